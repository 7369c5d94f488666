//! Models assembled in code (`Model::builder`).
//!
//! * A ring dropped on a wall with friction, assembled in code, steps bit for bit as the
//!   scenario that describes it (which builds its model the same way).
//! * Obstacles without contact, a filament starting inside an obstacle, and a boundary
//!   that does not hold the rod's ends as its rest shape does are refused.

use oddrod::constraints::{Boundary, EndCondition, EndSupport, Motion};
use oddrod::ddg::Polyline;
use oddrod::forces::{
    BendingViscosity, Disc, ElasticBending, ExternalField, NonreciprocalMoment, Obstacle,
    SubstrateFriction, Wall,
};
use oddrod::integrator::Integrator;
use oddrod::model::{Contact, Model};
use oddrod::rod::Rod;
use oddrod::scenario::Scenario;
use oddrod::{Vec2, shapes};

const DROPPED: &str = "[filament]\nshape = \"ring\"\nradius = 0.5\nvertices = 64\n\
    perturbation = [{ mode = 2, amplitude = 0.02 }]\n\
    [material]\nzeta = 1.0\n[environment]\nfield = [0.0, -5.0]\n\
    contact = { thickness = 0.05, stiffness = 8000.0, slip_velocity = 1e-3 }\n\
    [[obstacle]]\nshape = \"wall\"\npoint = [0.0, -0.7]\nnormal = [0.0, 1.0]\nfriction = 0.3\n\
    [time]\ndt = 2e-3\nduration = 1.0\noutput_interval = 0.1\n";

fn ring(vertices: usize) -> Rod {
    let perturbation = [shapes::Perturbation {
        mode: 2,
        amplitude: 0.02,
        phase: 0.0,
    }];
    Rod::at_rest(
        Polyline::ring(vertices),
        shapes::ring(0.5, vertices, &perturbation),
        1.0,
    )
}

fn contact() -> Contact {
    Contact {
        thickness: 0.05,
        stiffness: 8000.0,
        slip_velocity: 1e-3,
    }
}

fn floor(height: f64) -> Obstacle {
    Obstacle::Wall(Wall::new(Vec2::new(0.0, height), Vec2::new(0.0, 1.0)))
}

#[test]
fn a_model_assembled_in_code_steps_as_its_scenario() {
    let mut coded = Model::builder(ring(64), Boundary::default())
        .force(ElasticBending {
            rigidity: 1.0,
            spontaneous_curvature: 0.0,
        })
        .force(NonreciprocalMoment { zeta: 1.0 })
        .force(BendingViscosity { eta: 1.0 })
        .force(SubstrateFriction {
            tangential: 0.0,
            normal: 0.0,
        })
        .force(ExternalField {
            force_density: Vec2::new(0.0, -5.0),
        })
        .contact(contact())
        .obstacles(vec![(floor(-0.7), 0.3)])
        .build()
        .unwrap();
    let mut described = oddrod::scenario::build(&Scenario::parse(DROPPED, &[]).unwrap()).unwrap();
    let names = |m: &Model| m.forces.iter().map(|f| f.name()).collect::<Vec<_>>();
    assert_eq!(names(&coded), names(&described));
    let mut a = Integrator::new(&coded, Default::default()).unwrap();
    let mut b = Integrator::new(&described, Default::default()).unwrap();
    for _ in 0..400 {
        a.step(&mut coded, 2e-3).unwrap();
        b.step(&mut described, 2e-3).unwrap();
    }
    let lowest = coded
        .rod
        .positions
        .iter()
        .map(|p| p.y)
        .fold(f64::INFINITY, f64::min);
    println!("after 400 steps the ring's lowest vertex is at {lowest:.4} (wall at -0.7)");
    assert!(lowest < -0.6, "it fell onto the wall");
    assert_eq!(coded.rod.positions, described.rod.positions);
    assert_eq!(coded.rod.velocities, described.rod.velocities);
}

#[test]
fn what_cannot_be_assembled_is_refused() {
    let no_contact = Model::builder(ring(32), Boundary::default())
        .obstacles(vec![(floor(-0.7), 0.0)])
        .build()
        .unwrap_err();
    assert!(
        no_contact.contains("obstacles need contact"),
        "{no_contact}"
    );
    let inside = Obstacle::Disc(Disc {
        center: Vec2::new(0.5, 0.0),
        radius: 0.1,
        motion: Motion::STILL,
    });
    let inside = Model::builder(ring(32), Boundary::default())
        .contact(contact())
        .obstacles(vec![(floor(-0.7), 0.0), (inside, 0.0)])
        .build()
        .unwrap_err();
    assert!(
        inside.contains("obstacle[1]: the filament starts inside it"),
        "{inside}"
    );
    // A clamped boundary on a rod whose rest shape holds no tangent.
    let line = shapes::line(1.0, 16, &[]);
    let clamped = Boundary {
        start: EndSupport::held(EndCondition::Clamped),
        ..Default::default()
    };
    let mismatched = Model::builder(
        Rod::at_rest(Polyline::open(16), line.clone(), 1.0),
        clamped.clone(),
    )
    .build()
    .unwrap_err();
    assert!(mismatched.contains("Boundary::polyline"), "{mismatched}");
    let matched = Model::builder(Rod::at_rest(clamped.polyline(16), line, 1.0), clamped).build();
    assert!(matched.is_ok());
}
