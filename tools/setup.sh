#!/usr/bin/env bash
# Installs every system dependency of msstereo from Debian 12 packages.
# Idempotent: packages already present are left alone; safe to rerun as root.
#   bash tools/setup.sh                  the packages of the x86-64 build (the default)
#   bash tools/setup.sh --cross aarch64  those, plus the aarch64 cross toolchain, qemu-user and an
#                                        arm64 sysroot for tools/cross_test.sh (see README, Jetson)
set -euo pipefail

CROSS=""
if [ "${1:-}" = "--cross" ]; then
  CROSS=${2:-}
  if [ "$CROSS" != "aarch64" ]; then
    echo "setup: --cross takes 'aarch64' (the only cross target), got '${CROSS}'" >&2
    exit 2
  fi
elif [ $# -gt 0 ]; then
  echo "setup: unknown argument '$1' (usage: setup.sh [--cross aarch64])" >&2
  exit 2
fi

PACKAGES=(
  # build
  build-essential cmake pkg-config clang-format
  # core libraries
  libopencv-dev libopencv-contrib-dev libeigen3-dev libpcl-dev libyaml-cpp-dev nlohmann-json3-dev
  libpng-dev libdeflate-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # OpenCL on the CPU (PoCL)
  ocl-icd-opencl-dev opencl-c-headers opencl-clhpp-headers pocl-opencl-icd clinfo
  # Vulkan on the CPU (Mesa lavapipe) and shader tools
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers glslang-tools spirv-tools vulkan-tools
  # cameras (GenICam through Aravis)
  libaravis-dev aravis-tools aravis-tools-cli
  # OpenCV's stereo chessboard sample (left01..14.jpg, right01..14.jpg, in
  # /usr/share/doc/opencv-doc/examples/data): the calibrate model-choice test
  opencv-doc
  # fuzzing (tools/fuzz.sh): clang with libFuzzer and the sanitizer runtimes
  clang-14 libclang-rt-14-dev
  # ROS 1 (Debian's ros_comm): the nodelet, node and msstereo bag in ros/, roscore and rosbag for
  # their tests and tools/ros_demo.sh (Python modules for its recorder); nav_msgs and tf2_ros for
  # the traversability OccupancyGrid and its ground frame
  libroscpp-dev libnodeletlib-dev libnodeletlib-tools pluginlib-dev libsensor-msgs-dev
  libstereo-msgs-dev libdiagnostic-msgs-dev libcv-bridge-dev libimage-geometry-dev librosbag-dev
  libnav-msgs-dev libtf2-ros-dev
  ros-core python3-rosbag python3-sensor-msgs python3-stereo-msgs python3-diagnostic-msgs
  python3-nav-msgs
  # Python bindings (python/: the msstereo module and its test)
  pybind11-dev python3-pybind11 python3-numpy
)
if [ -n "$CROSS" ]; then
  # The cross compiler (glibc and libstdc++ for aarch64 come with it, in /usr/aarch64-linux-gnu),
  # the user-mode emulator, and netpbm to hand the real pair to a build without imgcodecs.
  PACKAGES+=(g++-aarch64-linux-gnu qemu-user-static netpbm)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
else
  echo "setup: installing ${#missing[@]} packages: ${missing[*]}"
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

if [ -n "$CROSS" ]; then
  # The arm64 libraries of the core (OpenCV core + imgproc, yaml-cpp, GoogleTest) and what they
  # load, unpacked into a private sysroot instead of installed as :arm64 packages. Installed
  # packages of two architectures must have the same version, so apt would first upgrade this
  # machine's amd64 glibc, systemd and -dev headers to the newest point release, and new system
  # headers make every x86-64 build folder rebuild from scratch. Unpacking touches nothing of the
  # system. The x86-64 OpenCV packages stay as they are. Libraries the cross toolchain has (libc,
  # libstdc++, libgcc) are not in the list.
  SYSROOT=${MSSTEREO_AARCH64_SYSROOT:-/opt/msstereo/sysroot-aarch64}
  SYSROOT_PACKAGES=(
    libopencv-core-dev libopencv-core406 libopencv-imgproc-dev libopencv-imgproc406
    libtbb12 libtbbmalloc2 zlib1g libblas3 liblapack3 libgfortran5
    # libopencv_core needs libGLX (OpenGL interop), which needs X11's client library
    libglx0 libglvnd0 libx11-6 libxcb1 libxau6 libxdmcp6 libbsd0 libmd0
    libyaml-cpp-dev libyaml-cpp0.7 libgtest-dev
  )
  stamp="$SYSROOT/.msstereo-packages"
  if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "${SYSROOT_PACKAGES[*]}" ]; then
    echo "setup: arm64 sysroot present in $SYSROOT"
  else
    if ! dpkg --print-foreign-architectures | grep -qx arm64; then
      $SUDO dpkg --add-architecture arm64
    fi
    if ! apt-cache show libopencv-core406:arm64 >/dev/null 2>&1; then $SUDO apt-get update -qq; fi
    debs=$(mktemp -d)
    # apt's download sandbox user cannot write into root's mktemp folder.
    chmod 777 "$debs"
    (cd "$debs" && apt-get download -qq "${SYSROOT_PACKAGES[@]/%/:arm64}")
    $SUDO rm -rf "$SYSROOT"
    $SUDO mkdir -p "$SYSROOT"
    for deb in "$debs"/*.deb; do $SUDO dpkg-deb -x "$deb" "$SYSROOT"; done
    rm -rf "$debs"
    # Debian reaches BLAS and LAPACK through update-alternatives links, which unpacking does not
    # make.
    lib="$SYSROOT/usr/lib/aarch64-linux-gnu"
    $SUDO ln -sf blas/libblas.so.3 "$lib/libblas.so.3"
    $SUDO ln -sf lapack/liblapack.so.3 "$lib/liblapack.so.3"
    echo "${SYSROOT_PACKAGES[*]}" | $SUDO tee "$stamp" >/dev/null
    echo "setup: arm64 sysroot unpacked into $SYSROOT"
  fi
fi
echo "setup: done"
