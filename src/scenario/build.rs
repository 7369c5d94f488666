//! From a validated scenario to a model.

use super::{DEFAULT_SLIP_VELOCITY, EndSpec, Filament, Scenario, ScenarioError, Shape};
use crate::Vec2;
use crate::constraints::{Boundary, EndSupport, Path};
use crate::ddg::Polyline;
use crate::forces::{
    AppliedTension, BendingViscosity, ElasticBending, EndLoad, ExternalField, NonreciprocalMoment,
    Pressure, SubstrateFriction,
};
use crate::model::{Contact, Model};
use crate::rod::Rod;
use crate::shapes::{self, Perturbation};

/// The supports of a scenario's ends.
fn boundary(s: &Scenario) -> Boundary {
    let support = |e: &EndSpec| EndSupport {
        condition: e.condition,
        motion: super::motion(e.velocity, e.until, e.path.as_deref()),
    };
    Boundary {
        start: support(&s.boundary.start),
        end: support(&s.boundary.end),
        held_period: s.filament.period.is_some(),
    }
}

/// The topology and initial points of filament `f` (with the supports of `boundary`),
/// placed: turned by its `rotation` about the origin, then moved by its `position`.
fn filament_points(
    f: &Filament,
    boundary: &Boundary,
) -> Result<(Polyline, Vec<Vec2>), ScenarioError> {
    let n = f.vertices;
    let perturbations: Vec<Perturbation> = f.perturbation.iter().map(|&p| p.into()).collect();
    let (polyline, mut points) = match f.shape {
        Shape::Ring => (
            Polyline::ring(n),
            shapes::ring(f.radius.expect("validated"), n, &perturbations),
        ),
        Shape::Line => (
            boundary.polyline(n),
            shapes::line(f.length.expect("validated"), n, &perturbations),
        ),
        Shape::Periodic => {
            let length = f.length.expect("validated");
            let points = match f.period {
                None => shapes::periodic(length, n, &perturbations)
                    .ok_or_else(|| ScenarioError(super::PERIODIC_WAVES_TOO_LARGE.into()))?,
                Some(period) => shapes::periodic_with_period(length, n, &perturbations, period)
                    .ok_or_else(|| {
                        ScenarioError(format!(
                            "filament.period: the perturbation cannot be scaled to fit {n} \
                             edges of {length} into a period of {period}"
                        ))
                    })?,
            };
            (Polyline::periodic(n), points)
        }
        Shape::Points => (
            if f.is_closed() {
                Polyline::ring(n)
            } else {
                boundary.polyline(n)
            },
            shapes::resample(&f.given_points(), f.is_closed(), n)
                .map_err(|e| ScenarioError(format!("filament.points: {e}")))?,
        ),
    };
    let (sin, cos) = f.rotation.unwrap_or(0.0).sin_cos();
    let [px, py] = f.position.unwrap_or([0.0, 0.0]);
    for p in polyline.vertices_of_mut(&mut points) {
        *p = Vec2::new(cos * p.x - sin * p.y + px, sin * p.x + cos * p.y + py);
    }
    if points.iter().any(|p| !p.x.is_finite() || !p.y.is_finite()) {
        return Err(ScenarioError(
            "filament: the initial shape could not be sampled".into(),
        ));
    }
    Ok((polyline, points))
}

/// Builds the rod, forces and boundary of a scenario: its filaments one after another
/// in the rod's vertex arrays, each at rest or moving rigidly at its `velocity`.
pub fn build(s: &Scenario) -> Result<Model, ScenarioError> {
    let f = &*s.filament;
    let n = f.vertices;
    let boundary = boundary(s);
    let mut polyline = Polyline::ring(n);
    let (mut points, mut velocities) = (Vec::new(), Vec::new());
    for (k, filament) in s.filament.all().iter().enumerate() {
        let (own, placed) =
            filament_points(filament, &boundary).map_err(|e| match s.filament.count() {
                1 => e,
                _ => ScenarioError(e.0.replacen("filament", &s.filament.key(k), 1)),
            })?;
        let [vx, vy] = filament.velocity.unwrap_or([0.0, 0.0]);
        velocities.extend(own.vertices_of(&placed).iter().map(|_| Vec2::new(vx, vy)));
        velocities.resize(points.len() + placed.len(), Vec2::zeros());
        points.extend(placed);
        polyline = own;
    }
    if s.filament.count() > 1 {
        polyline = polyline.repeated(s.filament.count());
    }
    let mut rod = Rod::at_rest(polyline, points, s.material.density);
    if s.material.density > 0.0 {
        rod.velocities = velocities;
    }
    let turn = |e: &EndSpec| {
        e.turn.as_deref().map_or_else(Path::zero, |knots| {
            Path::new(knots.iter().map(|&[t, angle]| (t, angle)))
        })
    };
    rod.rest.clamp_turns = [turn(&s.boundary.start), turn(&s.boundary.end)];
    if let Some(mass) = f.period_mass {
        rod.period_mass = mass;
    }
    let m = &s.material;
    let e = &s.environment;
    let (tangential, normal) = e.friction.coefficients();
    let mut builder = Model::builder(rod, boundary)
        .force(ElasticBending {
            rigidity: m.bending,
            spontaneous_curvature: m.kappa0,
        })
        .force(NonreciprocalMoment { zeta: m.zeta })
        .force(BendingViscosity { eta: m.viscosity })
        .force(SubstrateFriction { tangential, normal });
    if let Some(p) = &e.pressure {
        builder = builder.force(Pressure {
            chi: p.chi,
            target_area: p.target_area,
        });
    }
    if polyline.is_periodic() && f.period.is_none() {
        builder = builder.force(AppliedTension {
            tension: e.tension.unwrap_or(0.0),
        });
    }
    if let Some([fx, fy]) = e.field {
        builder = builder.force(ExternalField {
            force_density: Vec2::new(fx, fy),
        });
    }
    if let Some(c) = &e.contact {
        builder = builder.contact(Contact {
            thickness: c.thickness,
            stiffness: c.stiffness.unwrap_or(m.bending / c.thickness.powi(3)),
            slip_velocity: c.slip_velocity.unwrap_or(DEFAULT_SLIP_VELOCITY),
        });
        if !s.obstacle.is_empty() {
            let obstacles = s.obstacles().into_iter();
            builder = builder.obstacles(
                obstacles
                    .zip(s.obstacle.iter().map(|o| o.friction))
                    .collect(),
            );
        }
    }
    let b = &s.boundary;
    if !polyline.is_closed() {
        for (end, vertex, neighbour) in [(&b.start, 0, 1), (&b.end, n - 1, n - 2)] {
            if end.force != [0.0, 0.0] || end.torque != 0.0 {
                builder = builder.force(EndLoad {
                    vertex,
                    neighbour,
                    force: Vec2::new(end.force[0], end.force[1]),
                    torque: end.torque,
                });
            }
        }
    }
    builder.build().map_err(ScenarioError)
}
