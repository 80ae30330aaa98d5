#!/usr/bin/env bash
# The InstalledConsumer test: installs the build folder BUILD_DIR into a fresh prefix, builds
# tests/consumer (find_package(msstereo) + msstereo::core) against it, runs it on a real
# cross-spectral pair, and checks that the program loads none of the other layers' libraries
# (PCL, Aravis, yaml-cpp, nlohmann-json's users, calib3d).
# Usage: tools/test_consumer.sh BUILD_DIR DATA_DIR
set -euo pipefail
BUILD_DIR=$(cd "$1" && pwd)
DATA_DIR=$2
SOURCE_DIR=$(cd "$(dirname "$0")/.." && pwd)
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

cmake --install "$BUILD_DIR" --prefix "$WORK/prefix" >/dev/null
for f in include/msstereo/pipeline.hpp lib/cmake/msstereo/msstereoConfig.cmake \
         lib/pkgconfig/msstereo.pc bin/msstereo; do
  [ -e "$WORK/prefix/$f" ] || { echo "consumer: install lacks $f" >&2; exit 1; }
done
# pkg-config finds the core library and its flags in the installed tree.
PKG_CONFIG_PATH="$WORK/prefix/lib/pkgconfig" pkg-config --libs msstereo | grep -q -- "-lmsstereo_core" \
  || { echo "consumer: msstereo.pc does not name msstereo_core" >&2; exit 1; }

cmake -S "$SOURCE_DIR/tests/consumer" -B "$WORK/build" -DCMAKE_PREFIX_PATH="$WORK/prefix" \
      -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$WORK/build" -j"$(nproc)" >/dev/null

deps=$(ldd "$WORK/build/consumer")
echo "$deps" | grep -q "$WORK/prefix/lib/libmsstereo_core" \
  || { echo "consumer: not linked against the installed libmsstereo_core:"; echo "$deps"; exit 1; } >&2
if echo "$deps" | grep -E "libpcl|libaravis|libyaml-cpp|libmsstereo_(io|cloud|calib|acquire)|calib3d"; then
  echo "consumer: a program linking only msstereo::core loads the libraries above" >&2
  exit 1
fi

# A real pair (teddy turned cross-spectral).
TEDDY="$DATA_DIR/xspectral-middlebury/teddy"
out=$("$WORK/build/consumer" "$TEDDY/rgb.png" "$TEDDY/nir.png" 64)
echo "consumer: $out"
valid=$(echo "$out" | sed -n 's/.*valid \([0-9.]*\) %.*/\1/p')
awk -v v="$valid" 'BEGIN { exit !(v > 50) }' \
  || { echo "consumer: only $valid % of the pixels got a disparity" >&2; exit 1; }
# The installed CLI runs too, beside its installed libraries.
"$WORK/prefix/bin/msstereo" --version >/dev/null
# A TIFF goes through OpenCV's imgcodecs in the plugin, which the installed msstereo::io must find
# beside itself (the build tree is gone from its search path here).
[ -e "$WORK/prefix/lib/libmsstereo_imgcodecs.so" ] \
  || { echo "consumer: install lacks lib/libmsstereo_imgcodecs.so" >&2; exit 1; }
CONES="$DATA_DIR/middlebury/cones-lr"
score=$("$WORK/prefix/bin/msstereo" eval --disparity "$CONES/disp_left.tif" --gt "$CONES/disp_left.tif" \
        --json) || { echo "consumer: the installed CLI cannot read a TIFF" >&2; exit 1; }
echo "$score" | grep -q '"density": 100.0' \
  || { echo "consumer: a TIFF scored against itself is not complete: $score" >&2; exit 1; }
