# Turns the OpenCL C files given in SOURCES (a ;-list) into OUTPUT, a C++ file defining
# msstereo::kOpenclSource: the kernels are part of the library, nothing is read at run time.
# Run as: cmake -DSOURCES=... -DOUTPUT=... -P embed_opencl.cmake
set(text "")
foreach(src IN LISTS SOURCES)
  file(READ "${src}" body)
  get_filename_component(name "${src}" NAME)
  string(APPEND text "// ---- ${name}\n${body}\n")
endforeach()
# Raw string literals have a length limit on some compilers; split into chunks of ~8 KiB.
string(LENGTH "${text}" length)
set(pieces "")
set(offset 0)
while(offset LESS length)
  string(SUBSTRING "${text}" ${offset} 8000 piece)
  string(APPEND pieces "    R\"msstereo_cl(${piece})msstereo_cl\"\n")
  math(EXPR offset "${offset} + 8000")
endwhile()
file(WRITE "${OUTPUT}.tmp"
  "// Generated from cl/*.cl by cl/embed_opencl.cmake; do not edit.\n"
  "namespace msstereo {\nextern const char* const kOpenclSource;\n"
  "const char* const kOpenclSource =\n${pieces};\n}  // namespace msstereo\n")
# Only touch OUTPUT when it changes, so an unchanged kernel does not rebuild the library.
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
