//! `oddrod dispersion flat|ring|peak` and `oddrod phase`: the linear theory on the
//! command line, as tables, JSON, CSV and PNG plots.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use oddrod::linear::{
    Grid, Parameters, Roots, flat_peak, flat_roots, flat_spectrum, friction_threshold, phase_map,
    resting_periodic, resting_ring, ring_roots, ring_spectrum,
};
use oddrod::output::plots::{Curve, MINUS, PLUS, Panel, category_map, line_plot};
use oddrod::output::write_atomic;
use serde_json::json;

use super::Failure;

/// The passive material parameters (the paper's defaults).
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct PassiveArgs {
    /// Line density ρ (0: overdamped, one root).
    #[arg(long, default_value_t = 1.0)]
    density: f64,
    /// Bending rigidity A.
    #[arg(long, default_value_t = 1.0)]
    bending: f64,
    /// Bending viscosity η.
    #[arg(long, default_value_t = 1.0)]
    viscosity: f64,
}

/// Material parameters shared by the linear-theory commands.
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct MaterialArgs {
    /// Nonreciprocity ζ.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    zeta: f64,
    #[command(flatten)]
    passive: PassiveArgs,
}

impl MaterialArgs {
    fn parameters(&self, friction: f64) -> Result<Parameters, Failure> {
        let PassiveArgs {
            density,
            bending,
            viscosity,
        } = self.passive;
        let finite = |name: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(Failure::bad_input(format!(
                    "--{name} must be finite, got {v}"
                )))
            }
        };
        finite("zeta", self.zeta)?;
        for (name, v) in [("density", density), ("friction/--beta", friction)] {
            finite(name, v)?;
            if v < 0.0 {
                return Err(Failure::bad_input(format!("--{name} must be ≥ 0, got {v}")));
            }
        }
        for (name, v) in [("bending", bending), ("viscosity", viscosity)] {
            finite(name, v)?;
            if v <= 0.0 {
                return Err(Failure::bad_input(format!("--{name} must be > 0, got {v}")));
            }
        }
        Ok(Parameters {
            density,
            bending,
            viscosity,
            zeta: self.zeta,
            friction,
        })
    }
}

#[derive(clap::Subcommand, Debug)]
pub enum Dispersion {
    /// Flat filament under tension: roots λ± against wavenumber q.
    Flat {
        #[command(flatten)]
        material: MaterialArgs,
        /// Substrate friction β.
        #[arg(long, default_value_t = 0.0)]
        beta: f64,
        /// Base tension Λ₀ (negative: compression).
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        tension: f64,
        /// Wavenumbers LO:HI:N.
        #[arg(long, default_value = "0:3:301", value_name = "LO:HI:N")]
        q: Grid,
        /// Also the spectrum of the discrete periodic filament with this many vertices
        /// per period --length (repeatable): its own modes are q = 2πk/L, and between
        /// them its lattice's rates.
        #[arg(long)]
        vertices: Vec<usize>,
        /// The period of the discrete filaments of --vertices.
        #[arg(long, default_value_t = std::f64::consts::TAU)]
        length: f64,
        #[command(flatten)]
        output: OutputArgs,
    },
    /// Ring of radius R: roots λ± against mode number m.
    Ring {
        #[command(flatten)]
        material: MaterialArgs,
        /// Substrate friction β.
        #[arg(long, default_value_t = 0.0)]
        beta: f64,
        /// Ring radius.
        #[arg(long, default_value_t = 1.0)]
        radius: f64,
        /// Modes LO:HI (whole numbers, 2 ≤ LO ≤ HI).
        #[arg(long, default_value = "2:8", value_name = "LO:HI")]
        m: String,
        /// Also the spectrum of the discrete model with this many vertices (repeatable).
        #[arg(long)]
        vertices: Vec<usize>,
        #[command(flatten)]
        output: OutputArgs,
    },
    /// Flat filament: the wavenumber and rate of the fastest-growing mode against β,
    /// for one or more ζ (the paper's Fig. 4c), with q* = (3β)^{1/4}.
    Peak {
        #[command(flatten)]
        material: MaterialArgs,
        /// Nonreciprocities, comma separated (overrides --zeta).
        #[arg(long = "zetas", value_delimiter = ',', allow_negative_numbers = true)]
        zetas: Vec<f64>,
        /// Frictions LO:HI:N.
        #[arg(long, value_name = "LO:HI:N")]
        beta: Grid,
        /// Base tension Λ₀.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        tension: f64,
        #[command(flatten)]
        output: OutputArgs,
    },
}

