"""Refusals are Python exceptions that name the key."""

import pytest

import oddrod

from conftest import RING


def test_a_bad_value_names_its_key():
    with pytest.raises(oddrod.ScenarioError, match="material.bending"):
        oddrod.Scenario.from_toml(RING, ["material.bending=-1"])
    with pytest.raises(oddrod.ScenarioError, match="unknown field `zetta`"):
        oddrod.Scenario.from_toml(RING.replace("zeta", "zetta"))
    with pytest.raises(oddrod.ScenarioError, match="time.dt"):
        oddrod.Scenario.from_dict(
            {
                "filament": {"shape": "ring", "radius": 1.0, "vertices": 16},
                "time": {"dt": -1.0, "duration": 1.0, "output_interval": 0.1},
            }
        )
    # A dict's error names the table, not a line of TOML the user never wrote.
    with pytest.raises(oddrod.ScenarioError, match=r"^filament: missing field `vertices`"):
        oddrod.Scenario.from_dict(
            {
                "filament": {"shape": "ring", "radius": 1.0},
                "time": {"dt": 0.1, "duration": 1.0, "output_interval": 0.1},
            }
        )
    assert issubclass(oddrod.ScenarioError, ValueError)


def test_a_missing_file_is_refused(tmp_path):
    with pytest.raises(oddrod.ScenarioError, match="cannot read"):
        oddrod.Scenario.load(tmp_path / "nothing.toml")


def test_an_unknown_or_out_of_range_parameter_is_refused():
    sim = oddrod.Simulation(oddrod.Scenario.from_toml(RING))
    with pytest.raises(oddrod.ScenarioError, match="unknown parameter `zetta`.*zeta"):
        sim.set_parameter("zetta", 1.0)
    with pytest.raises(oddrod.ScenarioError, match="bending must be ≥ 0"):
        sim.set_parameter("bending", -1.0)
    assert sim.parameter("bending") == 1.0


def test_a_failed_step_raises_a_run_error():
    # One Newton iteration and no splitting cannot converge a step this long.
    sc = oddrod.Scenario.from_toml(RING, ["time.dt=0.2", "time.output_interval=0.2", "solver.max_iterations=1", "solver.max_splits=0"])
    with pytest.raises(oddrod.RunError, match="step"):
        oddrod.run(sc)
    assert issubclass(oddrod.RunError, RuntimeError)
