"""The linear theory from Python is the CLI's (`oddrod dispersion … --json`)."""

import json

import numpy as np
import pytest

import oddrod


def roots(pairs, width=2):
    """The CLI's roots, NaN (JSON null) for an undefined one, padded to `width`."""
    values = [complex(np.nan if re is None else re, np.nan if im is None else im) for re, im in pairs]
    return np.array(values + [complex(np.nan, np.nan)] * (width - len(values)))


def test_ring_roots_are_the_clis(cli):
    args = ["--zeta", "1.5", "--beta", "0.2", "--radius", "1.3", "--vertices", "24", "--json"]
    entries = json.loads(cli("dispersion", "ring", *args))
    for e in entries:
        mine = oddrod.linear.ring_roots(e["m"], radius=1.3, zeta=1.5, beta=0.2)
        np.testing.assert_array_equal(mine, roots(e["roots"]))
        discrete = oddrod.linear.ring_spectrum(e["m"], 24, radius=1.3, zeta=1.5, beta=0.2)
        np.testing.assert_array_equal(discrete, roots(e["discrete"]["24"]))
    modes = [e["m"] for e in entries]
    assert oddrod.linear.ring_roots(modes, radius=1.3, zeta=1.5, beta=0.2).shape == (len(modes), 2)


def test_flat_roots_are_the_clis(cli):
    args = ["--zeta", "1", "--beta", "0.5", "--tension", "-1", "--density", "0.5"]
    entries = json.loads(cli("dispersion", "flat", *args, "--vertices", "32", "--json"))
    qs = np.array([e["q"] for e in entries])
    mine = oddrod.linear.flat_roots(qs, zeta=1.0, beta=0.5, tension=-1.0, density=0.5)
    np.testing.assert_array_equal(mine, np.array([roots(e["roots"]) for e in entries]))
    discrete = oddrod.linear.flat_spectrum(qs, 32, zeta=1.0, beta=0.5, tension=-1.0, density=0.5)
    np.testing.assert_array_equal(discrete, np.array([roots(e["discrete"]["32"]) for e in entries]))


def test_the_discrete_ring_converges_to_the_continuum_at_second_order():
    continuum = oddrod.linear.ring_roots(2, zeta=1.5)[0]
    errors = [abs(oddrod.linear.ring_spectrum(2, n, zeta=1.5)[0] - continuum) for n in (32, 64, 128)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(orders - 2) < 0.1), orders
    assert oddrod.linear.ring_spectrum(2, 128, zeta=1.5)[0].real == pytest.approx(0.14771, abs=1e-5)


def test_the_marginal_flat_mode_sits_at_q_equal_zeta():
    # β = Λ₀ = 0, ρ = A = η = 1: Re λ₊ = 0 at q = ζ (the paper's inertial instability).
    zeta = 1.7
    assert abs(oddrod.linear.flat_roots(zeta, zeta=zeta)[0].real) < 1e-12
    assert oddrod.linear.flat_roots(0.9 * zeta, zeta=zeta)[0].real > 0
    assert oddrod.linear.flat_roots(1.1 * zeta, zeta=zeta)[0].real < 0


def test_the_overdamped_limit_has_one_root():
    assert oddrod.linear.flat_roots(1.0, zeta=1.0, beta=1.0, density=0.0).shape == (1,)
