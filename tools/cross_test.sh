#!/usr/bin/env bash
# The aarch64 (Jetson-class) check on this x86-64 machine: `bash tools/cross_test.sh aarch64`.
# Installs the cross toolchain, qemu-user and an arm64 sysroot (tools/setup.sh --cross aarch64),
# cross-builds the core and its tests (-DMSSTEREO_CORE_ONLY=ON, toolchain file
# tools/toolchains/aarch64-linux-gnu.cmake, -march=armv8.2-a unless MSSTEREO_MARCH says otherwise),
# runs the tests under qemu-user, then runs the real teddy pair through the Pipeline with the
# aarch64 build and an x86-64 build of the same program and compares the disparities (README,
# "Building for Jetson-class targets", says what is compared and why). Exits non-zero if anything
# fails. Emulation proves correctness, not speed: no timing from here means anything for a board.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" != "aarch64" ]; then
  echo "usage: tools/cross_test.sh aarch64   (the only cross target)" >&2
  exit 2
fi
started=$(date +%s)
bash tools/setup.sh --cross aarch64
export MSSTEREO_AARCH64_SYSROOT=${MSSTEREO_AARCH64_SYSROOT:-/opt/msstereo/sysroot-aarch64}
CROSS_DIR=${CROSS_DIR:-build-aarch64}
NATIVE_DIR=${NATIVE_DIR:-build-x86-64-core}
JOBS=${JOBS:-2}
LAUNCHER=()
if command -v ccache >/dev/null; then
  export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$(cd .. && pwd)}
  LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi

echo "cross_test: building the core and its tests for aarch64 in $CROSS_DIR"
cmake -S . -B "$CROSS_DIR" -DCMAKE_BUILD_TYPE=Release "${LAUNCHER[@]}" \
  -DCMAKE_TOOLCHAIN_FILE=tools/toolchains/aarch64-linux-gnu.cmake -DMSSTEREO_CORE_ONLY=ON \
  -DMSSTEREO_BUILD_TESTS=ON -DMSSTEREO_MARCH="${MSSTEREO_MARCH-armv8.2-a}" >/dev/null
cmake --build "$CROSS_DIR" -j"$JOBS"
echo "cross_test: building the same comparison programs for x86-64 in $NATIVE_DIR"
cmake -S . -B "$NATIVE_DIR" -DCMAKE_BUILD_TYPE=Release "${LAUNCHER[@]}" -DMSSTEREO_CORE_ONLY=ON \
  -DMSSTEREO_BUILD_TESTS=OFF >/dev/null
cmake --build "$NATIVE_DIR" -j"$JOBS" --target msstereo_run_pair msstereo_compare_disparity

built=$(date +%s)
work="$CROSS_DIR/cross-test"
rm -rf "$work"
mkdir -p "$work"

# One process for the whole binary rather than ctest's one per test: every process would start
# the emulator and render the demo scene of test_pipeline again (`ctest --test-dir build-aarch64`
# does work, at about three times the time). The timeout catches a test that hangs under emulation.
echo "cross_test: the core tests under qemu-user"
tests_status=0
timeout 1800 sh "$CROSS_DIR/emulator.sh" "$CROSS_DIR/msstereo_core_tests" \
  --gtest_output="xml:$work/core_tests.xml" || tests_status=$?
count() { sed -n "s/.*<testsuites[^>]* $1=\"\([0-9]*\)\".*/\1/p" "$work/core_tests.xml"; }
if [ ! -f "$work/core_tests.xml" ]; then
  echo "cross_test: FAILED: the core tests ended without a report (exit status $tests_status)" >&2
  exit 1
fi
ran=$(count tests)
failed=$(($(count failures) + $(count errors)))
echo "cross_test: core tests under qemu-user: $((ran - failed)) passed, $failed failed"
if [ "$tests_status" -ne 0 ] || [ "$ran" -eq 0 ]; then
  echo "cross_test: FAILED: core tests (exit status $tests_status, $ran tests ran)" >&2
  exit 1
fi
tested=$(date +%s)

pair=../shared/data/xspectral-middlebury/teddy
if [ ! -f "$pair/rgb.png" ] || [ ! -f "$pair/nir.png" ] || [ ! -f "$pair/gt.pfm" ]; then
  if [ -n "${CI:-}" ]; then
    echo "cross_test: the teddy pair is missing in $pair" >&2
    exit 1
  fi
  echo "cross_test: SKIPPED the x86-64 / aarch64 comparison: no teddy pair in $pair"
  exit 0
