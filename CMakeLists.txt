cmake_minimum_required(VERSION 3.16)
# C is needed as well: PCL's VTK dependency probes MPI's C part.
project(msstereo VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(MSSTEREO_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MSSTEREO_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MSSTEREO_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(MSSTEREO_WITH_OPENCL "Build the OpenCL compute backend (kernels in cl/)" ON)
option(MSSTEREO_WITH_VULKAN "Build the Vulkan compute backend (shaders in shaders/)" ON)

add_compile_options(-Wall -Wextra)
# The matcher's inner loops (popcount, 16-bit min/add over disparities) need the CPU's vector
# units: on x86-64 the default is this machine's instruction set. Set MSSTEREO_MARCH to "" for a
# portable binary, or to e.g. "armv8.2-a" for a Jetson (see README, "Building for Jetson").
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set(MSSTEREO_MARCH "native" CACHE STRING "value of -march (empty: compiler default)")
else()
  set(MSSTEREO_MARCH "" CACHE STRING "value of -march (empty: compiler default)")
endif()
if(MSSTEREO_MARCH)
  add_compile_options(-march=${MSSTEREO_MARCH})
endif()
# libFuzzer harnesses of the file readers (tests/fuzz, run by tools/fuzz.sh in its own build
# folder; clang only): everything is built with the coverage instrumentation they need.
option(MSSTEREO_BUILD_FUZZ "Build the libFuzzer harnesses in tests/fuzz (clang)" OFF)
if(MSSTEREO_BUILD_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(MSSTEREO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Only the core and its tests, with nothing but OpenCV core/imgproc and yaml-cpp: the aarch64
# cross build of tools/cross_test.sh (cmake/core_only.cmake says what is in it).
option(MSSTEREO_CORE_ONLY "Build only the core library, its tests and msstereo_run_pair" OFF)
if(MSSTEREO_CORE_ONLY)
  include(${CMAKE_SOURCE_DIR}/cmake/core_only.cmake)
  return()
endif()

find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(PCL 1.10 REQUIRED COMPONENTS common io)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
# PNG in and out without imgcodecs (host/io/png_codec.hpp): libpng reads, libdeflate writes.
find_package(PNG REQUIRED)
# Cameras (GenICam: USB3 Vision, GigE Vision, in-process fakes) for `msstereo capture`.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)
pkg_check_modules(LIBDEFLATE REQUIRED IMPORTED_TARGET libdeflate)

# The library layers (README, "Library"): shared libraries by default, so a program linking one
# layer loads only that layer's dependencies (msstereo::core: OpenCV core + imgproc, and the
# OpenCL/Vulkan loaders when those backends are built).
option(BUILD_SHARED_LIBS "Build the msstereo layers as shared libraries" ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(GNUInstallDirs)
# Installed programs find the installed layers beside them.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
include(${CMAKE_SOURCE_DIR}/cmake/layers.cmake)

# Headers in host/ are each layer's own; tests, benchmarks and the CLI reach them through this
# build-tree-only target (never installed or exported).
add_library(msstereo_internal INTERFACE)
target_include_directories(msstereo_internal INTERFACE $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/host>)

set(MSSTEREO_LAYERS)
# msstereo_add_layer(NAME SOURCES...): library msstereo_NAME, alias msstereo::NAME, public
# headers in include/, its own and the other layers' internal headers from host/.
function(msstereo_add_layer name)
  add_library(msstereo_${name} ${ARGN})
  add_library(msstereo::${name} ALIAS msstereo_${name})
  set_target_properties(msstereo_${name} PROPERTIES EXPORT_NAME ${name}
                        OUTPUT_NAME msstereo_${name} VERSION ${PROJECT_VERSION}
                        SOVERSION ${PROJECT_VERSION_MAJOR})
  target_include_directories(msstereo_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(msstereo_${name} PRIVATE $<BUILD_INTERFACE:msstereo_internal>)
  # Calls inside a layer may be inlined as in a static build.
  target_compile_options(msstereo_${name} PRIVATE -fno-semantic-interposition)
  # Each layer names every library it needs: an undefined symbol fails its own link, not a
  # consumer's (the sanitizers' runtimes come with the executable, so not there).
  if(BUILD_SHARED_LIBS AND NOT MSSTEREO_SANITIZE AND NOT MSSTEREO_BUILD_FUZZ)
    target_link_options(msstereo_${name} PRIVATE -Wl,--no-undefined)
  endif()
  set(MSSTEREO_LAYERS ${MSSTEREO_LAYERS} msstereo_${name} PARENT_SCOPE)
endfunction()

msstereo_add_layer(core ${MSSTEREO_CORE_SOURCES})
target_link_libraries(msstereo_core PUBLIC opencv_core opencv_imgproc Threads::Threads)
target_compile_definitions(msstereo_core PUBLIC MSSTEREO_VERSION="${PROJECT_VERSION}")
# The core needs only system libraries: no RPATH (CMake cannot add one to a file built without).
set_target_properties(msstereo_core PROPERTIES INSTALL_RPATH "")
if(MSSTEREO_WITH_OPENCL)
  include(${CMAKE_SOURCE_DIR}/host/backends/opencl/backend.cmake)
endif()
if(MSSTEREO_WITH_VULKAN)
  include(${CMAKE_SOURCE_DIR}/host/backends/vulkan/backend.cmake)
endif()

msstereo_add_layer(io ${MSSTEREO_IO_SOURCES})
target_link_libraries(msstereo_io PUBLIC msstereo_core
  PRIVATE PNG::PNG PkgConfig::LIBDEFLATE yaml-cpp nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
# OpenCV's imgcodecs (the formats other than PNG) in a plugin that msstereo::io loads on first
# use, so that a program reading and writing PNG never loads it and the GDAL stack behind it
# (host/codecs/imgcodecs_plugin.hpp). A static build links it in.
if(BUILD_SHARED_LIBS)
  add_library(msstereo_imgcodecs MODULE ${MSSTEREO_HOST}/codecs/imgcodecs_plugin.cpp)
  target_include_directories(msstereo_imgcodecs PRIVATE ${MSSTEREO_HOST})
  target_link_libraries(msstereo_imgcodecs PRIVATE opencv_imgcodecs opencv_core)
  add_dependencies(msstereo_io msstereo_imgcodecs)
  install(TARGETS msstereo_imgcodecs LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
else()
  target_sources(msstereo_io PRIVATE ${MSSTEREO_HOST}/codecs/imgcodecs_plugin.cpp)
  target_compile_definitions(msstereo_io PRIVATE MSSTEREO_IMGCODECS_LINKED)
  target_link_libraries(msstereo_io PRIVATE opencv_imgcodecs)
endif()

msstereo_add_layer(cloud ${MSSTEREO_CLOUD_SOURCES})
# include/msstereo/cloud.hpp names PCL's types.
target_include_directories(msstereo_cloud SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})
target_compile_definitions(msstereo_cloud PUBLIC ${PCL_DEFINITIONS})
# PCL's headers and pcl_common only: the files are written without pcl_io (host/cloud/write_cloud.cpp).
target_link_libraries(msstereo_cloud PUBLIC msstereo_core ${PCL_COMMON_LIBRARIES} PRIVATE msstereo_io)

msstereo_add_layer(outputs ${MSSTEREO_OUTPUTS_SOURCES})
target_link_libraries(msstereo_outputs PUBLIC msstereo_io msstereo_cloud)

msstereo_add_layer(calib ${MSSTEREO_CALIB_SOURCES})
target_link_libraries(msstereo_calib PUBLIC msstereo_core
  PRIVATE msstereo_io opencv_calib3d opencv_features2d yaml-cpp nlohmann_json::nlohmann_json)

msstereo_add_layer(synth ${MSSTEREO_SYNTH_SOURCES})
target_link_libraries(msstereo_synth PUBLIC msstereo_core PRIVATE msstereo_io yaml-cpp)

msstereo_add_layer(eval ${MSSTEREO_EVAL_SOURCES})
target_link_libraries(msstereo_eval PUBLIC msstereo_io PRIVATE msstereo_synth
  nlohmann_json::nlohmann_json)

msstereo_add_layer(acquire ${MSSTEREO_ACQUIRE_SOURCES})
target_link_libraries(msstereo_acquire PUBLIC msstereo_core
  PRIVATE msstereo_outputs msstereo_calib PkgConfig::ARAVIS yaml-cpp nlohmann_json::nlohmann_json)

# Every layer at once, for programs that use them all.
add_library(msstereo_all INTERFACE)
add_library(msstereo::all ALIAS msstereo_all)
set_target_properties(msstereo_all PROPERTIES EXPORT_NAME all)
target_link_libraries(msstereo_all INTERFACE ${MSSTEREO_LAYERS})

# Install (README, "Library"): headers, the layers with exported targets (msstereoConfig.cmake,
# find_package(msstereo)), msstereo.pc for pkg-config, and the CLI. The layers that need PCL
# (cloud, outputs, acquire, all) are in their own export file, loaded only where PCL is found, so
# a program using msstereo::core needs nothing but OpenCV.
include(CMakePackageConfigHelpers)
set(MSSTEREO_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/msstereo)
install(TARGETS msstereo_core msstereo_io msstereo_calib msstereo_synth msstereo_eval
        EXPORT msstereoTargets)
install(TARGETS msstereo_cloud msstereo_outputs msstereo_acquire msstereo_all
        EXPORT msstereoPclTargets)
install(DIRECTORY ${CMAKE_SOURCE_DIR}/include/msstereo DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT msstereoTargets NAMESPACE msstereo:: DESTINATION ${MSSTEREO_CMAKE_DIR})
install(EXPORT msstereoPclTargets NAMESPACE msstereo:: DESTINATION ${MSSTEREO_CMAKE_DIR})
configure_package_config_file(${CMAKE_SOURCE_DIR}/cmake/msstereoConfig.cmake.in
  ${CMAKE_BINARY_DIR}/msstereoConfig.cmake INSTALL_DESTINATION ${MSSTEREO_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/msstereoConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/msstereoConfig.cmake ${CMAKE_BINARY_DIR}/msstereoConfigVersion.cmake
        DESTINATION ${MSSTEREO_CMAKE_DIR})
configure_file(${CMAKE_SOURCE_DIR}/cmake/msstereo.pc.in ${CMAKE_BINARY_DIR}/msstereo.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/msstereo.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
# `cpack -G DEB` in the build folder: a Debian package of the installed tree.
set(CPACK_PACKAGE_NAME msstereo)
set(CPACK_PACKAGE_CONTACT "msstereo developers")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Multispectral (RGB + NIR) stereo with vegetation labels")
include(CPack)

# The CLI's commands, a build-tree library the tests and ros/'s msstereo_bag call as well.
set(MSSTEREO_CLI_MAIN ${CMAKE_SOURCE_DIR}/host/cli/main.cpp)
list(REMOVE_ITEM MSSTEREO_CLI_SOURCES ${MSSTEREO_CLI_MAIN})
add_library(msstereo_commands STATIC ${MSSTEREO_CLI_SOURCES})
# Not imgcodecs: the CLI starts in 20 ms instead of 160 without it (see msstereo_imgcodecs).
set(MSSTEREO_OPENCV_WITHOUT_CODECS ${OpenCV_LIBS})
list(REMOVE_ITEM MSSTEREO_OPENCV_WITHOUT_CODECS opencv_imgcodecs)
target_link_libraries(msstereo_commands PUBLIC msstereo_all msstereo_internal
                      ${MSSTEREO_OPENCV_WITHOUT_CODECS} yaml-cpp nlohmann_json::nlohmann_json)
add_executable(msstereo_cli ${MSSTEREO_CLI_MAIN})
set_target_properties(msstereo_cli PROPERTIES OUTPUT_NAME msstereo)
target_link_libraries(msstereo_cli PRIVATE msstereo_commands)
install(TARGETS msstereo_cli)

# Real data lives beside the repository (../shared/data); tests read it by path.
set(MSSTEREO_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Folder of the shared real data sets")

if(MSSTEREO_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB MSSTEREO_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*.cpp)
  add_executable(msstereo_tests ${MSSTEREO_TEST_SOURCES})
  # imgcodecs and pcl_io to check our own PNG, TIFF, PCD and PLY files against OpenCV and PCL.
  target_link_libraries(msstereo_tests PRIVATE msstereo_commands ${OpenCV_LIBS} ${PCL_LIBRARIES}
                        PNG::PNG PkgConfig::LIBDEFLATE GTest::gtest GTest::gtest_main)
  target_compile_definitions(msstereo_tests PRIVATE
    MSSTEREO_DATA_DIR="${MSSTEREO_DATA_DIR}"
    MSSTEREO_CLI="$<TARGET_FILE:msstereo_cli>"
    MSSTEREO_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    # Driver caches of the backend tests (PoCL kernels, Mesa shaders) stay inside the build.
    MSSTEREO_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}/driver-cache")
  add_dependencies(msstereo_tests msstereo_cli)
  include(GoogleTest)
  gtest_discover_tests(msstereo_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  add_test(NAME Formatting COMMAND bash ${CMAKE_SOURCE_DIR}/tools/check_format.sh)
  if(NOT MSSTEREO_SANITIZE)
    # An outside project on the installed tree (tests/consumer); the sanitizer build's libraries
    # need the sanitizer runtime in every program, so not there.
    add_test(NAME InstalledConsumer
             COMMAND bash ${CMAKE_SOURCE_DIR}/tools/test_consumer.sh ${CMAKE_BINARY_DIR} ${MSSTEREO_DATA_DIR})
    set_tests_properties(InstalledConsumer PROPERTIES TIMEOUT 300)
  endif()
endif()

if(MSSTEREO_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB MSSTEREO_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
  if(MSSTEREO_BENCH_SOURCES)
    add_executable(msstereo_bench ${MSSTEREO_BENCH_SOURCES})
    target_link_libraries(msstereo_bench PRIVATE msstereo_all msstereo_internal ${OpenCV_LIBS}
                          benchmark::benchmark)
    target_compile_definitions(msstereo_bench PRIVATE MSSTEREO_BENCH_DATA_DIR="${MSSTEREO_DATA_DIR}")
  endif()
endif()

# msstereo_compare (tools/compare): msstereo against OpenCV StereoSGBM and the contrib census
# matcher on the same data; used by tools/make_results.sh for docs/RESULTS.md.
option(MSSTEREO_BUILD_COMPARE "Build msstereo_compare (needs OpenCV contrib's stereo module)" ON)
if(MSSTEREO_BUILD_COMPARE)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d stereo)
  add_executable(msstereo_compare tools/compare/compare_matchers.cpp)
  target_link_libraries(msstereo_compare PRIVATE msstereo_all msstereo_internal opencv_stereo
                        opencv_calib3d)
  target_compile_definitions(msstereo_compare PRIVATE
    MSSTEREO_COMPARE_DATA_DIR="${MSSTEREO_DATA_DIR}"
    MSSTEREO_COMPARE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()
if(MSSTEREO_BUILD_COMPARE AND MSSTEREO_BUILD_TESTS)
  # tests/test_evaluate_compare.cpp runs the tool on a crafted case.
  target_compile_definitions(msstereo_tests PRIVATE MSSTEREO_COMPARE="$<TARGET_FILE:msstereo_compare>")
  add_dependencies(msstereo_tests msstereo_compare)
endif()

if(MSSTEREO_BUILD_FUZZ)
  # The harnesses link only the readers and what they call (found with nm on the full library),
  # so the instrumented build stays a few minutes on a small machine.
  set(MSSTEREO_FUZZ_CORE
    acquire/acquisition_config acquire/weighted_luminance backends/cpu/cpu_backend
    backends/create_backend calib/implausible_calibration calib/load_stereo_calibration
    calib/opencv_safe_text calib/rectifier calib/ros_camera_info
    common/huge_page_memory config/config_choices config/config_yaml config/validate_config
    eval/read_disparity_map eval/score_disparity eval/score_point_matches io/atomic_write io/disparity16 io/pfm
    io/read_image io/png_codec io/opencv_codecs codecs/imgcodecs_plugin io/regular_file io/yaml_file matching/compute_descriptors
    matching/fuse_binary_costs matching/fused_prematch_costs matching/prematch_costs
    matching/subpixel_disparity preprocess/enhance_image
    preprocess/laplace_edges preprocess/robinson_edges synth/material_table
    synth/scene_spec_yaml)
  list(TRANSFORM MSSTEREO_FUZZ_CORE PREPEND ${CMAKE_SOURCE_DIR}/host/)
  list(TRANSFORM MSSTEREO_FUZZ_CORE APPEND .cpp)
  add_library(msstereo_fuzz_core STATIC ${MSSTEREO_FUZZ_CORE})
  target_include_directories(msstereo_fuzz_core PUBLIC ${CMAKE_SOURCE_DIR}/include
    PRIVATE ${CMAKE_SOURCE_DIR}/host)
  target_include_directories(msstereo_fuzz_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS}
    ${PCL_INCLUDE_DIRS})
  target_compile_definitions(msstereo_fuzz_core PUBLIC ${PCL_DEFINITIONS}
    MSSTEREO_VERSION="${PROJECT_VERSION}" MSSTEREO_IMGCODECS_LINKED)
  target_link_libraries(msstereo_fuzz_core PUBLIC ${OpenCV_LIBS} Eigen3::Eigen ${PCL_LIBRARIES}
    PNG::PNG PkgConfig::LIBDEFLATE
    yaml-cpp nlohmann_json::nlohmann_json Threads::Threads PkgConfig::ARAVIS)
  file(GLOB MSSTEREO_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz_*.cpp)
  foreach(source IN LISTS MSSTEREO_FUZZ_SOURCES)
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE msstereo_fuzz_core)
    target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/host)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()

# Python module `msstereo` (python/, pybind11): Config, Pipeline, evaluate, devices, PFM files.
option(MSSTEREO_WITH_PYTHON "Build the Python module (python/)" ON)
if(MSSTEREO_WITH_PYTHON)
  add_subdirectory(python)
endif()

# ROS 1 nodelet, node and msstereo_bag (ros/): built when Debian's ROS packages are found.
option(MSSTEREO_WITH_ROS "Build ros/ when the ROS 1 packages are installed" ON)
if(MSSTEREO_WITH_ROS)
  add_subdirectory(ros)
endif()
