//! Rigid walls (`[[obstacle]] shape = "wall"`), kept out by the contact barrier.
//!
//! * A ring dropped on a wall under gravity comes to rest on it: no vertex ever reaches
//!   the wall, the ring stops, and at rest the wall carries its weight.
//! * Hard impacts at a large time step never cross a wall, tilted or not: every step's
//!   vertices are checked against the wall by their own signed distances.
//! * A straight filament (with ends, or periodic) on a wall tilted by α under gravity,
//!   with Coulomb friction μ, slides at g (sin α − μ cos α) when tan α > μ, to 10⁻⁶, and
//!   is held when tan α < μ at the smoothed law's creep speed, which is proportional to
//!   the slip velocity ε (the sliding does not depend on ε). Overdamped on a substrate
//!   of drag β it slides at g (sin α − μ cos α)/β or creeps at the smoothed law's root,
//!   and stops to the creep when its load drops below the friction limit, which Newton
//!   reaches only with its corrections cut at the slip velocity; the cut changes the
//!   work, not the answer.
//! * The walls' and their friction's Jacobians agree with finite differences of their
//!   forces, and the walls' force with differences of their energy, on a line and on a
//!   periodic filament (whose period vector they leave alone).
//! * Walls without contact, zero normals, a filament starting inside a wall and unknown
//!   shapes are refused by key, and an overdamped filament that nothing holds against a
//!   wall with its reason.

mod common;

use common::*;
use oddrod::Vec2;
use oddrod::constraints::Motion;
use oddrod::ddg::{Polyline, point_segment_distance};
use oddrod::forces::{
    Disc, Force, JacobianScale, Obstacle, ObstacleFriction, Obstacles, Polygon, RodState, Wall,
};
use oddrod::output::Recorder;
use oddrod::scenario::{RunStatus, Scenario, Simulation};

const GRAVITY: f64 = 5.0;

fn drop_scenario(g: f64, dt: f64, normal: [f64; 2]) -> String {
    format!(
        "[filament]\nshape = \"ring\"\nradius = 0.5\nvertices = 64\n\
         [environment]\nfield = [0.0, {}]\nfriction = 0.5\ncontact = {{ thickness = 0.05 }}\n\
         [[obstacle]]\nshape = \"wall\"\npoint = [0.0, -1.0]\nnormal = [{}, {}]\n\
         [time]\ndt = {dt}\nduration = 20.0\noutput_interval = 0.05\n[output]\nframes = false\n",
        -g, normal[0], normal[1]
    )
}

#[test]
fn a_ring_dropped_on_a_wall_comes_to_rest_on_it() {
    let mut sim =
        Simulation::new(Scenario::parse(&drop_scenario(GRAVITY, 1e-3, [0.0, 1.0]), &[]).unwrap())
            .unwrap();
    let mut recorder = Recorder::new(true);
    assert_eq!(sim.run(&mut recorder, |_| {}), RunStatus::Completed);
    // Never at the wall, at any output.
    let lowest = recorder
        .frames
        .y
        .iter()
        .flatten()
        .fold(f64::INFINITY, |m, &y| m.min(y));
    let rod = &sim.model.rod;
    let resting = rod.positions.iter().fold(f64::INFINITY, |m, p| m.min(p.y)) + 1.0;
    let kinetic = rod.kinetic_energy();
    // At rest the wall carries the weight ρ L g.
    let walls = Obstacles {
        obstacles: vec![Obstacle::Wall(Wall::new(
            Vec2::new(0.0, -1.0),
            Vec2::new(0.0, 1.0),
        ))],
        thickness: 0.05,
        stiffness: 1.0 / 0.05f64.powi(3),
    };
    let geometry = sim.model.geometry();
    let state = sim.model.state(&geometry);
    let mut force = vec![Vec2::zeros(); rod.positions.len()];
    walls.add_force(&state, &mut force);
    let carried: Vec2 = force.iter().sum();
    let weight = rod.rest.length() * GRAVITY;
    println!(
        "lowest vertex {:.4} above the wall over the run, {resting:.4} at rest; kinetic energy \
         {kinetic:.1e}; the wall carries {:.6} of the weight {weight:.6}",
        lowest + 1.0,
        carried.y
    );
    assert!(lowest > -1.0, "a vertex reached the wall");
    assert!(
        resting > 0.0 && resting < 0.05,
        "not resting on the wall: {resting}"
    );
    assert!(kinetic < 1e-12, "not at rest: kinetic energy {kinetic:e}");
    assert!((carried.y / weight - 1.0).abs() < 1e-6 && carried.x.abs() < 1e-9 * weight);
    assert!(sim.stats.max_edge_error < 1e-12);
}

