"""The linear theory: roots λ of the continuum dispersion relations (``ring_roots``,
``flat_roots``) and of the discrete model's (``ring_spectrum``, ``flat_spectrum``), larger
real part first (two roots, one in the overdamped limit ``density = 0``).

A mode grows as ``exp(λ t)``: ``Re λ`` is its growth rate and ``Im λ`` its angular
frequency. Parameters are the scenario's: ``zeta`` (ζ), ``beta`` (substrate friction
β), ``density`` (ρ), ``bending`` (A), ``viscosity`` (η) and, for the flat filament, the
base ``tension`` Λ₀ (< 0 compresses).
"""

import numpy as np

from . import _oddrod


def ring_roots(m, radius=1.0, zeta=0.0, beta=0.0, density=1.0, bending=1.0, viscosity=1.0):
    """Roots of the ring's relation at mode number ``m`` (an int, or an array of them:
    then one row per mode)::

        (ρλ² + βλ)(m² + 1) r⁵ + ηλ K r + K (A r + iζm) = 0,   K = m² (m² − 1)²
    """
    return _vectorized(
        lambda k: _oddrod.ring_roots(int(k), radius, zeta, beta, density, bending, viscosity),
        m,
    )


def flat_roots(q, zeta=0.0, beta=0.0, tension=0.0, density=1.0, bending=1.0, viscosity=1.0):
    """Roots of the flat filament's relation at wavenumber ``q`` (a number, or an array:
    then one row per wavenumber)::

        ρλ² + (β + ηq⁴) λ + A q⁴ + Λ₀ q² + iζ q⁵ = 0
    """
    return _vectorized(
        lambda k: _oddrod.flat_roots(float(k), zeta, beta, tension, density, bending, viscosity),
        q,
    )


def ring_spectrum(m, vertices, radius=1.0, zeta=0.0, beta=0.0, density=1.0, bending=1.0, viscosity=1.0):
    """The discrete model's roots at mode ``m`` (an int or an array): the ring of
    ``vertices`` linearised about its resting regular polygon, the simulator's own
    equations. It converges to ``ring_roots`` at second order in the edge length."""
    modes = np.atleast_1d(m).astype(int)
    roots = _padded(
        _oddrod.ring_spectrum([int(k) for k in modes], vertices, radius, zeta, beta, density, bending, viscosity)
    )
    return roots[0] if np.ndim(m) == 0 else roots


def flat_spectrum(
    q, vertices, length=2 * np.pi, zeta=0.0, beta=0.0, tension=0.0, density=1.0, bending=1.0, viscosity=1.0
):
    """The discrete model's roots at wavenumber ``q`` (a number or an array): the straight
    periodic filament of ``vertices`` per period ``length``, linearised about rest under
    the tension Λ₀. Its own modes are q = 2πk/length; between them, its lattice's rates.
    It converges to ``flat_roots`` at second order in the edge length. At q = 0, where
    no transverse mode is defined, the roots are NaN."""
    qs = np.atleast_1d(q).astype(float)
    roots = _padded(
        _oddrod.flat_spectrum(
            [float(k) for k in qs], vertices, length, zeta, beta, tension, density, bending, viscosity
        )
    )
    return roots[0] if np.ndim(q) == 0 else roots


def _padded(rows):
    """Rows of roots as a complex array, NaN where a row has fewer (an undefined mode)."""
    width = max(len(r) for r in rows)
    return np.array([list(r) + [complex(np.nan, np.nan)] * (width - len(r)) for r in rows], dtype=complex)


def _vectorized(roots, x):
    if np.ndim(x) == 0:
        return np.array(roots(x), dtype=complex)
    return np.array([roots(k) for k in np.asarray(x).ravel()], dtype=complex)


__all__ = ["flat_roots", "flat_spectrum", "ring_roots", "ring_spectrum"]