#[derive(clap::Args, Debug)]
pub struct OutputArgs {
    /// Print JSON on stdout instead of a table.
    #[arg(long)]
    json: bool,
    /// Write a CSV table and a PNG plot into this directory.
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(clap::Args, Debug)]
pub struct PhaseArgs {
    /// Ring radius.
    #[arg(long, default_value_t = 1.0)]
    radius: f64,
    /// Nonreciprocities LO:HI:N.
    #[arg(long, value_name = "LO:HI:N", allow_negative_numbers = true)]
    zeta: Grid,
    /// Frictions LO:HI:N.
    #[arg(long, value_name = "LO:HI:N")]
    beta: Grid,
    /// Output directory for phase.csv and phase.png.
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    passive: PassiveArgs,
}

fn roots_json(roots: &Roots) -> serde_json::Value {
    json!(roots.iter().map(|r| [r.re, r.im]).collect::<Vec<_>>())
}

fn positive(name: &str, v: f64) -> Result<(), Failure> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Failure::bad_input(format!("--{name} must be > 0, got {v}")))
    }
}

fn prepare(dir: &Path) -> Result<(), Failure> {
    std::fs::create_dir_all(dir)
        .map_err(|e| Failure::bad_input(format!("cannot create {}: {e}", dir.display())))
}

fn write(path: &Path, text: &str) -> Result<(), Failure> {
    write_atomic(path, text.as_bytes())
        .map_err(|e| Failure::run_failed(format!("writing {}: {e}", path.display())))
}

fn plot_failed(e: std::io::Error) -> Failure {
    Failure::run_failed(format!("writing the plot: {e}"))
}

/// Columns `re_plus, im_plus, re_minus, im_minus` (empty for a missing root).
fn root_cells(roots: &Roots) -> String {
    let cell = |k: usize| {
        roots
            .get(k)
            .map_or(",".to_string(), |r| format!("{:.12e},{:.12e}", r.re, r.im))
    };
    format!("{},{}", cell(0), cell(1))
}

/// Two panels: growth rates Re λ± and frequencies Im λ± against x. The axes fit λ₊
/// (and λ₋'s frequency); the fast decay rate Re λ₋ is clipped.
fn root_panels(xs: &[f64], roots: &[Roots], markers: bool) -> [Panel; 2] {
    let branch = |k: usize, imaginary: bool| -> Vec<(f64, f64)> {
        xs.iter()
            .zip(roots)
            .map(|(&x, r)| {
                (
                    x,
                    r.get(k)
                        .map_or(f64::NAN, |l| if imaginary { l.im } else { l.re }),
                )
            })
            .collect()
    };
    let curve = |label: &str, points, colour, dashed, fit| Curve {
        label: label.into(),
        points,
        colour,
        dashed,
        markers,
        line: true,
        fit,
    };
    [
        Panel {
            y_label: "growth rate Re λ".into(),
            curves: vec![
                curve("Re λ₊", branch(0, false), PLUS, false, true),
                curve("Re λ₋", branch(1, false), MINUS, false, false),
            ],
        },
        Panel {
            y_label: "frequency Im λ".into(),
            curves: vec![
                curve("Im λ₊", branch(0, true), PLUS, true, true),
                curve("Im λ₋", branch(1, true), MINUS, true, true),
            ],
        },
    ]
}