#[test]
fn hard_impacts_at_a_large_time_step_never_cross_a_wall() {
    for normal in [[0.0, 1.0], [0.6, 0.8]] {
        let scenario = Scenario::parse(&drop_scenario(400.0, 0.01, normal), &[]).unwrap();
        let mut model = oddrod::scenario::build(&scenario).unwrap();
        let wall = Wall::new(Vec2::new(0.0, -1.0), Vec2::new(normal[0], normal[1]));
        let mut integrator = integrator_for(&model);
        let (mut closest, mut steps) = (f64::INFINITY, 0);
        for _ in 0..300 {
            match integrator.step(&mut model, 0.01) {
                Ok(_) => steps += 1,
                Err(e) => {
                    // A step may fail, with the reason, but never cross.
                    println!("normal {normal:?}: step {steps} failed: {e}");
                    assert!(e.to_string().contains("obstacle 0"), "{e}");
                    break;
                }
            }
            closest = model
                .rod
                .positions
                .iter()
                .map(|&p| wall.distance(p))
                .fold(closest, f64::min);
        }
        println!("normal {normal:?}: {steps} steps, closest approach {closest:.3e}");
        assert!(steps > 50, "it must at least land");
        assert!(closest > 0.0, "a vertex crossed the wall: {closest:e}");
    }
}

#[test]
fn wall_jacobians_match_finite_differences() {
    // A wavy line whose vertices lie within the thickness of a tilted wall.
    let wavy: Vec<Vec2> = (0..9)
        .map(|i| Vec2::new(0.1 * i as f64, 0.01 * (1.7 * i as f64).sin()))
        .collect();
    let wall = Wall::new(Vec2::new(0.0, -0.02), Vec2::new(0.02, 1.0));
    check_obstacle_jacobians(Obstacle::Wall(wall), Polyline::open(9), wavy.clone());
    // The same wave one period of a periodic filament, above a wall along it that the
    // period vector (P, 0), no point of the plane, lies beyond: it touches the vertices.
    let mut periodic: Vec<Vec2> = wavy.iter().map(|p| p + Vec2::new(0.0, 0.03)).collect();
    periodic.push(Vec2::new(0.9, 0.0));
    let wall = Wall::new(Vec2::new(0.0, 0.01), Vec2::new(0.0, 1.0));
    check_obstacle_jacobians(Obstacle::Wall(wall), Polyline::periodic(9), periodic);
}

#[test]
fn disc_jacobians_match_finite_differences() {
    let disc = Obstacle::Disc(Disc {
        center: Vec2::new(0.1, -0.2),
        radius: 0.5,
        motion: Motion::STILL,
    });
    let around = |angle: f64, radius: f64| {
        Vec2::new(0.1, -0.2) + Vec2::new(angle.cos(), angle.sin()) * radius
    };
    // A wavy arc over the disc, its segments nearest the disc inside them, then a last
    // segment pointing away, nearest at its first end.
    let mut arc: Vec<Vec2> = (0..8)
        .map(|i| around(0.4 + 0.25 * i as f64, 0.52 + 0.008 * (1.7 * i as f64).sin()))
        .collect();
    arc.push(around(0.4 + 0.25 * 7.0 + 0.01, 0.545));
    check_obstacle_jacobians(disc.clone(), Polyline::open(9), arc);
    // A ring around it.
    let ring: Vec<Vec2> = (0..16)
        .map(|i| {
            around(
                std::f64::consts::TAU * i as f64 / 16.0,
                0.525 + 0.01 * (2.3 * i as f64).cos(),
            )
        })
        .collect();
    check_obstacle_jacobians(disc, Polyline::ring(16), ring);
}

