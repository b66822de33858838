#!/usr/bin/env python3
"""What calling the plane locator from Python adds to its C++ time, on one 640x480 frame.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py [--repetitions 300] [--preset fast]

Per call, in the same run on the same frame with one thread: the Python wall time of
Estimator.estimate (numpy depth in: its one copy into the frame, the GIL released and taken back, the
result's objects out) against the time the C++ estimator measures for the same call
(EstimateResult.total_ms). Medians over the repetitions; the overhead is their difference over the C++ median.
"""

import argparse
import statistics
import time

import pose6d


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repetitions", type=int, default=300)
    parser.add_argument("--preset", default="fast", choices=["fast", "standard", "accurate"])
    args = parser.parse_args()

    scene = pose6d.make_box_scene()  # the demo's 640x480 frame
    depth, camera = scene["depth"], scene["camera"]
    estimator = pose6d.Estimator("locate", preset=args.preset, threads=1)
    for _ in range(10):  # warm-up: buffers allocated, caches filled
        estimator.estimate(depth, camera)

    python_ms, cpp_ms = [], []
    for _ in range(args.repetitions):
        start = time.perf_counter()
        result = estimator.estimate(depth, camera)
        python_ms.append((time.perf_counter() - start) * 1e3)
        cpp_ms.append(result.total_ms)
    py, cpp = statistics.median(python_ms), statistics.median(cpp_ms)
    print(f"locate --preset {args.preset}, 640x480, 1 thread, {args.repetitions} calls (medians)")
    print(f"  C++ (EstimateResult.total_ms): {cpp:.3f} ms")
    print(f"  Python (Estimator.estimate):   {py:.3f} ms")
    print(f"  Python adds {py - cpp:.3f} ms = {100 * (py - cpp) / cpp:.2f} % (target: under 5 %)")


if __name__ == "__main__":
    main()
