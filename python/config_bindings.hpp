// msstereo.Config for Python: every key of the C++ Config, by the names of the YAML file.
#pragma once

#include <pybind11/pybind11.h>

namespace msstereo::python {

/// Adds Config (and its section type) to the module.
void bindConfig(pybind11::module_& m);

}  // namespace msstereo::python
