//! Contact that cannot tunnel. The barrier alone is evaluated at the step's midpoint, so
//! a fast enough approach could carry opposite walls past each other within one step.
//! Every motion of a contact model is therefore checked continuously: the predicted start
//! of each step and every Newton correction are cut short at the first time a vertex
//! could come within a tenth of its distance to a segment (additive CCD), and a step that
//! cannot converge so is halved, or fails naming the pair.
//!
//! Random rings collapsing under pressures from χ = 10 to 10⁴, some of them active, at
//! time steps up to 0.05: checked with a brute-force segment-intersection test written
//! here (not the crate's), no state the integrator evaluates forces at — the midpoint of
//! every Newton iterate, and the end of every iterate of an unsplit step — and no state
//! after a step crosses itself. Runs either complete or fail with the pair they could
//! not keep apart.

mod common;

use std::sync::{Arc, Mutex};

use common::*;
use oddrod::Vec2;
use oddrod::forces::{Force, ForceKind, JacobianBlocks, JacobianScale, RodState};
use oddrod::integrator::StepError;

/// Whether segments `[a, b]` and `[c, d]` cross (proper intersection or touching).
fn segments_cross(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let orient = |p: Vec2, q: Vec2, r: Vec2| (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x);
    let (o1, o2) = (orient(a, b, c), orient(a, b, d));
    let (o3, o4) = (orient(c, d, a), orient(c, d, b));
    let straddles = |u: f64, v: f64| (u <= 0.0 && v >= 0.0) || (u >= 0.0 && v <= 0.0);
    let boxes_overlap = a.x.min(b.x) <= c.x.max(d.x)
        && c.x.min(d.x) <= a.x.max(b.x)
        && a.y.min(b.y) <= c.y.max(d.y)
        && c.y.min(d.y) <= a.y.max(b.y);
    boxes_overlap && straddles(o1, o2) && straddles(o3, o4)
}

/// The first pair of non-adjacent edges of a closed polygon that cross, by brute force.
fn crossing(x: &[Vec2]) -> Option<(usize, usize)> {
    let n = x.len();
    for i in 0..n {
        for j in i + 2..n {
            if (j + 1) % n == i {
                continue;
            }
            if segments_cross(x[i], x[(i + 1) % n], x[j], x[(j + 1) % n]) {
                return Some((i, j));
            }
        }
    }
    None
}

/// The smallest distance from a vertex to a segment it is not an end of or next to.
fn closest_approach(x: &[Vec2]) -> f64 {
    let n = x.len();
    let mut closest = f64::INFINITY;
    for v in 0..n {
        for j in 0..n {
            let near = (v + n - j) % n <= 1 || (j + 1) % n == v || (j + 2) % n == v;
            if !near {
                closest = closest.min(oddrod::ddg::point_segment_distance(
                    x[v],
                    x[j],
                    x[(j + 1) % n],
                ));
            }
        }
    }
    closest
}

/// The positions and velocities of the states a force was evaluated at.
type States = Arc<Mutex<Vec<(Vec<Vec2>, Vec<Vec2>)>>>;

/// A zero force that records the states it is evaluated at.
struct Recorder(States);

impl std::fmt::Debug for Recorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Recorder")
    }
}

impl Force for Recorder {
    fn name(&self) -> &'static str {
        "recorder"
    }
    fn kind(&self) -> ForceKind {
        ForceKind::Active
    }
    fn add_force(&self, state: &RodState<'_>, _: &mut [Vec2]) {
        self.0
            .lock()
            .unwrap()
            .push((state.positions.to_vec(), state.velocities.to_vec()));
    }
    fn add_jacobian(&self, _: &RodState<'_>, _: JacobianScale, _: &mut JacobianBlocks) {}
}

/// xorshift64*: the cases' random numbers, reproducible.
struct Random(u64);

