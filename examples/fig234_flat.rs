//! Paper Figs. 2–4 by simulation: the rates of a flat filament's small modes, measured on
//! periodic filaments, over the flat dispersion relation.
//!
//! For each of `examples/fig2_flat_inertial.toml` (the inertial instability),
//! `fig3_flat_prestress.toml` (buckling under an applied compression, advected by ζ) and
//! `fig4_flat_friction.toml` (friction gapping, at β = 10 and β = 30), every mode `k` of
//! the period is seeded alone at amplitude 10⁻⁶ and run; both of its rates λ± are read
//! off the Fourier coefficient `ŷ_k` of every step by Prony's method (a small mode of the
//! discrete scheme obeys a two-term linear recurrence `ŷ_{n+2} = c₁ ŷ_{n+1} + c₀ ŷ_n`,
//! whose roots are `e^{λ± dt}`), over a window that ends before the growing mode leaves
//! the linear regime. The plots show Re λ± and Im λ± against `q = 2πk/P` over the
//! continuum curves; `fig234.csv` holds the numbers.
//!
//!     cargo run --release --example fig234_flat [-- OUT_DIR]     (default figs/fig234)

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use num_complex::Complex64;
use oddrod::integrator::{Integrator, IntegratorParams};
use oddrod::linear::{Parameters, flat_roots};
use oddrod::output::periodic_mode;
use oddrod::output::plots::{Curve, MINUS, PLUS, Panel, line_plot};
use oddrod::scenario::{Scenario, build};

/// One figure: its name, scenario file, overrides, modes, the q range of its curves.
struct Figure {
    name: &'static str,
    title: &'static str,
    file: &'static str,
    overrides: &'static [&'static str],
    modes: std::ops::RangeInclusive<u32>,
    q_max: f64,
}

const FIGURES: [Figure; 4] = [
    Figure {
        name: "fig2_flat_inertial",
        title: "Fig. 2a by simulation: ζ = 1, β = Λ₀ = 0",
        file: "examples/fig2_flat_inertial.toml",
        overrides: &[],
        modes: 1..=8,
        q_max: 2.0,
    },
    Figure {
        name: "fig3_flat_prestress",
        title: "Fig. 3 by simulation: ζ = 1, Λ₀ = −1",
        file: "examples/fig3_flat_prestress.toml",
        overrides: &[],
        modes: 1..=6,
        q_max: 1.5,
    },
    Figure {
        name: "fig4b_flat_friction",
        title: "Fig. 4b by simulation: ζ = 4.5, β = 10",
        file: "examples/fig4_flat_friction.toml",
        overrides: &[],
        modes: 1..=10,
        q_max: 5.0,
    },
    Figure {
        name: "fig4a_flat_friction",
        title: "Fig. 4a by simulation: ζ = 4.5, β = 30",
        file: "examples/fig4_flat_friction.toml",
        overrides: &["environment.friction=30"],
        modes: 1..=10,
        q_max: 5.0,
    },
];

/// The growing mode is followed until it has grown by this factor at most (from 10⁻⁶,
/// well inside the linear regime).
const MAX_GROWTH: f64 = 1e3;

/// Both rates of the seeded mode, by Prony's method over the samples `z` one step `dt`
/// apart taken `lag` steps apart: the least-squares `c₀, c₁` of
/// `z_{n+2s} = c₁ z_{n+s} + c₀ z_n` (each equation relative to the size of its samples,
/// so that neither the early nor the late ones dominate), then `λ = ln μ / (s dt)` for
/// the roots μ of `μ² − c₁ μ − c₀`, larger real part first. The lag keeps the two
/// exponentials apart (`|λ₊ − λ₋| s dt` of order 1: consecutive steps are nearly
/// parallel) and the phase unambiguous (`|Im λ| s dt < π`).
fn prony(z: &[Complex64], dt: f64, lag: usize) -> [Complex64; 2] {
    // Normal equations of the weighted complex least squares in (c₁, c₀).
    let (mut a11, mut a12, mut a22) = (0.0, Complex64::ZERO, 0.0);
    let (mut b1, mut b2) = (Complex64::ZERO, Complex64::ZERO);
    for n in 0..z.len().saturating_sub(2 * lag) {
        let scale = 1.0 / (z[n].norm() + z[n + lag].norm()).powi(2);
        let (u, v, target) = (z[n + lag], z[n], z[n + 2 * lag]);
        a11 += u.norm_sqr() * scale;
        a12 += u.conj() * v * scale;
        a22 += v.norm_sqr() * scale;
        b1 += u.conj() * target * scale;
        b2 += v.conj() * target * scale;
    }
    let det = a11 * a22 - a12.norm_sqr();
    let c1 = (b1 * a22 - a12 * b2) / det;
    let c0 = (b2 * a11 - a12.conj() * b1) / det;
    let d = (c1 * c1 + 4.0 * c0).sqrt();
    let mut rates = [(c1 + d) * 0.5, (c1 - d) * 0.5].map(|mu| mu.ln() / (lag as f64 * dt));
    if rates[1].re > rates[0].re {
        rates.swap(0, 1);
    }
    rates
}

