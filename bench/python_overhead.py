#!/usr/bin/env python3
"""What calling the plane locator from Python adds to the same call made from C++, on one 640x480 frame.

    PYTHONPATH=build/python taskset -c 1 /usr/bin/python3 bench/python_overhead.py [--repetitions 300] \\
        [--presets fast,standard]

Per preset, in the same process on the same frame with one thread, alternating in rounds so that a
machine's drift hits both alike:
  C++ call      Estimator._time_calls: the C++ estimate() timed from outside it, in C++, on a frame
                made once (what a C++ program calling the library pays);
  Python call   the wall time of Estimator.estimate(depth, camera) (the depth array into a Frame, the
                GIL released and taken back, the result made a Python object);
  total_ms      the estimator's own timer (EstimateResult.total_ms) in the Python calls, which leaves
                out what estimate() does outside its stages.
Medians over the repetitions; the overhead is (Python - C++ call) / C++ call. Target: under 5 %.
"""

import argparse
import statistics
import time

import pose6d


def measure(preset, repetitions, rounds=10):
    scene = pose6d.make_box_scene()  # the demo's 640x480 frame
    depth, camera = scene["depth"], scene["camera"]
    estimator = pose6d.Estimator("locate", preset=preset, threads=1)
    for _ in range(10):  # warm-up: buffers allocated, caches filled
        estimator.estimate(depth, camera)
    estimator._time_calls(depth, camera, 10)

    python_ms, cpp_ms, total_ms = [], [], []
    per_round = max(1, repetitions // rounds)
    for _ in range(rounds):
        cpp_ms += estimator._time_calls(depth, camera, per_round)
        for _ in range(per_round):
            start = time.perf_counter()
            result = estimator.estimate(depth, camera)
            python_ms.append((time.perf_counter() - start) * 1e3)
            total_ms.append(result.total_ms)
    return statistics.median(cpp_ms), statistics.median(python_ms), statistics.median(total_ms), len(python_ms)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repetitions", type=int, default=300, help="calls of each kind per preset")
    parser.add_argument("--presets", default="fast,standard", help="comma-separated locate presets")
    args = parser.parse_args()

    print("locate, 640x480, 1 thread (medians, ms)")
    print(f"{'preset':<10} {'calls':>5} {'C++ call':>9} {'Python':>9} {'total_ms':>9} {'Python adds':>12}")
    for preset in args.presets.split(","):
        cpp, py, total, n = measure(preset, args.repetitions)
        print(f"{preset:<10} {n:>5} {cpp:>9.3f} {py:>9.3f} {total:>9.3f} {py - cpp:>8.3f} ms = {100 * (py - cpp) / cpp:.2f} %")


if __name__ == "__main__":
    main()
