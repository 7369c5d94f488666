"""The quickstart example runs, plots, and finds the m = 2 growth rate of its 128-vertex
ring (0.1477, `oddrod dispersion ring --zeta 1.5 --vertices 128`)."""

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
    assert abs(rate / 0.14771 - 1) < 3e-3, done.stdout
