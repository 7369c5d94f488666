//! PNG plots of a run: shape snapshots, a curvature kymograph, and mode amplitudes.
//!
//! Drawn with plotters' bitmap backend and a bundled DejaVu font, so no system font or
//! library is needed.

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;

use super::{Frames, MODES, Recorder, write_atomic_with};
use crate::Vec2;
use crate::forces::Obstacle;

/// The plots of a run, as [`write_run_plots`] names them.
pub const RUN_PLOTS: [&str; 4] = [SNAPSHOTS_PNG, KYMOGRAPH_PNG, ENERGY_PNG, MODES_PNG];
const SNAPSHOTS_PNG: &str = "snapshots.png";
const KYMOGRAPH_PNG: &str = "kymograph.png";
const ENERGY_PNG: &str = "energy.png";
const MODES_PNG: &str = "modes.png";

/// Writes `snapshots.png` (with the `obstacles`), `kymograph.png`, `energy.png` and (rings)
/// `modes.png` into `dir`.
///
/// The kymograph covers `kymograph_window` (simulation times), or the whole run.
pub fn write_run_plots(
    dir: &Path,
    recorder: &Recorder,
    closed: bool,
    kymograph_window: Option<[f64; 2]>,
    obstacles: &[Obstacle],
) -> std::io::Result<()> {
    register_font();
    // Several filaments' curvatures are drawn side by side, along their vertices.
    let one_ring = closed && recorder.frames.filaments <= 1;
    if !recorder.frames.t.is_empty() {
        write_atomic_with(&dir.join(SNAPSHOTS_PNG), |p| {
            snapshots(p, recorder, closed, obstacles).map_err(other)
        })?;
        write_atomic_with(&dir.join(KYMOGRAPH_PNG), |p| {
            kymograph(p, recorder, one_ring, kymograph_window).map_err(other)
        })?;
    }
    if recorder.series.rows.len() > 1 {
        energy(&dir.join(ENERGY_PNG), recorder)?;
    }
    if one_ring && recorder.series.rows.len() > 1 {
        write_atomic_with(&dir.join(MODES_PNG), |p| modes(p, recorder).map_err(other))?;
    }
    Ok(())
}

type Result<T> = std::result::Result<T, Box<dyn std::error::Error>>;

fn other(e: Box<dyn std::error::Error>) -> std::io::Error {
    std::io::Error::other(e.to_string())
}

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .unwrap_or_else(|_| panic!("the bundled DejaVu font is valid"));
    });
}

/// Up to `count` frame indices spread evenly over the run, always including the last.
fn spread(frames: usize, count: usize) -> Vec<usize> {
    if frames <= count {
        return (0..frames).collect();
    }
    (0..count).map(|k| k * (frames - 1) / (count - 1)).collect()
}

/// A square window (equal aspect ratio) around the shapes of the picked frames.
fn square_window(
    f: &Frames,
    picks: &[usize],
    obstacles: &[Obstacle],
) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let (mut lo, mut hi) = (
        (f64::INFINITY, f64::INFINITY),
        (f64::NEG_INFINITY, f64::NEG_INFINITY),
    );
    for &k in picks {
        for (x, y) in f.x[k].iter().zip(&f.y[k]) {
            lo = (lo.0.min(*x), lo.1.min(*y));
            hi = (hi.0.max(*x), hi.1.max(*y));
        }
    }
    // Discs and polygons are shown whole (walls are unbounded: they show where the
    // shapes are).
    let mut include = |lower: Vec2, upper: Vec2| {
        lo = (lo.0.min(lower.x), lo.1.min(lower.y));
        hi = (hi.0.max(upper.x), hi.1.max(upper.y));
    };
    for o in obstacles {
        match o {
            Obstacle::Wall(_) => {}
            Obstacle::Disc(d) => include(
                d.center - Vec2::repeat(d.radius),
                d.center + Vec2::repeat(d.radius),
            ),
            Obstacle::Polygon(p) => {
                for &c in &p.corners {
                    include(c, c);
                }
            }
        }
    }
    let half = 0.55 * (hi.0 - lo.0).max(hi.1 - lo.1).max(1e-12);
    let c = (0.5 * (lo.0 + hi.0), 0.5 * (lo.1 + hi.1));
    (c.0 - half..c.0 + half, c.1 - half..c.1 + half)
}

