"""Simulations and linear theory of planar nonreciprocal active filaments.

>>> import oddrod
>>> sc = oddrod.Scenario.load("examples/ring_hopf.toml", ["time.duration=1.0"])
>>> run = oddrod.run(sc)                  # frames, series and summary, as numpy arrays
>>> run.frames["x"].shape                 # (frames, vertices)
>>> sim = oddrod.Simulation(sc)           # or step it yourself
>>> sim.step(100); sim.positions          # (vertices, 2)
>>> oddrod.linear.ring_roots(2, zeta=1.5) # the ring's dispersion relation at m = 2

Invalid scenarios, parameters and directories raise ScenarioError naming the key; a
failed step raises RunError. Stepping runs without the interpreter lock; Ctrl-C stops a
run between two steps and raises KeyboardInterrupt (a run directory written with
``out=`` is left resumable by ``oddrod resume``).
"""

from . import linear
from ._oddrod import Run, RunError, Scenario, ScenarioError, Simulation, __version__, run

__all__ = [
    "Run",
    "RunError",
    "Scenario",
    "ScenarioError",
    "Simulation",
    "__version__",
    "linear",
    "run",
]
