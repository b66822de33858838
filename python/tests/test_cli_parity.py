"""The CLI and the module give the same answers on the same input (locate, estimate, eval)."""

import csv
import json

import numpy as np
import pytest

import pose6d


def test_locate_same_poses_as_cli_json(cli, synth_dataset):
    depth_path = synth_dataset / "test" / "000000" / "depth" / "000001.png"
    camera_path = synth_dataset / "camera.json"
    printed = json.loads(cli("locate", "--depth", depth_path, "--camera", camera_path, "--preset", "fast", "--json"))

    camera = pose6d.read_camera(str(camera_path))
    result = pose6d.Estimator("locate", preset="fast").estimate(pose6d.read_depth(str(depth_path)), camera)

    assert printed["status"] == "ok" and result.ok
    assert len(printed["objects"]) == len(result.detections) >= 2
    for mine, theirs in zip(result.detections, printed["objects"]):
        # nlohmann::json prints doubles with 17 significant digits: the same doubles, exactly.
        assert np.array_equal(mine.T_cam_obj, np.array(theirs["T_cam_obj"]))
        assert mine.point_count == theirs["points"]
        assert mine.score == theirs["score"]
        assert np.float32(mine.extents[0]) == np.float32(theirs["length_m"])


def _rows_without_time(path):
    with open(path) as f:
        return [row[:6] for row in csv.reader(f)]  # time differs run to run: the method's own time


def test_estimate_same_rows_as_cli(cli, synth_dataset, tmp_path):
    cli("estimate", "--dataset", synth_dataset, "--method", "locate", "--eps", "0.015", "--out", tmp_path / "cli.csv", "-q")
    rows, stats = pose6d.estimate_bop(synth_dataset, "locate", eps=0.015)
    pose6d.write_results_csv(str(tmp_path / "py.csv"), rows)

    assert stats["frames"] == 3
    cli_rows = _rows_without_time(tmp_path / "cli.csv")
    assert len(cli_rows) > 3  # a header and several objects per frame
    assert _rows_without_time(tmp_path / "py.csv") == cli_rows


def _gt_rows_with_offsets(dataset):
    """The ground truth as results, instance k shifted by 4 k mm along x: errors from 0 to a few cm."""
    rows = []
    gt = pose6d.read_scene_gt(str(dataset / "test" / "000000" / "scene_gt.json"))
    k = 0
    for im_id, instances in gt.items():
        for instance in instances:
            T = instance.T_cam_obj
            rows.append(pose6d.BopResult(scene_id=0, im_id=im_id, obj_id=instance.obj_id, score=1.0, R=T[:3, :3],
                                         t_mm=T[:3, 3] * 1000.0 + np.array([4.0 * k, 0.0, 0.0]), time_s=0.5))
            k += 1
    return rows


def test_eval_same_scores_as_cli(cli, synth_dataset, tmp_path):
    results = tmp_path / "r.csv"
    pose6d.write_results_csv(str(results), _gt_rows_with_offsets(synth_dataset))
    printed = cli("eval", "--dataset", synth_dataset, "--results", results)

    evaluation = pose6d.evaluate_bop(str(synth_dataset), str(results))
    # The CLI prints the results path, the summary table, then its own time.
    assert printed.startswith(f"{results}\n{evaluation.summary_table()}")
    # The shifted estimates pass some MSSD thresholds and fail others: the table is not all zeros or ones.
    assert 0.0 < evaluation.bop19_average_recall_mssd < 1.0
    assert f"{evaluation.bop19_average_recall_mssd:.4f}" in printed
    assert evaluation.bop19_average_time_per_image == 0.5



def _key(row):
    return (row.scene_id, row.im_id, row.obj_id, row.score, row.R.tolist(), row.t_mm.tolist())


def test_shards_of_estimate_bop_merge_into_the_whole_run(cli, synth_dataset, tmp_path):
    whole, _ = pose6d.estimate_bop(synth_dataset, "locate", eps=0.015)
    parts = [pose6d.estimate_bop(synth_dataset, "locate", shard=f"{k}/2", eps=0.015) for k in (1, 2)]
    assert [s["frames"] for _, s in parts] == [2, 1]  # frames 0 and 2 to shard 1, frame 1 to shard 2
    merged = pose6d.merge_results([(f"shard {k}", rows) for k, (rows, _) in enumerate(parts, 1)])
    assert [_key(r) for r in merged] == [_key(r) for r in whole] and len(whole) > 3
    # The CLI's --shard 2/2 is the same run.
    cli("estimate", "--dataset", synth_dataset, "--eps", "0.015", "--shard", "2/2", "--out", tmp_path / "s.csv", "-q")
    assert [_key(r) for r in pose6d.read_results_csv(str(tmp_path / "s.csv"))] == [_key(r) for r in parts[1][0]]


def test_estimate_bop_bad_input_names_it(synth_dataset, tmp_path):
    with pytest.raises(pose6d.InvalidArgument, match="3/2"):
        pose6d.estimate_bop(synth_dataset, "locate", shard="3/2")
    with pytest.raises(pose6d.InvalidArgument, match="unknown method 'icp'"):
        pose6d.estimate_bop(synth_dataset, "icp")
    with pytest.raises(pose6d.IoError, match="no such targets file"):
        pose6d.estimate_bop(synth_dataset, "locate", targets=tmp_path / "none.json")
    # Without a targets file the object id must be given; with it, every image is run as that object.
    untargeted = tmp_path / "D"
    untargeted.mkdir()
    for entry in synth_dataset.iterdir():
        if entry.name != "test_targets_bop19.json":
            (untargeted / entry.name).symlink_to(entry)
    with pytest.raises(pose6d.InvalidArgument, match="obj_id=K"):
        pose6d.estimate_bop(untargeted, "locate")
    rows, stats = pose6d.estimate_bop(untargeted, "locate", obj_id=2)
    assert stats["frames"] == 3 and len(rows) == 3 and {r.obj_id for r in rows} == {2}
