#!/usr/bin/python3
"""pose6d's registration beside Open3D 0.16's global registration on the same frames, in one run.

Frames: the first --frames of the cluttered synthetic benchmark (bench/clutter_frames.hpp: LM-O models,
Kinect noise, 5-8 targets and 2 distractors per scene, seed 7), written as a BOP dataset into a temporary
folder by bench/eval_register_clutter --write, which also registers every target with pose6d (the register
method's defaults, one voting thread) and gives its rows; and, unless --no-lmo, the real LM-O scene 2
image 3 (../shared/data/lmo), pose6d's figures there from bench/eval_register_lmo.

Open3D, as its global registration tutorial (pipelines/global_registration.html) with a 5 mm voxel:
  model: 20000 points sampled uniformly on the mesh (as pose6d's table), scene: the whole depth frame
  (create_from_depth_image); both voxel_down_sample(5 mm), normals by KD-tree (radius 2 voxels, 30
  neighbours; the scene's oriented towards the camera), FPFH (radius 5 voxels, 100 neighbours);
  registration_ransac_based_on_feature_matching (mutual filter, 1.5 voxel distance, point-to-point,
  ransac_n 3, edge-length 0.9 and distance checkers, RANSACConvergenceCriteria(100000, 0.999)); then
  point-to-plane ICP (0.4 voxel) of the 20000 model points against the whole frame's points with normals.
  Per object: the RANSAC and the ICP (process CPU time, OMP_NUM_THREADS=1); the model's features (once
  per model) and the scene's (once per frame) apart.
Found: ADD(-S) < 0.1 d, computed here with numpy ([Hinterstoisser12]'s ADD over the models_eval vertices;
ADD-S, the mean closest-point distance, for the models that declare a symmetry in models_info.json, as
the BOP toolkit and evaluate::add_s_error do), checked against evaluate::add_s_error on pose6d's poses
(the two must agree to 1e-4 d: the script reads the ground truth from
scene_gt.json, rounded to its written digits, and the models' vertices in single precision; measured 7e-6 d). Targets: visib_fract > 0.5.

Run it on one core for the figures of docs/benchmarks.md:
    OMP_NUM_THREADS=1 taskset -c 1 /usr/bin/python3 bench/compare_register.py [--frames 10] [--no-lmo]
Skips (exit 0, one line saying so) without open3d (python3-open3d) or numpy.
The last line is one JSON object: per frame set the targets, found and median CPU ms per object of each
method, and the time ratio Open3D / pose6d.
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
VOXEL_M = 0.005  # the tutorial's voxel, for objects of 0.1-0.26 m


def read_models_info(models_dir):
    with open(os.path.join(models_dir, "models_info.json")) as f:
        info = json.load(f)
    return {int(k): v for k, v in info.items()}


def camera_K(camera):
    """The row-major K of a BOP camera.json."""
    return [camera["fx"], 0, camera["cx"], 0, camera["fy"], camera["cy"], 0, 0, 1]


def add_s_rel(R_est, t_est, R_gt, t_gt, points, diameter, symmetric):
    """ADD(-S) / d: points (N x 3, metres) in the model frame."""
    import numpy as np

    est = points @ R_est.T + t_est
    gt = points @ R_gt.T + t_gt
    if not symmetric:
        return float(np.mean(np.linalg.norm(est - gt, axis=1))) / diameter
    # The closest estimated point of each true one by SciPy's exact KD-tree. With Open3D's KDTreeFlann
    # here, the check against evaluate::add_s_error below failed by 0.0074 d on one run's poses, where
    # this agrees to 1e-14 d (the 10 frames' 66 poses, 2026-12-18).
    from scipy.spatial import cKDTree
    return float(np.mean(cKDTree(est).query(gt)[0])) / diameter


def model_features(o3d, mesh_path):
    """(20000 model points with normals, their 5 mm voxel cloud, its FPFH), metres."""
    mesh = o3d.io.read_triangle_mesh(mesh_path)
    mesh.scale(0.001, center=(0, 0, 0))
    mesh.compute_vertex_normals()
    pts = mesh.sample_points_uniformly(number_of_points=20000, use_triangle_normal=True)
    down = pts.voxel_down_sample(VOXEL_M)
    down.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=2 * VOXEL_M, max_nn=30))
    fpfh = o3d.pipelines.registration.compute_fpfh_feature(
        down, o3d.geometry.KDTreeSearchParamHybrid(radius=5 * VOXEL_M, max_nn=100))
    return pts, down, fpfh


def scene_features(o3d, depth_path, K, depth_scale_mm, width, height):
    """(the whole frame's points with normals, the 5 mm voxel cloud, its FPFH)."""
    depth = o3d.io.read_image(depth_path)
    intr = o3d.camera.PinholeCameraIntrinsic(width, height, K[0], K[4], K[2], K[5])
    cloud = o3d.geometry.PointCloud.create_from_depth_image(depth, intr, depth_scale=1000.0 / depth_scale_mm,
                                                            depth_trunc=10.0)
    cloud.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=2 * VOXEL_M, max_nn=30))
    cloud.orient_normals_towards_camera_location()
    down = cloud.voxel_down_sample(VOXEL_M)
    down.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=2 * VOXEL_M, max_nn=30))
    down.orient_normals_towards_camera_location()
    fpfh = o3d.pipelines.registration.compute_fpfh_feature(
        down, o3d.geometry.KDTreeSearchParamHybrid(radius=5 * VOXEL_M, max_nn=100))
    return cloud, down, fpfh


