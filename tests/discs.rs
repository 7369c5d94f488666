//! Disc obstacles (`[[obstacle]] shape = "disc"`): a barrier on the filament's segments.
//!
//! * A rope drawn over a disc with Coulomb friction μ (one end loaded by T_in, the other
//!   pulled at a steady speed) carries T_out = T_in e^{μθ} off it — the capstan equation —
//!   for three μθ, inertial and overdamped; the tensions are the frames' own edge
//!   tensions, the wrap angle θ the angle between the rope's straight parts.
//! * A ring dropped into the cradle of two discs comes to rest in it: no segment ever
//!   reaches a disc (checked from the recorded shapes by the test's own distances), the
//!   ring stops, and at rest the discs carry its weight.
//! * A coarse ring falling hard onto a disc smaller than its edges is stopped by the
//!   segment between two vertices, checked at every step.
//! * Discs without a center or radius, with a wall's keys, on a periodic filament, or with
//!   the filament starting inside are refused by key.

mod common;

use common::{Landing, assert_refused, land, segment_distance};
use oddrod::Vec2;
use oddrod::constraints::Motion;
use oddrod::forces::{Disc, Force, Obstacle, Obstacles};
use oddrod::output::Recorder;
use oddrod::scenario::{RunStatus, Scenario, Simulation};

/// The smallest gap between the segments of a filament (`closed`: a ring) and a disc.
fn smallest_gap(x: &[Vec2], closed: bool, center: Vec2, radius: f64) -> f64 {
    let n = x.len();
    let edges = if closed { n } else { n - 1 };
    (0..edges)
        .map(|j| segment_distance(center, x[j], x[(j + 1) % n]) - radius)
        .fold(f64::INFINITY, f64::min)
}

fn run(text: &str, keep_frames: bool) -> (Simulation, Recorder) {
    let mut sim = Simulation::new(Scenario::parse(text, &[]).unwrap()).unwrap();
    let mut recorder = Recorder::new(keep_frames);
    assert_eq!(sim.run(&mut recorder, |_| {}), RunStatus::Completed);
    (sim, recorder)
}

/// The capstan: a bending-free rope (ρ = 1) hangs over a disc of radius 0.5 with its
/// straight parts vertical; its first end carries a load T_in = 1 and its last end is
/// pulled down at 0.02, so the rope slides over the disc, far faster than the slip
/// velocity 10⁻³. Drag across the rope (β_n = 100) damps the barrier's normal vibration;
/// drag along it (β_t = 0.01) adds β_t v R (e^{μθ} − 1)/μ to the tension off the disc,
/// 2.7·10⁻⁴ of it at μ = 0.1. Inertial (ρ = 1), and overdamped (ρ = 0), without the
/// centripetal ρv² that lowers the ratio by 1.1–2.7·10⁻⁴.
#[test]
fn a_rope_over_a_disc_holds_the_capstan_ratio() {
    let (radius, h, drop) = (0.5f64, 0.02f64, 1.5f64);
    // The rope starts where the barrier carries a tension of about 1: 0.985 h out.
    let r = radius + 0.985 * h;
    let mut points = vec![format!("[{}, {}]", -r, -drop)];
    for k in 0..=64 {
        let a = std::f64::consts::PI * (1.0 - f64::from(k) / 64.0);
        points.push(format!("[{}, {}]", r * a.cos(), r * a.sin()));
    }
    points.push(format!("[{r}, {}]", -drop));
    println!("ρ  μ     μθ      T_in     T_out    T_out/T_in  e^μθ       relative");
    for (density, mu) in [1.0f64, 0.0]
        .into_iter()
        .flat_map(|d| [(d, 0.1f64), (d, 0.2), (d, 0.35)])
    {
        let (sim, recorder) = run(
            &format!(
                "[filament]\nshape = \"points\"\npoints = [{}]\nvertices = 200\n\
                 [material]\nbending = 0\nviscosity = 0\ndensity = {density}\n\
                 [environment]\nfriction = {{ tangential = 0.01, normal = 100 }}\n\
                 contact = {{ thickness = {h}, stiffness = 100 }}\n\
                 [[obstacle]]\nshape = \"disc\"\ncenter = [0, 0]\nradius = {radius}\nfriction = {mu}\n\
                 [boundary]\nstart = {{ force = [0, -1] }}\n\
                 end = {{ condition = \"pinned\", velocity = [0, -0.02] }}\n\
                 [time]\ndt = 0.01\nduration = 10\noutput_interval = 10\n",
                points.join(", ")
            ),
            true,
        );
        let frames = &recorder.frames;
        let last = frames.t.len() - 1;
        let x: Vec<Vec2> = frames.x[last]
            .iter()
            .zip(&frames.y[last])
            .map(|(&x, &y)| Vec2::new(x, y))
            .collect();
        let tension = &frames.tension[last];
        // The segments touching the disc (within the thickness), and the edges either side.
        let touching: Vec<usize> = (0..x.len() - 1)
            .filter(|&j| segment_distance(Vec2::zeros(), x[j], x[j + 1]) - radius < h)
            .collect();
        let (first, last) = (touching[0] - 1, touching[touching.len() - 1] + 1);
        assert!(
            touching.len() == last - first - 1,
            "the contact is not one stretch"
        );
        let (on, off) = (x[first + 1] - x[first], x[last + 1] - x[last]);
        let theta = on.perp(&off).atan2(on.dot(&off)).abs();
        let (t_in, t_out) = (tension[first], tension[last]);
        let capstan = (mu * theta).exp();
        let relative = t_out / t_in / capstan - 1.0;
        println!(
            "{density}  {mu:.2}  {:.4}  {t_in:.5}  {t_out:.5}  {:.5}     {capstan:.5}    {relative:+.1e}",
            mu * theta,
            t_out / t_in
        );
        assert!((theta - std::f64::consts::PI).abs() < 2e-3, "wrap {theta}");
        assert!(relative.abs() < 2e-3, "capstan ratio off by {relative:e}");
        // The pulled end slides at its speed; nothing went through the disc.
        let slide = sim.model.rod.velocities[0].y;
        assert!((slide - 0.02).abs() < 1e-6, "sliding at {slide}");
        assert!(smallest_gap(&x, false, Vec2::zeros(), radius) > 0.0);
    }
}

