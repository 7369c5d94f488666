"""A run from Python is the CLI's run: the same frames and series, bit for bit, in memory
and in a run directory; a step loop reaches the same state."""

import csv

import numpy as np
import pytest

import oddrod

from conftest import RING


def cli_outputs(cli, ring_file, tmp_path):
    out = tmp_path / "cli"
    cli("run", ring_file, "--out", out, "--quiet")
    return out


def test_a_run_returns_the_cli_frames_bit_for_bit(cli, ring_file, tmp_path):
    out = cli_outputs(cli, ring_file, tmp_path)
    npz = np.load(out / "frames.npz")
    run = oddrod.run(oddrod.Scenario.load(ring_file))
    assert set(run.frames) == set(npz.files)
    for name in npz.files:
        np.testing.assert_array_equal(run.frames[name], npz[name], err_msg=name)
    assert run.frames["x"].shape == (21, 48)
    assert run.frames["tension"].shape == (21, 48)
    assert run.summary["status"] == "completed"
    assert run.summary["steps"] == 500


def test_the_series_is_the_cli_series(cli, ring_file, tmp_path):
    out = cli_outputs(cli, ring_file, tmp_path)
    with open(out / "series.csv") as f:
        rows = list(csv.reader(f))
    header, values = rows[0], np.array(rows[1:], dtype=float)
    run = oddrod.run(oddrod.Scenario.load(ring_file))
    assert list(run.series) == header
    for k, name in enumerate(header):
        np.testing.assert_array_equal(run.series[name], values[:, k], err_msg=name)


def test_a_run_directory_written_from_python_is_the_cli_one(cli, ring_file, tmp_path):
    out = cli_outputs(cli, ring_file, tmp_path)
    mine = tmp_path / "python"
    run = oddrod.run(oddrod.Scenario.load(ring_file), out=mine)
    for name in ["frames.npz", "series.csv"]:
        assert (mine / name).read_bytes() == (out / name).read_bytes(), name
    np.testing.assert_array_equal(run.frames["kappa"], np.load(mine / "frames.npz")["kappa"])
    # A directory that holds a run is refused unless forced.
    with pytest.raises(oddrod.ScenarioError, match="not empty"):
        oddrod.run(oddrod.Scenario.load(ring_file), out=mine)
    oddrod.run(oddrod.Scenario.load(ring_file), out=mine, force=True)


def test_a_step_loop_reaches_the_runs_last_frame():
    sc = oddrod.Scenario.from_toml(RING)
    run = oddrod.run(sc)
    sim = oddrod.Simulation(sc)
    taken = 0
    while taken < sim.total_steps:
        taken += sim.step(7)
    assert sim.step(10) == 0, "no step beyond the scenario's duration"
    assert sim.steps == 500 and sim.time == pytest.approx(1.0)
    np.testing.assert_array_equal(sim.positions[:, 0], run.frames["x"][-1])
    np.testing.assert_array_equal(sim.positions[:, 1], run.frames["y"][-1])
    np.testing.assert_array_equal(sim.velocities[:, 1], run.frames["vy"][-1])
    np.testing.assert_array_equal(sim.curvature, run.frames["kappa"][-1])
    np.testing.assert_array_equal(sim.tension, run.frames["tension"][-1])
    budget = sim.energy_budget()
    assert budget["total"] == pytest.approx(budget["kinetic"] + budget["potential"])
    assert budget["total"] == pytest.approx(run.series["energy"][-1], rel=1e-12)


def test_a_parameter_set_between_steps_changes_the_motion():
    sc = oddrod.Scenario.from_toml(RING)
    a, b = oddrod.Simulation(sc), oddrod.Simulation(sc)
    a.step(100)
    b.step(100)
    b.set_parameter("zeta", 0.0)
    assert b.parameter("zeta") == 0.0 and a.parameter("zeta") == 1.6
    a.step(100)
    b.step(100)
    assert not np.array_equal(a.positions, b.positions)


def test_a_scenario_round_trips_through_a_dict():
    sc = oddrod.Scenario.from_toml(RING)
    d = sc.to_dict()
    assert d["material"]["zeta"] == 1.6 and d["filament"]["vertices"] == 48
    again = oddrod.Scenario.from_dict(d)
    assert again.to_dict() == d
    d["material"]["zeta"] = 2.5
    assert oddrod.Scenario.from_dict(d).to_dict()["material"]["zeta"] == 2.5
    assert oddrod.Scenario.from_dict(d, ["material.zeta=3.0"]).to_dict()["material"]["zeta"] == 3.0


def test_several_filaments_run_from_a_dict_with_their_offsets():
    ring = {"shape": "ring", "radius": 0.5, "vertices": 32}
    d = {
        "filament": [
            dict(ring, position=[-0.7, 0.0], velocity=[1.0, 0.0]),
            dict(ring, position=[0.7, 0.0], velocity=[-1.0, 0.0]),
        ],
        "material": {"viscosity": 0.0},
        "environment": {"contact": {"thickness": 0.05}},
        "time": {"dt": 0.002, "duration": 1.0, "output_interval": 0.1},
    }
    sc = oddrod.Scenario.from_dict(d)
    assert len(sc.to_dict()["filament"]) == 2
    run = oddrod.run(sc)
    assert list(run.frames["offsets"]) == [0, 32, 64]
    assert run.frames["x"].shape == (11, 64)
    # They met and parted: the left ring came in and went back, the momentum kept.
    left = run.series["centroid_x_0"]
    turn = int(np.argmax(left))
    assert 0 < turn < len(left) - 1 and left[-1] < left[turn] - 0.1
    assert np.abs(run.series["momentum_x"]).max() < 1e-13
