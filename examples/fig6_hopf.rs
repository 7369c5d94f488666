//! Paper Fig. 6: the supercritical Hopf bifurcation of the nonreciprocal ring.
//!
//! Sweeps ζ over `examples/fig6_hopf.toml` (r = 1, β = 0, small m = 2 seed) in parallel,
//! fits the saturated amplitude near threshold to the normal form's `amp² = a (ζ − ζ_c) +
//! b (ζ − ζ_c)²`, compares ζ_c with the discrete model's own threshold (and that
//! threshold's continuum extrapolation with 3/√5), and plots amplitude and frequency
//! against ζ with the linear prediction `|Im λ₊(ζ)|`.
//!
//!     cargo run --release --example fig6_hopf [-- OUT_DIR]     (default figs/fig6)
//!
//! Finished points are skipped when run again (the sweep directory is `OUT_DIR/sweep`).

use std::path::PathBuf;
use std::time::Instant;

use oddrod::linear::{Parameters, ring_roots, ring_spectrum, ring_threshold};
use oddrod::output::plots::{Curve, PLUS, Panel, line_plot};
use oddrod::output::{Series, limit_cycle};
use oddrod::scenario::{Scenario, build};
use oddrod::sweep::{PointOutcome, Sweep, SweptParameter};

fn main() {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "figs/fig6".into()),
    );
    let base =
        std::fs::read_to_string("examples/fig6_hopf.toml").expect("run from the repository root");
    let sweep = Sweep {
        scenario: base,
        overrides: vec![],
        parameters: vec![
            "zeta=1.36:1.60:13"
                .parse::<SweptParameter>()
                .expect("valid range"),
        ],
    };
    let dir = out.join("sweep");
    sweep.prepare(&dir).expect("sweep directory");
    let clock = Instant::now();
    let jobs = std::thread::available_parallelism().map_or(1, |n| n.get());
    let outcomes = sweep
        .run(&dir, None, jobs, |p, o| {
            eprintln!("ζ = {:.3}: {o:?}", p.values[0])
        })
        .expect("sweep");
    let failed: Vec<_> = outcomes
        .iter()
        .filter(|(_, o)| matches!(o, PointOutcome::Failed(_)))
        .collect();
    assert!(failed.is_empty(), "failed points: {failed:?}");
    sweep.write_table(&dir).expect("sweep.csv");

    let mut points = Vec::new();
    for p in sweep.points() {
        let text =
            std::fs::read_to_string(Sweep::point_dir(&dir, &p).join("series.csv")).expect("series");
        let cycle = limit_cycle(&Series::from_csv(&text).expect("series"), 0.25, None)
            .expect("limit cycle");
        points.push((
            p.values[0],
            cycle.amplitude,
            cycle.output_frequency,
            cycle.amplitude_spread,
        ));
    }
    // The threshold the simulation should show is the discrete model's own (128 vertices),
    // which tends to 3/√5 at second order in Δs.
    let exact = ring_threshold(&Parameters::default(), 1.0, 2);
    let base_text = std::fs::read_to_string("examples/fig6_hopf.toml").expect("scenario");
    let discrete: Vec<(usize, f64)> = [64, 128, 256, 512]
        .into_iter()
        .map(|n| (n, discrete_threshold(&base_text, n)))
        .collect();
    for w in discrete.windows(3) {
        let order = ((w[0].1 - w[1].1) / (w[1].1 - w[2].1)).log2();
        println!(
            "discrete ζ_c: {} vertices {:.6}, {} {:.6}, {} {:.6}: order {order:.2} in Δs",
            w[0].0, w[0].1, w[1].0, w[1].1, w[2].0, w[2].1
        );
    }
    let (fine_n, fine) = discrete[discrete.len() - 1];
    let coarse = discrete[discrete.len() - 2].1;
    let extrapolated = (4.0 * fine - coarse) / 3.0;
    println!(
        "extrapolated from {} and {fine_n} vertices: ζ_c = {extrapolated:.6} (3/√5 = {exact:.6}, {:+.1e})",
        fine_n / 2,
        extrapolated - exact
    );
    let own = discrete
        .iter()
        .find(|d| d.0 == 128)
        .expect("128 vertices")
        .1;

    // amp² = c₀ + c₁ ζ + c₂ ζ² (the next order of the normal form) by least squares over
    // the saturated points within 0.1 of threshold; ζ_c is its root near them.
    let near: Vec<_> = points
        .iter()
        .filter(|p| p.0 <= 1.46 && p.3 < 1e-3)
        .collect();
    let [c0, c1, c2] = quadratic_fit(near.iter().map(|p| (p.0, p.1 * p.1)));
    let disc = (c1 * c1 - 4.0 * c2 * c0).sqrt();
    let roots = [(-c1 - disc) / (2.0 * c2), (-c1 + disc) / (2.0 * c2)];
    let zeta_c = roots
        .into_iter()
        .min_by(|a, b| (a - own).abs().total_cmp(&(b - own).abs()))
        .expect("two roots");
    let slope = c1 + 2.0 * c2 * zeta_c;
    println!(
        "fitted ζ_c = {zeta_c:.5} over {} points (the discrete model's own at 128 vertices \
         {own:.5}, {:+.1e}; 3/√5 = {exact:.5}), amplitude ≈ {:.3} √(ζ − ζ_c) at threshold",
        near.len(),
        zeta_c - own,
        slope.sqrt()
    );
    let mut csv =
        String::from("zeta,amplitude,amplitude_spread,angular_frequency,linear_frequency\n");
    for &(z, a, w, spread) in &points {
        let linear = ring_roots(
            &Parameters {
                zeta: z,
                ..Default::default()
            },
            1.0,
            2,
        )[0]
        .im;
        println!(
            "ζ = {z:.2}: amp_rms = {a:.4}, ω = {w:.4} (linear {linear:.4}, {:+.2}%)",
            100.0 * (w / linear - 1.0)
        );
        csv.push_str(&format!("{z},{a},{spread},{w},{linear}\n"));
    }
    std::fs::write(out.join("hopf.csv"), csv).expect("hopf.csv");

    let grid: Vec<f64> = (0..=200).map(|k| 1.30 + 0.3 * k as f64 / 200.0).collect();
    let amplitude = Panel {
        y_label: "saturated amplitude √⟨u²⟩".into(),
        curves: vec![
            Curve {
                label: "simulation".into(),
                points: points.iter().map(|p| (p.0, p.1)).collect(),
                colour: PLUS,
                dashed: false,
                markers: true,
                line: true,
                fit: true,
            },
            Curve {
                label: format!("fit, ζ_c = {zeta_c:.4}"),
                points: grid
                    .iter()
                    .filter(|&&z| z >= zeta_c && z <= 1.46)
                    .map(|&z| (z, (c0 + c1 * z + c2 * z * z).max(0.0).sqrt()))
                    .collect(),
                colour: (0, 0, 0),
                dashed: true,
                markers: false,
                line: true,
                fit: true,
            },
        ],
    };
    let frequency = Panel {
        y_label: "frequency |ω| of û₂".into(),
        curves: vec![
            Curve {
                label: "simulation".into(),
                points: points.iter().map(|p| (p.0, p.2.abs())).collect(),
                colour: PLUS,
                dashed: false,
                markers: true,
                line: true,
                fit: true,
            },
            Curve {
                label: "linear |Im λ₊(ζ)|".into(),
                points: grid
                    .iter()
                    .map(|&z| {
                        (
                            z,
                            ring_roots(
                                &Parameters {
                                    zeta: z,
                                    ..Default::default()
                                },
                                1.0,
                                2,
                            )[0]
                            .im
                            .abs(),
                        )
                    })
                    .collect(),
                colour: (0, 0, 0),
                dashed: true,
                markers: false,
                line: true,
                fit: true,
            },
        ],
    };
    line_plot(
        &out.join("hopf.png"),
        "Hopf bifurcation of the ring (r = 1, β = 0)",
        "nonreciprocity ζ",
        &[amplitude, frequency],
    )
    .expect("plot");
    println!(
        "wrote {0}/hopf.png and {0}/hopf.csv in {1:.0} s",
        out.display(),
        clock.elapsed().as_secs_f64()
    );
}

