//! Analytic Jacobians of every force model against central finite differences, on random
//! rings, periodic filaments (their period vector included) and open filaments, free or
//! with clamped (held-tangent) ends and waves running either way (proptest). `∂F/∂x` and `∂F/∂v` are checked separately; the
//! pressure's dense rank-one term `−U'' ∇A ∇Aᵀ`, which the model leaves out of its
//! banded Jacobian on purpose, is added back before comparing. The total force the
//! integrator evaluates (moment laws summed before mapping, `forces::add_forces`) is
//! checked the same way.

mod common;

use common::*;
use oddrod::Vec2;
use oddrod::forces::*;
use oddrod::rod::RestShape;
use proptest::prelude::*;

const EPS: f64 = 1e-6;
const TOL: f64 = 1e-6;

fn models(closed: bool, zeta: f64) -> Vec<Box<dyn Force>> {
    let mut m: Vec<Box<dyn Force>> = vec![
        Box::new(ElasticBending {
            rigidity: 1.3,
            spontaneous_curvature: -0.7,
        }),
        Box::new(NonreciprocalMoment { zeta }),
        Box::new(BendingViscosity { eta: 0.8 }),
        Box::new(SubstrateFriction::isotropic(1.7)),
        Box::new(SubstrateFriction {
            tangential: 0.4,
            normal: 2.3,
        }),
        Box::new(EndLoad {
            vertex: 2,
            neighbour: 1,
            force: oddrod::Vec2::new(0.3, -1.1),
            torque: 0.7,
        }),
        Box::new(ExternalField {
            force_density: oddrod::Vec2::new(0.2, -0.5),
        }),
        Box::new(AppliedTension { tension: -0.6 }),
    ];
    if closed {
        m.push(Box::new(Pressure {
            chi: 3.0,
            target_area: 0.5,
        }));
    }
    m
}

/// Every model but the pressure at once, through `add_forces` / `add_jacobians`.
#[derive(Debug)]
struct Total(Vec<Box<dyn Force>>);

impl Force for Total {
    fn name(&self) -> &'static str {
        "total"
    }

    fn kind(&self) -> ForceKind {
        ForceKind::Active
    }

    fn add_force(&self, state: &RodState<'_>, out: &mut [Vec2]) {
        add_forces(&self.0, state, out);
    }

    fn add_jacobian(&self, state: &RodState<'_>, scale: JacobianScale, jac: &mut JacobianBlocks) {
        add_jacobians(&self.0, state, scale, jac);
    }
}

fn check(s: &Sample, zeta: f64) -> Result<(), TestCaseError> {
    // Rest lengths differ from the jittered shape's: forces must not assume they agree.
    let mut rest = RestShape::from_points(s.polyline, &s.positions);
    for l in &mut rest.voronoi {
        *l *= 1.1;
    }
    let mut all = models(s.polyline.is_closed(), zeta);
    all.push(Box::new(Total(models(false, zeta))));
    for force in all {
        let f = force.as_ref();
        let x = &s.positions;
        let v = &s.velocities;
        let jx = dense_jacobian(
            f,
            &rest,
            x,
            v,
            JacobianScale {
                position: 1.0,
                velocity: 0.0,
            },
        );
        let mut fx = fd_jacobian(x, EPS, |xx| force_at(f, &rest, xx, v));
        if force.name() == "pressure" {
            let a = oddrod::ddg::area(x);
            let upp = 3.0 / (a * a);
            let mut g = vec![Vec2::zeros(); x.len()];
            oddrod::ddg::area_gradient(x, &mut g);
            for r in 0..2 * x.len() {
                for c in 0..2 * x.len() {
                    fx[r][c] += upp * g[r / 2][r % 2] * g[c / 2][c % 2];
                }
            }
        }
        let ex = relative_difference(&jx, &fx);
        prop_assert!(ex < TOL, "{}: ∂F/∂x differs by {ex:e}", force.name());
        let jv = dense_jacobian(
            f,
            &rest,
            x,
            v,
            JacobianScale {
                position: 0.0,
                velocity: 1.0,
            },
        );
        let fv = fd_jacobian(v, EPS, |vv| force_at(f, &rest, x, vv));
        let ev = relative_difference(&jv, &fv);
        prop_assert!(ev < TOL, "{}: ∂F/∂v differs by {ev:e}", force.name());
    }
    // The total is the sum of its parts.
    let x = &s.positions;
    let v = &s.velocities;
    let total = force_at(&Total(models(false, zeta)), &rest, x, v);
    let mut sum = vec![Vec2::zeros(); x.len()];
    for force in models(false, zeta) {
        for (s, f) in sum.iter_mut().zip(force_at(force.as_ref(), &rest, x, v)) {
            *s += f;
        }
    }
    let scale = sum.iter().fold(0.0f64, |m, f| m.max(f.amax()));
    for (t, s) in total.iter().zip(&sum) {
        prop_assert!((t - s).amax() <= 1e-12 * scale, "total {t} vs sum {s}");
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn ring_force_jacobians_match_finite_differences(s in sample(true)) {
        check(&s, 2.1)?;
    }

    #[test]
    fn periodic_force_jacobians_match_finite_differences(
        s in periodic_sample(),
        backwards: bool,
    ) {
        check(&s, if backwards { -2.1 } else { 2.1 })?;
    }

    #[test]
    fn open_filament_force_jacobians_match_finite_differences(
        s in sample(false),
        held in any::<[bool; 2]>(),
        backwards: bool,
    ) {
        let s = Sample { polyline: s.polyline.holding_tangents(held), ..s };
        check(&s, if backwards { -2.1 } else { 2.1 })?;
    }
}