/// Sides of the polygon drawn for a disc.
const DISC_SIDES: usize = 96;

/// The part of `polygon` where `outside(p) ≤ 0` (Sutherland–Hodgman clipping by one
/// half-plane, `outside` affine: a signed distance).
fn clip(polygon: &[Vec2], outside: impl Fn(Vec2) -> f64) -> Vec<Vec2> {
    let mut kept = Vec::new();
    for (k, &p) in polygon.iter().enumerate() {
        let q = polygon[(k + 1) % polygon.len()];
        let (dp, dq) = (outside(p), outside(q));
        if dp <= 0.0 {
            kept.push(p);
        }
        if (dp < 0.0) != (dq < 0.0) && dp != dq {
            kept.push(p + (q - p) * (dp / (dp - dq)));
        }
    }
    kept
}

/// The part of `polygon` inside the window `xs × ys` (a convex clip of any polygon).
fn within(polygon: &[Vec2], xs: &std::ops::Range<f64>, ys: &std::ops::Range<f64>) -> Vec<Vec2> {
    let part = clip(polygon, |p| xs.start - p.x);
    let part = clip(&part, |p| p.x - xs.end);
    let part = clip(&part, |p| ys.start - p.y);
    clip(&part, |p| p.y - ys.end)
}

/// The part of the window `xs × ys` inside `obstacle`, as a polygon.
fn obstacle_in(
    obstacle: &Obstacle,
    xs: &std::ops::Range<f64>,
    ys: &std::ops::Range<f64>,
) -> Vec<(f64, f64)> {
    let window = [
        Vec2::new(xs.start, ys.start),
        Vec2::new(xs.end, ys.start),
        Vec2::new(xs.end, ys.end),
        Vec2::new(xs.start, ys.end),
    ];
    let region = match obstacle {
        Obstacle::Wall(wall) => clip(&window, |p| wall.distance(p)),
        Obstacle::Disc(disc) => {
            let rim: Vec<Vec2> = (0..DISC_SIDES)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / DISC_SIDES as f64;
                    disc.center + Vec2::new(a.cos(), a.sin()) * disc.radius
                })
                .collect();
            within(&rim, xs, ys)
        }
        Obstacle::Polygon(polygon) => within(&polygon.corners, xs, ys),
    };
    region.iter().map(|p| (p.x, p.y)).collect()
}

/// Shapes at eight times, earlier ones fainter; vertex 0 (a material point) marked; the
/// obstacles in grey.
/// The shapes of frame `k`, one path per filament (closed back to its first vertex on
/// rings).
fn filament_paths(f: &Frames, k: usize, closed: bool) -> Vec<Vec<(f64, f64)>> {
    f.offsets()
        .windows(2)
        .map(|w| {
            let (a, b) = (w[0] as usize, w[1] as usize);
            let mut pts: Vec<(f64, f64)> = f.x[k][a..b]
                .iter()
                .copied()
                .zip(f.y[k][a..b].iter().copied())
                .collect();
            if closed && !pts.is_empty() {
                pts.push(pts[0]);
            }
            pts
        })
        .collect()
}