impl Random {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

#[test]
fn random_fast_collapses_never_cross() {
    let cases = 36;
    let mut random = Random(0x5eed_c0de_1234_5678);
    let (mut completed, mut states, mut worst) = (0, 0usize, f64::INFINITY);
    for case in 0..cases {
        let vertices = random.uniform(32.0, 80.0) as usize;
        let chi = 10f64.powf(random.uniform(1.0, 4.0));
        let target = random.uniform(0.03, 0.4) * std::f64::consts::PI;
        let thickness = random.uniform(0.02, 0.1);
        let zeta = if case % 3 == 0 {
            random.uniform(0.0, 4.0)
        } else {
            0.0
        };
        // The collapse takes about 2/√(χ/10); dt from 10⁻³ to 0.05, for at least 20 steps.
        let dt = 10f64.powf(random.uniform(-3.0, -1.3));
        let duration = (2.0 / (chi / 10.0).sqrt()).max(20.0 * dt);
        let modes = format!(
            "{{ mode = 2, amplitude = {} }}, {{ mode = 3, amplitude = {}, phase = {} }}",
            random.uniform(0.0, 0.2),
            random.uniform(0.0, 0.1),
            random.uniform(0.0, 6.0)
        );
        let mut model = model_from(&format!(
            "[filament]\nshape = \"ring\"\nradius = 1.0\nvertices = {vertices}\n\
             perturbation = [{modes}]\n[material]\nzeta = {zeta}\n\
             [environment]\npressure = {{ chi = {chi}, target_area = {target} }}\n\
             contact = {{ thickness = {thickness} }}\n\
             [time]\ndt = {dt}\nduration = {duration}\noutput_interval = {duration}\n"
        ));
        let evaluated = Arc::new(Mutex::new(Vec::new()));
        model.forces.push(Box::new(Recorder(evaluated.clone())));
        let mut integrator = integrator_for(&model);
        let steps = (duration / dt).round() as usize;
        let mut outcome = "completed";
        for step in 0..steps {
            evaluated.lock().unwrap().clear();
            let result = integrator.step(&mut model, dt);
            let context = format!(
                "case {case} (N = {vertices}, χ = {chi:.0}, A0 = {target:.2}, h = {thickness:.3}, \
                 ζ = {zeta:.2}, dt = {dt:.2e}), step {step}"
            );
            for (mid, velocity) in evaluated.lock().unwrap().iter() {
                assert_eq!(
                    crossing(mid),
                    None,
                    "{context}: an iterate's midpoint crosses"
                );
                if matches!(result, Ok(info) if info.substeps == 1) {
                    let end: Vec<Vec2> = mid
                        .iter()
                        .zip(velocity)
                        .map(|(x, v)| x + v * (0.5 * dt))
                        .collect();
                    assert_eq!(crossing(&end), None, "{context}: an iterate's end crosses");
                }
                states += 1;
            }
            match result {
                Ok(_) => {}
                Err(e @ (StepError::ContactUnresolved { .. } | StepError::NotConverged { .. })) => {
                    outcome = "failed";
                    println!("  {e}");
                    break;
                }
                Err(e) => panic!("{context}: {e}"),
            }
            let x = &model.rod.positions;
            assert_eq!(crossing(x), None, "{context}: the step's end crosses");
            worst = worst.min(closest_approach(x) / thickness);
        }
        if outcome == "completed" {
            completed += 1;
        }
        println!(
            "case {case}: N = {vertices}, χ = {chi:.0}, h = {thickness:.3}, ζ = {zeta:.2}, \
             dt = {dt:.2e}: {outcome} at t = {:.3}",
            model.rod.time
        );
    }
    println!(
        "{completed} of {cases} cases completed; {states} evaluated states crossing-free; \
         closest approach {worst:.3e} of the thickness"
    );
    assert!(
        completed >= cases / 2,
        "only {completed} of {cases} completed"
    );
}

/// The collapse of `examples/ring_collapse_contact.toml` at ten times its pressure
/// (χ = 100, dt = 0.002): with the barrier alone, 126 of the first 201 frames crossed
/// (opposite walls jumped past each other within one step) and the area went negative.
#[test]
fn the_example_ring_collapsing_ten_times_faster_does_not_cross() {
    let mut model = model_from(include_str!("../examples/ring_collapse_contact.toml"));
    assert!(model.set_parameter("chi", 100.0));
    let mut integrator = integrator_for(&model);
    let mut smallest_area = f64::INFINITY;
    for step in 0..200 {
        integrator.step(&mut model, 2e-3).expect("step");
        let x = &model.rod.positions;
        assert_eq!(crossing(x), None, "step {step}");
        smallest_area = smallest_area.min(oddrod::ddg::area(x));
    }
    println!("smallest area {smallest_area:.3}");
    assert!(smallest_area > 0.1, "{smallest_area}");
}
