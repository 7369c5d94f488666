//! A compressed clamped–clamped nonreciprocal filament as ζ grows: static, snapping,
//! sustained oscillation.
//!
//! Runs `examples/clamped_compression.toml` (10% compression by a moving clamp, then
//! held) at several ζ in parallel and plots the deflection of the filament's midpoint
//! against time, writing `OUT/snapping.png` and `OUT/snapping.csv`:
//!
//!     cargo run --release --example clamped_snapping [-- OUT_DIR]    (default figs/snapping)

use std::path::PathBuf;

use oddrod::output::plots::{Curve, Panel, line_plot};
use oddrod::sweep::{PointOutcome, Sweep, SweptParameter};

fn main() {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "figs/snapping".into()),
    );
    let base = std::fs::read_to_string("examples/clamped_compression.toml")
        .expect("run from the repository root");
    let zetas = [0.05, 0.1, 0.4];
    let sweep = Sweep {
        scenario: base,
        overrides: vec!["output.plots=false".into()],
        parameters: vec![SweptParameter {
            key: "material.zeta".into(),
            values: zetas.to_vec(),
        }],
    };
    let dir = out.join("sweep");
    sweep.prepare(&dir).expect("sweep directory");
    let jobs = std::thread::available_parallelism().map_or(1, |n| n.get());
    let outcomes = sweep
        .run(&dir, None, jobs, |p, o| {
            eprintln!("ζ = {}: {o:?}", p.values[0])
        })
        .expect("sweep");
    assert!(
        outcomes
            .iter()
            .all(|(_, o)| !matches!(o, PointOutcome::Failed(_))),
        "{outcomes:?}"
    );

    let palette = [
        (120, 120, 120),
        (40, 100, 200),
        (230, 120, 20),
        (200, 40, 40),
    ];
    let mut curves = Vec::new();
    let mut csv = String::from("zeta,t,midpoint_deflection\n");
    for (p, colour) in sweep.points().iter().zip(palette) {
        let npz =
            std::fs::File::open(Sweep::point_dir(&dir, p).join("frames.npz")).expect("frames");
        let mut npz = ndarray_npy::NpzReader::new(npz).expect("npz");
        let t: ndarray::Array1<f64> = npz.by_name("t.npy").expect("t");
        let y: ndarray::Array2<f64> = npz.by_name("y.npy").expect("y");
        let mid = y.ncols() / 2;
        let points: Vec<(f64, f64)> = t.iter().zip(y.column(mid)).map(|(&t, &y)| (t, y)).collect();
        for (t, y) in &points {
            csv.push_str(&format!("{},{t},{y}\n", p.values[0]));
        }
        curves.push(Curve {
            label: format!("ζ = {}", p.values[0]),
            points,
            colour,
            dashed: false,
            markers: false,
            line: true,
            fit: true,
        });
    }
    std::fs::write(out.join("snapping.csv"), csv).expect("csv");
    let panel = Panel {
        y_label: "midpoint deflection y(L/2)".into(),
        curves,
    };
    line_plot(
        &out.join("snapping.png"),
        "compressed clamped filament (10%): static → snapping → oscillation",
        "t",
        &[panel],
    )
    .expect("plot");
    println!("wrote {0}/snapping.png and {0}/snapping.csv", out.display());
}
