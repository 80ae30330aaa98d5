# The sources of each library layer (README, "Library"), shared by CMakeLists.txt and
# cmake/core_only.cmake. A layer is a folder of host/ or named files of one; a new .cpp in a
# layer's folder joins that layer without an edit here.
set(MSSTEREO_HOST ${CMAKE_SOURCE_DIR}/host)

# msstereo::core: the matcher, preprocess, vegetation, the traversability step, the CPU backend
# and the Pipeline with its Config validation. OpenCV core + imgproc only (the device backends add
# their own sources in host/backends/*/backend.cmake).
file(GLOB MSSTEREO_CORE_SOURCES CONFIGURE_DEPENDS
     ${MSSTEREO_HOST}/matching/*.cpp ${MSSTEREO_HOST}/preprocess/*.cpp
     ${MSSTEREO_HOST}/vegetation/*.cpp ${MSSTEREO_HOST}/common/*.cpp
     ${MSSTEREO_HOST}/backends/cpu/*.cpp ${MSSTEREO_HOST}/traversability/*.cpp)
list(FILTER MSSTEREO_CORE_SOURCES EXCLUDE REGEX "/traversability/(traversability_files|read_traversability)\\.cpp$")
list(APPEND MSSTEREO_CORE_SOURCES ${MSSTEREO_HOST}/backends/create_backend.cpp
     ${MSSTEREO_HOST}/pipeline/run_pipeline.cpp ${MSSTEREO_HOST}/pipeline/retain_freed_memory.cpp
     ${MSSTEREO_HOST}/pipeline/prefault_heap.cpp
     ${MSSTEREO_HOST}/config/validate_config.cpp
     ${MSSTEREO_HOST}/config/config_choices.cpp)

# msstereo::io: image, PFM, 16-bit and TIFF disparity files, atomic writes, config YAML, the
# traversability files and the pictures (libpng, libdeflate, yaml-cpp, nlohmann-json; none in its headers;
# the other image formats through the msstereo_imgcodecs plugin, loaded on first use).
file(GLOB MSSTEREO_IO_SOURCES CONFIGURE_DEPENDS ${MSSTEREO_HOST}/io/*.cpp ${MSSTEREO_HOST}/vis/*.cpp)
list(APPEND MSSTEREO_IO_SOURCES ${MSSTEREO_HOST}/config/config_yaml.cpp
     ${MSSTEREO_HOST}/traversability/traversability_files.cpp
     ${MSSTEREO_HOST}/traversability/read_traversability.cpp)

# msstereo::cloud: PCL clouds and the direct binary PCD/PLY writer.
file(GLOB MSSTEREO_CLOUD_SOURCES CONFIGURE_DEPENDS ${MSSTEREO_HOST}/cloud/*.cpp)
# msstereo::outputs: the output set of one run (writeOutputs, OutputWriter): io + cloud.
set(MSSTEREO_OUTPUTS_SOURCES ${MSSTEREO_HOST}/pipeline/write_outputs.cpp
    ${MSSTEREO_HOST}/pipeline/output_writer.cpp)
# msstereo::calib: chessboard calibration, calibration files, rectification (calib3d).
file(GLOB MSSTEREO_CALIB_SOURCES CONFIGURE_DEPENDS ${MSSTEREO_HOST}/calib/*.cpp)
# msstereo::acquire: Aravis cameras, exposure control, recording and live processing.
file(GLOB MSSTEREO_ACQUIRE_SOURCES CONFIGURE_DEPENDS ${MSSTEREO_HOST}/acquire/*.cpp)
# msstereo::synth: the scene simulator.
file(GLOB MSSTEREO_SYNTH_SOURCES CONFIGURE_DEPENDS ${MSSTEREO_HOST}/synth/*.cpp)
# msstereo::eval: scores against ground truth.
file(GLOB MSSTEREO_EVAL_SOURCES CONFIGURE_DEPENDS ${MSSTEREO_HOST}/eval/*.cpp)
# The CLI (everything in host/cli).
file(GLOB MSSTEREO_CLI_SOURCES CONFIGURE_DEPENDS ${MSSTEREO_HOST}/cli/*.cpp)
