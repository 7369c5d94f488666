//! Paper Fig. 6: the supercritical Hopf bifurcation of the nonreciprocal ring.
//!
//! Sweeps ζ over `examples/fig6_hopf.toml` (r = 1, β = 0, small m = 2 seed) in parallel,
//! fits the saturated amplitude to `amp_rms = a √(ζ − ζ_c)` near threshold, and plots
//! amplitude and frequency against ζ with the linear prediction `|Im λ₊(ζ)|`.
//!
//!     cargo run --release --example fig6_hopf [-- OUT_DIR]     (default figs/fig6)
//!
//! Finished points are skipped when run again (the sweep directory is `OUT_DIR/sweep`).

use std::path::PathBuf;
use std::time::Instant;

use oddrod::linear::{Parameters, ring_roots, ring_threshold};
use oddrod::output::plots::{Curve, PLUS, Panel, line_plot};
use oddrod::output::{Series, limit_cycle};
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
    // amp² = a (ζ − ζ_c), least squares over the points within 0.06 of threshold that saturated.
    let near: Vec<_> = points
        .iter()
        .filter(|p| p.0 <= 1.42 && p.3 < 1e-3)
        .collect();
    let n = near.len() as f64;
    let (mz, ma) = (
        near.iter().map(|p| p.0).sum::<f64>() / n,
        near.iter().map(|p| p.1 * p.1).sum::<f64>() / n,
    );
    let slope = near
        .iter()
        .map(|p| (p.0 - mz) * (p.1 * p.1 - ma))
        .sum::<f64>()
        / near.iter().map(|p| (p.0 - mz).powi(2)).sum::<f64>();
    let zeta_c = mz - ma / slope;
    let exact = ring_threshold(&Parameters::default(), 1.0, 2);
    println!(
        "fitted ζ_c = {zeta_c:.5} (3/√5 = {exact:.5}, {:+.2}%), amplitude ≈ {:.3} √(ζ − ζ_c)",
        100.0 * (zeta_c / exact - 1.0),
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

    let fine: Vec<f64> = (0..=200).map(|k| 1.30 + 0.3 * k as f64 / 200.0).collect();
    let amplitude = Panel {
        y_label: "saturated amplitude √⟨u²⟩".into(),
        curves: vec![
            Curve {
                label: "simulation".into(),
                points: points.iter().map(|p| (p.0, p.1)).collect(),
                colour: PLUS,
                dashed: false,
                markers: true,
                fit: true,
            },
            Curve {
                label: format!("{:.3} √(ζ − {zeta_c:.4})", slope.sqrt()),
                points: fine
                    .iter()
                    .filter(|&&z| z >= zeta_c)
                    .map(|&z| (z, (slope * (z - zeta_c)).sqrt()))
                    .collect(),
                colour: (0, 0, 0),
                dashed: true,
                markers: false,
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
                fit: true,
            },
            Curve {
                label: "linear |Im λ₊(ζ)|".into(),
                points: fine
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
