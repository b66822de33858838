#!/usr/bin/env bash
# The reliability soak: the plane locator on synthetic D435 tabletop frames in one process.
#   scripts/soak.sh [FRAMES] [VALGRIND_FRAMES]
# One build, build-soak/ (RelWithDebInfo: -O2 with file:line for valgrind's stacks).
# 1. FRAMES (default 10,000) frames natively: resident memory and time per
#    frame every 100 frames; fails when RSS grows by more than 1 MB after the first 100 frames or a
#    frame's result differs from the same frame's first cycle.
# 2. VALGRIND_FRAMES (default 2,000: about 0.13 s of CPU a frame under valgrind, 5 minutes) frames under
#    valgrind --leak-check=full (the same binary);
#    fails on any definitely or indirectly lost byte or memory error. 0 skips it.
# Results are recorded in docs/reliability.md (Soak).
set -euo pipefail
cd "$(dirname "$0")/.."
frames="${1:-10000}"
valgrind_frames="${2:-2000}"
jobs="${POSE6D_JOBS:-$(nproc)}"
common=(-DPOSE6D_BUILD_TESTS=OFF -DPOSE6D_BUILD_BENCH=ON)

cmake -S . -B build-soak -DCMAKE_BUILD_TYPE=RelWithDebInfo "${common[@]}"
cmake --build build-soak -j"$jobs" --target soak_locate
echo "== soak: $frames frames, native"
/usr/bin/time -v build-soak/bench/soak_locate --frames "$frames" 2> build-soak/soak_time.txt
grep -E "Maximum resident|Elapsed" build-soak/soak_time.txt

if (( valgrind_frames > 0 )); then
  command -v valgrind > /dev/null || { echo "soak: valgrind is not installed (apt-get install valgrind)" >&2; exit 1; }
  echo "== soak: $valgrind_frames frames under valgrind --leak-check=full"
  # --distinct 10: the frames are made under valgrind too (about 3 s each there).
  valgrind --leak-check=full --show-leak-kinds=definite,indirect --errors-for-leak-kinds=definite,indirect \
    --error-exitcode=1 --track-origins=no --log-file=build-soak/valgrind.txt \
    build-soak/bench/soak_locate --frames "$valgrind_frames" --distinct 10 --every 100 --max-rss-growth-kb 0
  grep -E "definitely lost|indirectly lost|possibly lost|still reachable|ERROR SUMMARY|All heap blocks" \
    build-soak/valgrind.txt
fi
