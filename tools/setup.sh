#!/usr/bin/env bash
# Installs every system dependency of msstereo from Debian 12 packages.
# Idempotent: packages already present are left alone; safe to rerun as root.
set -euo pipefail

PACKAGES=(
  # build
  build-essential cmake pkg-config clang-format
  # core libraries
  libopencv-dev libopencv-contrib-dev libeigen3-dev libpcl-dev libyaml-cpp-dev nlohmann-json3-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # OpenCL on the CPU (PoCL)
  ocl-icd-opencl-dev opencl-c-headers opencl-clhpp-headers pocl-opencl-icd clinfo
  # Vulkan on the CPU (Mesa lavapipe) and shader tools
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers glslang-tools spirv-tools vulkan-tools
  # cameras (GenICam through Aravis)
  libaravis-dev aravis-tools aravis-tools-cli
  # ROS 1 (Debian's ros_comm): the nodelet, node and msstereo bag in ros/, roscore and rosbag for
  # their tests and tools/ros_demo.sh (Python modules for its recorder)
  libroscpp-dev libnodeletlib-dev libnodeletlib-tools pluginlib-dev libsensor-msgs-dev
  libstereo-msgs-dev libdiagnostic-msgs-dev libcv-bridge-dev libimage-geometry-dev librosbag-dev
  ros-core python3-rosbag python3-sensor-msgs python3-stereo-msgs python3-diagnostic-msgs
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "setup: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