fn main() {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "figs/fig234".into()),
    );
    std::fs::create_dir_all(&out).expect("output directory");
    let clock = Instant::now();
    let mut csv = String::from(
        "figure,k,q,re_plus,im_plus,re_minus,im_minus,theory_re_plus,theory_im_plus,theory_re_minus,theory_im_minus\n",
    );
    for figure in &FIGURES {
        let text = std::fs::read_to_string(figure.file).expect("run from the repository root");
        let fixed: Vec<String> = figure.overrides.iter().map(|s| s.to_string()).collect();
        let base = Scenario::parse(&text, &fixed).expect("valid scenario");
        let m = &base.material;
        let p = Parameters {
            density: m.density,
            bending: m.bending,
            viscosity: m.viscosity,
            zeta: m.zeta,
            friction: base.environment.friction.coefficients().1,
        };
        let tension = base.environment.tension.unwrap_or(0.0);
        let dt = base.time.dt;
        let mut measured = Vec::new();
        let mut worst: f64 = 0.0;
        for k in figure.modes.clone() {
            let seed = format!("filament.perturbation=[{{ mode = {k}, amplitude = 1e-6 }}]");
            let overrides: Vec<String> = fixed.iter().cloned().chain([seed]).collect();
            let scenario = Scenario::parse(&text, &overrides).expect("valid scenario");
            let mut model = build(&scenario).expect("model");
            let mut integrator = Integrator::new(&model, IntegratorParams::default()).unwrap();
            let polyline = model.rod.polyline();
            let period = model.rod.positions[polyline.vertices].x;
            let q = std::f64::consts::TAU * f64::from(k) / period;
            let theory = flat_roots(&p, tension, q);
            // Long enough to see both roots, short enough to stay linear.
            let fast = theory[1].re.abs().max(1e-12);
            let growth = theory[0].re.max(1e-12);
            let window = (25.0 / fast)
                .min(MAX_GROWTH.ln() / growth)
                .min(base.time.duration)
                .max(50.0 * dt);
            let steps = (window / dt).round() as usize;
            let separation = (theory[0] - theory[1]).norm();
            let frequency = theory[0].im.abs().max(theory[1].im.abs());
            let lag = ((1.0 / separation).min(1.0 / frequency).min(window / 4.0) / dt)
                .round()
                .max(1.0) as usize;
            let mode = |model: &oddrod::model::Model| {
                periodic_mode(&model.rod.positions, polyline.vertices, k)
            };
            let mut samples = vec![mode(&model)];
            for _ in 0..steps {
                integrator.step(&mut model, dt).expect("step");
                samples.push(mode(&model));
            }
            let rates = prony(&samples, dt, lag);
            let error = (rates[0] - theory[0]).norm() / theory[0].norm();
            worst = worst.max(error);
            println!(
                "{}: k = {k}, q = {q:.4}: λ₊ {:.5} (theory {:.5}, {:.2e}), λ₋ {:.4} (theory {:.4}) over t ≤ {window:.1}",
                figure.name, rates[0], theory[0], error, rates[1], theory[1]
            );
            let _ = writeln!(
                csv,
                "{},{k},{q},{},{},{},{},{},{},{},{}",
                figure.name,
                rates[0].re,
                rates[0].im,
                rates[1].re,
                rates[1].im,
                theory[0].re,
                theory[0].im,
                theory[1].re,
                theory[1].im
            );
            measured.push((q, rates));
        }
        println!("{}: largest relative error of λ₊ {worst:.2e}", figure.name);
        let grid: Vec<f64> = (0..=400)
            .map(|i| figure.q_max * f64::from(i) / 400.0)
            .collect();
        let theory: Vec<_> = grid.iter().map(|&q| flat_roots(&p, tension, q)).collect();
        let curve = |label: &str, root: usize, imaginary: bool, colour, fit| {
            let part = |l: Complex64| if imaginary { l.im } else { l.re };
            [
                Curve {
                    label: format!("{label}, dispersion relation"),
                    points: grid
                        .iter()
                        .zip(&theory)
                        .map(|(&q, r)| (q, part(r[root])))
                        .collect(),
                    colour,
                    dashed: imaginary,
                    markers: false,
                    line: true,
                    fit,
                },
                Curve {
                    label: format!("{label}, simulation"),
                    points: measured.iter().map(|(q, r)| (*q, part(r[root]))).collect(),
                    colour,
                    dashed: false,
                    markers: true,
                    line: false,
                    fit: false,
                },
            ]
        };
        let growth = Panel {
            y_label: "growth rate Re λ".into(),
            curves: [
                curve("Re λ₊", 0, false, PLUS, true),
                curve("Re λ₋", 1, false, MINUS, false),
            ]
            .concat(),
        };
        let frequency = Panel {
            y_label: "frequency Im λ".into(),
            curves: [
                curve("Im λ₊", 0, true, PLUS, true),
                curve("Im λ₋", 1, true, MINUS, true),
            ]
            .concat(),
        };
        let path = out.join(format!("{}.png", figure.name));
        line_plot(&path, figure.title, "wavenumber q", &[growth, frequency]).expect("plot");
    }
    std::fs::write(out.join("fig234.csv"), csv).expect("fig234.csv");
    println!(
        "wrote {0}/fig2_flat_inertial.png, fig3_flat_prestress.png, fig4a_flat_friction.png, \
         fig4b_flat_friction.png and fig234.csv in {1:.0} s",
        out.display(),
        clock.elapsed().as_secs_f64()
    );
}
