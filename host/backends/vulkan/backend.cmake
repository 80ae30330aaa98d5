# The Vulkan backend of msstereo_core: its source and the compute shaders of shaders/*.comp,
# compiled to SPIR-V, validated (a shader spirv-val rejects fails the build) and embedded as
# uint32_t arrays. Included from CMakeLists.txt after msstereo_core exists.
find_package(Vulkan REQUIRED)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
find_program(SPIRV_VAL spirv-val REQUIRED)
file(GLOB MSSTEREO_SHADERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/*.comp)
file(GLOB MSSTEREO_SHADER_INCLUDES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/*.glsl)
set(MSSTEREO_SHADER_DIR ${CMAKE_BINARY_DIR}/generated/shaders)
file(MAKE_DIRECTORY ${MSSTEREO_SHADER_DIR})
set(MSSTEREO_SHADER_HEADERS)
foreach(shader IN LISTS MSSTEREO_SHADERS)
  get_filename_component(stem ${shader} NAME_WE)
  set(spv ${MSSTEREO_SHADER_DIR}/${stem}.spv)
  set(header ${MSSTEREO_SHADER_DIR}/${stem}_spv.h)
  add_custom_command(OUTPUT ${header}
    COMMAND ${GLSLANG_VALIDATOR} -V --quiet ${shader} -o ${spv}
    COMMAND ${SPIRV_VAL} --target-env vulkan1.0 ${spv}
    COMMAND ${GLSLANG_VALIDATOR} -V --quiet --vn kSpirv_${stem} ${shader} -o ${header}
    DEPENDS ${shader} ${MSSTEREO_SHADER_INCLUDES}
    COMMENT "Compiling and validating shader ${stem}.comp" VERBATIM)
  list(APPEND MSSTEREO_SHADER_HEADERS ${header})
endforeach()
target_sources(msstereo_core PRIVATE ${CMAKE_CURRENT_LIST_DIR}/vulkan_backend.cpp
                                     ${MSSTEREO_SHADER_HEADERS})
target_compile_definitions(msstereo_core PUBLIC MSSTEREO_WITH_VULKAN=1)
target_include_directories(msstereo_core PRIVATE ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(msstereo_core PRIVATE Vulkan::Vulkan)
