#!/usr/bin/env bash
# The README's second command: installs what is missing, builds, and runs the whole test suite
# with CTest. `tools/test.sh --sanitize` does the same in an AddressSanitizer +
# UndefinedBehaviorSanitizer build (folder build-asan).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
if [ "${1:-}" = "--sanitize" ]; then
  export BUILD_DIR=build-asan BUILD_TYPE=RelWithDebInfo
  # intercept_tls_get_addr=0: LeakSanitizer's own tracer crashed at exit ("Tracer caught signal
  # 11", a bogus dynamic-TLS block, 0x349d..0x8000459f) in every test that ran PoCL, on a passing
  # test, from 2026-12-25 10:40 on this VM (kernel 6.18.44), though the same tests had passed at
  # 08:39; a plain program that runs a PoCL kernel under the same options does not crash. Without
  # the interception LSan does not scan dynamically allocated TLS blocks as roots, so it can only
  # report more, never hide a leak.
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:intercept_tls_get_addr=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  # Driver libraries (PoCL, LLVM, Vulkan loader, lavapipe) hold memory until exit; see the file.
  export LSAN_OPTIONS=suppressions=$PWD/tools/lsan.supp:print_suppressions=0
  bash tools/build.sh -DMSSTEREO_SANITIZE=ON -DMSSTEREO_BUILD_TESTS=ON -DMSSTEREO_BUILD_BENCH=OFF
else
  export BUILD_DIR=build
  # Explicit options: tools/demo.sh configures the same folder without tests, and CMake's cache
  # would otherwise keep that.
  bash tools/build.sh -DMSSTEREO_SANITIZE=OFF -DMSSTEREO_BUILD_TESTS=ON -DMSSTEREO_BUILD_BENCH=ON
fi
ctest --test-dir "$BUILD_DIR" --output-on-failure --no-tests=error -j"$(nproc)"