fn snapshots(path: &Path, r: &Recorder, closed: bool, obstacles: &[Obstacle]) -> Result<()> {
    let f = &r.frames;
    let picks = spread(f.t.len(), 8);
    // Moving obstacles are drawn where they are at each shape's time, fixed ones once.
    let (moving, fixed): (Vec<Obstacle>, Vec<Obstacle>) =
        obstacles.iter().cloned().partition(Obstacle::moves);
    let shown: Vec<Obstacle> = picks
        .iter()
        .flat_map(|&k| obstacles.iter().map(move |o| o.at(f.t[k])))
        .collect();
    let (xs, ys) = square_window(f, &picks, &shown);
    let root = BitMapBackend::new(path, (700, 700)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "shape at t = {:.3} … {:.3} (darker = later; red: vertex 0)",
                f.t[picks[0]],
                f.t[*picks.last().unwrap()]
            ),
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(xs.clone(), ys.clone())?;
    chart.configure_mesh().x_desc("x").y_desc("y").draw()?;
    draw_obstacles(&mut chart, &fixed, &xs, &ys, OBSTACLE_ALPHA)?;
    for (j, &k) in picks.iter().enumerate() {
        let here: Vec<Obstacle> = moving.iter().map(|o| o.at(f.t[k])).collect();
        let alpha = OBSTACLE_ALPHA * (j + 1) as f64 / picks.len() as f64;
        draw_obstacles(&mut chart, &here, &xs, &ys, alpha)?;
    }
    let period_column = r.series.columns.iter().position(|c| c == "period");
    for (j, &k) in picks.iter().enumerate() {
        let alpha = 0.15 + 0.85 * (j + 1) as f64 / picks.len() as f64;
        let mut paths = filament_paths(f, k, closed);
        let colour = RGBColor(30, 80, 180).mix(alpha);
        let last = paths.pop().expect("a filament");
        for pts in paths {
            chart.draw_series(LineSeries::new(pts, colour.stroke_width(2)))?;
        }
        let mut pts = last;
        // A periodic filament: its seam edge to vertex 0's image, and the neighbouring
        // periods faintly (the series row of the frame's time holds its period).
        let period = period_column.and_then(|c| {
            r.series
                .rows
                .iter()
                .find(|row| row[0] == f.t[k])
                .map(|row| row[c])
        });
        if let Some(p) = period {
            pts.push((pts[0].0 + p, pts[0].1));
            for image in [-1.0, 1.0] {
                let shifted = pts.iter().map(|&(x, y)| (x + image * p, y));
                chart.draw_series(LineSeries::new(shifted, colour.mix(0.3).stroke_width(1)))?;
            }
        }
        chart.draw_series(LineSeries::new(pts, colour.stroke_width(2)))?;
        chart.draw_series(std::iter::once(Circle::new(
            (f.x[k][0], f.y[k][0]),
            4,
            RED.mix(alpha).filled(),
        )))?;
    }
    root.present()?;
    Ok(())
}

/// Blue–white–red for `v ∈ [−1, 1]`.
fn diverging(v: f64) -> RGBColor {
    let v = v.clamp(-1.0, 1.0);
    let mix = |a: f64, b: f64, s: f64| (a + (b - a) * s).round() as u8;
    if v < 0.0 {
        RGBColor(
            mix(255.0, 40.0, -v),
            mix(255.0, 70.0, -v),
            mix(255.0, 180.0, -v),
        )
    } else {
        RGBColor(
            mix(255.0, 190.0, v),
            mix(255.0, 30.0, v),
            mix(255.0, 30.0, v),
        )
    }
}

/// Polar angle in `[0, 2π)` of every vertex of a frame about the vertices' mean.
fn polar_angles(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len() as f64;
    let (cx, cy) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    x.iter()
        .zip(y)
        .map(|(a, b)| (b - cy).atan2(a - cx).rem_euclid(std::f64::consts::TAU))
        .collect()
}