/// The ζ at which the m = 2 mode of the discrete model with `vertices` vertices (the
/// unperturbed ring of `base`, otherwise as in the sweep) turns unstable: the root of
/// its growth rate `Re λ₊(ζ)`, by bisection.
fn discrete_threshold(base: &str, vertices: usize) -> f64 {
    let rate = |zeta: f64| {
        let overrides = [
            format!("filament.vertices={vertices}"),
            "filament.perturbation=[]".to_string(),
            format!("material.zeta={zeta}"),
        ];
        let scenario = Scenario::parse(base, &overrides).expect("scenario");
        let model = build(&scenario).expect("model");
        ring_spectrum(&model, [2]).expect("spectrum")[0].1[0].re
    };
    let (mut lo, mut hi) = (1.2, 1.5);
    assert!(rate(lo) < 0.0 && rate(hi) > 0.0, "threshold bracketed");
    while hi - lo > 1e-12 {
        let mid = 0.5 * (lo + hi);
        if rate(mid) < 0.0 { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

/// Least-squares coefficients `[c₀, c₁, c₂]` of `y ≈ c₀ + c₁ x + c₂ x²` (normal equations
/// about the mean of x, which keeps them well conditioned).
fn quadratic_fit(points: impl Iterator<Item = (f64, f64)> + Clone) -> [f64; 3] {
    let n = points.clone().count() as f64;
    let mean = points.clone().map(|p| p.0).sum::<f64>() / n;
    let mut a = [[0.0; 3]; 3];
    let mut b = [0.0; 3];
    for (x, y) in points {
        let u = x - mean;
        let basis = [1.0, u, u * u];
        for r in 0..3 {
            for c in 0..3 {
                a[r][c] += basis[r] * basis[c];
            }
            b[r] += basis[r] * y;
        }
    }
    // Gaussian elimination on the 3×3 normal equations.
    for k in 0..3 {
        for r in k + 1..3 {
            let f = a[r][k] / a[k][k];
            let pivot = a[k];
            for (x, p) in a[r][k..].iter_mut().zip(&pivot[k..]) {
                *x -= f * p;
            }
            b[r] -= f * b[k];
        }
    }
    let mut d = [0.0; 3];
    for k in (0..3).rev() {
        d[k] = (b[k] - (k + 1..3).map(|c| a[k][c] * d[c]).sum::<f64>()) / a[k][k];
    }
    // Back from u = x − mean to x.
    [
        d[0] - d[1] * mean + d[2] * mean * mean,
        d[1] - 2.0 * d[2] * mean,
        d[2],
    ]
}