pub fn dispersion(command: Dispersion) -> Result<(), Failure> {
    match command {
        Dispersion::Flat {
            material,
            beta,
            tension,
            q,
            vertices,
            length,
            output,
        } => {
            let p = material.parameters(beta)?;
            if !tension.is_finite() {
                return Err(Failure::bad_input("--tension must be finite"));
            }
            if q.lo < 0.0 {
                return Err(Failure::bad_input("--q must be ≥ 0"));
            }
            positive("length", length)?;
            let qs = q.values();
            let roots: Vec<Roots> = qs.iter().map(|&q| flat_roots(&p, tension, q)).collect();
            let mut discrete = Vec::new();
            for &n in &vertices {
                if n < 3 {
                    return Err(Failure::bad_input(format!(
                        "--vertices must be ≥ 3, got {n}"
                    )));
                }
                let model = resting_periodic(&p, tension, length, n).map_err(Failure::bad_input)?;
                let spectrum =
                    flat_spectrum(&model, qs.iter().copied()).map_err(Failure::run_failed)?;
                discrete.push((n, spectrum.into_iter().map(|(_, r)| r).collect::<Vec<_>>()));
            }
            let title = format!(
                "flat filament: ζ = {}, β = {beta}, Λ₀ = {tension}, ρ = {}",
                p.zeta, p.density
            );
            report(
                &qs,
                &roots,
                "q",
                output,
                &title,
                "wavenumber q",
                false,
                Some(&discrete),
            )
        }
        Dispersion::Ring {
            material,
            beta,
            radius,
            m,
            vertices,
            output,
        } => {
            let p = material.parameters(beta)?;
            positive("radius", radius)?;
            let (lo, hi) = parse_modes(&m)?;
            let modes: Vec<u32> = (lo..=hi).collect();
            let roots: Vec<Roots> = modes.iter().map(|&m| ring_roots(&p, radius, m)).collect();
            let mut discrete = Vec::new();
            for &n in &vertices {
                if n < 3 {
                    return Err(Failure::bad_input(format!(
                        "--vertices must be ≥ 3, got {n}"
                    )));
                }
                let model = resting_ring(&p, radius, n).map_err(Failure::bad_input)?;
                let spectrum =
                    ring_spectrum(&model, modes.iter().copied()).map_err(Failure::run_failed)?;
                discrete.push((n, spectrum.into_iter().map(|(_, r)| r).collect::<Vec<_>>()));
            }
            let xs: Vec<f64> = modes.iter().map(|&m| f64::from(m)).collect();
            let title = format!(
                "ring r = {radius}: ζ = {}, β = {beta}, ρ = {}",
                p.zeta, p.density
            );
            report(
                &xs,
                &roots,
                "m",
                output,
                &title,
                "mode m",
                true,
                Some(&discrete),
            )
        }
        Dispersion::Peak {
            material,
            zetas,
            beta,
            tension,
            output,
        } => {
            let zetas = if zetas.is_empty() {
                vec![material.zeta]
            } else {
                zetas
            };
            let mut rows = Vec::new();
            for &z in &zetas {
                for b in beta.values() {
                    let p = MaterialArgs {
                        zeta: z,
                        ..material
                    }
                    .parameters(b)?;
                    let (q_star, _) = friction_threshold(&p);
                    let q_max = 4.0
                        * (z.abs() * (p.density / p.bending).sqrt() / p.viscosity)
                            .max(q_star)
                            .max(1.0);
                    let (q, rate) = flat_peak(&p, tension, q_max);
                    rows.push((z, b, q, rate, q_star));
                }
            }
            peak_report(&rows, output)
        }
    }
}

fn parse_modes(s: &str) -> Result<(u32, u32), Failure> {
    let bad = || {
        Failure::bad_input(format!(
            "--m expects LO:HI with whole numbers 2 ≤ LO ≤ HI, got `{s}`"
        ))
    };
    let (lo, hi) = s.split_once(':').ok_or_else(bad)?;
    let (lo, hi): (u32, u32) = (
        lo.trim().parse().map_err(|_| bad())?,
        hi.trim().parse().map_err(|_| bad())?,
    );
    if lo < 2 || hi < lo || hi > 100_000 {
        return Err(bad());
    }
    Ok((lo, hi))
}