/// Curvature deviation `κ − ⟨κ⟩` against time. Rings: over the lab-frame polar angle,
/// with the material point of vertex 0 marked, which moves against the waves; lines:
/// over material arclength.
fn kymograph(path: &Path, r: &Recorder, closed: bool, window: Option<[f64; 2]>) -> Result<()> {
    let f = &r.frames;
    let n = f.kappa[0].len();
    let inside: Vec<usize> = match window {
        Some([a, b]) => (0..f.t.len())
            .filter(|&k| f.t[k] >= a && f.t[k] <= b)
            .collect(),
        None => (0..f.t.len()).collect(),
    };
    let inside = if inside.is_empty() {
        (0..f.t.len()).collect()
    } else {
        inside
    };
    let rows: Vec<usize> = spread(inside.len(), 600)
        .into_iter()
        .map(|k| inside[k])
        .collect();
    let cols = spread(n, 400);
    let mean = f.kappa[0].iter().sum::<f64>() / n as f64;
    let range = rows
        .iter()
        .flat_map(|&k| f.kappa[k].iter())
        .fold(0.0f64, |m, k| m.max((k - mean).abs()))
        .max(1e-300);
    let (t0, t1) = (f.t[rows[0]], f.t[*rows.last().unwrap()]);
    let t1 = if t1 > t0 { t1 } else { t0 + 1.0 };
    let width = if closed { std::f64::consts::TAU } else { 1.0 };
    let root = BitMapBackend::new(path, (800, 650)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("curvature κ − ⟨κ⟩ (colour range ±{range:.3})"),
            ("sans-serif", 22),
        )
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..width, t0..t1)?;
    let x_desc = if closed {
        "polar angle θ (black: material point, vertex 0)"
    } else {
        "material arclength s / L"
    };
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc("t")
        .disable_mesh()
        .draw()?;
    let ds = width / cols.len() as f64;
    let mut cells = Vec::with_capacity(rows.len() * cols.len());
    let mut material = Vec::with_capacity(rows.len());
    for (r, &k) in rows.iter().enumerate() {
        let t = f.t[k];
        // Each row's cells reach the next row's time (the last row's, as far again as
        // the row before it), so that the rows leave no gaps between them.
        let dt = match (rows.get(r + 1), r.checked_sub(1).map(|p| rows[p])) {
            (Some(&next), _) => f.t[next] - t,
            (None, Some(previous)) => t - f.t[previous],
            (None, None) => (t1 - t0).max(f64::MIN_POSITIVE),
        };
        // Each column's cell spans from midway to the previous column to midway to the
        // next, so that unevenly spread (or folded) shapes leave no gaps.
        let (centres, halves): (Vec<f64>, Vec<(f64, f64)>) = if closed {
            let theta = polar_angles(&f.x[k], &f.y[k]);
            material.push((theta[0], t));
            let m = cols.len();
            let turn = |a: f64, b: f64| {
                (b - a + std::f64::consts::PI).rem_euclid(width) - std::f64::consts::PI
            };
            let c: Vec<f64> = cols.iter().map(|&i| theta[i]).collect();
            let h = (0..m)
                .map(|j| {
                    let before = turn(c[j], c[(j + m - 1) % m]).abs();
                    let after = turn(c[j], c[(j + 1) % m]).abs();
                    (0.5 * before.min(0.5), 0.5 * after.min(0.5))
                })
                .collect();
            (c, h)
        } else {
            (
                (0..cols.len()).map(|j| (j as f64 + 0.5) * ds).collect(),
                vec![(0.5 * ds, 0.5 * ds); cols.len()],
            )
        };
        for ((&i, c), (h0, h1)) in cols.iter().zip(centres).zip(halves) {
            let colour = diverging((f.kappa[k][i] - mean) / range).filled();
            let (a, b) = (c - h0.max(h1), c + h0.max(h1));
            // A ring's cell may straddle θ = 0: draw both pieces.
            for (lo, hi) in [(a, b), (a + width, b + width), (a - width, b - width)] {
                if hi > 0.0 && lo < width {
                    cells.push(Rectangle::new(
                        [(lo.max(0.0), t), (hi.min(width), t + dt)],
                        colour,
                    ));
                }
            }
        }
    }
    chart.draw_series(cells)?;
    chart.draw_series(material.iter().map(|&p| Circle::new(p, 1, BLACK.filled())))?;
    root.present()?;
    Ok(())
}

/// Stored energy (top) and power (bottom) against time: the energy budget
/// `dE/dt = P_active − 2R`.
fn energy(path: &Path, r: &Recorder) -> std::io::Result<()> {
    let s = &r.series;
    let t = s.column("t").expect("t column");
    let curve = |name: &str, label: &str, colour| Curve {
        label: label.into(),
        points: t
            .iter()
            .copied()
            .zip(s.column(name).expect("series column"))
            .collect(),
        colour,
        dashed: false,
        markers: false,
        line: true,
        fit: true,
    };
    let stored = Panel {
        y_label: "energy".into(),
        curves: vec![
            curve("energy", "stored E = T + V", (0, 0, 0)),
            curve("kinetic", "kinetic T", (40, 100, 200)),
            curve("potential", "bending + pressure V", (40, 160, 60)),
        ],
    };
    let flows = Panel {
        y_label: "power".into(),
        curves: vec![
            curve("active_power", "injected by activity P", (230, 120, 20)),
            curve("dissipation", "dissipated 2R", (200, 40, 40)),
        ],
    };
    line_plot(path, "energy budget", "t", &[stored, flows])
}