#[test]
fn polygon_jacobians_match_finite_differences() {
    let square = Obstacle::Polygon(Polygon {
        corners: vec![
            Vec2::new(-0.5, -0.5),
            Vec2::new(0.5, -0.5),
            Vec2::new(0.5, 0.5),
            Vec2::new(-0.5, 0.5),
        ],
        motion: Motion::STILL,
    });
    // A wavy line along the top side and round the corner (0.5, 0.5): its vertices near
    // the side's inside and beyond its end, the corner near a segment's middle.
    let around: Vec<Vec2> = [
        (-0.3, 0.53),
        (-0.1, 0.52),
        (0.1, 0.535),
        (0.3, 0.525),
        (0.45, 0.53),
        (0.535, 0.515),
        (0.54, 0.43),
        (0.525, 0.3),
        (0.53, 0.15),
    ]
    .iter()
    .map(|&(x, y)| Vec2::new(x, y))
    .collect();
    check_obstacle_jacobians(square, Polyline::open(9), around);
}

/// An obstacle's and its friction's Jacobians at `x` (every vertex within the thickness
/// 0.05 of it) against finite differences of their forces, and the obstacle's force
/// against differences of its energy.
fn check_obstacle_jacobians(obstacle: Obstacle, polyline: Polyline, x: Vec<Vec2>) {
    let name = if polyline.is_periodic() {
        "periodic"
    } else if polyline.is_closed() {
        "ring"
    } else {
        "open"
    };
    let v = vec![Vec2::zeros(); x.len()];
    let rest = oddrod::rod::RestShape::from_points(polyline, &x);
    let walls = Obstacles {
        obstacles: vec![obstacle.clone()],
        thickness: 0.05,
        stiffness: 3.0,
    };
    let gap = |p: Vec2| match &obstacle {
        Obstacle::Wall(w) => w.distance(p),
        Obstacle::Disc(d) => (p - d.center).norm() - d.radius,
        Obstacle::Polygon(polygon) => {
            let m = polygon.corners.len();
            let outside = !polygon.contains(p);
            let to_sides = (0..m)
                .map(|k| {
                    point_segment_distance(p, polygon.corners[k], polygon.corners[(k + 1) % m])
                })
                .fold(f64::INFINITY, f64::min);
            if outside { to_sides } else { -to_sides }
        }
    };
    assert!(
        polyline
            .vertices_of(&x)
            .iter()
            .all(|&p| gap(p) > 0.0 && gap(p) < 0.05)
    );
    let scale = JacobianScale {
        position: 1.0,
        velocity: 0.0,
    };
    let analytic = dense_jacobian(&walls, &rest, &x, &v, scale);
    let numeric = fd_jacobian(&x, 1e-8, |xx| force_at(&walls, &rest, xx, &v));
    let error = relative_difference(&analytic, &numeric);
    println!("{name}: ∂F/∂x differs by {error:.1e}");
    assert!(error < 1e-6);
    // Friction, with vertices sliding slower and faster than the slip velocity, on the
    // obstacle at rest and moving (the slip is relative to it).
    let steady = |velocity| Motion::Steady {
        velocity,
        until: f64::INFINITY,
    };
    let mut moving_obstacle = obstacle.clone();
    match &mut moving_obstacle {
        Obstacle::Wall(w) => w.motion = steady(Vec2::new(0.02, 0.0)),
        Obstacle::Disc(d) => d.motion = steady(Vec2::new(0.04, -0.02)),
        Obstacle::Polygon(p) => p.motion = steady(Vec2::new(-0.03, 0.01)),
    }
    for (motion, obstacle) in [("at rest", &obstacle), ("moving", &moving_obstacle)] {
        let friction = ObstacleFriction {
            obstacles: vec![(obstacle.clone(), 0.4)],
            thickness: 0.05,
            stiffness: 3.0,
            slip_velocity: 0.05,
        };
        let mut moving: Vec<Vec2> = (0..x.len())
            .map(|i| Vec2::new(0.03 * (i as f64 - 4.0), 0.01 * i as f64))
            .collect();
        if let Some(w) = polyline.period_index() {
            moving[w].y = 0.0;
        }
        for (derivative, scale) in [
            ("∂F/∂x", scale),
            (
                "∂F/∂v",
                JacobianScale {
                    position: 0.0,
                    velocity: 1.0,
                },
            ),
        ] {
            let analytic = dense_jacobian(&friction, &rest, &x, &moving, scale);
            let numeric = if scale.position == 1.0 {
                fd_jacobian(&x, 1e-8, |xx| force_at(&friction, &rest, xx, &moving))
            } else {
                fd_jacobian(&moving, 1e-9, |vv| force_at(&friction, &rest, &x, vv))
            };
            let error = relative_difference(&analytic, &numeric);
            println!("{name}: friction ({motion}) {derivative} differs by {error:.1e}");
            assert!(
                error < 1e-5,
                "{name}: friction ({motion}) {derivative}: {error:e}"
            );
        }
    }
    // The force is minus the energy's gradient.
    let energy = |xx: &[Vec2]| {
        let mut g = rest.geometry();
        g.update(xx, &rest.voronoi);
        let state = RodState {
            rest: &rest,
            positions: xx,
            velocities: &v,
            geometry: &g,
            time: 0.0,
        };
        walls.energy(&state).unwrap()
    };
    let force = force_at(&walls, &rest, &x, &v);
    for i in 0..x.len() {
        for d in 0..2 {
            let (mut xp, mut xm) = (x.clone(), x.clone());
            xp[i][d] += 1e-8;
            xm[i][d] -= 1e-8;
            let fd = -(energy(&xp) - energy(&xm)) / 2e-8;
            assert!(
                (fd - force[i][d]).abs() < 1e-5 * (1.0 + fd.abs()),
                "{fd} vs {}",
                force[i][d]
            );
        }
    }
}

