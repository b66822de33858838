#!/usr/bin/env bash
# pose6d_node's latency, queueing and memory on a stream (docs/benchmarks.md, "ROS node"): a
# rosmaster on 127.0.0.1 at a free port, the node with the plane locator's defaults, and
# pose6d_ros_stream publishing one depth frame at 30 Hz. Prints the stream tool's summary: the time
# from a depth message's arrival at the node to the PoseArray's publication, the library's own time
# for the frame, the difference, the longest wait in the node's one-frame mailbox, and the node's
# resident memory after the warm-up and at the end.
#   bench/ros_latency.sh [BUILD_DIR] [FRAMES] [pose6d_ros_stream options...]
#   bench/ros_latency.sh build 10000                   # the rendered box scene, 10,000 frames (5.6 min)
#   bench/ros_latency.sh build 3000 --depth ../shared/data/uoc/000005-depth.png --camera ../shared/data/uoc/camera_params.json
set -euo pipefail
build="${1:-build}"
frames="${2:-10000}"
shift $(( $# > 2 ? 2 : $# ))
for program in "$build/ros1/pose6d_node" "$build/pose6d_ros_stream"; do
  [[ -x "$program" ]] || { echo "ros_latency: $program not built (cmake --build $build --target pose6d_node pose6d_ros_stream)" >&2; exit 2; }
done
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
work=$(mktemp -d)
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_IP=127.0.0.1 ROS_HOME="$work" ROS_LOG_DIR="$work"
rosmaster --core -p "$port" > "$work/master.log" 2>&1 &
master=$!
node=""
# SIGTERM: a script's background jobs ignore SIGINT.
cleanup() {
  [[ -n "$node" ]] && kill -TERM "$node" 2> /dev/null && wait "$node" 2> /dev/null || true
  kill -TERM "$master" 2> /dev/null && wait "$master" 2> /dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
until (exec 3<> "/dev/tcp/127.0.0.1/$port") 2> /dev/null; do sleep 0.2; done  # the master listens
"$build/ros1/pose6d_node" __ns:=/camera > "$work/node.log" 2>&1 &
node=$!
"$build/pose6d_ros_stream" --ns /camera --node "$node" --rate 30 --frames "$frames" --warmup 300 "$@"
