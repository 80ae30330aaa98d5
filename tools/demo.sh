#!/usr/bin/env bash
# The README's first command: installs what is missing, builds, and runs `msstereo demo` on the
# built-in scene. Outputs land in out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
BUILD_DIR=build bash tools/build.sh -DMSSTEREO_BUILD_TESTS=OFF -DMSSTEREO_BUILD_BENCH=OFF
./build/msstereo demo --out out/demo "$@"
