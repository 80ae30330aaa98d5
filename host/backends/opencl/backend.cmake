# The OpenCL backend of msstereo_core: its source and the kernels of cl/*.cl, embedded into the
# library at build time (nothing is read at run time). Included from CMakeLists.txt after
# msstereo_core exists.
find_package(OpenCL REQUIRED)
file(GLOB MSSTEREO_CL_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cl/*.cl)
set(MSSTEREO_CL_EMBEDDED ${CMAKE_BINARY_DIR}/generated/opencl_source.cpp)
add_custom_command(OUTPUT ${MSSTEREO_CL_EMBEDDED}
  COMMAND ${CMAKE_COMMAND} "-DSOURCES=${MSSTEREO_CL_SOURCES}" -DOUTPUT=${MSSTEREO_CL_EMBEDDED}
          -P ${CMAKE_SOURCE_DIR}/cl/embed_opencl.cmake
  DEPENDS ${MSSTEREO_CL_SOURCES} ${CMAKE_SOURCE_DIR}/cl/embed_opencl.cmake
  COMMENT "Embedding OpenCL kernels" VERBATIM)
target_sources(msstereo_core PRIVATE ${CMAKE_CURRENT_LIST_DIR}/opencl_backend.cpp
                                     ${MSSTEREO_CL_EMBEDDED})
# OpenCL 1.2 is what PoCL's and most GPU drivers' compilers accept; 300/120 does not compile
# with Debian's opencl.hpp.
target_compile_definitions(msstereo_core PUBLIC MSSTEREO_WITH_OPENCL=1
  PRIVATE CL_HPP_TARGET_OPENCL_VERSION=120 CL_HPP_MINIMUM_OPENCL_VERSION=120
          CL_HPP_ENABLE_EXCEPTIONS=1)
target_link_libraries(msstereo_core PRIVATE OpenCL::OpenCL)
