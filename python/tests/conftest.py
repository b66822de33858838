"""Shared fixtures: the CLI built beside the module, a synthetic BOP dataset made by that CLI, the real data."""

import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("POSE6D_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


def _cli_path():
    path = os.environ.get("POSE6D_CLI", str(SOURCE_DIR / "build" / "pose6d"))
    if not os.path.isfile(path):
        pytest.skip(f"the pose6d CLI is not built ({path}); set POSE6D_CLI")
    return path


@pytest.fixture(scope="session")
def cli():
    """A function running the CLI with the given arguments; returns its stdout (raises on failure)."""
    path = _cli_path()

    def run(*args):
        done = subprocess.run([path, *map(str, args)], capture_output=True, text=True)
        assert done.returncode == 0, f"pose6d {' '.join(map(str, args))} failed:\n{done.stderr}"
        return done.stdout

    return run


@pytest.fixture(scope="session")
def synth_dataset(cli, tmp_path_factory):
    """A small tabletop BOP dataset with D435 noise, written by `pose6d synth` (so independent of the module)."""
    root = tmp_path_factory.mktemp("synth") / "ds"
    cli("synth", "--out", root, "--scenes", 1, "--images", 3, "--sensor", "d435", "--seed", 7)
    return root


@pytest.fixture(scope="session")
def shared_data():
    path = pathlib.Path(os.environ.get("POSE6D_SHARED_DATA", SOURCE_DIR.parent / "shared" / "data"))
    if not (path / "lmo").is_dir():
        pytest.skip(f"the real test data is not at {path}")
    return path