fi
# The core build has no imgcodecs: the programs read binary netpbm.
pngtopnm "$pair/rgb.png" >"$work/rgb.ppm"
pngtopnm "$pair/nir.png" >"$work/nir.pgm"
max_disparity=$(awk '$1 == "max_disparity" { print $2 }' "$pair/meta.txt")
size=$(awk '$1 == "size" { print $2 }' "$pair/meta.txt")
width=${size%x*}
height=${size#*x}
printf 'max_disparity: %s\n' "$max_disparity" >"$work/default.yaml"
# The exact case: one CLAHE tile, and the pair cut to a multiple of 8 pixels. OpenCV's CLAHE
# interpolates between tiles in float, and its INTER_AREA downsampling (the mean-shift
# segmentation's) weighs pixels in float unless the factor is whole; Debian's arm64 and amd64
# builds of OpenCV round those differently (README). With one tile and whole factors both are
# exact, so every other stage must give the same bytes on both.
printf 'max_disparity: %s\nenhance:\n  clahe_tiles: 1\n' "$max_disparity" >"$work/exact.yaml"
pamcut -width $((width / 8 * 8)) -height $((height / 8 * 8)) "$work/rgb.ppm" >"$work/rgb-cut.ppm"
pamcut -width $((width / 8 * 8)) -height $((height / 8 * 8)) "$work/nir.pgm" >"$work/nir-cut.pgm"

status=0
for arch in x86-64 aarch64; do
  if [ "$arch" = x86-64 ]; then run=("$NATIVE_DIR/msstereo_run_pair"); else
    run=(sh "$CROSS_DIR/emulator.sh" "$CROSS_DIR/msstereo_run_pair")
  fi
  echo "cross_test: teddy through the $arch build"
  "${run[@]}" "$work/rgb.ppm" "$work/nir.pgm" "$work/default.yaml" "$work/default-$arch.pfm"
  "${run[@]}" "$work/rgb-cut.ppm" "$work/nir-cut.pgm" "$work/exact.yaml" "$work/exact-$arch.pfm"
done
if cmp -s "$work/exact-x86-64.pfm" "$work/exact-aarch64.pfm"; then
  echo "cross_test: exact case (one CLAHE tile, whole downsampling factors): x86-64 and aarch64 disparities are identical"
else
  echo "cross_test: FAILED: exact case: x86-64 and aarch64 disparities differ" >&2
  "$NATIVE_DIR/msstereo_compare_disparity" "$work/exact-x86-64.pfm" "$work/exact-aarch64.pfm" \
    "$work/exact-x86-64.pfm" 0 0 || true
  status=1
fi
if cmp -s "$work/default-x86-64.pfm" "$work/default-aarch64.pfm"; then
  echo "cross_test: default configuration: x86-64 and aarch64 disparities are identical"
else
  # The bound (README): OpenCV's differently rounded CLAHE and INTER_AREA values move some
  # superpixels' boundaries and subpixel inputs; that may change a few percent of the pixels but
  # must not change the quality against the ground truth. Matcher v2 keeps each pixel's own
  # winner, so such a 1 in an 8-bit value flips more pixels than the superpixel path did (measured
  # on teddy: 5.7 % of the pixels, bad-2 44.0 / 44.5 %, density 80.1 / 80.5 %). P2 across
  # borders (P1 where the CLAHE'd guide steps by >= 48, else P2) flips a pixel's penalty when that
  # 1 lands on the threshold: 8.4 % of the pixels, bad-2 28.7 / 29.4 %, density 98.0 / 98.0 %
  # (6.1 % with the gradual P2 before it), hence 10 %; the quality bound stays 1 point.
  # The colour model of the NIR band (2026-12-24) is fitted on the pre-match winners, so such a 1
  # moves its weights a little and with them most pixels' subpixel value: 68.8 % of the pixels
  # differ, but 1.8 % by more than 1 px (1.2 % before), bad-2 22.00 / 22.01 %, density equal.
  # Since then the bound counts the pixels valid in one map only or more than 1 px apart: 5 %.
  echo "cross_test: default configuration: x86-64 and aarch64 disparities differ; bounded:"
  "$NATIVE_DIR/msstereo_compare_disparity" "$work/default-x86-64.pfm" \
    "$work/default-aarch64.pfm" "$pair/gt.pfm" 5 1.0 || status=1
fi
echo "cross_test: took $(($(date +%s) - started)) s (set-up and builds $((built - started)) s, tests" \
  "$((tested - built)) s, teddy comparison $(($(date +%s) - tested)) s)"
exit $status
