// The attributes are not listed here: they are found by walking the one table of Config keys
// (host/config/config_table.hpp) that the YAML loader, validateConfig and --print-config use, so
// a key added there appears in Python with the same name, type and place.
#include "config_bindings.hpp"

#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "config/config_table.hpp"
#include "msstereo/config.hpp"
#include "msstereo/config_file.hpp"

namespace py = pybind11;

namespace msstereo::python {
namespace {

using ConfigPtr = std::shared_ptr<Config>;

// Calls `f(ref)` on the field `key` of section `section` ("" = top level); false if none.
template <class F>
struct FieldFinder {
  const std::string& wanted_section;
  const std::string& wanted_key;
  F& f;
  std::string current;
  bool found = false;

  void section(const std::string& name, const std::string&) { current = name; }
  template <class T>
  void field(const std::string& key, T& ref, T, T, const std::string& comment) {
    field(key, ref, comment);
  }
  template <class T>
  void field(const std::string& key, T& ref, const std::string&) {
    if (!found && current == wanted_section && key == wanted_key) {
      found = true;
      f(ref);
    }
  }
  void end() {}
};

template <class F>
bool withField(Config& c, const std::string& section, const std::string& key, F f) {
  FieldFinder<F> finder{section, key, f, "", false};
  detail::visitConfig(c, finder);
  return finder.found;
}

// Names of the sections, or of the keys of one section ("" = the top-level keys).
struct NameLister {
  const std::string* of_section = nullptr;  // nullptr: list sections
  std::vector<std::string> names;
  std::string current;

  void section(const std::string& name, const std::string&) {
    current = name;
    if (!of_section) names.push_back(name);
  }
  template <class T>
  void field(const std::string& key, T&, T, T, const std::string&) {
    add(key);
  }
  template <class T>
  void field(const std::string& key, T&, const std::string&) {
    add(key);
  }
  void add(const std::string& key) {
    if (of_section && current == *of_section) names.push_back(key);
  }
  void end() {}
};

std::vector<std::string> sectionNames() {
  Config c;
  NameLister l;
  detail::visitConfig(c, l);
  return l.names;
}

std::vector<std::string> keyNames(const std::string& section) {
  Config c;
  NameLister l{&section, {}, ""};
  detail::visitConfig(c, l);
  return l.names;
}

bool isSection(const std::string& name) {
  for (const std::string& s : sectionNames())
    if (s == name) return true;
  return false;
}

std::string fullName(const std::string& section, const std::string& key) {
  return section.empty() ? key : section + "." + key;
}

py::object getField(Config& c, const std::string& section, const std::string& key) {
  py::object out;
  const bool found = withField(c, section, key, [&](auto& ref) {
    // A choice (an enum in C++) is seen as its YAML string.
    if constexpr (std::is_enum_v<std::decay_t<decltype(ref)>>)
      out = py::str(toString(ref));
    else
      out = py::cast(ref);
  });
  if (!found) throw py::attribute_error("Config has no key '" + fullName(section, key) + "'");
  return out;
}

// Only the Python type of the field's C++ type is taken (an int where a float is wanted is fine;
// a float or a string for an int, or 1 for a bool, is a TypeError naming the key). Ranges are
// checked by validate() and Pipeline(), as for a YAML file.
void setField(Config& c, const std::string& section, const std::string& key, py::handle value) {
  const std::string full = fullName(section, key);
  const bool found = withField(c, section, key, [&](auto& ref) {
    using T = std::decay_t<decltype(ref)>;
    const bool ok = std::is_same_v<T, bool> ? py::isinstance<py::bool_>(value)
                    : std::is_same_v<T, int>
                        ? py::isinstance<py::int_>(value) && !py::isinstance<py::bool_>(value)
                    : std::is_same_v<T, double>
                        ? (py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value)) &&
                              !py::isinstance<py::bool_>(value)
                    : std::is_same_v<T, std::string> || std::is_enum_v<T>
                        ? py::isinstance<py::str>(value)
                        : false;
    if (!ok)
      throw py::type_error("Config key '" + full + "' must be " +
                           (std::is_same_v<T, bool>     ? "a bool"
                            : std::is_same_v<T, int>    ? "an int"
                            : std::is_same_v<T, double> ? "a float"
                                                        : "a str") +
                           ", got " +
                           std::string(py::str(py::type::handle_of(value).attr("__name__"))));
    try {
      if constexpr (std::is_enum_v<T>)
        parseChoice(value.cast<std::string>(), ref);  // InputError (ValueError) lists the choices
      else
        ref = value.cast<T>();
    } catch (const py::cast_error&) {
      // e.g. an int too large for the C++ int
      throw py::value_error("Config key '" + full + "': value out of range for its type");
    }
  });
  if (!found) throw py::attribute_error("Config has no key '" + full + "'");
}

// One section of a Config (cfg.sky, cfg.pixel, ...): reads and writes go to the Config itself.
struct Section {
  ConfigPtr config;
  std::string name;
};

py::dict toDict(Config& c) {
  py::dict d;
  for (const std::string& key : keyNames("")) d[py::str(key)] = getField(c, "", key);
  for (const std::string& s : sectionNames()) {
    py::dict sd;
    for (const std::string& key : keyNames(s)) sd[py::str(key)] = getField(c, s, key);
    d[py::str(s)] = sd;
  }
  return d;
}

}  // namespace