#[test]
fn bad_walls_are_refused_by_key() {
    let good = drop_scenario(GRAVITY, 1e-3, [0.0, 1.0]);
    let cases = [
        (
            good.replace("contact = { thickness = 0.05 }\n", ""),
            "obstacle[0] needs environment.contact",
        ),
        (
            good.replace("normal = [0, 1]", "normal = [0.0, 0.0]"),
            "obstacle[0].normal: a wall's normal cannot be zero",
        ),
        (
            good.replace("point = [0.0, -1.0]", "point = [0.0, -0.2]"),
            "obstacle[0]: the filament starts inside it",
        ),
        (
            good.replace("shape = \"wall\"", "shape = \"cone\""),
            "unknown variant `cone`",
        ),
        (
            good.replace("friction = 0.5\n", "")
                .replace("[environment]", "[material]\ndensity = 0.0\n[environment]"),
            "needs substrate friction (environment.friction > 0) or ends held so that no \
             rigid motion is free (free here: 3 of 3)",
        ),
        (
            good.replace("normal = [0, 1]", "normal = [0, 1]\nradius = 2.0"),
            "obstacle[0].radius: a wall has none",
        ),
        (
            good.replace("normal = [0, 1]\n", ""),
            "obstacle[0].normal: a wall needs it",
        ),
    ];
    assert_refused(&cases);
}