/// The filament thickness of the disc scenes.
const THICKNESS: f64 = 0.05;

fn cradle(g: f64, dt: f64, vertices: usize, discs: &[(f64, f64, f64)], duration: f64) -> String {
    let discs: String = discs
        .iter()
        .map(|(x, y, r)| {
            format!("[[obstacle]]\nshape = \"disc\"\ncenter = [{x}, {y}]\nradius = {r}\n")
        })
        .collect();
    format!(
        "[filament]\nshape = \"ring\"\nradius = 0.5\nvertices = {vertices}\n\
         [environment]\nfield = [0.0, {}]\nfriction = 0.5\ncontact = {{ thickness = {THICKNESS} }}\n\
         {discs}\
         [time]\ndt = {dt}\nduration = {duration}\noutput_interval = 0.05\n[output]\nframes = false\n",
        -g
    )
}

#[test]
fn a_ring_dropped_into_a_cradle_of_two_discs_comes_to_rest_in_it() {
    let (g, discs) = (5.0, [(-0.6, -0.9, 0.3), (0.6, -0.9, 0.3)]);
    let (sim, recorder) = run(&cradle(g, 1e-3, 64, &discs, 30.0), true);
    let frames = &recorder.frames;
    let mut closest = f64::INFINITY;
    for k in 0..frames.t.len() {
        let x: Vec<Vec2> = frames.x[k]
            .iter()
            .zip(&frames.y[k])
            .map(|(&x, &y)| Vec2::new(x, y))
            .collect();
        for &(cx, cy, r) in &discs {
            closest = closest.min(smallest_gap(&x, true, Vec2::new(cx, cy), r));
        }
    }
    let rod = &sim.model.rod;
    let kinetic = rod.kinetic_energy();
    let obstacles = Obstacles {
        obstacles: discs
            .iter()
            .map(|&(x, y, radius)| {
                Obstacle::Disc(Disc {
                    center: Vec2::new(x, y),
                    radius,
                    motion: Motion::STILL,
                })
            })
            .collect(),
        thickness: THICKNESS,
        stiffness: 1.0 / THICKNESS.powi(3),
    };
    let geometry = sim.model.geometry();
    let state = sim.model.state(&geometry);
    let mut force = vec![Vec2::zeros(); rod.positions.len()];
    obstacles.add_force(&state, &mut force);
    let carried: Vec2 = force.iter().sum();
    let weight = rod.rest.length() * g;
    let centroid: Vec2 = rod.positions.iter().sum::<Vec2>() / rod.positions.len() as f64;
    println!(
        "closest approach {closest:.4} over the run; at rest at ({:.2e}, {:.4}), kinetic energy \
         {kinetic:.1e}; the discs carry ({:.2e}, {:.6}) of the weight {weight:.6}",
        centroid.x, centroid.y, carried.x, carried.y
    );
    assert!(closest > 0.0, "a segment reached a disc");
    assert!(centroid.y < -0.2, "it did not fall into the cradle");
    assert!(kinetic < 1e-12, "not at rest: kinetic energy {kinetic:e}");
    assert!((carried.y / weight - 1.0).abs() < 1e-6 && carried.x.abs() < 1e-9 * weight);
    assert!(sim.stats.max_edge_error < 1e-12);
}

