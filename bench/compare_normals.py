#!/usr/bin/python3
"""Normal estimation on the same 640x480 frame's points with pose6d and with Open3D, in the same run.

pose6d: bench_geometry's BM_NormalsKnn30 (geometry::estimate_normals, PCA on the 30 nearest
neighbours, k-d tree build included; one thread). Open3D: PointCloud.estimate_normals with
KDTreeSearchParamKNN(30) on the same points (bench_geometry writes them, POSE6D_BENCH_POINTS_OUT),
timed over the same kind of repetitions on a fresh copy each time (so its tree is built every time
too), once with its default threads and once with OMP_NUM_THREADS=1 (a child process, since OpenMP
reads it at start). Also prints the median angle between the two sets of normals, point by point and
ignoring the sign (Open3D does not orient them towards the camera unless asked).

Usage: bench/compare_normals.py [--build build] [--depth D.png --camera CAM.json] [--reps 20]
The last line printed is one JSON object with the medians (ms) and the ratios.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
DATA = os.path.join(ROOT, "..", "shared", "data")


def time_open3d(points_path, reps, normals_out=None):
    """Median ms of estimate_normals(KNN 30) over reps calls (after 2 warm-up calls)."""
    import numpy as np
    import open3d as o3d

    xyz = np.loadtxt(points_path, dtype=np.float64).reshape(-1, 3)
    base = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(xyz))
    times = []
    for i in range(reps + 2):
        pcd = o3d.geometry.PointCloud(base)
        t0 = time.perf_counter()
        pcd.estimate_normals(o3d.geometry.KDTreeSearchParamKNN(30))
        t1 = time.perf_counter()
        if i >= 2:
            times.append((t1 - t0) * 1e3)
    if normals_out:
        np.save(normals_out, np.asarray(pcd.normals))
    return statistics.median(times), len(xyz)


def time_pose6d(build, env):
    exe = os.path.join(build, "bench", "bench_geometry")
    out = subprocess.run(
        [exe, "--benchmark_filter=BM_NormalsKnn30|BM_NormalsOrganised5x5|BM_KdTreeBuild", "--benchmark_format=json",
         "--benchmark_repetitions=5", "--benchmark_report_aggregates_only=true"],
        env=env, check=True, capture_output=True, text=True).stdout
    result = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("aggregate_name") == "median":
            scale = {"us": 1e-3, "ms": 1.0, "ns": 1e-6}[b["time_unit"]]
            result[b["run_name"]] = b["real_time"] * scale
    return result


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--depth", default=os.path.join(DATA, "lmo/test/000002/depth/000003.png"))
    ap.add_argument("--camera", default=os.path.join(DATA, "lmo/camera.json"))
    ap.add_argument("--reps", type=int, default=20)
    ap.add_argument("--open3d-only", metavar="POINTS", help=argparse.SUPPRESS)
    ap.add_argument("--normals-out", help=argparse.SUPPRESS)
    args = ap.parse_args()

    if args.open3d_only:  # child process: print one line of JSON
        ms, n = time_open3d(args.open3d_only, args.reps, args.normals_out)
        print(json.dumps({"ms": ms, "points": n}))
        return

    with tempfile.TemporaryDirectory() as tmp:
        points = os.path.join(tmp, "points.xyz")
        normals = os.path.join(tmp, "normals.txt")
        env = dict(os.environ, POSE6D_BENCH_DEPTH=args.depth, POSE6D_BENCH_CAMERA=args.camera,
                   POSE6D_BENCH_POINTS_OUT=points, POSE6D_BENCH_NORMALS_OUT=normals)
        pose6d = time_pose6d(args.build, env)

        def open3d_child(threads, normals_out=None):
            child_env = dict(os.environ)
            if threads:
                child_env["OMP_NUM_THREADS"] = str(threads)
            cmd = [sys.executable, __file__, "--open3d-only", points, "--reps", str(args.reps)]
            if normals_out:
                cmd += ["--normals-out", normals_out]
            out = subprocess.run(cmd, env=child_env, check=True, capture_output=True, text=True).stdout
            return json.loads(out.strip().splitlines()[-1])

        o3d_default = open3d_child(None)
        o3d_single = open3d_child(1, os.path.join(tmp, "o3d_normals.npy"))
        agreement = normals_agreement(normals, os.path.join(tmp, "o3d_normals.npy"))

    knn_ms = pose6d["BM_NormalsKnn30"]
    print(f"frame: {args.depth} ({o3d_single['points']} valid points)")
    print(f"pose6d estimate_normals (k = 30, tree included, 1 thread): {knn_ms:.2f} ms")
    print(f"pose6d estimate_normals_organised (5x5 window):            {pose6d['BM_NormalsOrganised5x5']:.2f} ms")
    print(f"pose6d KdTree build:                                        {pose6d['BM_KdTreeBuild']:.2f} ms")
    print(f"Open3D estimate_normals(KNN 30), default threads:           {o3d_default['ms']:.2f} ms")
    print(f"Open3D estimate_normals(KNN 30), 1 thread:                  {o3d_single['ms']:.2f} ms")
    print(f"median angle between pose6d's and Open3D's normals: {agreement:.4f} deg")
    summary = {
        "pose6d_knn30_ms": round(knn_ms, 3),
        "pose6d_organised_ms": round(pose6d["BM_NormalsOrganised5x5"], 3),
        "pose6d_kdtree_build_ms": round(pose6d["BM_KdTreeBuild"], 3),
        "open3d_ms": round(o3d_default["ms"], 3),
        "open3d_1thread_ms": round(o3d_single["ms"], 3),
        "points": o3d_single["points"],
        "speedup_vs_open3d": round(o3d_default["ms"] / knn_ms, 2),
        "speedup_vs_open3d_1thread": round(o3d_single["ms"] / knn_ms, 2),
        "organised_speedup_vs_open3d_1thread": round(o3d_single["ms"] / pose6d["BM_NormalsOrganised5x5"], 2),
        "median_angle_to_open3d_deg": round(agreement, 5),
    }
    print(json.dumps(summary))


def normals_agreement(pose6d_normals, o3d_normals):
    """Median angle (degrees) between the two sets of normals, point by point, ignoring their sign."""
    import numpy as np

    ours = np.loadtxt(pose6d_normals, dtype=np.float64).reshape(-1, 3)
    theirs = np.load(o3d_normals)
    dots = np.abs(np.sum(ours * theirs, axis=1))
    ok = np.isfinite(dots)
    return float(np.degrees(np.arccos(np.clip(np.median(dots[ok]), -1.0, 1.0))))


if __name__ == "__main__":
    main()
