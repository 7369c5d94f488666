#!/usr/bin/env bash
# Regenerates the linear-theory figures of the paper (Figs. 2, 3, 4, 5a–c) into
# figs/ (or the directory given as the first argument), as CSV tables and PNG plots.
# Units: the paper's dimensionless scheme (ρ = A = η = 1) unless stated.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-figs}
cargo build --release --quiet
oddrod=target/release/oddrod

# Fig. 2a — inertial instability of a flat filament (β = Λ₀ = 0): reciprocal, then
# nonreciprocal; Re λ₊ > 0 for 0 < q < ζ.
$oddrod dispersion flat --zeta 0 --q 0:2:401 --out "$out/fig2a_reciprocal"
$oddrod dispersion flat --zeta 1 --q 0:2:401 --out "$out/fig2a_nonreciprocal"
# Fig. 2b — towards the overdamped limit, in active units (L = ζ/A, T = η/A):
# the dimensionless inertia ε = ρζ⁴/(A²η²) is the density at ζ = 1.
$oddrod dispersion flat --zeta 1 --density 0.01 --q 0:2:401 --out "$out/fig2b_epsilon_0.01"
$oddrod dispersion flat --zeta 1 --density 0 --q 0:2:401 --out "$out/fig2b_overdamped"

# Fig. 3 — prestress Λ₀ = −1: reciprocal buckling band q² < −Λ₀, and its advection.
$oddrod dispersion flat --zeta 0 --tension -1 --q 0:1.5:301 --out "$out/fig3_reciprocal"
$oddrod dispersion flat --zeta 1 --tension -1 --q 0:1.5:301 --out "$out/fig3_nonreciprocal"

# Fig. 4a,b — friction gaps the instability (ζ = 4.5, above ζ* = (4/3)(3β)^{1/4}).
$oddrod dispersion flat --zeta 4.5 --beta 30 --q 0:5:501 --out "$out/fig4a_beta30"
$oddrod dispersion flat --zeta 4.5 --beta 10 --q 0:5:501 --out "$out/fig4b_beta10"
# Fig. 4c — the fastest-growing wavenumber against friction, with q* = (3β)^{1/4}.
$oddrod dispersion peak --zetas 2,4,6 --beta 0:60:241 --out "$out/fig4c"

# Fig. 5a–c — most unstable ring mode over (ζ, β) for r = 0.5, 1, 1.5.
for r in 0.5 1 1.5; do
  $oddrod phase --radius "$r" --zeta 0:10:201 --beta 0:40:161 --out "$out/fig5_r$r"
done
echo "figures in $out/"
