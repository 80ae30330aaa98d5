#!/usr/bin/env bash
# The README's ROS command: tools/ros_demo.sh OUT.bag
# Starts a roscore on a free loopback port, renders a few frames of a built-in scene (msstereo
# synth), writes them to a bag (msstereo bag), runs msstereo_node, plays the bag, records every
# output topic into OUT.bag, stops everything it started, and exits 0 only when every output
# topic has a message for every input frame (stamped with that frame's RGB stamp).
# Environment: MSSTEREO_BUILD_DIR (default build), MSSTEREO_ROS_DEMO_WIDTH (default 640),
# MSSTEREO_ROS_DEMO_FRAMES (default 3), MSSTEREO_ROS_DEMO_MAX_DISPARITY (default width / 10),
# MSSTEREO_ROS_DEMO_TOPICS (the topics recorded, default every output; the node builds only
# subscribed outputs, so fewer topics measure the node without the others' cost).
set -euo pipefail
if [ $# -ne 1 ]; then
  echo "usage: tools/ros_demo.sh OUT.bag" >&2
  exit 2
fi
OUT=$1
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${MSSTEREO_BUILD_DIR:-$ROOT/build}
WIDTH=${MSSTEREO_ROS_DEMO_WIDTH:-640}
FRAMES=${MSSTEREO_ROS_DEMO_FRAMES:-3}
MAX_DISPARITY=${MSSTEREO_ROS_DEMO_MAX_DISPARITY:-$((WIDTH / 10))}
PY=/usr/bin/python3  # the ROS Python modules are Debian's, not a virtual environment's
for exe in "$BUILD/msstereo" "$BUILD/msstereo_bag" "$BUILD/ros/msstereo_node"; do
  if [ ! -x "$exe" ]; then
    echo "ros_demo: $exe is missing; build with the ROS packages of tools/setup.sh installed" >&2
    exit 2
  fi
done
command -v roscore >/dev/null || { echo "ros_demo: roscore not found (tools/setup.sh)" >&2; exit 2; }

WORK=$(mktemp -d "${TMPDIR:-/tmp}/msstereo-ros-demo.XXXXXX")
PIDS=()
cleanup() {
  # Each child leads its own process group (setsid): stop the group, then make sure.
  for pid in "${PIDS[@]}"; do kill -INT -- "-$pid" 2>/dev/null || true; done
  for pid in "${PIDS[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL -- "-$pid" 2>/dev/null || true
  done
  wait 2>/dev/null || true
  rm -rf "$WORK"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

PORT=$($PY -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$PORT/ ROS_IP=127.0.0.1 ROS_HOME=$WORK/ros_home
export ROS_LOG_DIR=$WORK/ros_home/log PYTHONUNBUFFERED=1
unset ROS_HOSTNAME
setsid roscore -p "$PORT" >"$WORK/roscore.log" 2>&1 &
PIDS+=($!)

echo "ros_demo: rendering $FRAMES frames of post-hedge at width $WIDTH"
for i in $(seq 0 $((FRAMES - 1))); do
  "$BUILD/msstereo" synth --scene post-hedge --width "$WIDTH" --seed $((i + 1)) \
    --out "$WORK/frames/$(printf %03d "$i")" >/dev/null
done
"$BUILD/msstereo" bag --pairs "$WORK/frames" --out "$WORK/input.bag"

timeout 60 bash -c "until rosnode list >/dev/null 2>&1; do sleep 0.2; done" ||
  { echo "ros_demo: roscore did not start:"; cat "$WORK/roscore.log"; exit 1; } >&2
# max disparity in proportion to the width (the scenes' focal length scales with it); the queue
# holds every frame, so a slow machine delays frames instead of dropping them.
setsid "$BUILD/ros/msstereo_node" __name:=msstereo _max_disparity:="$MAX_DISPARITY" \
  _queue_size:=$FRAMES >"$WORK/node.log" 2>&1 &
PIDS+=($!)

# The recorder: subscribes to every output topic, waits until the node is subscribed to the
# inputs and every output is connected, signals readiness, then writes what arrives to OUT.bag
# and checks that every topic has the stamp of every input frame.
TOPICS=${MSSTEREO_ROS_DEMO_TOPICS:-"/disparity /points2 /depth /ndvi /classes /traversability /rgb/image_rect_color /rgb/camera_info_rect /nir/image_rect /nir/camera_info_rect /status"}
$PY - "$OUT" "$WORK/input.bag" "$WORK/ready" "$TOPICS" >"$WORK/recorder.log" 2>&1 <<'PYEOF' &
import os, sys, threading, time
import rosbag, rospy, rosgraph
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import OccupancyGrid
from sensor_msgs.msg import CameraInfo, Image, PointCloud2
from stereo_msgs.msg import DisparityImage

out, input_bag, ready, topics = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4].split()
types = {"/disparity": DisparityImage, "/points2": PointCloud2, "/status": DiagnosticArray,
         "/traversability": OccupancyGrid,
         "/rgb/camera_info_rect": CameraInfo, "/nir/camera_info_rect": CameraInfo}
with rosbag.Bag(input_bag) as b:
    stamps = sorted({m.header.stamp for _, m, _ in b.read_messages(topics=["/rgb/image_raw"])})
rospy.init_node("msstereo_ros_demo_recorder", disable_signals=True)
lock = threading.Lock()
got = {t: [] for t in topics}
arrivals = []
def keep(topic):
    def cb(msg):
        with lock:
            got[topic].append(msg)
            if topic == "/disparity":
                arrivals.append(time.time())
    return cb
subs = [rospy.Subscriber(t, types.get(t, Image), keep(t), queue_size=100) for t in topics]
master = rosgraph.Master("/msstereo_ros_demo_recorder")
deadline = time.time() + 60
while True:
    pubs, subs_state, _ = master.getSystemState()
    subscribers = {t: n for t, n in subs_state}
    connected = all(s.get_num_connections() > 0 for s in subs)
    if connected and all("/msstereo" in subscribers.get(t, []) for t in ("/rgb/image_raw", "/nir/image_raw")):
        break
    if time.time() > deadline:
        sys.exit("recorder: the node did not come up within 60 s")
    time.sleep(0.1)
open(ready, "w").close()
deadline = time.time() + float(os.environ.get("MSSTEREO_ROS_DEMO_TIMEOUT", "180"))
def complete():
    with lock:
        return all({m.header.stamp for m in got[t]} >= set(stamps) for t in topics)
while not complete() and time.time() < deadline:
    time.sleep(0.05)
tmp = out + ".tmp"
with lock, rosbag.Bag(tmp, "w") as bag:
    for t in topics:
        for m in got[t]:
            bag.write(t, m, m.header.stamp)
os.replace(tmp, out)
missing = [t for t in topics if not {m.header.stamp for m in got[t]} >= set(stamps)]
for t in topics:
    print("  %-24s %d messages" % (t, len(got[t])))
if missing:
    sys.exit("recorder: no message for some input frame on " + ", ".join(missing))
fps = [kv for m in got["/status"] for s in m.status for kv in s.values]
print("recorder: %d frames, every output topic complete" % len(stamps))
for key in ("rectify_ms", "traversability_ms", "pipeline_ms", "convert_ms", "publish_ms", "total_ms"):
    values = sorted(float(kv.value) for kv in fps if kv.key == key)
    if values:
        print("  %-12s median %.1f ms" % (key, values[len(values) // 2]))
if len(arrivals) > 1:
    period = (arrivals[-1] - arrivals[0]) / (len(arrivals) - 1)
    print("  %.3f frames per second, %.0f ms per frame (disparity arrivals, %d frames)" %
          (1 / period, 1000 * period, len(arrivals)))
PYEOF
RECORDER=$!
PIDS+=($RECORDER)
timeout 90 bash -c "until [ -e '$WORK/ready' ] || ! kill -0 $RECORDER 2>/dev/null; do sleep 0.1; done"
if [ ! -e "$WORK/ready" ]; then
  echo "ros_demo: the node or the recorder did not come up" >&2
  cat "$WORK/recorder.log" "$WORK/node.log" >&2
  exit 1
fi
echo "ros_demo: playing $FRAMES frames"
rosbag play --quiet --wait-for-subscribers "$WORK/input.bag" >"$WORK/play.log" 2>&1
status=0
wait "$RECORDER" || status=$?
cat "$WORK/recorder.log"
if [ "$status" -ne 0 ]; then
  echo "ros_demo: FAILED; rosbag play log, then the node's:" >&2
  cat "$WORK/play.log" >&2
  tail -n 40 "$WORK/node.log" >&2
  exit 1
fi
echo "ros_demo: outputs recorded in $OUT"
