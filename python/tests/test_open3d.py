"""pose6d.to_open3d / from_open3d with Debian's python3-open3d (skipped only when open3d is absent)."""

import numpy as np
import pytest

import pose6d

o3d = pytest.importorskip("open3d")


def test_round_trip_drops_invalid_points_and_keeps_colours():
    scene = pose6d.make_box_scene()
    cloud = pose6d.depth_to_cloud(scene["depth"], scene["camera"])  # (H, W, 3), NaN without depth
    pcd = pose6d.to_open3d(cloud)
    assert isinstance(pcd, o3d.geometry.PointCloud)
    valid = cloud.reshape(-1, 3)[np.isfinite(cloud.reshape(-1, 3)).all(axis=1)]
    assert len(pcd.points) == int(np.count_nonzero(scene["depth"])) == len(valid)
    back = pose6d.from_open3d(pcd)
    assert back.dtype == np.float32 and np.array_equal(back, valid)

    colours = np.full((len(valid), 3), 255, np.uint8)
    assert np.allclose(np.asarray(pose6d.to_open3d(valid, colours).colors), 1.0)


def test_plane_agrees_with_open3ds_ransac():
    scene = pose6d.make_box_scene()
    cloud = pose6d.depth_to_cloud(scene["depth"], scene["camera"])
    (a, b, c, _), _ = pose6d.to_open3d(cloud).segment_plane(0.005, 3, 500)
    ours = pose6d.fit_plane(cloud, distance_threshold_m=0.005)["normal"]
    assert abs(np.dot(ours, (a, b, c))) > np.cos(np.radians(1.0))