/// An animated GIF of the shape (at most 300 frames, 50 ms each, fixed axes).
pub fn write_animation(
    path: &Path,
    frames: &Frames,
    closed: bool,
    obstacles: &[Obstacle],
) -> std::io::Result<()> {
    register_font();
    write_atomic_with(path, |p| {
        animation(p, frames, closed, obstacles).map_err(other)
    })
}

/// The opacity of an obstacle's grey (moving ones are fainter at earlier snapshots).
const OBSTACLE_ALPHA: f64 = 0.6;

/// Draws the parts of the window `xs × ys` inside `obstacles`, in grey of opacity
/// `alpha`.
fn draw_obstacles<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    obstacles: &[Obstacle],
    xs: &std::ops::Range<f64>,
    ys: &std::ops::Range<f64>,
    alpha: f64,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    for obstacle in obstacles {
        let region = obstacle_in(obstacle, xs, ys);
        if region.len() >= 3 {
            chart.draw_series(std::iter::once(Polygon::new(
                region,
                RGBColor(150, 150, 150).mix(alpha).filled(),
            )))?;
        }
    }
    Ok(())
}

fn animation(path: &Path, f: &Frames, closed: bool, obstacles: &[Obstacle]) -> Result<()> {
    let picks = spread(f.t.len(), 300);
    let (xs, ys) = square_window(f, &picks, obstacles);
    let root = BitMapBackend::gif(path, (500, 500), 50)?.into_drawing_area();
    for &k in &picks {
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(format!("t = {:.3}", f.t[k]), ("sans-serif", 18))
            .margin(10)
            .build_cartesian_2d(xs.clone(), ys.clone())?;
        let here: Vec<Obstacle> = obstacles.iter().map(|o| o.at(f.t[k])).collect();
        draw_obstacles(&mut chart, &here, &xs, &ys, OBSTACLE_ALPHA)?;
        for pts in filament_paths(f, k, closed) {
            chart.draw_series(LineSeries::new(pts, RGBColor(30, 80, 180).stroke_width(3)))?;
        }
        chart.draw_series(std::iter::once(Circle::new(
            (f.x[k][0], f.y[k][0]),
            5,
            RED.filled(),
        )))?;
        root.present()?;
    }
    Ok(())
}

/// `|û_m|(t)` for m = 2…8 and `amp_rms`, log scale.
fn modes(path: &Path, r: &Recorder) -> Result<()> {
    let s = &r.series;
    let t = s.column("t").expect("t column");
    let mut curves: Vec<(String, Vec<f64>)> = MODES
        .map(|m| {
            let re = s.column(&format!("re_m{m}")).expect("mode column");
            let im = s.column(&format!("im_m{m}")).expect("mode column");
            (
                format!("|û_{m}|"),
                re.iter().zip(&im).map(|(a, b)| a.hypot(*b)).collect(),
            )
        })
        .collect();
    curves.push((
        "amp_rms".into(),
        s.column("amp_rms").expect("amp_rms column"),
    ));
    let top = curves
        .iter()
        .flat_map(|(_, v)| v.iter().copied())
        .filter(|v| v.is_finite())
        .fold(f64::MIN_POSITIVE, f64::max);
    // Modes that stay at round-off (e.g. odd modes of an even perturbation) are left out.
    let floor = top * 1e-12;
    curves.retain(|(_, v)| v.iter().any(|a| *a > floor));
    let bottom = curves
        .iter()
        .flat_map(|(_, v)| v.iter().copied())
        .filter(|v| *v > floor)
        .fold(top, f64::min);
    let root = BitMapBackend::new(path, (800, 550)).into_drawing_area();
    root.fill(&WHITE)?;
    let (t0, t1) = (t[0], *t.last().unwrap());
    let mut chart = ChartBuilder::on(&root)
        .caption("mode amplitudes", ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(
            t0..t1.max(t0 + 1e-12),
            (bottom * 0.5..top * 2.0).log_scale(),
        )?;
    chart
        .configure_mesh()
        .x_desc("t")
        .y_desc("amplitude")
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()?;
    for (k, (name, values)) in curves.iter().enumerate() {
        let colour = Palette99::pick(k).to_rgba();
        let pts = t
            .iter()
            .copied()
            .zip(values.iter().copied())
            .filter(|(_, v)| *v > floor);
        let style = if name == "amp_rms" {
            BLACK.stroke_width(2)
        } else {
            colour.stroke_width(2)
        };
        chart
            .draw_series(LineSeries::new(pts, style))?
            .label(name.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], style));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}

