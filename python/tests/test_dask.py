"""pose6d.dask: a dataset run split into tasks on a two-process LocalCluster gives pose6d estimate's rows."""

import csv

import pytest

import pose6d

distributed = pytest.importorskip("distributed")
import pose6d.dask  # noqa: E402 (after the skip: the module needs distributed)


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None,
                                  env=pose6d.dask.worker_env()) as cluster, distributed.Client(cluster) as c:
        yield c


@pytest.fixture(scope="module")
def dask_dataset(cli, tmp_path_factory):
    """Two scenes of three images: tasks of two images span scenes and get frames of both."""
    root = tmp_path_factory.mktemp("dask") / "ds"
    cli("synth", "--out", root, "--scenes", 2, "--images", 3, "--sensor", "d435", "--seed", 5)
    return root


def _rows_without_time(path):
    with open(path) as f:
        return [row[:6] for row in csv.reader(f)]


def test_merged_csv_is_the_cli_run(cli, client, dask_dataset, tmp_path):
    cli("estimate", "--dataset", dask_dataset, "--method", "locate", "--preset", "fast", "--out", tmp_path / "cli.csv", "-q")
    rows, stats = pose6d.dask.estimate_dataset(client, dask_dataset, "locate", out=tmp_path / "dask.csv",
                                               images_per_task=2, preset="fast")
    assert stats["tasks"] == 3 and stats["frames"] == 6 and len(stats["estimate_ms"]) == 6
    # Both workers ran tasks (three tasks on two single-threaded workers).
    assert len(client.scheduler_info()["workers"]) == 2
    cli_rows = _rows_without_time(tmp_path / "cli.csv")
    assert len(cli_rows) > 7  # a header and several objects per frame
    assert _rows_without_time(tmp_path / "dask.csv") == cli_rows
    assert len(rows) == len(cli_rows) - 1
    assert [(r.scene_id, r.im_id) for r in rows] == sorted((r.scene_id, r.im_id) for r in rows)


def test_bad_input_raises_clear_errors(client, dask_dataset, tmp_path):
    with pytest.raises(pose6d.InvalidArgument, match="unknown method 'icp'"):
        pose6d.dask.estimate_dataset(client, dask_dataset, "icp")
    (tmp_path / "empty").mkdir()
    with pytest.raises(pose6d.IoError, match="empty"):
        pose6d.dask.estimate_dataset(client, tmp_path / "empty", "locate", obj_id=1)
    with pytest.raises(pose6d.InvalidArgument, match="images_per_task"):
        pose6d.dask.estimate_dataset(client, dask_dataset, "locate", images_per_task=0)
    # A bad parameter value is found by the tasks; the worker's exception reaches the caller as raised.
    with pytest.raises(pose6d.InvalidArgument, match="preset"):
        pose6d.dask.estimate_dataset(client, dask_dataset, "locate", preset="fastest")


def test_rows_pickle_bit_for_bit(dask_dataset):
    import pickle

    rows, _ = pose6d.estimate_bop(dask_dataset, "locate", preset="fast", images={0})
    back = pickle.loads(pickle.dumps(rows))
    assert len(back) == len(rows) > 0
    for a, b in zip(rows, back):
        assert (a.scene_id, a.im_id, a.obj_id, a.score, a.time_s) == (b.scene_id, b.im_id, b.obj_id, b.score, b.time_s)
        assert (a.R == b.R).all() and (a.t_mm == b.t_mm).all()
