"""The loop of ``pose6d estimate``: a method over a BOP dataset's frames, as result rows."""

import os

from . import _pose6d


def estimate_bop(dataset, method="locate", obj_id=0, split="test", scenes=(), images=(), targets=None,
                 models=None, with_color=False, progress=None, **params):
    """Runs `method` (its parameters as keyword arguments) over a BOP dataset's frames.

    Returns (rows, stats): rows are BopResult (write them with write_results_csv), stats the run's
    counts and per-frame times. Frames and object ids are chosen as ``pose6d estimate`` chooses them:
    the targets file (default <dataset>/test_targets_bop19.json) when there is one, else every image,
    reported as obj_id (then required). progress(done, total) is called after each frame.
    """
    data = _pose6d.BopDataset(str(dataset))
    targets_path = str(targets) if targets else data.targets_path()
    target_list = None
    if os.path.isfile(targets_path):
        target_list = _pose6d.read_targets(targets_path)
    elif targets:
        raise _pose6d.IoError(f"{targets}: no such targets file")
    elif obj_id <= 0:
        raise _pose6d.InvalidArgument(
            f"estimate_bop: {targets_path} is missing, so which object each frame shows is unknown: give obj_id")
    frames, _skipped = _pose6d.list_bop_frames(data, split, set(scenes), set(images), target_list)
    assignment = _pose6d.TargetAssignment(obj_id=obj_id, have_targets=target_list is not None,
                                          model_volumes_m3=_pose6d.model_volumes(data))
    estimator = _pose6d.Estimator(method, models, **params)
    return _pose6d.run_bop(estimator, frames, assignment, with_color, progress)
