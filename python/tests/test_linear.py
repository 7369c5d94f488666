"""The linear theory from Python is the CLI's (`oddrod dispersion … --json`)."""

import json

import numpy as np

import oddrod


def test_ring_roots_are_the_clis(cli):
    entries = json.loads(cli("dispersion", "ring", "--zeta", "1.5", "--beta", "0.2", "--radius", "1.3", "--json"))
    for e in entries:
        mine = oddrod.linear.ring_roots(e["m"], radius=1.3, zeta=1.5, beta=0.2)
        theirs = np.array([complex(re, im) for re, im in e["roots"]])
        np.testing.assert_array_equal(mine, theirs)
    modes = [e["m"] for e in entries]
    assert oddrod.linear.ring_roots(modes, radius=1.3, zeta=1.5, beta=0.2).shape == (len(modes), 2)


def test_flat_roots_are_the_clis(cli):
    args = ["--zeta", "1", "--beta", "0.5", "--tension", "-1", "--density", "0.5"]
    entries = json.loads(cli("dispersion", "flat", *args, "--json"))
    qs = np.array([e["q"] for e in entries])
    mine = oddrod.linear.flat_roots(qs, zeta=1.0, beta=0.5, tension=-1.0, density=0.5)
    theirs = np.array([[complex(re, im) for re, im in e["roots"]] for e in entries])
    np.testing.assert_array_equal(mine, theirs)


def test_the_marginal_flat_mode_sits_at_q_equal_zeta():
    # β = Λ₀ = 0, ρ = A = η = 1: Re λ₊ = 0 at q = ζ (the paper's inertial instability).
    zeta = 1.7
    assert abs(oddrod.linear.flat_roots(zeta, zeta=zeta)[0].real) < 1e-12
    assert oddrod.linear.flat_roots(0.9 * zeta, zeta=zeta)[0].real > 0
    assert oddrod.linear.flat_roots(1.1 * zeta, zeta=zeta)[0].real < 0


def test_the_overdamped_limit_has_one_root():
    assert oddrod.linear.flat_roots(1.0, zeta=1.0, beta=1.0, density=0.0).shape == (1,)
