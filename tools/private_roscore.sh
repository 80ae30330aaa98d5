# Sourced by tools/ros_demo.sh and tools/ros_bench.sh: a roscore of this script alone, on a free
# loopback port, so a run never talks to (or disturbs) a robot's master. Children started with
# `setsid CMD & PIDS+=($!)` lead their own process groups; the EXIT trap stops them all and
# removes WORK.
#   private_roscore_start WORK NAME   (NAME prefixes the messages)
PIDS=()
private_roscore_cleanup() {
  for pid in "${PIDS[@]}"; do kill -INT -- "-$pid" 2>/dev/null || true; done
  for pid in "${PIDS[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL -- "-$pid" 2>/dev/null || true
  done
  wait 2>/dev/null || true
  rm -rf "$PRIVATE_ROSCORE_WORK"
}
private_roscore_start() {
  PRIVATE_ROSCORE_WORK=$1
  local name=$2 port
  command -v roscore >/dev/null || { echo "$name: roscore not found (tools/setup.sh)" >&2; exit 2; }
  trap private_roscore_cleanup EXIT
  trap 'exit 130' INT TERM
  port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  export ROS_MASTER_URI=http://127.0.0.1:$port/ ROS_IP=127.0.0.1 ROS_HOME=$1/ros_home
  export ROS_LOG_DIR=$1/ros_home/log PYTHONUNBUFFERED=1
  unset ROS_HOSTNAME
  setsid roscore -p "$port" >"$1/roscore.log" 2>&1 &
  PIDS+=($!)
}
# Waits until the master answers (it starts while the caller renders its frames).
private_roscore_wait() {
  timeout 60 bash -c "until rosnode list >/dev/null 2>&1; do sleep 0.2; done" ||
    { echo "$1: roscore did not start:"; cat "$PRIVATE_ROSCORE_WORK/roscore.log"; exit 1; } >&2
}