void bindConfig(py::module_& m) {
  py::class_<Section>(m, "ConfigSection",
                      "One section of a Config (e.g. cfg.sky); its attributes are the section's "
                      "YAML keys. Writes go to the Config it came from.")
      .def("__getattr__",
           [](Section& s, const std::string& key) { return getField(*s.config, s.name, key); })
      .def("__setattr__", [](Section& s, const std::string& key,
                             py::handle value) { setField(*s.config, s.name, key, value); })
      .def("__dir__", [](const Section& s) { return keyNames(s.name); })
      .def("__repr__", [](const Section& s) {
        py::dict d;
        for (const std::string& key : keyNames(s.name))
          d[py::str(key)] = getField(*s.config, s.name, key);
        return "ConfigSection('" + s.name + "', " + std::string(py::repr(d)) + ")";
      });

  py::class_<Config, ConfigPtr>(
      m, "Config",
      "Every tunable of the pipeline, defaults as `msstereo process --print-config` prints them. "
      "Attributes are the YAML keys: top-level keys (cfg.max_disparity, cfg.backend) and sections "
      "(cfg.sky.enabled, cfg.pixel.min_confidence). Choices (backend, aggregation.method) are "
      "strings; an unknown one raises InputError at once. Ranges are "
      "checked by validate() and by Pipeline(cfg), not on assignment.")
      .def(py::init<>())
      .def_static(
          "load",
          [](const std::string& path) {
            // Checked on loading (loadConfig validates): a file never gives a Config that the
            // pipeline refuses later.
            return std::make_shared<Config>(loadConfig(path));
          },
          py::arg("path"),
          "Loads a YAML file on top of the defaults (any subset of keys) and validates it; "
          "raises InputError (a ValueError) naming the file and the key.")
      .def(
          "to_yaml", [](const Config& c) { return configToYaml(c); },
          "The config as YAML (every key, with comments), loadable by Config.load.")
      .def(
          "validate", [](const Config& c) { validateConfig(c); },
          "Raises InputError (a ValueError) naming the first key out of range.")
      .def(
          "copy", [](const Config& c) { return std::make_shared<Config>(c); }, "A deep copy.")
      .def(
          "to_dict", [](Config& c) { return toDict(c); }, "Every key as a nested dict (a copy).")
      .def("__getattr__",
           [](const ConfigPtr& c, const std::string& name) -> py::object {
             if (isSection(name)) return py::cast(Section{c, name});
             return getField(*c, "", name);
           })
      .def("__setattr__",
           [](Config& c, const std::string& name, py::handle value) {
             if (isSection(name))
               throw py::attribute_error("Config: '" + name +
                                         "' is a section; set its keys, e.g. cfg." + name + "." +
                                         keyNames(name).front());
             setField(c, "", name, value);
           })
      .def("__dir__",
           [](const Config&) {
             std::vector<std::string> names = keyNames("");
             for (const std::string& s : sectionNames()) names.push_back(s);
             for (const char* method : {"load", "to_yaml", "validate", "copy", "to_dict"})
               names.push_back(method);
             return names;
           })
      .def("__repr__", [](const Config& c) {
        return "<msstereo.Config max_disparity=" + std::to_string(c.max_disparity) + " backend='" +
               toString(c.backend) + "'>";
      });
}

}  // namespace msstereo::python