/// A straight filament along y = 0 (ρ = A = 1, one unit long, or one period long), lying
/// on a wall beneath it with friction `mu`, under gravity g tilted by `alpha` from the
/// wall's normal: the wall placed where the barrier carries its weight's normal part;
/// run for `duration`; inertial, or overdamped (ρ = 0) on a substrate of drag `drag`;
/// `extra` appended to the scenario (a protocol).
fn tilted_wall(
    filament: Filament,
    alpha: f64,
    mu: f64,
    slip: f64,
    duration: f64,
    drag: Option<f64>,
    extra: &str,
) -> Scenario {
    let (g, h): (f64, f64) = (10.0, 0.05);
    let k = 1.0 / h.powi(3);
    // Where the barrier carries the weight's normal part, ρ g cos α per length.
    let y0 = barrier_rest_fraction(g * alpha.cos(), h, k) * h;
    let filament = match filament {
        Filament::Line => "shape = \"points\"\npoints = [[0.0, 0.0], [1.0, 0.0]]\nvertices = 17",
        Filament::Periodic => "shape = \"periodic\"\nlength = 1.0\nvertices = 16",
    };
    let text = format!(
        "[filament]\n{filament}\n[material]\nviscosity = 0.0\n{density}\
         [environment]\n{drag}field = [{}, {}]\ncontact = {{ thickness = {h}, slip_velocity = {slip} }}\n\
         [[obstacle]]\nshape = \"wall\"\npoint = [0.0, {}]\nnormal = [0.0, 1.0]\nfriction = {mu}\n\
         [time]\ndt = 1e-3\nduration = {duration}\noutput_interval = {}\n[output]\nframes = false\n{extra}",
        g * alpha.sin(),
        -g * alpha.cos(),
        -y0,
        duration / 2.0,
        density = if drag.is_some() {
            "density = 0.0\n"
        } else {
            ""
        },
        drag = drag.map_or(String::new(), |b| format!("friction = {b}\n")),
    );
    Scenario::parse(&text, &[]).unwrap()
}

/// The mean velocity along the wall of the filament of a [`tilted_wall`] scenario at
/// half its duration and at its end.
fn on_a_tilted_wall(scenario: Scenario) -> (f64, f64) {
    let duration = scenario.time.duration;
    let overdamped = scenario.material.density == 0.0;
    let mut sim = Simulation::new(scenario).unwrap();
    let mean_vx = |sim: &Simulation| {
        let rod = &sim.model.rod;
        if overdamped {
            let v = rod.polyline().vertices_of(&rod.velocities);
            v.iter().map(|v| v.x).sum::<f64>() / v.len() as f64
        } else {
            rod.momentum().x / (rod.density * rod.rest.length())
        }
    };
    let half = (duration / 2.0 / 1e-3).round() as u64;
    let status = sim.run_until(&mut Recorder::new(false), |step| {
        if step >= half {
            std::ops::ControlFlow::Break(())
        } else {
            std::ops::ControlFlow::Continue(())
        }
    });
    assert!(matches!(status, RunStatus::Stopped(_)), "{status:?}");
    let middle = mean_vx(&sim);
    assert_eq!(
        sim.run(&mut Recorder::new(false), |_| {}),
        RunStatus::Completed
    );
    (middle, mean_vx(&sim))
}

/// A filament on a wall: a line with ends, or a periodic filament (an infinite one).
#[derive(Clone, Copy, Debug)]
enum Filament {
    Line,
    Periodic,
}

#[test]
fn a_filament_on_a_tilted_wall_slides_above_the_friction_angle_and_sticks_below() {
    for filament in [Filament::Line, Filament::Periodic] {
        slides_above_the_friction_angle_and_sticks_below(filament);
    }
}