#[allow(clippy::too_many_arguments)]
fn report(
    xs: &[f64],
    roots: &[Roots],
    key: &str,
    output: OutputArgs,
    title: &str,
    x_label: &str,
    markers: bool,
    discrete: Option<&[(usize, Vec<Roots>)]>,
) -> Result<(), Failure> {
    let discrete = discrete.unwrap_or(&[]);
    let as_key = |x: f64| {
        if key == "m" {
            json!(x as u32)
        } else {
            json!(x)
        }
    };
    if output.json {
        let entries: Vec<serde_json::Value> = xs
            .iter()
            .zip(roots)
            .enumerate()
            .map(|(k, (&x, r))| {
                let mut e = json!({ key: as_key(x), "roots": roots_json(r) });
                if !discrete.is_empty() {
                    let d: serde_json::Map<String, serde_json::Value> = discrete
                        .iter()
                        .map(|(n, rs)| (n.to_string(), roots_json(&rs[k])))
                        .collect();
                    e["discrete"] = serde_json::Value::Object(d);
                }
                e
            })
            .collect();
        println!("{}", serde_json::to_string(&entries).expect("serialisable"));
    } else if output.out.is_none() {
        let mut table = format!(
            "{key:>8}  {:>13} {:>13}  {:>13} {:>13}",
            "Re λ+", "Im λ+", "Re λ-", "Im λ-"
        );
        for (n, _) in discrete {
            let _ = write!(
                table,
                "  {:>13} {:>13}",
                format!("Re λ+ N={n}"),
                format!("Im λ+ N={n}")
            );
        }
        table.push('\n');
        let cell = |l: &num_complex::Complex64| format!("{:>13.6e} {:>13.6e}", l.re, l.im);
        for (k, (x, r)) in xs.iter().zip(roots).enumerate() {
            let cells: Vec<String> = r.iter().map(cell).collect();
            let _ = write!(table, "{x:>8.4}  {}", cells.join("  "));
            for (_, rs) in discrete {
                let _ = write!(table, "  {}", rs[k].first().map_or(String::new(), cell));
            }
            table.push('\n');
        }
        print!("{table}");
    }
    if let Some(dir) = output.out {
        prepare(&dir)?;
        let mut csv = format!("{key},re_plus,im_plus,re_minus,im_minus");
        for (n, _) in discrete {
            let _ = write!(
                csv,
                ",re_plus_n{n},im_plus_n{n},re_minus_n{n},im_minus_n{n}"
            );
        }
        csv.push('\n');
        for (k, (x, r)) in xs.iter().zip(roots).enumerate() {
            let _ = write!(csv, "{x},{}", root_cells(r));
            for (_, rs) in discrete {
                let _ = write!(csv, ",{}", root_cells(&rs[k]));
            }
            csv.push('\n');
        }
        write(&dir.join("dispersion.csv"), &csv)?;
        let mut panels = root_panels(xs, roots, markers);
        let greys = [(60, 60, 60), (120, 120, 120), (170, 170, 170)];
        for (k, (n, rs)) in discrete.iter().enumerate() {
            for (panel, imaginary) in panels.iter_mut().zip([false, true]) {
                let points = xs
                    .iter()
                    .zip(rs)
                    .map(|(&x, r)| (x, if imaginary { r[0].im } else { r[0].re }))
                    .collect();
                let label = format!("λ₊ of the discrete model, N = {n}");
                let colour = greys[k % greys.len()];
                panel.curves.push(Curve {
                    label,
                    points,
                    colour,
                    dashed: false,
                    markers: true,
                    line: true,
                    fit: true,
                });
            }
        }
        line_plot(&dir.join("dispersion.png"), title, x_label, &panels).map_err(plot_failed)?;
        eprintln!(
            "wrote {0}/dispersion.csv and {0}/dispersion.png",
            dir.display()
        );
    }
    Ok(())
}

