"""numpy in and out (dtypes, shapes, no copies) and the exceptions' types and messages."""

import numpy as np
import pytest

import pose6d


@pytest.fixture(scope="module")
def scene():
    return pose6d.make_box_scene()


def test_images_come_out_as_views_of_the_library_buffer(tmp_path, scene):
    depth = scene["depth"]
    assert depth.dtype == np.uint16 and depth.shape == (480, 640)
    assert not depth.flags.owndata  # the array views the C++ image (no copy on the way out)
    path = str(tmp_path / "d.png")
    pose6d.write_depth(path, depth)
    assert np.array_equal(pose6d.read_depth(path), depth)

    grey = pose6d.depth_to_grey(depth)
    assert grey.dtype == np.uint8 and grey.shape == (480, 640, 3)
    pose6d.write_color(str(tmp_path / "g.png"), grey)
    assert np.array_equal(pose6d.read_color(str(tmp_path / "g.png")), grey)


def test_depth_to_cloud_is_the_pinhole_deprojection(scene):
    depth, camera = scene["depth"], scene["camera"]
    cloud = pose6d.depth_to_cloud(depth, camera)
    assert cloud.dtype == np.float32 and cloud.shape == (480, 640, 3)
    v, u = np.nonzero(depth)
    z = depth[v, u] * camera.depth_scale * 1e-3
    expected = np.stack([(u - camera.cx) * z / camera.fx, (v - camera.cy) * z / camera.fy, z], axis=1)
    assert np.allclose(cloud[v, u], expected, atol=1e-6)
    assert np.isnan(cloud[depth == 0]).all()


@pytest.mark.parametrize("extension", [".pcd", ".ply"])
def test_clouds_round_trip(tmp_path, extension):
    points = np.random.default_rng(1).uniform(-1, 1, (500, 3)).astype(np.float32)
    colors = np.random.default_rng(2).integers(0, 256, (500, 3), dtype=np.uint8)
    path = str(tmp_path / ("c" + extension))
    pose6d.write_point_cloud(path, points, colors)
    read, read_colors = pose6d.read_point_cloud(path)
    assert read.dtype == np.float32 and read.shape == (500, 3)
    assert np.array_equal(read, points) and np.array_equal(read_colors, colors)


def test_wrong_dtype_and_shape_raise_naming_the_argument(scene):
    estimator = pose6d.Estimator("locate")
    with pytest.raises(pose6d.InvalidArgument, match=r"depth must be a uint16 array of shape \(H, W\), got float64"):
        estimator.estimate(scene["depth"].astype(np.float64))
    with pytest.raises(pose6d.InvalidArgument, match=r"rgb must be a uint8 array of shape \(H, W, 3\)"):
        estimator.estimate(scene["depth"], rgb=np.zeros((480, 640), np.uint8))
    with pytest.raises(pose6d.InvalidArgument, match="T_world_cam must be a rigid transform"):
        estimator.estimate(scene["depth"], T_world_cam=np.full((4, 4), 2.0))
    with pytest.raises(pose6d.InvalidArgument, match=r"points must be a float32 or float64 array of shape \(N, 3\)"):
        pose6d.dbscan(np.zeros((10, 2), np.float32))
    with pytest.raises(pose6d.InvalidArgument, match="the colour image is 10x10 but the frame is 640x480"):
        estimator.estimate(scene["depth"], rgb=np.zeros((10, 10, 3), np.uint8))


def test_exception_types_and_messages(tmp_path):
    assert issubclass(pose6d.IoError, OSError) and issubclass(pose6d.IoError, pose6d.Error)
    assert issubclass(pose6d.FormatError, ValueError) and issubclass(pose6d.InvalidArgument, ValueError)
    missing = str(tmp_path / "none.png")
    with pytest.raises(OSError, match=f"^{missing}: "):
        pose6d.read_depth(missing)
    bad = tmp_path / "bad.csv"
    bad.write_text("scene_id,im_id,obj_id,score,R,t,time\n1,2,3,not-a-number,1 0 0 0 1 0 0 0 1,0 0 0,1\n")
    with pytest.raises(pose6d.FormatError, match=f"{bad}.*line 2"):
        pose6d.read_results_csv(str(bad))
    with pytest.raises(pose6d.InvalidArgument, match="no method 'nope'.*locate|nope.*locate"):
        pose6d.Estimator("nope")
    with pytest.raises(pose6d.InvalidArgument, match="locate: eps must be a number, got 'wide'"):
        pose6d.make_estimator("locate", eps="wide")
    with pytest.raises(pose6d.InvalidArgument, match="unknown parameter 'epsilon'"):
        pose6d.Estimator("locate", epsilon=0.02)
    with pytest.raises(pose6d.InvalidArgument, match="DbscanParams: unknown parameter 'eps'"):
        pose6d.DbscanParams(eps=0.02)
    with pytest.raises(pose6d.InvalidArgument, match="DbscanParams.eps_m"):
        pose6d.dbscan(np.zeros((10, 3), np.float32), eps_m=-1.0)


def test_parameters_are_the_methods_param_specs():
    locate = pose6d.find_method("locate")
    names = [p.name for p in locate.params]
    assert "preset" in names and "eps" in names
    preset = next(p for p in locate.params if p.name == "preset")
    assert set(preset.choices) >= {"fast", "standard", "accurate"}
    estimator = pose6d.Estimator("locate", preset="fast", eps=0.02, size=(0.2, 0.12), occlusion_merge=False)
    assert estimator.params == {"preset": "fast", "eps": "0.02", "size": "0.2,0.12", "occlusion_merge": "false"}