fn slides_above_the_friction_angle_and_sticks_below(filament: Filament) {
    let mu = 0.3;
    let g = 10.0;
    // Above: tan 30° = 0.58 > μ, sliding at g (sin α − μ cos α).
    let alpha = 30f64.to_radians();
    let expected = g * (alpha.sin() - mu * alpha.cos());
    for slip in [1e-3, 1e-4] {
        let (v1, v2) = on_a_tilted_wall(tilted_wall(filament, alpha, mu, slip, 1.0, None, ""));
        let a = (v2 - v1) / 0.5;
        println!(
            "{filament:?}, α = 30°, ε = {slip:e}: acceleration {a:.6} (Coulomb {expected:.6})"
        );
        assert!(
            (a / expected - 1.0).abs() < 1e-6,
            "acceleration {a} vs {expected}"
        );
    }
    // Below: tan 10° = 0.18 < μ: held at the creep ε (1 − √(1 − tan α / μ)), which
    // vanishes with ε.
    let alpha = 10f64.to_radians();
    for slip in [1e-3, 1e-4] {
        let creep = slip * (1.0 - (1.0 - alpha.tan() / mu).sqrt());
        let (v1, v2) = on_a_tilted_wall(tilted_wall(filament, alpha, mu, slip, 1.0, None, ""));
        println!(
            "{filament:?}, α = 10°, ε = {slip:e}: velocity {v1:.3e}, {v2:.3e} (creep {creep:.3e})"
        );
        assert!((v2 / creep - 1.0).abs() < 1e-4 && (v1 / creep - 1.0).abs() < 1e-4);
    }
}

/// Overdamped (ρ = 0) on a substrate of drag β, the same filament slides at the speed
/// the drag leaves it above the friction angle, `g (sin α − μ cos α)/β`, and below it
/// creeps at the root `u < ε` of `β u + μ g cos α (2 u/ε − u²/ε²) = g sin α` (the smoothed
/// Coulomb force's), for a line and a periodic filament. Without cutting the corrections
/// that carry a contact's slip across its slip velocity, Newton's iteration cycles and
/// the sliding filament's steps fail (`solver.limit_corrections`, checked below).
#[test]
fn an_overdamped_filament_on_a_tilted_wall_slides_at_the_drag_limited_speed_or_creeps() {
    let (mu, g, beta) = (0.3, 10.0, 2.0);
    for filament in [Filament::Line, Filament::Periodic] {
        let alpha = 30f64.to_radians();
        let expected = g * (alpha.sin() - mu * alpha.cos()) / beta;
        for slip in [1e-3, 1e-4] {
            let (v1, v2) =
                on_a_tilted_wall(tilted_wall(filament, alpha, mu, slip, 0.5, Some(beta), ""));
            println!(
                "{filament:?}, α = 30°, ε = {slip:e}: {v1:.9}, {v2:.9} (Coulomb {expected:.9})"
            );
            for v in [v1, v2] {
                assert!((v / expected - 1.0).abs() < 1e-6, "speed {v} vs {expected}");
            }
        }
        let alpha = 10f64.to_radians();
        for slip in [1e-3, 1e-4] {
            let (s, c) = (g * alpha.sin(), mu * g * alpha.cos());
            let (qa, qb) = (c / (slip * slip), beta + 2.0 * c / slip);
            let creep = (qb - (qb * qb - 4.0 * qa * s).sqrt()) / (2.0 * qa);
            let (v1, v2) =
                on_a_tilted_wall(tilted_wall(filament, alpha, mu, slip, 0.5, Some(beta), ""));
            println!("{filament:?}, α = 10°, ε = {slip:e}: {v1:.4e}, {v2:.4e} (creep {creep:.4e})");
            for v in [v1, v2] {
                assert!((v / creep - 1.0).abs() < 1e-6, "creep {v} vs {creep}");
            }
        }
    }
    // A sliding line whose load drops below the friction limit (the wall tilted from
    // 30° to 10° along it at t = 0.2) stops at once, to the creep; with its energy
    // budget closed. Its step from sliding to creeping cycles without the cut
    // corrections, and fails.
    let alpha = 30f64.to_radians();
    let drop = format!(
        "[[protocol]]\nat = 0.2\nset = {{ field_x = {} }}\n",
        g * 10f64.to_radians().sin()
    );
    let scenario = tilted_wall(Filament::Line, alpha, mu, 1e-3, 0.5, Some(beta), &drop);
    let mut sim = Simulation::new(scenario.clone()).unwrap();
    assert_eq!(
        sim.run(&mut Recorder::new(false), |_| {}),
        RunStatus::Completed
    );
    let slip = 1e-3;
    let (s, c) = (g * 10f64.to_radians().sin(), mu * g * alpha.cos());
    let (qa, qb) = (c / (slip * slip), beta + 2.0 * c / slip);
    let creep = (qb - (qb * qb - 4.0 * qa * s).sqrt()) / (2.0 * qa);
    let v = &sim.model.rod.velocities;
    let v = v.iter().map(|v| v.x).sum::<f64>() / v.len() as f64;
    let (error, flowed) = (sim.budget_error(), sim.stats.work.dissipated);
    println!("stopped: {v:.6e} (creep {creep:.6e}); budget error {error:.3e} of {flowed:.4}");
    assert!((v / creep - 1.0).abs() < 1e-6, "creep {v} vs {creep}");
    assert!(error.abs() < 1e-6 * flowed, "{error} of {flowed}");
    let mut uncut = scenario;
    uncut.solver.limit_corrections = false;
    let status = Simulation::new(uncut)
        .unwrap()
        .run(&mut Recorder::new(false), |_| {});
    assert!(matches!(status, RunStatus::Failed(_)), "{status:?}");
}