fn peak_report(rows: &[(f64, f64, f64, f64, f64)], output: OutputArgs) -> Result<(), Failure> {
    if output.json {
        let entries: Vec<serde_json::Value> = rows
            .iter()
            .map(|&(z, b, q, rate, q_star)| json!({"zeta": z, "beta": b, "q_peak": q, "rate": rate, "q_star": q_star}))
            .collect();
        println!("{}", serde_json::to_string(&entries).expect("serialisable"));
    } else if output.out.is_none() {
        println!(
            "{:>10} {:>10} {:>12} {:>13} {:>12}",
            "zeta", "beta", "q_peak", "max Re λ+", "(3β)^1/4"
        );
        for (z, b, q, rate, q_star) in rows {
            println!("{z:>10.4} {b:>10.4} {q:>12.6} {rate:>13.6e} {q_star:>12.6}");
        }
    }
    if let Some(dir) = output.out {
        prepare(&dir)?;
        let mut csv = String::from("zeta,beta,q_peak,rate,q_star\n");
        for (z, b, q, rate, q_star) in rows {
            let _ = writeln!(csv, "{z},{b},{q:.12e},{rate:.12e},{q_star:.12e}");
        }
        write(&dir.join("peak.csv"), &csv)?;
        let mut zetas: Vec<f64> = rows.iter().map(|r| r.0).collect();
        zetas.dedup();
        let palette = [
            (40, 100, 200),
            (230, 120, 20),
            (40, 160, 60),
            (200, 40, 40),
            (140, 90, 190),
        ];
        let mut curves: Vec<Curve> = zetas
            .iter()
            .enumerate()
            .map(|(k, &z)| Curve {
                label: format!("argmax_q Re λ₊, ζ = {z}"),
                // Only where the filament is unstable.
                points: rows
                    .iter()
                    .filter(|r| r.0 == z)
                    .map(|r| (r.1, if r.3 > 0.0 { r.2 } else { f64::NAN }))
                    .collect(),
                colour: palette[k % palette.len()],
                dashed: false,
                markers: false,
                line: true,
                fit: true,
            })
            .collect();
        let threshold: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.0 == zetas[0])
            .map(|r| (r.1, r.4))
            .collect();
        curves.push(Curve {
            label: "q* = (3β/η)^{1/4}".into(),
            points: threshold,
            colour: (0, 0, 0),
            dashed: true,
            markers: false,
            line: true,
            fit: true,
        });
        let panel = Panel {
            y_label: "wavenumber of the fastest-growing mode".into(),
            curves,
        };
        line_plot(
            &dir.join("peak.png"),
            "fastest-growing wavenumber against friction",
            "friction β",
            &[panel],
        )
        .map_err(plot_failed)?;
        eprintln!("wrote {0}/peak.csv and {0}/peak.png", dir.display());
    }
    Ok(())
}

pub fn phase(args: PhaseArgs) -> Result<(), Failure> {
    positive("radius", args.radius)?;
    if args.zeta.lo < 0.0 && args.zeta.hi > 0.0 {
        // Allowed: the map is symmetric in the sign of ζ, but say what it means.
        eprintln!("note: ζ and −ζ have the same most unstable mode (opposite travel direction)");
    }
    if args.beta.lo < 0.0 {
        return Err(Failure::bad_input(format!(
            "--beta must be ≥ 0, got {}",
            args.beta.lo
        )));
    }
    let p = MaterialArgs {
        zeta: 0.0,
        passive: args.passive,
    }
    .parameters(0.0)?;
    if p.density == 0.0 {
        return Err(Failure::bad_input(
            "--density must be > 0 for the ring phase map (the inertial instability)",
        ));
    }
    let map = phase_map(&p, args.radius, args.zeta, args.beta);
    let categories: Vec<(f64, f64, u32)> = map
        .iter()
        .map(|&(z, b, m)| (z, b, m.saturating_sub(1)))
        .collect();
    prepare(&args.out)?;
    let mut csv = String::from("zeta,beta,mode\n");
    for (z, b, m) in &map {
        let _ = writeln!(csv, "{z},{b},{m}");
    }
    write(&args.out.join("phase.csv"), &csv)?;
    category_map(
        &args.out.join("phase.png"),
        &format!("most unstable ring mode, r = {}", args.radius),
        "nonreciprocity ζ",
        "friction β",
        &categories,
        |k| {
            if k == 0 {
                "stable".into()
            } else {
                format!("m = {}", k + 1)
            }
        },
    )
    .map_err(plot_failed)?;
    eprintln!("wrote {0}/phase.csv and {0}/phase.png", args.out.display());
    Ok(())
}
