#!/usr/bin/env bash
# Builds the libFuzzer harnesses (tests/fuzz/fuzz_*.cpp) with clang, ASan and UBSan in their own
# build folder and runs each for a fixed time from its seed corpus (tests/fuzz/corpus/NAME).
#   tools/fuzz.sh              CI mode: 10 s per harness (about 1.5 minutes in all)
#   tools/fuzz.sh --hour       one hour in all, split over the harnesses
#   tools/fuzz.sh --seconds N  N seconds per harness
# Environment: FUZZ_BUILD_DIR (default build-fuzz), JOBS. New inputs that reach new code are kept
# in FUZZ_BUILD_DIR/corpus/NAME (the seeds in the tree are never changed); a crash, a hang, a
# leak or a sanitizer report is written to FUZZ_BUILD_DIR/findings/NAME/ and fails the script.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=10
case "${1:-}" in
  --hour) SECONDS_EACH=hour ;;
  --seconds) SECONDS_EACH=${2:?--seconds needs a number} ;;
  "") ;;
  *) echo "usage: tools/fuzz.sh [--hour | --seconds N]" >&2; exit 2 ;;
esac
BUILD=${FUZZ_BUILD_DIR:-build-fuzz}
JOBS=${JOBS:-$(nproc)}
CLANG=$(command -v clang++-14 || command -v clang++ || true)
if [ -z "$CLANG" ]; then echo "fuzz: clang++ not found (tools/setup.sh installs clang-14)" >&2; exit 2; fi
LAUNCHER=()
if command -v ccache >/dev/null; then LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache); fi
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$CLANG" \
  -DCMAKE_C_COMPILER="${CLANG/clang++/clang}" "${LAUNCHER[@]}" \
  -DMSSTEREO_BUILD_FUZZ=ON -DMSSTEREO_SANITIZE=ON -DMSSTEREO_BUILD_TESTS=OFF \
  -DMSSTEREO_BUILD_BENCH=OFF -DMSSTEREO_BUILD_COMPARE=OFF -DMSSTEREO_WITH_OPENCL=OFF \
  -DMSSTEREO_WITH_VULKAN=OFF >/dev/null
HARNESSES=()
for f in tests/fuzz/fuzz_*.cpp; do HARNESSES+=("$(basename "$f" .cpp)"); done
cmake --build "$BUILD" -j"$JOBS" --target "${HARNESSES[@]}"
if [ "$SECONDS_EACH" = hour ]; then SECONDS_EACH=$((3600 / ${#HARNESSES[@]})); fi

failed=0
total_runs=0
printf '%-24s %10s %8s %s\n' harness executions seconds result
for h in "${HARNESSES[@]}"; do
  name=${h#fuzz_}
  corpus="$BUILD/corpus/$name" findings="$BUILD/findings/$name"
  mkdir -p "$corpus" "$findings"
  work=$(mktemp -d)
  # TMPDIR: the harnesses write each input to a file; keep those out of /tmp's listing.
  if TMPDIR="$work" ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 \
      "$BUILD/$h" -max_total_time="$SECONDS_EACH" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
      -artifact_prefix="$findings/" -print_final_stats=1 "$corpus" "tests/fuzz/corpus/$name" \
      > "$BUILD/$h.log" 2>&1; then
    result=ok
  else
    result="FINDING (see $findings/ and $BUILD/$h.log)"; failed=1
  fi
  rm -rf "$work"
  runs=$(awk '/stat::number_of_executed_units/{print $2}' "$BUILD/$h.log" | tail -1)
  total_runs=$((total_runs + ${runs:-0}))
  printf '%-24s %10s %8s %s\n' "$h" "${runs:-?}" "$SECONDS_EACH" "$result"
done
echo "fuzz: $total_runs executions in all"
exit $failed
