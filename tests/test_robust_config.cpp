// Robustness of the configuration (issue 12, items 6, 11, 12, 13, 20, 21): every numeric key has
// one range, in the table the loader, the checks and --print-config share; NaN, inf and values
// outside the range are refused naming the file and the key; YAML complex and duplicate keys are
// refused naming the file and the line.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "config/config_table.hpp"
#include "msstereo/config.hpp"
#include "msstereo/config_file.hpp"
#include "msstereo/scene.hpp"
#include "msstereo/types.hpp"
#include "test_robust_support.hpp"

namespace {

using msstereo::Config;
using msstereo::InputError;

// One numeric key of the table with its range, as the tests walk it.
struct NumericKey {
  std::string section, key;
  double lo, hi;
  bool integer;
  std::string full() const { return section.empty() ? key : section + "." + key; }
};

struct Collector {
  std::string section_name;
  std::vector<NumericKey> keys;
  void section(const std::string& name, const std::string&) { section_name = name; }
  template <class T>
  void field(const std::string& key, T&, T lo, T hi, const std::string&) {
    keys.push_back({section_name, key, double(lo), double(hi), std::is_integral_v<T>});
  }
  template <class T>
  void field(const std::string&, T&, const std::string&) {}
  void end() {}
};

std::vector<NumericKey> numericKeys() {
  Config c;
  Collector v;
  msstereo::detail::visitConfig(c, v);
  return v.keys;
}

std::string yamlFor(const NumericKey& k, const std::string& value) {
  return k.section.empty() ? k.key + ": " + value + "\n"
                           : k.section + ":\n  " + k.key + ": " + value + "\n";
}

std::string number(double v, bool integer) {
  std::ostringstream s;
  s.precision(17);
  if (integer)
    s << static_cast<long long>(v);
  else
    s << v;
  return s.str();
}

class ConfigRangeTable : public msstereo::test::RobustTest {
 protected:
  // loadConfig on `text`; "" when it loads, else the message.
  std::string loadError(const std::string& text) {
    writeText("c.yaml", text);
    try {
      msstereo::loadConfig(path("c.yaml"));
      return "";
    } catch (const InputError& e) {
      return e.what();
    }
  }
};

TEST_F(ConfigRangeTable, TableCoversEveryNumericKeyThePrinterWrites) {
  // Every "key: number" line of --print-config is in the table, so no key escapes the checks.
  const std::string yaml = msstereo::configToYaml(Config{});
  std::size_t numeric_lines = 0;
  std::istringstream in(yaml);
  for (std::string line; std::getline(in, line);) {
    const auto colon = line.find(": ");
    // `device: 0` is a string (an index or part of a name) that only looks like a number.
    if (colon == std::string::npos || line[0] == '#' || line.rfind("device:", 0) == 0) continue;
    const std::string value = line.substr(colon + 2, line.find("  #") - colon - 2);
    char* end = nullptr;
    std::strtod(value.c_str(), &end);
    if (!value.empty() && *end == '\0') ++numeric_lines;
  }
  EXPECT_EQ(numeric_lines, numericKeys().size());
  EXPECT_GT(numericKeys().size(), 40u);
}

TEST_F(ConfigRangeTable, EveryNumericKeyRefusesNanInfAndOutOfRange) {
  for (const NumericKey& k : numericKeys()) {
    SCOPED_TRACE(k.full());
    // Both ends of the range load, except where a rule between two keys (sgm_p1 <= sgm_p2,
    // blue_hue_min <= blue_hue_max, the traversability grid's range_min < range_max and
    // free_max_height <= grass_max_height) objects to one end against the other key's default.
    const std::string f = k.full();
    if (f != "aggregation.sgm_p1" && f != "sky.blue_hue_min" && f != "traversability.range_min" &&
        f != "traversability.free_max_height")
      EXPECT_EQ(loadError(yamlFor(k, number(k.hi, k.integer))), "");
    if (f != "aggregation.sgm_p2" && f != "sky.blue_hue_max" && f != "traversability.range_max" &&
        f != "traversability.grass_max_height")
      EXPECT_EQ(loadError(yamlFor(k, number(k.lo, k.integer))), "")
          << "lower end " << number(k.lo, k.integer);
    const double step = k.integer ? 1.0 : std::max(1e-6, 1e-3 * (k.hi - k.lo));
    for (const double bad : {k.lo - step, k.hi + step}) {
      const std::string e = loadError(yamlFor(k, number(bad, k.integer)));
      EXPECT_NE(e.find(k.full()), std::string::npos) << number(bad, k.integer) << ": " << e;
      EXPECT_NE(e.find(path("c.yaml")), std::string::npos) << e;
    }
    if (!k.integer)
      for (const char* bad : {".nan", ".inf", "-.inf"}) {
        const std::string e = loadError(yamlFor(k, bad));
        EXPECT_NE(e.find(k.full()), std::string::npos) << bad << ": " << e;
      }
  }
}

TEST_F(ConfigRangeTable, PrintConfigDocumentsEachRange) {
  const std::string yaml = msstereo::configToYaml(Config{});
  for (const NumericKey& k : numericKeys()) {
    const std::string range = "[" + number(k.lo, k.integer) + " .. ";
    const auto at = yaml.find("\n" + std::string(k.section.empty() ? "" : "  ") + k.key + ": ",
                              k.section.empty() ? 0 : yaml.find("\n" + k.section + ":"));
    ASSERT_NE(at, std::string::npos) << k.full();
    const std::string line = yaml.substr(at + 1, yaml.find('\n', at + 1) - at - 1);
    EXPECT_NE(line.find("["), std::string::npos) << line;
  }
}

// Issue 12 item 6: the values that used to change the output silently.
TEST_F(ConfigRangeTable, IssueValuesAreRefused) {
  for (const auto& [text, key] : std::vector<std::pair<std::string, std::string>>{
           {"refine_cluster:\n  confident_cost: .nan\n", "refine_cluster.confident_cost"},
           {"superpixel:\n  cost_tolerance: .nan\n", "superpixel.cost_tolerance"},
           {"sky:\n  blur_sigma: -5\n", "sky.blur_sigma"},
           {"sky:\n  downscale: 1000\n", "sky.downscale"},
           {"exclusion:\n  gray_card_rows: 100000\n", "exclusion.gray_card_rows"},
           // item 11, 12, 13: crash, endless drawPattern loop, unbounded loops and allocation
           {"threads: 100000\n", "threads"},
           {"descriptor:\n  area_sigma: .inf\n", "descriptor.area_sigma"},
           {"descriptor:\n  local_sigma: .inf\n", "descriptor.local_sigma"},
           {"descriptor:\n  local_sigma: 1e-9\n", "descriptor.local_sigma"},
           {"descriptor:\n  area_sigma: 1e300\n", "descriptor.area_sigma"},
           {"refine_vote:\n  iterations: 2000000000\n", "refine_vote.iterations"},
           {"enhance:\n  clahe_tiles: 100000\n", "enhance.clahe_tiles"}}) {
    const std::string e = loadError(text);
    EXPECT_NE(e.find(key), std::string::npos) << text << " -> " << e;
  }
}

TEST_F(ConfigRangeTable, PrintConfigNeverPrintsNan) {
  Config c;
  c.refine_vote.hue_tolerance = std::numeric_limits<double>::quiet_NaN();
  const std::string yaml = msstereo::configToYaml(c);
  EXPECT_EQ(yaml.find("nan.0"), std::string::npos);
  EXPECT_NE(yaml.find("hue_tolerance: .nan"), std::string::npos);
  // And the CLI refuses such a config before printing it.
  writeText("nan.yaml", "refine_vote:\n  hue_tolerance: .nan\n");
  const auto r = run({"process", "--config", path("nan.yaml"), "--print-config"});
  expectError(r, {path("nan.yaml"), "refine_vote.hue_tolerance"});
  EXPECT_EQ(r.out.find("nan"), std::string::npos) << r.out;
  // A --threads out of range on the command line too.
  expectError(run({"process", "--threads", "65537", "--print-config"}), {"threads"});
}

TEST_F(ConfigRangeTable, ComplexAndDuplicateKeysAreRefusedNamingFileAndLine) {
  const std::string dup =
      loadError("max_disparity: 20\nsky:\n  enabled: true\nmax_disparity: 30\n");
  EXPECT_NE(dup.find("max_disparity"), std::string::npos) << dup;
  EXPECT_NE(dup.find("twice"), std::string::npos) << dup;
  EXPECT_NE(dup.find("line 4"), std::string::npos) << dup;
  const std::string nested = loadError("sky:\n  downscale: 2\n  downscale: 3\n");
  EXPECT_NE(nested.find("downscale"), std::string::npos) << nested;
  const std::string complex = loadError("? [a, b]\n: 3\n");
  EXPECT_NE(complex.find(path("c.yaml")), std::string::npos) << complex;
  EXPECT_NE(complex.find("key"), std::string::npos) << complex;
  // Through the CLI: exit 2 (it was an internal error, exit 1).
  writeText("complex.yaml", "? [a, b]\n: 3\n");
  expectError(run({"process", "--config", path("complex.yaml"), "--print-config"}),
              {path("complex.yaml")});
}

// yaml-cpp kept a NUL inside a value (`device: or<NUL>` loaded as "or\0", which printed and loaded
// back as "or"; found by fuzz_config): every YAML loader refuses C0 control characters but tab,
// line feed and carriage return, and DEL, naming the file and the line.
TEST_F(ConfigRangeTable, ControlCharactersAreRefusedNamingFileAndLine) {
  const std::string nul = loadError(std::string("backend: cpu\ndevice: or\0\n", 25));
  EXPECT_NE(nul.find(path("c.yaml")), std::string::npos) << nul;
  EXPECT_NE(nul.find("line 2"), std::string::npos) << nul;
  EXPECT_NE(nul.find("0x00"), std::string::npos) << nul;
  const std::string esc = loadError("# a comment\n\nthreads: 1\x1b\n");
  EXPECT_NE(esc.find("line 3"), std::string::npos) << esc;
  EXPECT_NE(esc.find("0x1B"), std::string::npos) << esc;
  EXPECT_NE(loadError("threads: 1\x7f\n").find("0x7F"), std::string::npos);
  // Tab, CR LF and non-ASCII UTF-8 (in a comment) still load.
  writeText("ok.yaml", "# caf\xc3\xa9\r\nthreads:\t1\r\n");
  EXPECT_EQ(msstereo::loadConfig(path("ok.yaml")).threads, 1);
  writeText("scene3.yaml", std::string("name: a\0b\n", 10));
  expectError(run({"synth", "--scene", path("scene3.yaml"), "--out", path("s")}),
              {path("scene3.yaml"), "line 1", "0x00"});
  EXPECT_FALSE(std::filesystem::exists(path("s")));
}

TEST_F(ConfigRangeTable, ComplexAndDuplicateKeysInSceneAndCaptureFiles) {
  writeText("scene.yaml", "name: a\nname: b\n");
  expectError(run({"synth", "--scene", path("scene.yaml"), "--out", path("s")}),
              {path("scene.yaml"), "name"});
  writeText("scene2.yaml", "? [a, b]\n: 1\n");
  expectError(run({"synth", "--scene", path("scene2.yaml"), "--out", path("s")}),
              {path("scene2.yaml")});
  EXPECT_FALSE(std::filesystem::exists(path("s")));
  writeText("cap.yaml", "? [a, b]\n: 1\n");
  expectError(
      run({"capture", "--fake", "--config", path("cap.yaml"), "--out", path("k"), "--frames", "1"}),
      {path("cap.yaml")});
  writeText("cap2.yaml", "buffers: 4\nbuffers: 5\n");
  expectError(run({"capture", "--fake", "--config", path("cap2.yaml"), "--out", path("k"),
                   "--frames", "1"}),
              {path("cap2.yaml"), "buffers"});
}

// Item 8: a NaN position dropped the object and wrote a scene.yaml that did not load again.
TEST_F(ConfigRangeTable, SceneFileRefusesNonFiniteNumbers) {
  writeText("nan.yaml",
            "name: n\nrig: {width: 64, height: 48}\nobjects:\n"
            "  - {type: cylinder, x: .nan, z: 2, radius: 0.05, height: 1}\n");
  expectError(run({"synth", "--scene", path("nan.yaml"), "--out", path("s")}),
              {path("nan.yaml"), "objects[0].x"});
  EXPECT_FALSE(std::filesystem::exists(path("s")));
  writeText("inf.yaml", "name: n\nrig: {width: 64, height: 48, focal_px: .inf}\n");
  expectError(run({"synth", "--scene", path("inf.yaml"), "--out", path("s")}),
              {path("inf.yaml"), "focal_px"});
}

// Item 8: object_ids.png is 16 bit (0 sky, 1 card, 2 ground, then objects and grass patches);
// more objects and patches than its ids wrapped around and gave the last patch id 0, the sky's.
TEST_F(ConfigRangeTable, SceneWithMoreObjectsThanObjectIdsIsRefused) {
  msstereo::SceneSpec spec = msstereo::namedScene("post-hedge");
  msstereo::GrassPatch tiny;  // 1 cm square: a few blades in all, far below the blade limit
  tiny.x0 = 0, tiny.x1 = 0.01, tiny.z0 = 1, tiny.z1 = 1.01, tiny.density = 1;
  const std::size_t ids = 65535 - msstereo::kObjectIdFirst + 1;  // 3 .. 65535
  spec.grass.resize(ids - 1 - spec.objects.size(), tiny);
  EXPECT_NO_THROW(msstereo::validateSceneSpec(spec, "many"));
  spec.grass.resize(ids + 1 - spec.objects.size(), tiny);  // the last one would get id 0
  try {
    msstereo::validateSceneSpec(spec, "many");
    ADD_FAILURE() << "accepted " << spec.objects.size() + spec.grass.size() << " ids";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("object_ids.png"), std::string::npos) << e.what();
  }
}

}  // namespace
