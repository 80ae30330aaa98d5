# MSSTEREO_CORE_ONLY: the core of msstereo (matcher, preprocess, vegetation, the cpu backend, the
# Pipeline and its Config) with nothing but OpenCV core + imgproc and yaml-cpp, its unit tests
# (msstereo_core_tests), msstereo_run_pair (one real pair through the Pipeline) and
# msstereo_compare_disparity (for the cross-target comparison). This is what tools/cross_test.sh
# builds for aarch64; see the README, "Building for Jetson-class targets". Included from
# CMakeLists.txt, which stops after it.
#
# OpenCV is found module by module: its CMake package (libopencv-dev) lists every module and
# fails where only core and imgproc are present, as in the cross sysroot.
find_path(MSSTEREO_OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
find_library(MSSTEREO_OPENCV_CORE_LIB opencv_core)
find_library(MSSTEREO_OPENCV_IMGPROC_LIB opencv_imgproc)
if(NOT MSSTEREO_OPENCV_INCLUDE_DIR OR NOT MSSTEREO_OPENCV_CORE_LIB OR NOT MSSTEREO_OPENCV_IMGPROC_LIB)
  message(FATAL_ERROR "MSSTEREO_CORE_ONLY needs OpenCV core and imgproc (headers: "
                      "${MSSTEREO_OPENCV_INCLUDE_DIR}, core: ${MSSTEREO_OPENCV_CORE_LIB}, imgproc: "
                      "${MSSTEREO_OPENCV_IMGPROC_LIB})")
endif()
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)

# msstereo_core is the layer of the full build (cmake/layers.cmake, no device backends). Its tests
# also need the scene renderer, the disparity score, the PFM writer and the config loader with the
# regular-file and YAML-file checks: those files of the io, synth and eval layers form
# msstereo_core_support here. Everything else (PCL clouds, Aravis cameras, JSON, calib3d,
# imgcodecs, the OpenCL and Vulkan backends, the CLI) is left out.
include(${CMAKE_SOURCE_DIR}/cmake/layers.cmake)
add_library(msstereo_core STATIC ${MSSTEREO_CORE_SOURCES})
target_include_directories(msstereo_core PUBLIC ${CMAKE_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_SOURCE_DIR}/host)
target_include_directories(msstereo_core SYSTEM PUBLIC ${MSSTEREO_OPENCV_INCLUDE_DIR})
target_compile_definitions(msstereo_core PUBLIC MSSTEREO_VERSION="${PROJECT_VERSION}")
target_link_libraries(msstereo_core PUBLIC ${MSSTEREO_OPENCV_IMGPROC_LIB}
                                           ${MSSTEREO_OPENCV_CORE_LIB} Threads::Threads)
set(MSSTEREO_CORE_SUPPORT io/pfm io/atomic_write io/regular_file io/yaml_file config/config_yaml
    synth/render_scene synth/named_scenes synth/materials synth/material_table
    synth/scene_spec_yaml eval/score_disparity)
list(TRANSFORM MSSTEREO_CORE_SUPPORT PREPEND ${CMAKE_SOURCE_DIR}/host/)
list(TRANSFORM MSSTEREO_CORE_SUPPORT APPEND .cpp)
add_library(msstereo_core_support STATIC ${MSSTEREO_CORE_SUPPORT})
target_include_directories(msstereo_core_support PRIVATE ${CMAKE_SOURCE_DIR}/host)
target_link_libraries(msstereo_core_support PUBLIC msstereo_core yaml-cpp)

# The cross-target comparison on a real pair (tools/cross_test.sh).
add_executable(msstereo_run_pair tools/cross/run_pair.cpp)
target_link_libraries(msstereo_run_pair PRIVATE msstereo_core_support)
add_executable(msstereo_compare_disparity tools/cross/compare_disparity.cpp)
target_link_libraries(msstereo_compare_disparity PRIVATE msstereo_core_support)
if(CMAKE_CROSSCOMPILING_EMULATOR)
  # The toolchain file's emulator command as a script, so tools/cross_test.sh runs the cross-built
  # programs exactly as ctest runs the tests.
  list(JOIN CMAKE_CROSSCOMPILING_EMULATOR "' '" MSSTEREO_EMULATOR_WORDS)
  file(WRITE ${CMAKE_BINARY_DIR}/emulator.sh
       "#!/bin/sh\nexec '${MSSTEREO_EMULATOR_WORDS}' \"$@\"\n")
endif()

set(MSSTEREO_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Folder of the shared real data sets")
if(MSSTEREO_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  # The test files named for a core stage, so that a new one (test_matching_simd.cpp, ...) is
  # cross-tested without an edit here; such a file must need no more than the core.
  set(MSSTEREO_CORE_TEST_FILES)
  foreach(stem matching aggregat sgm preprocess vegetation pipeline config)
    file(GLOB files CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/test_${stem}*.cpp)
    list(APPEND MSSTEREO_CORE_TEST_FILES ${files})
  endforeach()
  add_executable(msstereo_core_tests ${MSSTEREO_CORE_TEST_FILES} tools/cross/sequential_test_main.cpp)
  target_link_libraries(msstereo_core_tests PRIVATE msstereo_core_support GTest::gtest)
  target_include_directories(msstereo_core_tests PRIVATE ${CMAKE_SOURCE_DIR}/host)
  target_compile_definitions(msstereo_core_tests PRIVATE MSSTEREO_DATA_DIR="${MSSTEREO_DATA_DIR}")
  include(GoogleTest)
  gtest_discover_tests(msstereo_core_tests DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)
endif()