def open3d_register(o3d, model, scene):
    """T_cam_obj (4 x 4) by RANSAC on FPFH matches, then point-to-plane ICP; the tutorial's parameters."""
    reg = o3d.pipelines.registration
    m_pts, m_down, m_fpfh = model
    s_cloud, s_down, s_fpfh = scene
    d = 1.5 * VOXEL_M
    ransac = reg.registration_ransac_based_on_feature_matching(
        m_down, s_down, m_fpfh, s_fpfh, True, d, reg.TransformationEstimationPointToPoint(False), 3,
        [reg.CorrespondenceCheckerBasedOnEdgeLength(0.9), reg.CorrespondenceCheckerBasedOnDistance(d)],
        reg.RANSACConvergenceCriteria(100000, 0.999))
    icp = reg.registration_icp(m_pts, s_cloud, 0.4 * VOXEL_M, ransac.transformation,
                               reg.TransformationEstimationPointToPlane())
    return icp.transformation


def run_pose6d_clutter(build, frames, tmp):
    """eval_register_clutter's rows (one dict per target) and the dataset folder it wrote."""
    out = os.path.join(tmp, "clutter")
    rows_path = os.path.join(tmp, "rows.jsonl")
    subprocess.run([os.path.join(build, "bench", "eval_register_clutter"), "--frames", str(frames), "--write", out,
                    "--rows", rows_path, "--no-diagnose"], check=True, capture_output=True, text=True)
    with open(rows_path) as f:
        return [json.loads(line) for line in f], os.path.join(out, "dataset")


