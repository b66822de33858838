#!/usr/bin/env bash
# Instructions of `pose6d locate` inside PlaneLocator::locate (valgrind --tool=callgrind, file
# reading and the JSON left out) on the three uoc RealSense frames and the six mOSD clouds, one
# call per frame: the count of each frame, and OUT/FRAME.cg (callgrind_annotate --inclusive=yes
# OUT/FRAME.cg gives the stages) and OUT/FRAME.json (the answer, to diff against another binary).
# A count repeats to the instruction whatever the machine's load.
#   scripts/callgrind_locate_frames.sh [POSE6D_BINARY] [OUT] [locate options...]
#   (defaults: build/pose6d, callgrind_frames; CORE=0 picks the core)
# docs/benchmarks.md ("The nine real frames") has the tables this gives.
set -euo pipefail
bin=${1:-build/pose6d}
out=${2:-callgrind_frames}
shift $(( $# < 2 ? $# : 2 ))
data=${POSE6D_SHARED_DATA:-../shared/data}
mkdir -p "$out"
run() {  # name, then the locate arguments
  local name=$1; shift
  taskset -c "${CORE:-0}" valgrind --tool=callgrind --callgrind-out-file="$out/$name.cg" \
    --toggle-collect='pose6d::estimate::PlaneLocator::locate*' "$bin" locate "$@" --json >"$out/$name.json" 2>"$out/$name.log"
  printf '%-8s %12s\n' "$name" "$(awk '/^(summary|totals):/ {print $2; exit}' "$out/$name.cg")"
}
for f in 000000 000005 000007; do
  run "$f" --depth "$data/uoc/$f-depth.png" --camera "$data/uoc/camera_params.json" "$@"
done
for s in test0 test16 test24 test31 test43 test55; do
  run "$s" --cloud "$data/mosd/test/$s.pcd" "$@"
done
