#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) in build-fuzz/fuzz, writes their seed
# corpora from ../shared/data into build-fuzz/corpus/, and runs each target for a fixed budget:
#
#   tests/fuzz/run_fuzz.sh [SECONDS_PER_TARGET [MAX_EXECUTIONS]] [TARGET...]
#
# Each target stops after SECONDS_PER_TARGET (default 300) or MAX_EXECUTIONS executions (default
# 1000000), whichever comes first, on one core (taskset -c ${FUZZ_CPU:-1}). Inputs that grow
# coverage go to build-fuzz/corpus-work/<target>/ (kept between runs); a crash, sanitizer report,
# leak, timeout (> 10 s) or an allocation over 2 GiB is saved under build-fuzz/artifacts/<target>/
# and counted as a finding. tests/fuzz/dict/ holds each format's keywords for libFuzzer's -dict.
# Prints a table: target, seeds, executions, exec/s, findings.
# Exit status: 0 when no target had a finding.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
OUT="${FUZZ_OUT:-$ROOT/build-fuzz}"
DATA="${POSE6D_SHARED_DATA:-$ROOT/../shared/data}"
SECONDS_PER_TARGET="${1:-300}"
MAX_RUNS="${2:-1000000}"
shift $(( $# >= 2 ? 2 : $# )) || true
CPU="${FUZZ_CPU:-1}"
ALL_TARGETS=(fuzz_pcd fuzz_lzf fuzz_ply fuzz_obj fuzz_image fuzz_camera_json fuzz_pose_json fuzz_scene_camera
             fuzz_scene_gt fuzz_scene_gt_info fuzz_models_info fuzz_targets fuzz_results_csv)
TARGETS=("$@")
[ ${#TARGETS[@]} -eq 0 ] && TARGETS=("${ALL_TARGETS[@]}")

if ! command -v clang++ >/dev/null; then
  echo "run_fuzz.sh: clang++ not found (Debian: apt-get install clang libclang-rt-14-dev)" >&2
  exit 2
fi

# Configure and build only the fuzz targets (the rest of the project is not needed here).
if [ ! -f "$OUT/fuzz/build.ninja" ]; then
  CC=clang CXX=clang++ cmake -S "$ROOT" -B "$OUT/fuzz" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DPOSE6D_FUZZ=ON -DPOSE6D_BUILD_TESTS=OFF -DPOSE6D_BUILD_BENCH=OFF \
    -DPOSE6D_SHARED_DATA="$DATA" >"$OUT/fuzz-configure.log"
fi
ninja -C "$OUT/fuzz" -j "${FUZZ_JOBS:-2}" pose6d_fuzz >"$OUT/fuzz-build.log" || {
  tail -40 "$OUT/fuzz-build.log" >&2
  exit 2
}

# Seeds: rewritten every run from ../shared/data (never copied into the repository).
if [ ! -d "$DATA" ]; then
  echo "run_fuzz.sh: $DATA not found; the seed corpora come from ../shared/data" >&2
  exit 2
fi
rm -rf "$OUT/corpus"
ASAN_OPTIONS=detect_leaks=0 "$OUT/fuzz/tests/fuzz/pose6d_fuzz_seeds" "$DATA" "$OUT/corpus" >"$OUT/corpus.log"

printf '%-20s %6s %12s %9s %9s %s\n' target seeds executions exec/s findings note
status=0
for target in "${TARGETS[@]}"; do
  seeds="$OUT/corpus/$target"
  work="$OUT/corpus-work/$target"
  artifacts="$OUT/artifacts/$target"
  log="$OUT/logs/$target.log"
  mkdir -p "$seeds" "$work" "$artifacts" "$(dirname "$log")"
  case "$target" in
    fuzz_pcd) dict=pcd ;; fuzz_ply) dict=ply ;; fuzz_obj) dict=obj ;; fuzz_image) dict=image ;;
    fuzz_results_csv) dict=csv ;; fuzz_lzf) dict="" ;; *) dict=json ;;
  esac
  # LZF may expand 88-fold and the decoder fills its whole output: short inputs keep it fast.
  max_len=65536
  [ "$target" = fuzz_lzf ] && max_len=8192
  dict_flag=()
  [ -n "$dict" ] && dict_flag=(-dict="$ROOT/tests/fuzz/dict/$dict.dict")
  nseeds=$(find "$seeds" -type f | wc -l)
  before=$(find "$artifacts" -type f | wc -l)
  set +e
  taskset -c "$CPU" "$OUT/fuzz/tests/fuzz/$target" -runs="$MAX_RUNS" -max_total_time="$SECONDS_PER_TARGET" \
    -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 -max_len="$max_len" -print_final_stats=1 "${dict_flag[@]}" \
    -artifact_prefix="$artifacts/" "$work" "$seeds" >"$log" 2>&1
  rc=$?
  set -e
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  findings=$(( $(find "$artifacts" -type f | wc -l) - before ))
  note=""
  if [ "$rc" -ne 0 ] && [ "$findings" -eq 0 ]; then findings=1; note="exit $rc, see $log"; fi
  [ "$findings" -gt 0 ] && { status=1; [ -z "$note" ] && note="see $artifacts/ and $log"; }
  [ -n "$runs" ] && [ "$runs" -lt "$MAX_RUNS" ] && [ "$findings" -eq 0 ] && note="${note}time budget reached first"
  printf '%-20s %6s %12s %9s %9s %s\n' "$target" "$nseeds" "${runs:-?}" "${rate:-?}" "$findings" "$note"
done
exit $status
