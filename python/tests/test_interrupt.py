"""Ctrl-C stops a run between two steps; the interpreter runs other threads while it
steps."""

import _thread
import threading
import time

import numpy as np
import pytest

import oddrod

from conftest import RING

LONG = ["time.duration=400.0", "output.checkpoint_every=2"]


def interrupt_after(seconds):
    timer = threading.Timer(seconds, _thread.interrupt_main)
    timer.start()
    return timer


def test_ctrl_c_stops_a_run_and_leaves_its_directory_resumable(cli, tmp_path):
    sc = oddrod.Scenario.from_toml(RING, ["time.duration=60.0", "output.checkpoint_every=2"])
    out = tmp_path / "interrupted"
    interrupt_after(0.3)
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        oddrod.run(sc, out=out)
    assert time.monotonic() - start < 30, "the run did not stop at Ctrl-C"
    assert (out / "checkpoint.json").exists()
    cli("resume", out, "--quiet")
    whole = tmp_path / "whole"
    oddrod.run(sc, out=whole)
    for name in ["frames.npz", "series.csv"]:
        assert (out / name).read_bytes() == (whole / name).read_bytes(), name


def test_ctrl_c_stops_a_step_loop_which_can_go_on():
    sim = oddrod.Simulation(oddrod.Scenario.from_toml(RING, LONG))
    interrupt_after(0.3)
    with pytest.raises(KeyboardInterrupt):
        sim.step(10**9)
    stopped = sim.steps
    assert 0 < stopped < sim.total_steps
    assert sim.step(5) == 5 and sim.steps == stopped + 5


def test_other_threads_run_while_it_steps():
    sim = oddrod.Simulation(oddrod.Scenario.from_toml(RING, LONG))
    counted = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            counted.append(None)

    worker = threading.Thread(target=count)
    worker.start()
    try:
        before = len(counted)
        sim.step(20000)
        during = len(counted) - before
    finally:
        stop.set()
        worker.join()
    # Holding the interpreter lock for the whole call would leave the counter a few
    # thousand increments (the lock's switch interval) at most.
    assert during > 100_000, during
    assert np.isfinite(sim.positions).all()