/// One curve of a [`line_plot`].
#[derive(Clone, Debug)]
pub struct Curve {
    /// Legend text.
    pub label: String,
    /// Points `(x, y)`; non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
    /// Colour `(r, g, b)`.
    pub colour: (u8, u8, u8),
    /// Dashed instead of solid.
    pub dashed: bool,
    /// Mark the points with dots (for discrete abscissae such as mode numbers).
    pub markers: bool,
    /// Join the points with a line (without one, only the markers show: measurements
    /// over a theory curve).
    pub line: bool,
    /// Whether the y axis is fitted to this curve; a curve that is not (say a fast
    /// decay rate hundreds of times larger than the growth rate of interest) is
    /// clipped at the panel's edge.
    pub fit: bool,
}

/// A tick label: at most six significant decimals, without trailing zeros.
fn tick(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// One panel of a [`line_plot`]: a y-axis label and its curves.
#[derive(Clone, Debug)]
pub struct Panel {
    /// y-axis label.
    pub y_label: String,
    /// The curves.
    pub curves: Vec<Curve>,
}

/// The paper's colours: λ₊ orange, λ₋ blue.
pub const PLUS: (u8, u8, u8) = (230, 120, 20);
/// See [`PLUS`].
pub const MINUS: (u8, u8, u8) = (40, 100, 200);

/// A PNG of panels stacked vertically over a shared x axis, written atomically, with a
/// zero line where y changes sign.
pub fn line_plot(path: &Path, title: &str, x_label: &str, panels: &[Panel]) -> std::io::Result<()> {
    register_font();
    write_atomic_with(path, |p| {
        draw_panels(p, title, x_label, panels).map_err(other)
    })
}

fn draw_panels(path: &Path, title: &str, x_label: &str, panels: &[Panel]) -> Result<()> {
    let finite = |c: &Curve| {
        c.points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect::<Vec<_>>()
    };
    let all: Vec<(f64, f64)> = panels
        .iter()
        .flat_map(|p| p.curves.iter())
        .flat_map(&finite)
        .collect();
    let (mut x0, mut x1) = all
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
    if !x0.is_finite() {
        (x0, x1) = (0.0, 1.0);
    }
    let x1 = if x1 > x0 { x1 } else { x0 + 1.0 };
    let root =
        BitMapBackend::new(path, (900, 380 * panels.len().max(1) as u32 + 40)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 22))?;
    for (area, panel) in root
        .split_evenly((panels.len().max(1), 1))
        .iter()
        .zip(panels)
    {
        let fitted: Vec<(f64, f64)> = panel
            .curves
            .iter()
            .filter(|c| c.fit)
            .flat_map(&finite)
            .collect();
        let (mut y0, mut y1) = fitted
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.1), b.max(p.1))
            });
        if !y0.is_finite() {
            (y0, y1) = (-1.0, 1.0);
        }
        let pad = 0.08 * (y1 - y0).max(1e-9 * y1.abs().max(1.0));
        let (y0, y1) = (y0 - pad, y1 + pad);
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(75)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        let integer_x = all.iter().all(|(x, _)| x.fract() == 0.0);
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(panel.y_label.as_str())
            .x_label_formatter(&|x| {
                if integer_x {
                    format!("{x:.0}")
                } else {
                    tick(*x)
                }
            })
            .draw()?;
        if y0 < 0.0 && y1 > 0.0 {
            chart.draw_series(LineSeries::new([(x0, 0.0), (x1, 0.0)], BLACK.mix(0.6)))?;
        }
        for c in &panel.curves {
            let colour = RGBColor(c.colour.0, c.colour.1, c.colour.2);
            let style = colour.stroke_width(2);
            // Unfitted curves show only where they fall inside the panel.
            let all_points = finite(c);
            let pts: Vec<(f64, f64)> = all_points
                .iter()
                .copied()
                .filter(|(_, y)| (y0..=y1).contains(y))
                .collect();
            let label = if pts.len() < all_points.len() {
                format!("{} (partly off scale)", c.label)
            } else {
                c.label.clone()
            };
            let legend = move |(x, y): (i32, i32)| PathElement::new([(x, y), (x + 24, y)], style);
            if !c.line {
                let dot = move |(x, y): (i32, i32)| Circle::new((x + 12, y), 4, colour.filled());
                chart
                    .draw_series(pts.iter().map(|&p| Circle::new(p, 4, colour.filled())))?
                    .label(label)
                    .legend(dot);
                continue;
            }
            if c.dashed {
                chart
                    .draw_series(DashedLineSeries::new(pts.clone(), 8, 5, style))?
                    .label(label)
                    .legend(legend);
            } else {
                chart
                    .draw_series(LineSeries::new(pts.clone(), style))?
                    .label(label)
                    .legend(legend);
            }
            if c.markers {
                chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, colour.filled())))?;
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
    }
    root.present()?;
    Ok(())
}

