//! Self-contact (parry2d broad phase, barrier potential between segments).
//!
//! * On hairpins whose arms are closer than the thickness, the contact force is exactly
//!   the negative gradient of the contact energy (finite differences), and has zero net
//!   force and torque (proptest).
//! * Segments that are near neighbours along the filament never interact.

mod common;

use common::*;
use oddrod::Vec2;
use oddrod::ddg::{Polyline, cross};
use oddrod::forces::{Force, RodState, SelfContact};
use oddrod::rod::RestShape;
use proptest::prelude::*;

/// An open hairpin: two parallel arms `gap` apart joined by a half circle, jittered.
fn hairpin() -> impl Strategy<Value = (Vec<Vec2>, f64)> {
    (
        0.02f64..0.06,
        proptest::collection::vec((-0.004f64..0.004, -0.004f64..0.004), 60),
        -1.0f64..1.0,
    )
        .prop_map(|(gap, jitter, tilt)| {
            let ds = 0.02;
            let mut pts = Vec::new();
            for k in 0..25 {
                pts.push(Vec2::new(-(25 - k) as f64 * ds, 0.0));
            }
            let r = 0.5 * gap;
            let turns = 10;
            for k in 0..=turns {
                let a = std::f64::consts::PI * k as f64 / turns as f64;
                pts.push(Vec2::new(r * a.sin(), r - r * a.cos()));
            }
            for k in 1..25 {
                pts.push(Vec2::new(-(k as f64) * ds, gap));
            }
            let (s, c) = tilt.sin_cos();
            let pts: Vec<Vec2> = pts
                .iter()
                .zip(jitter.iter().cycle())
                .map(|(p, (a, b))| {
                    let q = p + Vec2::new(*a, *b) * 0.5;
                    Vec2::new(c * q.x - s * q.y, s * q.x + c * q.y)
                })
                .collect();
            (pts, gap)
        })
}

fn energy(c: &SelfContact, rest: &RestShape, x: &[Vec2]) -> f64 {
    let mut g = rest.geometry();
    g.update(x, &rest.voronoi);
    let v = vec![Vec2::zeros(); x.len()];
    c.energy(&RodState {
        rest,
        positions: x,
        velocities: &v,
        geometry: &g,
        time: 0.0,
    })
    .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn contact_force_is_minus_the_energy_gradient_and_free_of_net_force((x, gap) in hairpin()) {
        let polyline = Polyline::open(x.len());
        let rest = RestShape::from_points(polyline, &x);
        let contact = SelfContact::new(1.5 * gap + 0.01, 50.0);
        let pairs = contact.contacts(polyline, &x, &rest.edge_lengths);
        prop_assert!(!pairs.is_empty(), "the hairpin's arms must be in contact");
        let v = vec![Vec2::zeros(); x.len()];
        let f = force_at(&contact, &rest, &x, &v);
        let eps = 1e-7;
        let scale = f.iter().fold(0.0f64, |m, v| m.max(v.amax()));
        for i in 0..x.len() {
            for d in 0..2 {
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[i][d] += eps;
                xm[i][d] -= eps;
                let fresh = || SelfContact::new(contact.thickness, contact.stiffness);
                let fd = -(energy(&fresh(), &rest, &xp) - energy(&fresh(), &rest, &xm)) / (2.0 * eps);
                prop_assert!((fd - f[i][d]).abs() <= 1e-5 * scale, "vertex {i}: {fd} vs {}", f[i][d]);
            }
        }
        let total: Vec2 = f.iter().sum();
        let torque: f64 = x.iter().zip(&f).map(|(p, q)| cross(*p, *q)).sum();
        prop_assert!(total.norm() <= 1e-12 * scale * x.len() as f64);
        prop_assert!(torque.abs() <= 1e-12 * scale * x.len() as f64);
    }
}

