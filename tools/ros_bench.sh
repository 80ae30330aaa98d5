#!/usr/bin/env bash
# What the ROS nodelet adds per frame over `msstereo process` (README "ROS", issue 15), measured
# by build/ros/msstereo_ros_bench in one process beside a private roscore: the same 1280x1024
# post-hedge frame (max disparity 100) through rectify + Pipeline + traversability, and through
# msstereo/StereoNodelet with every output subscribed zero-copy in the same process. The two
# benchmarks are interleaved at random over the repetitions, so drift on a shared machine hits
# both alike; medians are printed, then the nodelet's share over process, wall and CPU.
# Usage: tools/ros_bench.sh [REPETITIONS (default 5)]; environment MSSTEREO_BUILD_DIR (build),
# MSSTEREO_ROS_BENCH_WIDTH (1280).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${MSSTEREO_BUILD_DIR:-$ROOT/build}
REPS=${1:-5}
WIDTH=${MSSTEREO_ROS_BENCH_WIDTH:-1280}
for exe in "$BUILD/msstereo" "$BUILD/ros/msstereo_ros_bench"; do
  [ -x "$exe" ] || { echo "ros_bench: $exe is missing (build with ROS and MSSTEREO_BUILD_BENCH)" >&2; exit 2; }
done
WORK=$(mktemp -d "${TMPDIR:-/tmp}/msstereo-ros-bench.XXXXXX")
source "$ROOT/tools/private_roscore.sh"
private_roscore_start "$WORK" ros_bench
"$BUILD/msstereo" synth --scene post-hedge --width "$WIDTH" --seed 1 --out "$WORK/scene" >/dev/null
private_roscore_wait ros_bench
MSSTEREO_ROS_BENCH_SCENE=$WORK/scene "$BUILD/ros/msstereo_ros_bench" \
  --benchmark_repetitions="$REPS" --benchmark_enable_random_interleaving=true \
  --benchmark_report_aggregates_only=false --benchmark_out="$WORK/bench.json" \
  --benchmark_out_format=json
/usr/bin/python3 - "$WORK/bench.json" <<'PYEOF'
import json, statistics, sys
runs = [b for b in json.load(open(sys.argv[1]))["benchmarks"] if b.get("run_type") == "iteration"]
med = {}
for name in ("BM_ProcessFrame", "BM_NodeletFrame"):
    mine = [b for b in runs if b["run_name"].startswith(name)]
    med[name] = (statistics.median(b["real_time"] for b in mine),
                 statistics.median(b["cpu_s_frame"] for b in mine), len(mine))
(pw, pc, n), (nw, nc, _) = med["BM_ProcessFrame"], med["BM_NodeletFrame"]
print("ros_bench: medians over %d repetitions of 4 frames each" % n)
print("  process frame: %.0f ms wall, %.3f s CPU" % (pw, pc))
print("  nodelet frame: %.0f ms wall, %.3f s CPU" % (nw, nc))
print("  nodelet over process: %+.1f %% wall, %+.1f %% CPU" % (100 * (nw / pw - 1), 100 * (nc / pc - 1)))
PYEOF