/// A 16-gon of radius 0.5 (edges 0.195 long) falls at g = 400 (dt = 0.01, so 0.14 a step
/// at impact) onto a disc of radius 0.02 under the middle of an edge: a barrier on the
/// vertices alone would let that edge through.
#[test]
fn a_coarse_ring_is_stopped_by_its_segment_on_a_small_disc() {
    let angle = -std::f64::consts::FRAC_PI_2 - std::f64::consts::PI / 16.0;
    // The middle of edge 11 (from angle 11π/8 to 3π/2), 0.3 above the disc.
    let middle = Vec2::new(angle.cos(), angle.sin()) * (0.5 * (std::f64::consts::PI / 16.0).cos());
    let center = middle - Vec2::new(0.0, 0.3);
    let radius = 0.02;
    let scenario = Scenario::parse(
        &cradle(400.0, 0.01, 16, &[(center.x, center.y, radius)], 3.0),
        &[],
    )
    .unwrap();
    let mut model = oddrod::scenario::build(&scenario).unwrap();
    let Landing {
        steps,
        closest,
        touch,
    } = land(
        &mut model,
        THICKNESS,
        |x| smallest_gap(x, true, center, radius),
        |x| {
            x.iter()
                .map(|&p| (p - center).norm() - radius)
                .fold(f64::INFINITY, f64::min)
        },
    );
    let (touch, gap, vertices) = touch.expect("it must land on the disc");
    println!(
        "{steps} steps, closest approach of a segment {closest:.3e}; at step {touch} a segment \
         came within {gap:.3e} and the vertices were {vertices:.3e} from the disc"
    );
    assert!(steps > 50, "it must at least land");
    assert!(closest > 0.0, "a segment crossed the disc: {closest:e}");
    // The disc met a segment between its vertices, beyond the thickness of either: a
    // barrier on the vertices could not have acted.
    assert!(vertices > THICKNESS, "{vertices} vs {gap}");
}

#[test]
fn bad_discs_are_refused_by_key() {
    let good = cradle(5.0, 1e-3, 64, &[(0.0, -1.0, 0.3)], 1.0);
    let cases = [
        (
            good.replace("radius = 0.3", "radius = 0.0"),
            "obstacle[0].radius",
        ),
        (
            good.replace("center = [0, -1]\n", ""),
            "obstacle[0].center: a disc needs it",
        ),
        (
            good.replace("radius = 0.3\n", ""),
            "obstacle[0].radius: a disc needs it",
        ),
        (
            good.replace("radius = 0.3\n", "radius = 0.3\nnormal = [0, 1]\n"),
            "obstacle[0].normal: a disc has none",
        ),
        (
            good.replace("radius = 0.3", "radius = 0.6"),
            "obstacle[0]: the filament starts inside it (segment",
        ),
        (
            good.replace(
                "shape = \"ring\"\nradius = 0.5\nvertices = 64",
                "shape = \"periodic\"\nlength = 2.0\nvertices = 64",
            ),
            "obstacle[0].shape: a disc would meet one period",
        ),
    ];
    for (text, mentions) in &cases {
        assert_ne!(text, &good, "{mentions}: the case changed nothing");
    }
    assert_refused(&cases);
}