/// Cutting the corrections that carry a contact's slip across its slip velocity changes
/// the work, not the answer: a light line (ρ = 0.1) on a substrate (β = 2) sliding down
/// a wall, whose load drops below the friction limit so that it stops, reaches the same
/// state with and without the cut (which is taken: the iterations differ). (Lighter
/// still, the stop sets the midpoint rule's alternating mode going, `v_{n+1} = 2V − v_n`
/// with `V` the creep, which a step split in one run and not the other leaves different.)
#[test]
fn cutting_corrections_at_the_slip_velocity_changes_the_work_not_the_answer() {
    let g = 10.0;
    let drop = format!(
        "[[protocol]]\nat = 0.2\nset = {{ field_x = {} }}\n",
        g * 10f64.to_radians().sin()
    );
    let mut scenario = tilted_wall(
        Filament::Line,
        30f64.to_radians(),
        0.3,
        1e-3,
        0.5,
        Some(2.0),
        &drop,
    );
    scenario.material.density = 0.1;
    let run = |limit: bool| {
        let mut scenario = scenario.clone();
        scenario.solver.limit_corrections = limit;
        let mut sim = Simulation::new(scenario).unwrap();
        assert_eq!(
            sim.run(&mut Recorder::new(false), |_| {}),
            RunStatus::Completed
        );
        let rod = &sim.model.rod;
        (
            rod.positions.clone(),
            rod.velocities.clone(),
            sim.stats.newton_iterations,
        )
    };
    let (x, v, cut) = run(true);
    let (y, w, uncut) = run(false);
    let largest = |a: &[Vec2], b: &[Vec2]| {
        a.iter()
            .zip(b)
            .fold(0.0f64, |m, (p, q)| m.max((p - q).amax()))
    };
    let (dx, dv) = (largest(&x, &y), largest(&v, &w));
    println!(
        "iterations {cut} cut, {uncut} uncut; differences: positions {dx:.2e}, velocities {dv:.2e}; stopped at {:.3e}",
        v[8].x
    );
    assert!(cut != uncut, "the cut was never taken");
    assert!(dx < 1e-9 && dv < 1e-9, "{dx:e}, {dv:e}");
}
