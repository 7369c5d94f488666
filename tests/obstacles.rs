//! Rigid walls (`[[obstacle]] shape = "wall"`), kept out by the contact barrier.
//!
//! * A ring dropped on a wall under gravity comes to rest on it: no vertex ever reaches
//!   the wall, the ring stops, and at rest the wall carries its weight.
//! * Hard impacts at a large time step never cross a wall, tilted or not: every step's
//!   vertices are checked against the wall by their own signed distances.
//! * The walls' Jacobian agrees with finite differences of their force, and their force
//!   with differences of their energy.
//! * Walls without contact, zero normals, a filament starting inside a wall and unknown
//!   shapes are refused by key.

mod common;

use common::*;
use oddrod::Vec2;
use oddrod::forces::{Force, JacobianScale, RodState, Wall, Walls};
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
    let walls = Walls {
        walls: vec![Wall::new(Vec2::new(0.0, -1.0), Vec2::new(0.0, 1.0))],
        thickness: 0.05,
        stiffness: 1.0 / 0.05f64.powi(3),
    };
    let geometry = sim.model.geometry();
    let state = RodState {
        rest: &rod.rest,
        positions: &rod.positions,
        velocities: &rod.velocities,
        geometry: &geometry,
        time: rod.time,
    };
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
    let wall = Wall::new(Vec2::new(0.0, -0.02), Vec2::new(0.02, 1.0));
    let x: Vec<Vec2> = (0..9)
        .map(|i| Vec2::new(0.1 * i as f64, 0.01 * (1.7 * i as f64).sin()))
        .collect();
    let v = vec![Vec2::zeros(); x.len()];
    let rest = oddrod::rod::RestShape::from_points(oddrod::ddg::Polyline::open(x.len()), &x);
    let walls = Walls {
        walls: vec![wall],
        thickness: 0.05,
        stiffness: 3.0,
    };
    assert!(
        x.iter()
            .all(|&p| wall.distance(p) > 0.0 && wall.distance(p) < 0.05)
    );
    let scale = JacobianScale {
        position: 1.0,
        velocity: 0.0,
    };
    let analytic = dense_jacobian(&walls, &rest, &x, &v, scale);
    let numeric = fd_jacobian(&x, 1e-8, |xx| force_at(&walls, &rest, xx, &v));
    let error = relative_difference(&analytic, &numeric);
    println!("∂F/∂x differs by {error:.1e}");
    assert!(error < 1e-6);
    // The force is minus the energy's gradient.
    let energy = |xx: &[Vec2]| {
        let mut g = oddrod::ddg::CurveGeometry::new(&rest);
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
            good.replace("normal = [0, 1]", "normal = [0, 1]\nradius = 2.0"),
            "unknown field `radius`",
        ),
    ];
    for (text, mentions) in cases {
        let error = match Scenario::parse(&text, &[]) {
            Err(e) => e.0,
            Ok(s) => match oddrod::scenario::build(&s) {
                Ok(_) => panic!("accepted: {mentions}"),
                Err(e) => e.0,
            },
        };
        assert!(
            error.contains(mentions),
            "expected {mentions:?}, got {error:?}"
        );
    }
}
