"""A dataset run on a Dask cluster: ``pose6d estimate`` split into tasks, merged into the single run's CSV.

    from distributed import Client, LocalCluster
    import pose6d.dask
    with LocalCluster(n_workers=2, threads_per_worker=1, env=pose6d.dask.worker_env()) as cluster, \\
            Client(cluster) as client:
        rows, stats = pose6d.dask.estimate_dataset(client, "synth_ds", "locate", out="r.csv", preset="fast")

Each task is one shard of the run (io/shard.hpp: frame i of the run's list to task (i mod N) + 1)
and runs the library's dataset run (``pose6d.estimate_bop(..., shard="K/N")``, the one
``pose6d estimate`` makes) on a worker; the client merges the tasks' rows with ``merge_results``
(``pose6d merge``), so the CSV is ``pose6d estimate``'s except the measured time column. The
workers read the dataset themselves: on a cluster it must be on storage every worker sees, at the
same path, and every worker must import the same pose6d (see README "On a cluster").
"""

import math
import os
import time

from . import _pose6d


def worker_env():
    """{"PYTHONPATH": ...} that makes worker processes import this pose6d (LocalCluster(env=...)).

    A LocalCluster's worker processes start a fresh interpreter; with the package's folder first on
    their path they import the build tree's (or installed) pose6d that the client imported.
    """
    package_parent = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    path = [package_parent] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p and p != package_parent]
    return {"PYTHONPATH": os.pathsep.join(path)}


def _run_task(dataset, method, shard, selection, models_path, params):
    """One task on a worker: the library's dataset run on one shard; the rows and the run's stats."""
    models = _pose6d.load_bop_models(models_path) if models_path else None
    return _pose6d.estimate_bop(dataset, method, shard=shard, models=models, **selection, **params)


def estimate_dataset(client, dataset, method="locate", out=None, images_per_task=10, obj_id=0, split="test",
                     scenes=(), images=(), targets=None, models=None, **params):
    """Runs `method` over a BOP dataset on the workers of a ``distributed.Client``; (rows, stats).

    The run's frames (chosen as ``pose6d estimate`` chooses them: targets file, scenes, images,
    obj_id) are dealt into ceil(frames / images_per_task) tasks. rows are the merged results in the
    single run's order, written to `out` as a BOP CSV when it is given. stats: frames, with_detection,
    tasks, estimate_ms (every frame's method time), seconds (the wall time from submission to merge).
    models: a models folder path (each worker loads it; a ModelDatabase does not travel). The
    method's parameters are keyword arguments, as for Estimator. Bad input raises before any task
    runs: an unknown method or a dataset without frames raises pose6d.InvalidArgument / IoError with
    the library's message; a bad parameter value raises the same from the first task.
    """
    if not isinstance(images_per_task, int) or images_per_task < 1:
        raise _pose6d.InvalidArgument(f"estimate_dataset: images_per_task must be an integer >= 1, got {images_per_task!r}")
    dataset = os.path.abspath(os.fspath(dataset))  # the workers may run in another folder
    selection = dict(obj_id=obj_id, split=split, scenes=set(scenes), images=set(images),
                     targets=os.path.abspath(os.fspath(targets)) if targets else None)
    # The client checks the method and lists the frames (the same call the tasks make) to size the tasks.
    frames, _skipped = _pose6d.estimate_bop_frames(dataset, method, **selection)
    tasks = max(1, math.ceil(len(frames) / images_per_task))
    models_path = os.path.abspath(os.fspath(models)) if models else None

    start = time.perf_counter()
    futures = [client.submit(_run_task, dataset, method, f"{k}/{tasks}", selection, models_path, params, pure=False)
               for k in range(1, tasks + 1)]
    done = client.gather(futures)  # a task's exception is raised here, as the worker raised it
    rows = _pose6d.merge_results([(f"task {k}/{tasks}", task_rows) for k, (task_rows, _) in enumerate(done, 1)])
    stats = {
        "frames": sum(s["frames"] for _, s in done),
        "with_detection": sum(s["with_detection"] for _, s in done),
        "tasks": tasks,
        "estimate_ms": [ms for _, s in done for ms in s["estimate_ms"]],
        "seconds": time.perf_counter() - start,
    }
    if out is not None:
        _pose6d.write_results_csv(os.fspath(out), rows)
    return rows, stats
