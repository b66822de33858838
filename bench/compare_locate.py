#!/usr/bin/python3
"""The locate pipeline of pose6d beside the same pipeline in Open3D 0.16 and PCL 1.13, on the same frames, in one run.

Frames (written into a temporary folder by the pose6d CLI under test): the demo's box on a floor
(`pose6d demo --scene box`) and 10 synthetic tabletop frames, 640x480 with D435 noise, one cube (obj 1, 65 mm)
seen by 10 cameras (`pose6d synth --scenes 1 --images 10 --objects-per-scene 1 --sensor d435 --seed 1
--no-rgb`). Every program reads the same 16-bit PNG and the same camera.json (written per frame
from scene_camera.json's cam_K and depth_scale).

The plane locator's pipeline ([PlaneIso] Alg. 3) up to the largest cluster:
  Open3D: create_from_depth_image, segment_plane (1 cm, 1000 iterations), drop the points within
    1 cm of the plane, cluster_dbscan (eps 2 cm, min_points 10), largest cluster, its centroid;
    in process, default threads, 1 warm-up call per frame.
  PCL: bench/pcl_locate (built only where CMake finds PCL 1.13): depth -> cloud, SACSegmentation
    (SACMODEL_PLANE, SAC_RANSAC, 1000 iterations, 1 cm, PCL's default coefficient refit),
    ExtractIndices negative (drop the plane's 1 cm inliers), EuclideanClusterExtraction (2 cm, min
    10 points, search::KdTree), largest cluster, its centroid; 1 warm-up call per frame.
  pose6d: bench/eval_locate_frames, PlaneLocator::locate with the standard preset (what
    `pose6d locate` runs): the same up to the cluster and the box pose on top, from the decoded
    16-bit image to the poses; one locator for all frames, 1 warm-up call per frame, as for the peers.
Each time is the median over --reps repetitions per frame, then the median over the frames.

Accuracy: distance from the estimated centre (pose6d: the first object's T_cam_obj translation, the
box centre; Open3D, PCL: the largest cluster's centroid, which sees only the visible faces and can
only approximate it) to the true centre in the camera frame: the model's bounding-box centre
(models_info min + size / 2) moved by the ground-truth pose; the demo box's is 40 mm above its base.
The median over the frames where the method found something (failures are counted).

Run it on one idle core for the figures of docs/benchmarks.md (Open3D would otherwise use both cores
for some stages): taskset -c 1 /usr/bin/python3 bench/compare_locate.py

Usage: bench/compare_locate.py [--build build] [--reps 5]
The last line is one JSON object: pose6d_ms, open3d_ms, pcl_ms (medians), their ratios to
pose6d_ms and the median centre errors in mm (pcl_* null when pcl_locate is not built).
"""
import argparse
import json
import os
import statistics
import subprocess
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
SYNTH_ARGS = ["--scenes", "1", "--images", "10", "--objects-per-scene", "1", "--sensor", "d435", "--seed", "1",
              "--no-rgb"]


def make_frames(cli, tmp):
    """[(name, depth.png, camera.json, true centre in the camera frame, m)]: the demo frame, then the synth frames."""
    import numpy as np

    demo = os.path.join(tmp, "demo")
    subprocess.run([cli, "demo", "--scene", "box", "--out", demo], check=True, capture_output=True)
    with open(os.path.join(demo, "T_cam_box_gt.json")) as f:
        gt = json.load(f)
    R = np.array(gt["R"]).reshape(3, 3)
    frames = [("demo", os.path.join(demo, "depth.png"), os.path.join(demo, "camera.json"),
               np.array(gt["t"]) + R @ np.array([0, 0, 0.04]))]  # the demo box is 80 mm tall, origin at its base

    ds = os.path.join(tmp, "synth")
    subprocess.run([cli, "synth", "--out", ds] + SYNTH_ARGS, check=True, capture_output=True)
    with open(os.path.join(ds, "camera.json")) as f:
        camera = json.load(f)
    with open(os.path.join(ds, "models", "models_info.json")) as f:
        models = json.load(f)
    test = os.path.join(ds, "test")
    for scene in sorted(os.listdir(test)):
        with open(os.path.join(test, scene, "scene_camera.json")) as f:
            scene_camera = json.load(f)
        with open(os.path.join(test, scene, "scene_gt.json")) as f:
            scene_gt = json.load(f)
        for im_id in sorted(scene_gt, key=int):
            gt = scene_gt[im_id][0]
            info = models[str(gt["obj_id"])]
            centre_model = np.array([info["min_" + a] + info["size_" + a] / 2 for a in "xyz"])  # mm
            centre = (np.array(gt["cam_R_m2c"]).reshape(3, 3) @ centre_model + np.array(gt["cam_t_m2c"])) / 1e3
            K = scene_camera[im_id]["cam_K"]
            cam_path = os.path.join(tmp, f"camera_{scene}_{int(im_id):06d}.json")
            with open(cam_path, "w") as f:
                json.dump({"fx": K[0], "fy": K[4], "cx": K[2], "cy": K[5], "width": camera["width"],
                           "height": camera["height"], "depth_scale": scene_camera[im_id]["depth_scale"]}, f)
            frames.append((f"synth {scene}/{int(im_id):06d} obj {gt['obj_id']}",
                           os.path.join(test, scene, "depth", f"{int(im_id):06d}.png"), cam_path, centre))
    return frames


def pose6d_locate(exe, frames, reps):
    """([median ms per frame], [first object's centre or None per frame]) from one eval_locate_frames call."""
    import numpy as np

    args = [exe, "--reps", str(reps), "--warmup", "1"]
    for _, depth, camera, _ in frames:
        args += [depth, camera]
    out = json.loads(subprocess.run(args, check=True, capture_output=True, text=True).stdout)
    return ([f["median_ms"] for f in out["frames"]],
            [np.array(f["centre"]) if f["centre"] is not None else None for f in out["frames"]])


