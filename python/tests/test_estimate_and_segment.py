"""The estimator and the segment stages on the demo's exact frame, against its known geometry."""

import threading
import time

import numpy as np
import pytest

import pose6d


@pytest.fixture(scope="module")
def scene():
    return pose6d.make_box_scene()


def test_locate_finds_the_box_where_the_scene_put_it(scene):
    result = pose6d.Estimator("locate", preset="standard").estimate(scene["depth"], scene["camera"],
                                                                     T_world_cam=scene["T_world_cam"])
    assert result.ok and len(result.detections) == 1
    box = result.detections[0]
    assert np.allclose(sorted(box.extents), sorted([0.20, 0.12, 0.08]), atol=0.005)
    # The detection's origin is the box centre; the scene's box frame is its bottom-face centre.
    centre_world = scene["T_world_box"] @ np.array([0.0, 0.0, 0.04, 1.0])
    assert np.linalg.norm(box.T_world_obj[:3, 3] - centre_world[:3]) < 0.005
    assert np.allclose(box.T_world_obj, scene["T_world_cam"] @ box.T_cam_obj)
    assert box.pixels.dtype == np.uint32 and len(box.pixels) == box.point_count
    assert list(result.timings)[0] == "deproject" and result.total_ms > 0


def test_without_T_world_cam_the_plane_gives_the_world_frame(scene):
    """The support plane's world frame (z up the floor's normal, origin under the camera): the camera's
    height, pitch and roll against the scene's own T_world_cam, and T_world_obj in that frame."""
    truth = scene["T_world_cam"]
    result = pose6d.Estimator("locate", preset="standard").estimate(scene["depth"], scene["camera"])
    assert result.ok and len(result.detections) == 1
    w = result.world_frame
    assert w is not None
    assert abs(w["height_m"] - truth[2, 3]) < 0.002
    assert abs(np.degrees(w["pitch_rad"] - np.arcsin(-truth[2, 2]))) < 0.3
    assert abs(np.degrees(w["roll_rad"] - np.arctan2(-truth[2, 0], -truth[2, 1]))) < 0.3
    box = result.detections[0]
    assert np.allclose(box.T_world_obj, w["T_world_cam"] @ box.T_cam_obj, atol=1e-12)
    assert abs(box.T_world_obj[2, 3] - 0.04) < 0.002  # the 80 mm box's centre above the floor
    # A given T_world_cam is the world: no plane frame then.
    given = pose6d.Estimator("locate").estimate(scene["depth"], scene["camera"], T_world_cam=truth)
    assert given.world_frame is None


def test_preprocess_fit_plane_and_dbscan(scene):
    cloud = pose6d.depth_to_cloud(scene["depth"], scene["camera"])
    plane = pose6d.fit_plane(cloud, distance_threshold_m=0.005)
    # The floor is world z = 0: its normal in the camera frame is the third column of R_cam_world.
    floor_normal = np.linalg.inv(scene["T_world_cam"])[:3, 2]
    assert plane["reason"] == pose6d.Reason.ok
    assert np.degrees(np.arccos(min(1.0, abs(np.dot(plane["normal"], floor_normal))))) < 0.5

    segmented = pose6d.preprocess(cloud, pose6d.PreprocessParams.fast())
    assert segmented["reason"] == pose6d.Reason.ok and len(segmented["objects"]) == 1
    box_pixels = scene["box_pixels"]
    assert abs(len(segmented["objects"][0]) - box_pixels) < 0.05 * box_pixels

    blobs = np.concatenate([np.zeros((50, 3)), np.full((30, 3), 1.0)]).astype(np.float32)
    blobs += np.random.default_rng(0).normal(0, 0.002, blobs.shape).astype(np.float32)
    clusters = pose6d.dbscan(blobs, eps_m=0.02, min_points=3)
    assert [len(c) for c in clusters["clusters"]] == [50, 30]
    assert set(clusters["clusters"][1]) == set(range(50, 80))


def test_estimate_releases_the_gil(scene):
    """Another Python thread runs while estimate() runs.

    A spinning thread records timestamps while the main thread estimates. With the GIL held through
    the call, no Python code of another thread could run inside it: no timestamp would fall in the
    middle third of any call. (A count, not a share of the time: on a loaded machine the spinning
    thread gets little CPU, but not none, over five calls of tens of milliseconds.)
    """
    estimator = pose6d.Estimator("locate", preset="accurate", decimation=1, threads=1)
    stamps, stop = [], threading.Event()

    def spin():
        while not stop.is_set():
            stamps.append(time.perf_counter())

    spinner = threading.Thread(target=spin)
    spinner.start()
    calls = []
    try:
        for _ in range(5):
            start = time.perf_counter()
            estimator.estimate(scene["depth"], scene["camera"])
            calls.append((start, time.perf_counter()))
    finally:
        stop.set()
        spinner.join()
    inside = sum(1 for a, b in calls for t in stamps if a + (b - a) / 3 < t < b - (b - a) / 3)
    assert inside > 10, (inside, calls)


def test_run_bop_calls_progress_with_the_gil(synth_dataset):
    calls = []
    rows, stats = pose6d.estimate_bop(synth_dataset, progress=lambda done, total: calls.append((done, total)))
    assert calls == [(1, 3), (2, 3), (3, 3)]
    assert stats["frames"] == 3 and len(stats["estimate_ms"]) == 3 and len(rows) >= 3


def test_a_progress_callback_that_raises_stops_the_run(synth_dataset):
    def stop(done, total):
        raise KeyboardInterrupt("stop")

    with pytest.raises(KeyboardInterrupt):
        pose6d.estimate_bop(synth_dataset, progress=stop)