/// A PNG map of integer categories over a regular (x, y) grid, e.g. the most unstable
/// mode over (ζ, β): `cells` are `(x, y, category)`, `name(category)` labels the legend.
pub fn category_map(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    cells: &[(f64, f64, u32)],
    name: impl Fn(u32) -> String,
) -> std::io::Result<()> {
    register_font();
    write_atomic_with(path, |p| {
        draw_categories(p, title, x_label, y_label, cells, &name).map_err(other)
    })
}

/// Grey for category 0 (stable), then the paper's blue, orange, green, … for 1, 2, 3, …
/// (the phase map passes mode `m` as category `m − 1`).
fn category_colour(k: u32) -> RGBColor {
    const COLOURS: [RGBColor; 8] = [
        RGBColor(40, 100, 200),
        RGBColor(230, 120, 20),
        RGBColor(40, 160, 60),
        RGBColor(200, 40, 40),
        RGBColor(140, 90, 190),
        RGBColor(140, 80, 60),
        RGBColor(220, 110, 190),
        RGBColor(120, 120, 30),
    ];
    if k == 0 {
        RGBColor(190, 190, 190)
    } else {
        COLOURS[(k as usize - 1) % COLOURS.len()]
    }
}

fn draw_categories(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    cells: &[(f64, f64, u32)],
    name: &dyn Fn(u32) -> String,
) -> Result<()> {
    let mut xs: Vec<f64> = cells.iter().map(|c| c.0).collect();
    let mut ys: Vec<f64> = cells.iter().map(|c| c.1).collect();
    for v in [&mut xs, &mut ys] {
        v.sort_by(f64::total_cmp);
        v.dedup();
    }
    let half = |v: &[f64]| {
        if v.len() > 1 {
            0.5 * (v[1] - v[0])
        } else {
            0.5
        }
    };
    let (hx, hy) = (half(&xs), half(&ys));
    let root = BitMapBackend::new(path, (850, 650)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(
            xs[0] - hx..xs[xs.len() - 1] + hx,
            ys[0] - hy..ys[ys.len() - 1] + hy,
        )?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .disable_mesh()
        .draw()?;
    chart.draw_series(cells.iter().map(|&(x, y, k)| {
        Rectangle::new(
            [(x - hx, y - hy), (x + hx, y + hy)],
            category_colour(k).filled(),
        )
    }))?;
    let mut present: Vec<u32> = cells.iter().map(|c| c.2).collect();
    present.sort_unstable();
    present.dedup();
    for k in present {
        let colour = category_colour(k);
        chart
            .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())?
            .label(name(k))
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], colour.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()?;
    root.present()?;
    Ok(())
}
