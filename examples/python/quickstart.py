"""oddrod from Python: a ring just above its Hopf threshold, run, plotted, and checked
against the linear theory.

    pip install .[examples]            # at the repository root: oddrod, numpy, matplotlib
    python examples/python/quickstart.py [OUT]   # writes OUT/quickstart.png (runs/quickstart)

The ring of examples/ring_hopf.toml (ζ = 1.5 > ζ_c = 3/√5 for m = 2): its small m = 2
mode grows at the rate and turns at the frequency of the dispersion relation's root,
then saturates into a travelling wave.
"""

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import oddrod  # noqa: E402

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "runs/quickstart")
out.mkdir(parents=True, exist_ok=True)
examples = pathlib.Path(__file__).resolve().parents[1]

# A scenario file, with overrides as on the command line (or build one from a dict).
scenario = oddrod.Scenario.load(examples / "ring_hopf.toml", ["time.duration=60.0"])
zeta = scenario.to_dict()["material"]["zeta"]

# The whole run in memory: frames (x, y, kappa, … per output), series and summary.
run = oddrod.run(scenario)
t, x, y = run.frames["t"], run.frames["x"], run.frames["y"]
mode = run.series["re_m2"] + 1j * run.series["im_m2"]
print(run, f"{x.shape[1]} vertices, {len(t)} frames")

# The linear theory: the m = 2 root with the larger growth rate, of the continuum and of
# the discrete ring of as many vertices (which converges to it at second order).
rate = oddrod.linear.ring_roots(2, zeta=zeta)[0]
discrete = oddrod.linear.ring_spectrum(2, x.shape[1], zeta=zeta)[0]
print(f"linear theory: growth rate {rate.real:.4f}, angular frequency {abs(rate.imag):.4f}")
print(f"{x.shape[1]} vertices:  growth rate {discrete.real:.4f}, angular frequency {abs(discrete.imag):.4f}")

# Fit the linear growth: after the other root's transient (t > 5), below 10% of the
# saturated amplitude.
amplitude = np.abs(mode)
early = (amplitude < 0.1 * amplitude[-1]) & (run.series["t"] > 5.0)
fit = np.polyfit(run.series["t"][early], np.log(amplitude[early]), 1)[0]
print(f"simulation:    growth rate {fit:.4f}")

fig, (shapes, growth) = plt.subplots(1, 2, figsize=(10, 4.5))
for k in np.linspace(0, len(t) - 1, 6).astype(int):
    shapes.plot(np.append(x[k], x[k, 0]), np.append(y[k], y[k, 0]), label=f"t = {t[k]:.0f}")
shapes.set_aspect("equal")
shapes.legend(fontsize=8)
shapes.set_title("shapes")
growth.semilogy(run.series["t"], amplitude, label="|m = 2 mode| (simulation)")
t0 = run.series["t"][0]
growth.semilogy(
    run.series["t"][early],
    amplitude[0] * np.exp(rate.real * (run.series["t"][early] - t0)),
    "--",
    label=f"linear theory, Re λ = {rate.real:.3f}",
)
growth.set_xlabel("t")
growth.legend(fontsize=8)
growth.set_title(f"ζ = {zeta}: growth and saturation")
fig.tight_layout()
fig.savefig(out / "quickstart.png", dpi=120)
print(f"wrote {out / 'quickstart.png'}")
