//! Polygon obstacles (`[[obstacle]] shape = "polygon"`): filament vertices against the
//! sides, the corners against the filament's segments.
//!
//! * A ring dropped into the V-shaped groove of a block (a non-convex polygon) comes to
//!   rest in it, the block carrying its weight; no recorded shape crosses or touches the
//!   block, by the test's own segment-intersection test and distances.
//! * A coarse ring falling hard onto the apex of a spike is stopped by the segment between
//!   two vertices, checked at every step.
//! * Polygons with too few corners, a repeated corner, a boundary crossing itself, no
//!   area, a disc's keys, beside a periodic filament, or with the filament starting inside
//!   or cutting a corner are refused by key.

mod common;

use common::{Landing, assert_refused, land, segment_distance};
use oddrod::Vec2;
use oddrod::constraints::Motion;
use oddrod::forces::{Force, Obstacle, Obstacles, Polygon};
use oddrod::output::Recorder;
use oddrod::scenario::{RunStatus, Scenario, Simulation};

/// The filament thickness of the scenes.
const THICKNESS: f64 = 0.05;

/// Whether the segments `[a, b]` and `[c, d]` cross or touch (computed here).
fn cross(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let side = |p: Vec2, q: Vec2, r: Vec2| (q - p).perp(&(r - p));
    let (d1, d2, d3, d4) = (side(c, d, a), side(c, d, b), side(a, b, c), side(a, b, d));
    d1 * d2 <= 0.0 && d3 * d4 <= 0.0
}

/// The smallest gap between a ring's segments and a polygon's boundary (vertex–side and
/// corner–segment distances), or 0 if a segment crosses a side.
fn smallest_gap(x: &[Vec2], corners: &[Vec2]) -> f64 {
    let (n, m) = (x.len(), corners.len());
    let mut gap = f64::INFINITY;
    for j in 0..n {
        let (a, b) = (x[j], x[(j + 1) % n]);
        for k in 0..m {
            let (c, d) = (corners[k], corners[(k + 1) % m]);
            if cross(a, b, c, d) {
                return 0.0;
            }
            gap = gap
                .min(segment_distance(a, c, d))
                .min(segment_distance(c, a, b));
        }
    }
    gap
}

fn points(corners: &[Vec2]) -> String {
    let list: Vec<String> = corners
        .iter()
        .map(|c| format!("[{}, {}]", c.x, c.y))
        .collect();
    list.join(", ")
}

fn scene(g: f64, dt: f64, ring: (f64, usize), corners: &[Vec2], duration: f64) -> String {
    format!(
        "[filament]\nshape = \"ring\"\nradius = {}\nvertices = {}\n\
         [environment]\nfield = [0.0, {}]\nfriction = 0.5\ncontact = {{ thickness = {THICKNESS} }}\n\
         [[obstacle]]\nshape = \"polygon\"\npoints = [{}]\n\
         [time]\ndt = {dt}\nduration = {duration}\noutput_interval = 0.05\n[output]\nframes = false\n",
        ring.0,
        ring.1,
        -g,
        points(corners)
    )
}

/// A block with a V-shaped groove in its top, the groove's walls at 45°.
fn grooved_block() -> Vec<Vec2> {
    [
        (-1.0, -1.6),
        (1.0, -1.6),
        (1.0, -0.6),
        (0.0, -1.4),
        (-1.0, -0.6),
    ]
    .iter()
    .map(|&(x, y)| Vec2::new(x, y))
    .collect()
}

#[test]
fn a_ring_dropped_into_a_groove_comes_to_rest_in_it() {
    let (g, block) = (5.0, grooved_block());
    // 63 vertices: a 64-gon dropped upright sits first on both walls alike, which its
    // corners make a little higher than resting one turn of theirs over, and rolls there
    // only at t ≈ 45 (measured).
    let text = scene(g, 1e-3, (0.5, 63), &block, 30.0);
    let mut sim = Simulation::new(Scenario::parse(&text, &[]).unwrap()).unwrap();
    let mut recorder = Recorder::new(true);
    assert_eq!(sim.run(&mut recorder, |_| {}), RunStatus::Completed);
    let frames = &recorder.frames;
    let closest = (0..frames.t.len())
        .map(|k| {
            let x: Vec<Vec2> = frames.x[k]
                .iter()
                .zip(&frames.y[k])
                .map(|(&x, &y)| Vec2::new(x, y))
                .collect();
            smallest_gap(&x, &block)
        })
        .fold(f64::INFINITY, f64::min);
    let rod = &sim.model.rod;
    let kinetic = rod.kinetic_energy();
    let obstacles = Obstacles {
        obstacles: vec![Obstacle::Polygon(Polygon {
            corners: block.clone(),
            motion: Motion::STILL,
        })],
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
        "closest approach {closest:.4} over the run; at rest at ({:.2e}, {:.4}), kinetic \
         energy {kinetic:.1e}; the block carries ({:.2e}, {:.6}) of the weight {weight:.6}",
        centroid.x, centroid.y, carried.x, carried.y
    );
    assert!(closest > 0.0, "the ring reached the block");
    // Resting on both walls of the groove: its center about √2 r above the groove's
    // bottom (r = 0.5, a little more for the thickness and the squashing).
    assert!(
        centroid.y > -1.4 + 0.6 && centroid.y < -1.4 + 0.8,
        "{centroid:?}"
    );
    assert!(kinetic < 1e-12, "not at rest: kinetic energy {kinetic:e}");
    assert!((carried.y / weight - 1.0).abs() < 1e-6 && carried.x.abs() < 1e-9 * weight);
    assert!(sim.stats.max_edge_error < 1e-12);
}