def open3d_locate(depth_path, camera_path, reps):
    """(median ms over reps calls after 1 warm-up, largest cluster's centroid or None)."""
    import numpy as np
    import open3d as o3d

    with open(camera_path) as f:
        cam = json.load(f)
    intr = o3d.camera.PinholeCameraIntrinsic(cam["width"], cam["height"], cam["fx"], cam["fy"], cam["cx"], cam["cy"])
    depth = o3d.io.read_image(depth_path)
    times, centre = [], None
    for i in range(reps + 1):
        t0 = time.perf_counter()
        pcd = o3d.geometry.PointCloud.create_from_depth_image(depth, intr, depth_scale=1000.0 / cam["depth_scale"],
                                                              depth_trunc=1e6)
        plane, _ = pcd.segment_plane(distance_threshold=0.01, ransac_n=3, num_iterations=1000)
        pts = np.asarray(pcd.points)
        dist = np.abs(pts @ np.asarray(plane[:3]) + plane[3])
        rest = pcd.select_by_index(np.nonzero(dist > 0.01)[0])
        labels = np.asarray(rest.cluster_dbscan(eps=0.02, min_points=10))
        cluster = None
        if (labels >= 0).any():
            largest = np.bincount(labels[labels >= 0]).argmax()
            cluster = np.asarray(rest.points)[labels == largest]
        t1 = time.perf_counter()
        if i >= 1:
            times.append((t1 - t0) * 1e3)
        centre = cluster.mean(axis=0) if cluster is not None else None
    return statistics.median(times), centre


def pcl_locate(exe, frames, reps):
    """([median ms per frame], [centroid or None per frame], PCL version) from one pcl_locate call."""
    import numpy as np

    args = [exe, "--reps", str(reps), "--warmup", "1"]
    for _, depth, camera, _ in frames:
        args += [depth, camera]
    out = json.loads(subprocess.run(args, check=True, capture_output=True, text=True).stdout)
    return ([f["median_ms"] for f in out["frames"]],
            [np.array(f["centroid"]) if f["centroid"] is not None else None for f in out["frames"]],
            out["pcl_version"])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--reps", type=int, default=5, help="timed repetitions per frame and method (default 5)")
    args = ap.parse_args()

    import numpy as np

    start = time.perf_counter()
    cli = os.path.join(args.build, "pose6d")
    pcl_exe = os.path.join(args.build, "bench", "pcl_locate")
    have_pcl = os.access(pcl_exe, os.X_OK)
    if not have_pcl:
        print(f"compare_locate: {pcl_exe} not built (CMake found no PCL 1.13; scripts/setup.sh --bench installs "
              "libpcl-dev): pcl_ms is null")
    with tempfile.TemporaryDirectory() as tmp:
        frames = make_frames(cli, tmp)
        results = {"pose6d": [], "open3d": [], "pcl": []}  # per method: [(ms, centre or None)] per frame
        pose6d_ms, pose6d_centres = pose6d_locate(os.path.join(args.build, "bench", "eval_locate_frames"), frames,
                                                  args.reps)
        results["pose6d"] = list(zip(pose6d_ms, pose6d_centres))
        for _, depth, camera, _ in frames:
            results["open3d"].append(open3d_locate(depth, camera, args.reps))
        pcl_version = None
        if have_pcl:
            pcl_ms, pcl_centres, pcl_version = pcl_locate(pcl_exe, frames, args.reps)
            results["pcl"] = list(zip(pcl_ms, pcl_centres))

    def error_mm(centre, truth):
        return None if centre is None else float(np.linalg.norm(centre - truth)) * 1e3

    print(f"{'frame':<26} " + "  ".join(f"{m + ' ms':>10} {m + ' err mm':>14}" for m in results))
    for k, (name, _, _, truth) in enumerate(frames):
        cells = []
        for m, rows in results.items():
            if not rows:
                cells.append(f"{'-':>10} {'-':>14}")
                continue
            e = error_mm(rows[k][1], truth)
            cells.append(f"{rows[k][0]:>10.2f} {('none' if e is None else f'{e:.2f}'):>14}")
        print(f"{name:<26} " + "  ".join(cells))

    summary = {"frames": f"{len(frames)}: pose6d demo box on a floor + {len(frames) - 1} synth D435 tabletop frames "
                         "(one cube), 640x480", "reps": args.reps}
    for m, rows in results.items():
        summary[f"{m}_ms"] = round(statistics.median(r[0] for r in rows), 3) if rows else None
    for m in ("open3d", "pcl"):
        summary[f"{m}_ms_over_pose6d_ms"] = (round(summary[f"{m}_ms"] / summary["pose6d_ms"], 2)
                                             if summary[f"{m}_ms"] is not None else None)
    for m, rows in results.items():
        errors = [error_mm(r[1], f[3]) for r, f in zip(rows, frames)]
        found = [e for e in errors if e is not None]
        summary[f"{m}_centre_error_mm"] = round(statistics.median(found), 2) if found else None
        summary[f"{m}_failed_frames"] = len(errors) - len(found) if rows else None
    summary["pcl_version"] = pcl_version
    summary["script_s"] = round(time.perf_counter() - start, 1)
    print(f"medians: pose6d locate {summary['pose6d_ms']} ms, Open3D {summary['open3d_ms']} ms, "
          f"PCL {summary['pcl_ms']} ms")
    print(json.dumps(summary))


if __name__ == "__main__":
    main()
