# Cross build for 64-bit ARM Linux (Jetson Orin and other aarch64 boards) on a Debian x86-64 host:
# Debian's g++-aarch64-linux-gnu, glibc/libstdc++ of /usr/aarch64-linux-gnu, and the arm64
# libraries that `tools/setup.sh --cross aarch64` unpacks into a sysroot of their own. Binaries run
# here under qemu-user (CMAKE_CROSSCOMPILING_EMULATOR, which ctest and gtest_discover_tests use).
# Used by tools/cross_test.sh; with -DMSSTEREO_CORE_ONLY=ON (the sysroot has OpenCV core and
# imgproc, not the whole library's dependencies).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# The toolchain file is read again for every try_compile, where only the environment survives:
# the sysroot's place comes from there.
if(DEFINED ENV{MSSTEREO_AARCH64_SYSROOT})
  set(MSSTEREO_AARCH64_SYSROOT "$ENV{MSSTEREO_AARCH64_SYSROOT}")
else()
  set(MSSTEREO_AARCH64_SYSROOT "/opt/msstereo/sysroot-aarch64")
endif()
# zlib sits in /lib (Debian 12 is not fully usr-merged inside its packages).
set(_msstereo_libdirs
    "${MSSTEREO_AARCH64_SYSROOT}/usr/lib/aarch64-linux-gnu:${MSSTEREO_AARCH64_SYSROOT}/usr/lib/aarch64-linux-gnu/blas:${MSSTEREO_AARCH64_SYSROOT}/usr/lib/aarch64-linux-gnu/lapack:${MSSTEREO_AARCH64_SYSROOT}/lib/aarch64-linux-gnu")

set(CMAKE_FIND_ROOT_PATH "${MSSTEREO_AARCH64_SYSROOT}" /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# The sysroot's libraries need others of it (libopencv_core: libtbb, libGLX, LAPACK, ...): the
# linker finds those through -rpath-link, the emulated loader through LD_LIBRARY_PATH. glibc and
# the loader come from /usr/aarch64-linux-gnu (qemu's -L prefix).
set(CMAKE_EXE_LINKER_FLAGS_INIT "-Wl,-rpath-link,${_msstereo_libdirs}")
set(CMAKE_SHARED_LINKER_FLAGS_INIT "${CMAKE_EXE_LINKER_FLAGS_INIT}")
set(CMAKE_CROSSCOMPILING_EMULATOR
    qemu-aarch64-static -L /usr/aarch64-linux-gnu
    -E "LD_LIBRARY_PATH=${_msstereo_libdirs}")