/// A 16-gon of radius 0.5 (edges 0.195 long) falls at g = 400 (0.14 a step at impact)
/// onto the apex of a spike under the middle of an edge: a barrier on the vertices alone
/// would let that edge through.
#[test]
fn a_coarse_ring_is_stopped_by_its_segment_on_a_spike() {
    let angle = -std::f64::consts::FRAC_PI_2 - std::f64::consts::PI / 16.0;
    let middle = Vec2::new(angle.cos(), angle.sin()) * (0.5 * (std::f64::consts::PI / 16.0).cos());
    let apex = middle - Vec2::new(0.0, 0.3);
    let spike = vec![
        apex + Vec2::new(-0.05, -1.0),
        apex + Vec2::new(0.05, -1.0),
        apex,
    ];
    let scenario = Scenario::parse(&scene(400.0, 0.01, (0.5, 16), &spike, 3.0), &[]).unwrap();
    let mut model = oddrod::scenario::build(&scenario).unwrap();
    let Landing {
        steps,
        closest,
        touch,
    } = land(
        &mut model,
        THICKNESS,
        |x| smallest_gap(x, &spike),
        |x| {
            x.iter()
                .map(|&p| (p - apex).norm())
                .fold(f64::INFINITY, f64::min)
        },
    );
    let (touch, gap, vertices) = touch.expect("it must land on the spike");
    println!(
        "{steps} steps, closest approach {closest:.3e}; at step {touch} a segment came within \
         {gap:.3e} of the spike, its vertices {vertices:.3e} from the apex"
    );
    assert!(steps > 50, "it must at least land");
    assert!(closest > 0.0, "the ring crossed the spike: {closest:e}");
    assert!(vertices > THICKNESS, "{vertices} vs {gap}");
}

#[test]
fn bad_polygons_are_refused_by_key() {
    let good = scene(5.0, 1e-3, (0.5, 64), &grooved_block(), 1.0);
    let groove = points(&grooved_block());
    let cases = [
        (
            good.replace(&groove, "[0, -1], [1, -1]"),
            "obstacle[0].points: a polygon needs at least three corners, not 2",
        ),
        (
            good.replace(&groove, "[0, -1], [1, -1], [1, -1], [0, -2]"),
            "obstacle[0].points: corners 1 and 2 are the same point",
        ),
        (
            good.replace(&groove, "[0, -1], [1, -2], [1, -1], [0, -2]"),
            "obstacle[0].points: the polygon's boundary crosses itself",
        ),
        (
            good.replace(&groove, "[0, -1], [1, -1], [2, -1]"),
            "obstacle[0].points: the polygon encloses no area",
        ),
        (
            good.replace(&groove, "[0, -1], [1, -1], [nan, -2]"),
            "obstacle[0].points[2][0]",
        ),
        (
            good.replace("points = [", "radius = 1.0\npoints = ["),
            "obstacle[0].radius: a polygon has none",
        ),
        (
            good.replace(&format!("points = [{groove}]\n"), ""),
            "obstacle[0].points: a polygon needs it",
        ),
        (
            good.replace(&groove, "[-2, -0.6], [2, -0.6], [2, 2], [-2, 2]"),
            "obstacle[0]: the filament starts inside it (vertex",
        ),
        (
            // A thin wedge whose tip pokes through the ring's first segment, between
            // vertices (0.5, 0) and (0.4976, 0.0490).
            good.replace(&groove, "[0.49, 0.0245], [2, 0.0], [2, 0.05]"),
            "obstacle[0]: the filament starts inside it (segment 0",
        ),
        (
            good.replace(
                "shape = \"ring\"\nradius = 0.5\nvertices = 64",
                "shape = \"periodic\"\nlength = 2.0\nvertices = 64",
            ),
            "obstacle[0].shape: a polygon would meet one period",
        ),
    ];
    for (text, mentions) in &cases {
        assert_ne!(text, &good, "{mentions}: the case changed nothing");
    }
    assert_refused(&cases);
}
