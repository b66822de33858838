#!/usr/bin/env bash
# Per-frame times of `pose6d locate` (its own total_ms, file reading excluded) on the uoc RealSense
# frames and the six mOSD clouds: the median of REPEAT runs per frame, on one core.
#   scripts/time_locate_frames.sh [POSE6D_BINARY] [REPEAT]     (defaults: build/pose6d, 7)
# UOC_CAMERA=cam.json names a camera file in the BOP format for a binary that cannot read
# camera_params.json.
# docs/benchmarks.md ("Rooms: the plane set and the workspace") has the table this prints.
set -euo pipefail
bin=${1:-build/pose6d}
repeat=${2:-7}
data=${POSE6D_SHARED_DATA:-../shared/data}
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
run() {  # name, then the locate arguments
  local name=$1; shift
  local times=() objects=0
  for _ in $(seq "$repeat"); do
    out=$(taskset -c 1 "$bin" locate "$@" --json)
    times+=("$(grep -A8 '"timings_ms"' <<<"$out" | grep '"total"' | grep -oE '[0-9.]+')")
    objects=$(grep -c '"T_cam_obj"' <<<"$out" || true)
  done
  printf '%-8s %8s ms  %3s objects\n' "$name" "$(printf '%s\n' "${times[@]}" | median)" "$objects"
}
for f in 000000 000005 000007; do
  run "$f" --depth "$data/uoc/$f-depth.png" --camera "${UOC_CAMERA:-$data/uoc/camera_params.json}"
done
for s in test0 test16 test24 test31 test43 test55; do
  run "$s" --cloud "$data/mosd/test/$s.pcd"
done
