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

find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(PCL 1.10 REQUIRED COMPONENTS common io)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
# Cameras (GenICam: USB3 Vision, GigE Vision, in-process fakes) for `msstereo capture`.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET aravis-0.8)

file(GLOB_RECURSE MSSTEREO_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/*.cpp)
list(FILTER MSSTEREO_SOURCES EXCLUDE REGEX ".*/host/cli/main\\.cpp$")
if(NOT MSSTEREO_WITH_OPENCL)
  list(FILTER MSSTEREO_SOURCES EXCLUDE REGEX ".*/host/backends/opencl/.*")
endif()
if(NOT MSSTEREO_WITH_VULKAN)
  list(FILTER MSSTEREO_SOURCES EXCLUDE REGEX ".*/host/backends/vulkan/.*")
endif()

# Compute kernels are embedded into the library at build time.
set(MSSTEREO_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
if(MSSTEREO_WITH_OPENCL)
  find_package(OpenCL REQUIRED)
  file(GLOB MSSTEREO_CL_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cl/*.cl)
  set(MSSTEREO_CL_EMBEDDED ${MSSTEREO_GENERATED_DIR}/opencl_source.cpp)
  add_custom_command(OUTPUT ${MSSTEREO_CL_EMBEDDED}
    COMMAND ${CMAKE_COMMAND} "-DSOURCES=${MSSTEREO_CL_SOURCES}" -DOUTPUT=${MSSTEREO_CL_EMBEDDED}
            -P ${CMAKE_SOURCE_DIR}/cl/embed_opencl.cmake
    DEPENDS ${MSSTEREO_CL_SOURCES} ${CMAKE_SOURCE_DIR}/cl/embed_opencl.cmake
    COMMENT "Embedding OpenCL kernels" VERBATIM)
  list(APPEND MSSTEREO_SOURCES ${MSSTEREO_CL_EMBEDDED})
endif()
if(MSSTEREO_WITH_VULKAN)
  find_package(Vulkan REQUIRED)
  find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
  find_program(SPIRV_VAL spirv-val REQUIRED)
  file(GLOB MSSTEREO_SHADERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/*.comp)
  file(GLOB MSSTEREO_SHADER_INCLUDES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/*.glsl)
  file(MAKE_DIRECTORY ${MSSTEREO_GENERATED_DIR}/shaders)
  foreach(shader IN LISTS MSSTEREO_SHADERS)
    get_filename_component(stem ${shader} NAME_WE)
    set(spv ${MSSTEREO_GENERATED_DIR}/shaders/${stem}.spv)
    set(header ${MSSTEREO_GENERATED_DIR}/shaders/${stem}_spv.h)
    # Compile, validate (a shader spirv-val rejects fails the build), then embed as uint32_t[].
    add_custom_command(OUTPUT ${header}
      COMMAND ${GLSLANG_VALIDATOR} -V --quiet ${shader} -o ${spv}
      COMMAND ${SPIRV_VAL} --target-env vulkan1.0 ${spv}
      COMMAND ${GLSLANG_VALIDATOR} -V --quiet --vn kSpirv_${stem} ${shader} -o ${header}
      DEPENDS ${shader} ${MSSTEREO_SHADER_INCLUDES}
      COMMENT "Compiling and validating shader ${stem}.comp" VERBATIM)
    list(APPEND MSSTEREO_SHADER_HEADERS ${header})
  endforeach()
  list(APPEND MSSTEREO_SOURCES ${MSSTEREO_SHADER_HEADERS})
endif()

add_library(msstereo STATIC ${MSSTEREO_SOURCES})
target_include_directories(msstereo PUBLIC ${CMAKE_SOURCE_DIR}/include PRIVATE ${CMAKE_SOURCE_DIR}/host)
target_include_directories(msstereo SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS})
target_compile_definitions(msstereo PUBLIC ${PCL_DEFINITIONS}
  MSSTEREO_VERSION="${PROJECT_VERSION}")
target_link_libraries(msstereo PUBLIC ${OpenCV_LIBS} Eigen3::Eigen ${PCL_LIBRARIES}
  yaml-cpp nlohmann_json::nlohmann_json Threads::Threads)
target_link_libraries(msstereo PRIVATE PkgConfig::ARAVIS)
if(MSSTEREO_WITH_OPENCL)
  # OpenCL 1.2 is what PoCL's and most GPU drivers' compilers accept; 300/120 does not compile
  # with Debian's opencl.hpp.
  target_compile_definitions(msstereo PUBLIC MSSTEREO_WITH_OPENCL=1
    PRIVATE CL_HPP_TARGET_OPENCL_VERSION=120 CL_HPP_MINIMUM_OPENCL_VERSION=120
            CL_HPP_ENABLE_EXCEPTIONS=1)
  target_link_libraries(msstereo PRIVATE OpenCL::OpenCL)
endif()
if(MSSTEREO_WITH_VULKAN)
  target_compile_definitions(msstereo PUBLIC MSSTEREO_WITH_VULKAN=1)
  target_include_directories(msstereo PRIVATE ${MSSTEREO_GENERATED_DIR})
  target_link_libraries(msstereo PRIVATE Vulkan::Vulkan)
endif()

add_executable(msstereo_cli host/cli/main.cpp)
set_target_properties(msstereo_cli PROPERTIES OUTPUT_NAME msstereo)
target_link_libraries(msstereo_cli PRIVATE msstereo)
target_include_directories(msstereo_cli PRIVATE ${CMAKE_SOURCE_DIR}/host)

# Real data lives beside the repository (../shared/data); tests read it by path.
set(MSSTEREO_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Folder of the shared real data sets")

if(MSSTEREO_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB MSSTEREO_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*.cpp)
  add_executable(msstereo_tests ${MSSTEREO_TEST_SOURCES})
  target_link_libraries(msstereo_tests PRIVATE msstereo GTest::gtest GTest::gtest_main)
  target_include_directories(msstereo_tests PRIVATE ${CMAKE_SOURCE_DIR}/host)
  target_compile_definitions(msstereo_tests PRIVATE
    MSSTEREO_DATA_DIR="${MSSTEREO_DATA_DIR}"
    MSSTEREO_CLI="$<TARGET_FILE:msstereo_cli>"
    # Driver caches of the backend tests (PoCL kernels, Mesa shaders) stay inside the build.
    MSSTEREO_TEST_CACHE_DIR="${CMAKE_BINARY_DIR}/driver-cache")
  add_dependencies(msstereo_tests msstereo_cli)
  include(GoogleTest)
  gtest_discover_tests(msstereo_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()

if(MSSTEREO_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB MSSTEREO_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
  if(MSSTEREO_BENCH_SOURCES)
    add_executable(msstereo_bench ${MSSTEREO_BENCH_SOURCES})
    target_link_libraries(msstereo_bench PRIVATE msstereo benchmark::benchmark)
    target_include_directories(msstereo_bench PRIVATE ${CMAKE_SOURCE_DIR}/host)
    target_compile_definitions(msstereo_bench PRIVATE MSSTEREO_BENCH_DATA_DIR="${MSSTEREO_DATA_DIR}")
  endif()
endif()

# msstereo_compare (tools/compare): msstereo against OpenCV StereoSGBM and the contrib census
# matcher on the same data; used by tools/make_results.sh for docs/RESULTS.md.
option(MSSTEREO_BUILD_COMPARE "Build msstereo_compare (needs OpenCV contrib's stereo module)" ON)
if(MSSTEREO_BUILD_COMPARE)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d stereo)
  add_executable(msstereo_compare tools/compare/compare_matchers.cpp)
  target_link_libraries(msstereo_compare PRIVATE msstereo opencv_stereo)
  target_include_directories(msstereo_compare PRIVATE ${CMAKE_SOURCE_DIR}/host)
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
    backends/create_backend calib/load_stereo_calibration calib/rectifier calib/ros_camera_info
    common/advise_huge_pages config/config_yaml config/validate_config eval/read_disparity_map
    eval/score_disparity eval/score_point_matches io/atomic_write io/disparity16 io/pfm
    io/read_image io/regular_file io/yaml_file matching/compute_descriptors
    matching/prematch_costs matching/subpixel_disparity preprocess/enhance_image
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
    MSSTEREO_VERSION="${PROJECT_VERSION}")
  target_link_libraries(msstereo_fuzz_core PUBLIC ${OpenCV_LIBS} Eigen3::Eigen ${PCL_LIBRARIES}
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
