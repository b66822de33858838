"""The pose errors against values computed here, and synth against the CLI's files."""

import filecmp

import numpy as np
import pytest

import pose6d


@pytest.fixture(scope="module")
def lmo_models(shared_data):
    return pose6d.load_bop_models(str(shared_data / "lmo" / "models_eval"))


def test_errors_of_known_offsets(lmo_models, shared_data):
    gt = pose6d.read_scene_gt(str(shared_data / "lmo" / "test" / "000002" / "scene_gt.json"))[3][0]
    T_gt = gt.T_cam_obj
    shifted = T_gt.copy()
    shifted[:3, 3] += [0.01, 0.0, 0.0]
    # A pure translation moves every model point by the same 1 cm: ADD = MSSD = 1 cm.
    assert pose6d.add_error(shifted, T_gt, lmo_models, gt.obj_id) == pytest.approx(0.01, abs=1e-12)
    assert pose6d.mssd_error(shifted, T_gt, lmo_models, gt.obj_id) == pytest.approx(0.01, abs=1e-12)
    # ADD by numpy from the model's own eval points.
    turn = pose6d.make_isometry(pose6d.rotation_from_euler_xyz(0.0, 0.0, 0.1), np.zeros(3))
    T_est = T_gt @ turn
    points = lmo_models.eval_points(gt.obj_id)
    moved = lambda T: points @ T[:3, :3].T + T[:3, 3]
    expected = np.linalg.norm(moved(T_est) - moved(T_gt), axis=1).mean()
    assert pose6d.add_error(T_est, T_gt, lmo_models, gt.obj_id) == pytest.approx(expected, rel=1e-12)
    # The LM-O ground-truth rotations carry scales of a few tenths of a percent: within 0.002 degrees.
    assert pose6d.rotation_error_deg(T_est[:3, :3], T_gt[:3, :3]) == pytest.approx(np.degrees(0.1), abs=2e-3)


def _same_tree(left, right):
    """Both folders hold the same files with the same bytes (filecmp compares contents when the times differ)."""
    def same(c):
        return not (c.left_only or c.right_only or c.diff_files or c.funny_files) and all(same(s) for s in c.subdirs.values())

    return same(filecmp.dircmp(left, right))


def test_synthesize_writes_the_files_the_cli_writes(cli, tmp_path):
    cli("synth", "--out", tmp_path / "cli", "--scenes", 1, "--images", 2, "--seed", 5, "--sensor", "kinect")
    calls = []
    summary = pose6d.synthesize(str(tmp_path / "py"), scenes=1, images=2, seed=5, sensor="kinect",
                                progress=lambda done, total: calls.append((done, total)))
    assert summary["images"] == 2 and calls == [(1, 2), (2, 2)]
    assert _same_tree(tmp_path / "cli", tmp_path / "py")
    with pytest.raises(pose6d.InvalidArgument, match="sensor must be one of none, d435, kinect, got 'lidar'"):
        pose6d.synthesize(str(tmp_path / "bad"), sensor="lidar")


def test_synthesize_room_layout_is_the_clis(cli, tmp_path):
    cli("synth", "--out", tmp_path / "cli", "--images", 1, "--seed", 3, "--layout", "room", "--objects-per-scene", 4,
        "--sensor", "d435")
    summary = pose6d.synthesize(str(tmp_path / "py"), images=1, seed=3, layout="room", objects_per_scene=4, sensor="d435")
    assert summary["images"] == 1 and summary["instances"] == 4
    assert (tmp_path / "py" / "test" / "000000" / "scene_room.json").is_file()
    assert _same_tree(tmp_path / "cli", tmp_path / "py")


def test_synthesize_clutter_layout_with_distractors_is_the_clis(cli, tmp_path, shared_data):
    models = shared_data / "lmo" / "models"
    cli("synth", "--out", tmp_path / "cli", "--images", 1, "--seed", 4, "--layout", "clutter", "--objects", models,
        "--distractors", 2, "--sensor", "kinect")
    summary = pose6d.synthesize(str(tmp_path / "py"), images=1, seed=4, layout="clutter", objects=str(models),
                                distractors=2, sensor="kinect")
    assert summary["images"] == 1 and 5 <= summary["instances"] <= 8  # the distractors are not instances
    assert _same_tree(tmp_path / "cli", tmp_path / "py")
    with pytest.raises(pose6d.InvalidArgument, match="layout must be one of tabletop, single, room, clutter, got 'shelf'"):
        pose6d.synthesize(str(tmp_path / "bad"), layout="shelf")
