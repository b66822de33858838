#!/usr/bin/python3
"""Tracking by ICP alone, pose6d against Open3D 0.16's point-to-plane ICP, on the same clouds and starts.

The frames come from bench/eval_icp_tracking --dump DIR (each object's sequence: the raw depth, the
start pose, which is the previous frame's pose6d estimate, the truth, and pose6d's own ICP pose and
CPU time there). For each frame Open3D gets:
  source  the model points pose6d's ICP fits (model::ObjectModel::surface, 2048 per object);
  target  the frame's valid points, deprojected as pose6d does (pixel centres at integer
          coordinates, z = depth x depth_scale mm), with normals from
          estimate_normals(KDTreeSearchParamHybrid(radius 1 cm, 30 neighbours)) (point-to-plane
          needs the target's normals; pose6d's ICP uses the model's, so this step is Open3D's
          cost alone: timed apart, and added in the "with normals" column);
  ICP     registration_icp with TransformationEstimationPointToPlane from the same start, the same
          coarse-to-fine schedule as pose6d's default levels (4 cm / 8, 2 cm / 6, 1 cm / 6
          iterations; every model point at every level).
Success: ADD < 0.1 d against the truth (the mean distance of the model's eval points, as
evaluate::add_error). Time: wall clock per call on one thread (OMP_NUM_THREADS=1, set before Open3D
loads); pose6d's is its ICP's thread CPU time from the dump.

Usage: build/bench/eval_icp_tracking --frames 30 --dump /tmp/icp_dump --dump-frames 30
       bench/compare_icp.py /tmp/icp_dump
Without open3d (or numpy) it says so and exits 0. The last line printed is one JSON object.
"""
import json
import os
import statistics
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")


def add_d(T_a, T_b, points, diameter, np):
    """ADD in diameters: the mean distance between the eval points moved by T_a and by T_b."""
    pa = points @ T_a[:3, :3].T + T_a[:3, 3]
    pb = points @ T_b[:3, :3].T + T_b[:3, 3]
    return float(np.linalg.norm(pa - pb, axis=1).mean()) / diameter


def main():
    if len(sys.argv) != 2:
        print(__doc__)
        return 2
    try:
        import numpy as np
        import open3d as o3d
    except ImportError as e:
        print(f"compare_icp: skipped, {e.name} is not installed (scripts/setup.sh --bench installs python3-open3d)")
        return 0
    root = sys.argv[1]
    with open(os.path.join(root, "manifest.json")) as f:
        manifest = json.load(f)
    cam = manifest["camera"]
    w, h = cam["width"], cam["height"]
    u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
    levels = manifest["levels"]
    rows = []
    all_o3d, all_o3d_normals, all_ours = [], [], []
    all_ok_o3d = all_ok_ours = all_frames = 0
    print("| object | frames | pose6d: ADD < 0.1 d | ICP CPU ms, median | Open3D: ADD < 0.1 d | ICP ms, median | "
          "+ normals ms, median | ratio (ICP) | ratio (with normals) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for obj in manifest["objects"]:
        d = os.path.join(root, obj["dir"])
        model = np.fromfile(os.path.join(d, "model.f32"), dtype=np.float32).reshape(-1, 6).astype(np.float64)
        eval_points = np.fromfile(os.path.join(d, "eval.f64"), dtype=np.float64).reshape(-1, 3)
        source = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(model[:, :3]))
        source.normals = o3d.utility.Vector3dVector(model[:, 3:])
        o3d_ms, o3d_normals_ms, ours_ms = [], [], []
        ok_o3d = ok_ours = 0
        for frame in obj["frames"]:
            depth = np.fromfile(os.path.join(d, frame["depth"]), dtype=np.uint16).reshape(h, w).astype(np.float64)
            z = depth * cam["depth_scale"] * 1e-3
            valid = z > 0
            xyz = np.stack([(u - cam["cx"]) * z / cam["fx"], (v - cam["cy"]) * z / cam["fy"], z], axis=-1)[valid]
            target = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(xyz))
            t0 = time.perf_counter()
            target.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=0.01, max_nn=30))
            normals_ms = 1e3 * (time.perf_counter() - t0)
            T = np.array(frame["start"], dtype=np.float64)
            t0 = time.perf_counter()
            for level in levels:
                result = o3d.pipelines.registration.registration_icp(
                    source, target, level["max_distance_m"], T,
                    o3d.pipelines.registration.TransformationEstimationPointToPlane(),
                    o3d.pipelines.registration.ICPConvergenceCriteria(max_iteration=level["max_iterations"]))
                T = result.transformation
            icp_ms = 1e3 * (time.perf_counter() - t0)
            truth = np.array(frame["truth"], dtype=np.float64)
            ok_o3d += add_d(T, truth, eval_points, obj["diameter_m"], np) < 0.1
            ok_ours += frame["pose6d_add_d"] < 0.1
            o3d_ms.append(icp_ms)
            o3d_normals_ms.append(icp_ms + normals_ms)
            ours_ms.append(frame["pose6d_cpu_ms"])
        n = len(obj["frames"])
        mo, mn, mu = statistics.median(o3d_ms), statistics.median(o3d_normals_ms), statistics.median(ours_ms)
        print(f"| {obj['obj_id']} | {n} | {100.0 * ok_ours / n:.1f} % | {mu:.2f} | {100.0 * ok_o3d / n:.1f} % | "
              f"{mo:.1f} | {mn:.1f} | {mo / mu:.0f}x | {mn / mu:.0f}x |", flush=True)
        rows.append({"obj_id": obj["obj_id"], "frames": n, "pose6d_success": ok_ours / n, "open3d_success": ok_o3d / n,
                     "pose6d_median_cpu_ms": mu, "open3d_median_icp_ms": mo, "open3d_median_with_normals_ms": mn})
        all_o3d += o3d_ms
        all_o3d_normals += o3d_normals_ms
        all_ours += ours_ms
        all_ok_o3d += ok_o3d
        all_ok_ours += ok_ours
        all_frames += n
    mo, mn, mu = statistics.median(all_o3d), statistics.median(all_o3d_normals), statistics.median(all_ours)
    print(f"\nall {all_frames} frames: pose6d {100.0 * all_ok_ours / all_frames:.1f} % at {mu:.2f} ms, Open3D "
          f"{100.0 * all_ok_o3d / all_frames:.1f} % at {mo:.1f} ms ({mn:.1f} ms with its normals): "
          f"{mo / mu:.0f}x ({mn / mu:.0f}x) faster")
    print(json.dumps({"open3d": o3d.__version__, "frames": all_frames, "pose6d_success": all_ok_ours / all_frames,
                      "open3d_success": all_ok_o3d / all_frames, "pose6d_median_cpu_ms": mu,
                      "open3d_median_icp_ms": mo, "open3d_median_with_normals_ms": mn, "ratio_icp": mo / mu,
                      "ratio_with_normals": mn / mu, "objects": rows}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