#[test]
fn neighbours_along_the_filament_do_not_touch() {
    // A tightly coiled ring: every vertex is within the thickness of its neighbours, but
    // none of the segments is close to a non-neighbour.
    let n = 64;
    let x = oddrod::shapes::ring(0.2, n, &[]);
    let polyline = Polyline::ring(n);
    let rest = RestShape::from_points(polyline, &x);
    let contact = SelfContact::new(0.05, 1.0);
    assert!(
        contact
            .contacts(polyline, &x, &rest.edge_lengths)
            .is_empty()
    );
    // Squash it: opposite sides come within the thickness.
    let squashed: Vec<Vec2> = x.iter().map(|p| Vec2::new(p.x, 0.1 * p.y)).collect();
    assert!(
        !contact
            .contacts(polyline, &squashed, &rest.edge_lengths)
            .is_empty()
    );
}

const COLLAPSE: &str = "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 64\nperturbation = [{ mode = 2, amplitude = 1e-2 }]\n\
    [environment]\npressure = { chi = 10.0, target_area = 0.15707963267948966 }\ncontact = { thickness = 0.05 }\n\
    [time]\ndt = 2e-3\nduration = 30.0\noutput_interval = 0.1\n";

fn run(text: &str) -> (oddrod::scenario::Simulation, oddrod::output::Recorder) {
    let mut sim =
        oddrod::scenario::Simulation::new(oddrod::scenario::Scenario::parse(text, &[]).unwrap())
            .unwrap();
    let mut rec = oddrod::output::Recorder::new(false);
    assert_eq!(
        sim.run(&mut rec, |_| {}),
        oddrod::scenario::RunStatus::Completed
    );
    (sim, rec)
}

/// A ring whose pressure wants 5% of the circle's area collapses onto itself; contact
/// holds its walls apart at every output frame, and its length is conserved.
#[test]
fn collapsing_ring_never_crosses_itself() {
    let (sim, rec) = run(COLLAPSE);
    let crossings = rec.series.column("self_intersecting").unwrap();
    let area = rec.series.column("area").unwrap();
    println!(
        "final area {:.4} (target {:.4}); frames checked {}",
        area[area.len() - 1],
        0.05 * std::f64::consts::PI,
        crossings.len()
    );
    assert!(
        crossings.iter().all(|&c| c == 0.0),
        "the ring crossed itself"
    );
    assert!(
        area[area.len() - 1] < 0.2 * std::f64::consts::PI,
        "the ring must have collapsed"
    );
    assert!(sim.stats.max_edge_error <= 1e-12);
    assert!((sim.model.rod.length() / sim.initial.length - 1.0).abs() <= 1e-12);
}

/// Conservative limit with contact (η = β = ζ = 0): the collapsing ring bounces off
/// itself. The energy error stays bounded (below 0.5%; after the first collisions it
/// does not grow beyond a factor two by the end) and is a discretisation error: halving
/// dt shrinks it about fourfold.
#[test]
fn contact_keeps_energy_bounded_in_the_conservative_limit() {
    let text = "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = 64\nperturbation = [{ mode = 2, amplitude = 0.05 }]\n\
        [material]\nviscosity = 0.0\n[environment]\npressure = { chi = 3.0, target_area = 0.3 }\n\
        contact = { thickness = 0.1, stiffness = 200.0 }\n[time]\ndt = 1e-3\nduration = 20.0\noutput_interval = 0.05\n";
    let bands = |dt: &str| {
        let (_, rec) = run(&text.replace("dt = 1e-3", &format!("dt = {dt}")));
        let e = rec.series.column("energy").unwrap();
        let (n, e0) = (e.len(), e[0]);
        let band = |s: &[f64]| s.iter().fold(0.0f64, |m, x| m.max((x - e0).abs())) / e0;
        (band(&e[n / 4..n / 2]), band(&e[3 * n / 4..]), band(&e))
    };
    let (_, _, coarse) = bands("1e-3");
    let (second, last, fine) = bands("5e-4");
    println!(
        "relative |ΔE| over t ≤ 20: {coarse:.2e} at dt = 1e-3, {fine:.2e} at dt = 5e-4 (second quarter {second:.2e}, last {last:.2e})"
    );
    assert!(coarse < 5e-3, "energy error too large");
    assert!(
        coarse / fine > 3.0,
        "the energy error must be a second-order discretisation error"
    );
    assert!(last < 2.0 * second, "energy error grows");
}
