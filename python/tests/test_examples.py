"""The examples in examples/python run and do what they say."""

import json
import os
import re
import subprocess
import sys

import numpy as np
import pytest

import pose6d
from conftest import SOURCE_DIR

EXAMPLES = SOURCE_DIR / "examples" / "python"
# The folder holding the package under test, absolute (the examples run in a temporary folder).
PACKAGE_PARENT = os.path.dirname(os.path.dirname(os.path.abspath(pose6d.__file__)))


def run(script, *args, cwd):
    done = subprocess.run([sys.executable, str(EXAMPLES / script), *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, env=dict(os.environ, PYTHONPATH=PACKAGE_PARENT))
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_locate_example_finds_the_synthetic_box(tmp_path):
    out = run("locate.py", "--overlay", tmp_path / "o.png", cwd=tmp_path)
    error_mm = float(re.search(r"centre error vs the scene: ([0-9.]+) mm", out).group(1))
    assert error_mm < 5.0
    overlay = pose6d.read_color(str(tmp_path / "o.png"))
    assert overlay.shape == (480, 640, 3)
    grey = pose6d.depth_to_grey(pose6d.make_box_scene()["depth"])
    assert np.count_nonzero((overlay != grey).any(axis=2)) > 500  # the box's edges and axes are drawn


def test_evaluate_example_writes_the_report(synth_dataset, tmp_path, cli):
    results = tmp_path / "r.csv"
    cli("estimate", "--dataset", synth_dataset, "--out", results, "-q")
    out = run("evaluate.py", "--dataset", synth_dataset, "--results", results, "--out", tmp_path / "rep", cwd=tmp_path)
    scores = json.loads((tmp_path / "rep" / "scores.json").read_text())
    assert f"{scores['bop19_average_recall_mssd']:.4f}" in out
    assert any(p.suffix == ".png" for p in (tmp_path / "rep").iterdir())


def test_dask_example_writes_the_cli_rows(synth_dataset, tmp_path, cli):
    pytest.importorskip("distributed")
    cli("estimate", "--dataset", synth_dataset, "--preset", "fast", "--out", tmp_path / "cli.csv", "-q")
    out = run("dask_estimate.py", "--dataset", synth_dataset, "--out", tmp_path / "d.csv", "--images-per-task", 1,
              cwd=tmp_path)
    assert "3 frames in 3 tasks on 2 workers" in out
    rows = [(r.scene_id, r.im_id, r.obj_id, r.score, r.R.tolist(), r.t_mm.tolist())
            for r in pose6d.read_results_csv(str(tmp_path / "d.csv"))]
    expected = [(r.scene_id, r.im_id, r.obj_id, r.score, r.R.tolist(), r.t_mm.tolist())
                for r in pose6d.read_results_csv(str(tmp_path / "cli.csv"))]
    assert rows == expected and len(rows) > 3
