"""The quickstart example runs, plots, and finds the m = 2 growth rate of its 128-vertex
ring (its discrete spectrum's, which it prints too)."""

import pathlib
import re
import subprocess
import sys

QUICKSTART = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python" / "quickstart.py"


def test_the_quickstart_runs_and_measures_the_growth_rate(tmp_path):
    done = subprocess.run([sys.executable, QUICKSTART, tmp_path], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "quickstart.png").stat().st_size > 10_000
    rate = float(re.search(r"simulation: +growth rate ([0-9.]+)", done.stdout).group(1))
    discrete = float(re.search(r"128 vertices: +growth rate ([0-9.]+)", done.stdout).group(1))
    assert discrete == 0.1477, done.stdout
    assert abs(rate / discrete - 1) < 3e-3, done.stdout
