"""Fixtures shared by the Python package's tests: the CLI of the same build (to compare
with) and short scenarios."""

import os
import pathlib
import shutil
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]

RING = """
[filament]
shape = "ring"
radius = 1.0
vertices = 48
perturbation = [{ mode = 2, amplitude = 0.02 }, { mode = 3, amplitude = 0.01 }]
[material]
zeta = 1.6
[environment]
friction = 0.1
[time]
dt = 2e-3
duration = 1.0
output_interval = 0.05
[output]
plots = false
checkpoint_every = 5
"""


@pytest.fixture(scope="session")
def cli():
    """The `oddrod` executable of this build (ODDROD_CLI, else target/release/oddrod)."""
    path = os.environ.get("ODDROD_CLI") or str(ROOT / "target" / "release" / "oddrod")
    assert shutil.which(path), f"no oddrod CLI at {path}: build it (cargo build --release)"

    def call(*args):
        done = subprocess.run([path, *map(str, args)], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        return done.stdout

    return call


@pytest.fixture
def ring_file(tmp_path):
    path = tmp_path / "ring.toml"
    path.write_text(RING)
    return path
