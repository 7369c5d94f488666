"""The continuum linear theory: roots λ of the dispersion relations, larger real part
first (two roots, one in the overdamped limit ``density = 0``).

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


def _vectorized(roots, x):
    if np.ndim(x) == 0:
        return np.array(roots(x), dtype=complex)
    return np.array([roots(k) for k in np.asarray(x).ravel()], dtype=complex)


__all__ = ["flat_roots", "ring_roots"]
