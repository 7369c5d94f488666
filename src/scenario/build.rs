//! From a validated scenario to a model.

use super::{Scenario, ScenarioError, Shape};
use crate::constraints::Boundary;
use crate::ddg::Polyline;
use crate::forces::{
    BendingViscosity, ElasticBending, Force, NonreciprocalMoment, Pressure, SubstrateFriction,
};
use crate::integrator::Model;
use crate::rod::Rod;
use crate::shapes::{self, Perturbation};

/// Builds the rod, forces and boundary of a scenario.
pub fn build(s: &Scenario) -> Result<Model, ScenarioError> {
    let f = &s.filament;
    let n = f.vertices;
    let perturbations: Vec<Perturbation> = f
        .perturbation
        .iter()
        .map(|p| Perturbation {
            mode: p.mode,
            amplitude: p.amplitude,
            phase: p.phase,
        })
        .collect();
    let (polyline, points) = match f.shape {
        Shape::Ring => (
            Polyline::ring(n),
            shapes::ring(f.radius.expect("validated"), n, &perturbations),
        ),
        Shape::Line => (
            Polyline::open(n),
            shapes::line(f.length.expect("validated"), n, &perturbations),
        ),
    };
    if points.iter().any(|p| !p.x.is_finite() || !p.y.is_finite()) {
        return Err(ScenarioError(
            "filament: the initial shape could not be sampled".into(),
        ));
    }
    let rod = Rod::at_rest(polyline, points, s.material.density);
    let m = &s.material;
    let mut forces: Vec<Box<dyn Force>> = vec![
        Box::new(ElasticBending {
            rigidity: m.bending,
            spontaneous_curvature: m.kappa0,
        }),
        Box::new(NonreciprocalMoment { zeta: m.zeta }),
        Box::new(BendingViscosity { eta: m.viscosity }),
        Box::new(SubstrateFriction {
            beta: s.environment.friction,
        }),
    ];
    if let Some(p) = &s.environment.pressure {
        forces.push(Box::new(Pressure {
            chi: p.chi,
            target_area: p.target_area,
        }));
    }
    let boundary = match f.ends {
        Some([start, end]) => Boundary { start, end },
        None => Boundary::default(),
    };
    Ok(Model {
        rod,
        forces,
        boundary,
    })
}