def run_pose6d_lmo(build):
    """{obj_id: (add/d or None, CPU ms)} from eval_register_lmo's table."""
    text = subprocess.run([os.path.join(build, "bench", "eval_register_lmo"), "1"], check=True, capture_output=True,
                          text=True).stdout
    out = {}
    for line in text.splitlines():
        f = line.split()
        if f and f[0].isdigit():
            add = float(f[2])
            out[int(f[0])] = (add if add >= 0 else None, float(f[-1]))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--frames", type=int, default=10, help="clutter frames (a multiple of 5; default 10)")
    ap.add_argument("--no-lmo", action="store_true", help="skip the real LM-O frame")
    ap.add_argument("--data", default=os.environ.get("POSE6D_SHARED_DATA", os.path.join(ROOT, "..", "shared", "data")))
    args = ap.parse_args()
    try:
        import numpy as np
        import open3d as o3d
        import scipy.spatial  # noqa: F401 (ADD-S's exact closest points)
    except ImportError as e:
        print(f"compare_register: skipped, {e} (python3-open3d, python3-numpy and python3-scipy are the peers' packages)")
        return 0
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)
    o3d.utility.random.seed(1)

    lmo = os.path.join(args.data, "lmo")
    info = read_models_info(os.path.join(lmo, "models"))
    eval_points = {}
    for obj in info:
        mesh = o3d.io.read_triangle_mesh(os.path.join(lmo, "models_eval", f"obj_{obj:06d}.ply"))
        eval_points[obj] = np.asarray(mesh.vertices) * 0.001
    symmetric = {obj: bool(v.get("symmetries_discrete") or v.get("symmetries_continuous")) for obj, v in info.items()}
    diameter = {obj: v["diameter"] * 0.001 for obj, v in info.items()}

    t0 = time.process_time()
    models = {obj: model_features(o3d, os.path.join(lmo, "models", f"obj_{obj:06d}.ply")) for obj in info}
    model_ms = 1e3 * (time.process_time() - t0) / len(models)

    summary = {"voxel_m": VOXEL_M, "open3d": o3d.__version__, "open3d_model_ms_mean": model_ms}
    table = []
    with tempfile.TemporaryDirectory() as tmp:
        rows, dataset = run_pose6d_clutter(args.build, args.frames, tmp)
        with open(os.path.join(dataset, "camera.json")) as f:
            camera = json.load(f)
        sets = {"clutter": []}  # per set: (pose6d found, pose6d ms, open3d found, open3d ms)
        scene_ms = []
        check = 0.0
        cached = {}
        for r in rows:
            if r["visib"] <= 0.5:
                continue
            obj = r["obj_id"]
            sdir = os.path.join(dataset, "test", f"{r['scene_id']:06d}")
            with open(os.path.join(sdir, "scene_gt.json")) as f:
                gt = [g for g in json.load(f)[str(r["im_id"])] if g["obj_id"] == obj][0]
            R_gt = np.array(gt["cam_R_m2c"]).reshape(3, 3)
            t_gt = np.array(gt["cam_t_m2c"]) * 0.001
            key = (r["scene_id"], r["im_id"])
            if key not in cached:
                t0 = time.process_time()
                cached = {key: scene_features(o3d, os.path.join(sdir, "depth", f"{r['im_id']:06d}.png"), camera_K(camera),
                                              camera["depth_scale"], camera["width"], camera["height"])}
                scene_ms.append(1e3 * (time.process_time() - t0))
            t0 = time.process_time()
            T = open3d_register(o3d, models[obj], cached[key])
            o3d_ms = 1e3 * (time.process_time() - t0)
            o3d_err = add_s_rel(T[:3, :3], T[:3, 3], R_gt, t_gt, eval_points[obj], diameter[obj], symmetric[obj])
            if "R" in r:  # the numpy ADD(-S) against evaluate::add_s_error on pose6d's pose
                ours = add_s_rel(np.array(r["R"]).reshape(3, 3), np.array(r["t_m"]), R_gt, t_gt, eval_points[obj],
                                 diameter[obj], symmetric[obj])
                check = max(check, abs(ours - r["add_rel"]))
            sets["clutter"].append((r["found"], r["ms"], o3d_err < 0.1, o3d_ms))
            table.append(("clutter", r["frame"], obj, r["visib"], r.get("add_rel"), r["ms"], o3d_err, o3d_ms))
        summary["add_check_max_abs_diff"] = check
        summary["open3d_scene_ms_median"] = statistics.median(scene_ms) if scene_ms else None
        if check > 1e-4:
            print(f"compare_register: the numpy ADD(-S) differs from evaluate::add_s_error by {check} d")
            return 1

    if not args.no_lmo:
        ours = run_pose6d_lmo(args.build)
        sdir = os.path.join(lmo, "test", "000002")
        with open(os.path.join(lmo, "camera.json")) as f:
            camera = json.load(f)
        with open(os.path.join(sdir, "scene_gt.json")) as f:
            gts = json.load(f)["3"]
        with open(os.path.join(sdir, "scene_gt_info.json")) as f:
            infos = json.load(f)["3"]
        scene = scene_features(o3d, os.path.join(sdir, "depth", "000003.png"),
                               camera_K(camera), camera["depth_scale"],
                               camera["width"], camera["height"])
        sets["lmo"] = []
        for gt, inf in zip(gts, infos):
            obj = gt["obj_id"]
            if inf["visib_fract"] <= 0.5:
                continue
            t0 = time.process_time()
            T = open3d_register(o3d, models[obj], scene)
            o3d_ms = 1e3 * (time.process_time() - t0)
            err = add_s_rel(T[:3, :3], T[:3, 3], np.array(gt["cam_R_m2c"]).reshape(3, 3),
                            np.array(gt["cam_t_m2c"]) * 0.001, eval_points[obj], diameter[obj], symmetric[obj])
            add, ms = ours[obj]
            sets["lmo"].append((add is not None and add < 0.1, ms, err < 0.1, o3d_ms))
            table.append(("lmo", 0, obj, inf["visib_fract"], add, ms, err, o3d_ms))

    print(f"{'set':<8} {'frame':>5} {'obj':>3} {'visib':>5} {'pose6d add/d':>12} {'ms':>6} | {'open3d add/d':>12} {'ms':>6}")
    for s, fr, obj, visib, add, ms, err, o3d_ms in table:
        add_text = f"{add:12.3f}" if add is not None else f"{'none':>12}"
        print(f"{s:<8} {fr:>5} {obj:>3} {visib:5.2f} {add_text} {ms:6.0f} | {err:12.3f} {o3d_ms:6.0f}")
    print("\n| frames | targets visib > 0.5 | pose6d found | Open3D found | pose6d median ms | Open3D median ms | "
          "Open3D / pose6d time |\n|---|---|---|---|---|---|---|")
    for name, v in sets.items():
        if not v:
            continue
        ours_ms = statistics.median(x[1] for x in v)
        theirs_ms = statistics.median(x[3] for x in v)
        entry = {"targets": len(v), "pose6d_found": sum(x[0] for x in v), "open3d_found": sum(x[2] for x in v),
                 "pose6d_ms_median": ours_ms, "open3d_ms_median": theirs_ms, "time_ratio": theirs_ms / ours_ms}
        summary[name] = entry
        print(f"| {name} | {entry['targets']} | {entry['pose6d_found']} | {entry['open3d_found']} | {ours_ms:.0f} | "
              f"{theirs_ms:.0f} | {entry['time_ratio']:.1f} |")
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
