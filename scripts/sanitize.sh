#!/usr/bin/env bash
# The test suite under the sanitizers, as CI (.ci/run) runs it. A finding fails.
#   scripts/sanitize.sh          both stages below
#   scripts/sanitize.sh asan     AddressSanitizer + UndefinedBehaviorSanitizer: every test (ctest) but the
#                                slow data-heavy ones, in build-asan
#   scripts/sanitize.sh tsan     ThreadSanitizer: the multi-threaded kernels' tests, in build-tsan
# The threaded kernels are the segment stage's (fit_plane, remove_plane, radius_filter, dbscan,
# split_surface_breaks, farthest_point_sampling and the preprocess chain and plane locator above
# them, all with `threads`); test_segment runs each with 2 and 3 threads (test_determinism.cpp among
# others), so the TSan stage builds and runs that program, and of test_refine the RANSAC tests
# (refine::ransac_rigid scores its hypotheses on `threads` workers; Ransac.SameSeedSamePoseFor...
# runs 1, 2 and 3), and of test_registration the point-pair voting's and the verification batch's
# (registration::match_ppf votes and verify_poses renders on `threads` workers; the two tests
# compare 1 thread with 3).
# The ASan stage runs every stage's own tests, the parsers' (test_io, the truncated real files
# included) and the threaded kernels', but not the tests whose suite name ends in "Slow"
# (`TEST(LmoEvaluationSlow, ...)`): whole real scenes and datasets through the full pipeline, which
# exercise no code the other tests leave out and would take most of the stage's time under ASan.
# The normal build (.ci/run's first step) runs them; tests/CMakeLists.txt states the convention.
# -O1 -g1: a third less compile time than -O2 -g, with file:line in every report. Uses the default
# compiler (GCC 12 on Debian 12: its libasan, libubsan and libtsan come with build-essential).
set -euo pipefail
cd "$(dirname "$0")/.."
stage="${1:-all}"
case "$stage" in all | asan | tsan) ;; *) echo "usage: $0 [asan|tsan]" >&2; exit 2 ;; esac
jobs="${POSE6D_JOBS:-$(nproc)}"
# No learn stage (POSE6D_TORCH=OFF; CMake also turns it off under POSE6D_SANITIZE): libtorch is not
# instrumented, and TSan would report its OpenMP thread pool, whose synchronisation it cannot see.
# No ROS node (POSE6D_ROS=OFF; CMake also turns it off under POSE6D_SANITIZE): the ROS libraries are not
# instrumented, and the node only converts messages and calls the library, whose code these tests run.
flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" -DPOSE6D_BUILD_BENCH=OFF -DPOSE6D_PYTHON=OFF -DPOSE6D_TORCH=OFF -DPOSE6D_ROS=OFF)
supp="$(pwd)/scripts/sanitize"
seconds() { date +%s; }
slow_tests='Slow\.'  # ctest names are Suite.Test: every suite whose name ends in Slow

if [[ "$stage" == all || "$stage" == asan ]]; then
  t0=$(seconds)
  cmake -S . -B build-asan "${flags[@]}" -DPOSE6D_SANITIZE=address,undefined
  cmake --build build-asan -j"$jobs"
  t1=$(seconds)
  # detect_leaks: a leak fails the test that leaked; abort_on_error/halt_on_error: the first report
  # ends the program with a failure; check_initialization_order and strict_init_order: static
  # initialisation order bugs too. LeakSanitizer suppressions (third-party only) in scripts/sanitize/.
  ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:check_initialization_order=1:strict_init_order=1:detect_stack_use_after_return=1" \
  LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0" \
  UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    ctest --test-dir build-asan --output-on-failure -j"$jobs" --exclude-regex "$slow_tests"
  t2=$(seconds)
  echo "sanitize: asan+ubsan build $((t1 - t0)) s, tests $((t2 - t1)) s"
fi

if [[ "$stage" == all || "$stage" == tsan ]]; then
  t0=$(seconds)
  # -DPOSE6D_TESTS_BUILD_CLI=OFF: the three programs below run no CLI test, so the CLI is not built.
  cmake -S . -B build-tsan "${flags[@]}" -DPOSE6D_SANITIZE=thread -DPOSE6D_TESTS_BUILD_CLI=OFF
  cmake --build build-tsan -j"$jobs" --target test_segment test_refine test_registration
  t1=$(seconds)
  # The programs directly, not ctest: only these three are built here.
  tsan="halt_on_error=1:second_deadlock_stack=1:suppressions=$supp/tsan.supp"
  TSAN_OPTIONS="$tsan" build-tsan/tests/test_segment
  TSAN_OPTIONS="$tsan" build-tsan/tests/test_refine --gtest_filter='Ransac.*'
  TSAN_OPTIONS="$tsan" build-tsan/tests/test_registration \
    --gtest_filter='PpfMatch.SameHypothesesForAnyThreadCount:VerifyBatch.*AnyThreadCount'
  t2=$(seconds)
  echo "sanitize: tsan build $((t1 - t0)) s, test_segment + test_refine's Ransac + test_registration's threaded $((t2 - t1)) s"
fi
