# The Python module `msstereo` (pybind11): a thin layer over the library's public headers.
# Debian's python3-numpy and pybind11 belong to Debian's Python; one found first on PATH (pyenv, a
# virtual environment) may lack numpy or the headers (same default as ros/CMakeLists.txt).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python for the module and its test")
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

file(GLOB MSSTEREO_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(msstereo_python ${MSSTEREO_PYTHON_SOURCES})
# The import name is `msstereo`; the CMake target keeps its own name beside the library's.
set_target_properties(msstereo_python PROPERTIES OUTPUT_NAME msstereo
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
# The Pipeline and Config (core), files and pictures (io), scores (eval); the config table's
# internal header for the attribute names.
target_link_libraries(msstereo_python PRIVATE msstereo_core msstereo_io msstereo_eval
                                              msstereo_internal)
# Installed as lib/python3/dist-packages/msstereo*.so (Debian's layout), beside lib/'s layers.
set_target_properties(msstereo_python PROPERTIES INSTALL_RPATH "$ORIGIN/../..")
install(TARGETS msstereo_python LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages)

# A sanitized module only loads into a python with the ASan runtime preloaded (and Python's own
# allocations at exit read as leaks), so the sanitizer build (tools/test.sh --sanitize) leaves the
# test out; the regular build runs it.
if(MSSTEREO_BUILD_TESTS AND NOT MSSTEREO_SANITIZE)
  # The test compares the module with the CLI on real data: build msstereo_python and msstereo_cli.
  add_test(NAME PythonBindings
    COMMAND ${Python3_EXECUTABLE} -m unittest -v test_msstereo
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}/tests/python)
  set_tests_properties(PythonBindings PROPERTIES TIMEOUT 600 ENVIRONMENT
    "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=${CMAKE_BINARY_DIR}/python;MSSTEREO_CLI=$<TARGET_FILE:msstereo_cli>;MSSTEREO_DATA_DIR=${MSSTEREO_DATA_DIR}")
endif()
