//! Internal forces are force- and torque-free: every moment model acts through
//! `F = −Σ M_i ℓ̄_i ∇κ_i`, and `κ_i` is invariant under rigid motions, so
//! `Σ_i F_i = 0` and `Σ_i x_i × F_i = 0` up to round-off, on any shape and velocity
//! (proptest). The same holds for pressure (a function of the area) but not for
//! friction, which is checked to *not* vanish as a control.

mod common;

use common::*;
use oddrod::Vec2;
use oddrod::ddg::cross;
use oddrod::forces::*;
use oddrod::rod::RestShape;
use proptest::prelude::*;

fn net(force: &dyn Force, s: &Sample) -> (Vec2, f64, f64) {
    let rest = RestShape::from_points(s.polyline, &s.positions);
    let f = force_at(force, &rest, &s.positions, &s.velocities);
    let total: Vec2 = f.iter().sum();
    let torque: f64 = s.positions.iter().zip(&f).map(|(x, f)| cross(*x, *f)).sum();
    // Round-off scale: the sum of magnitudes of the contributions.
    let scale: f64 = s
        .positions
        .iter()
        .zip(&f)
        .map(|(x, f)| f.norm() * (1.0 + x.norm()))
        .sum();
    (total, torque, scale)
}

fn internal(closed: bool) -> Vec<Box<dyn Force>> {
    let mut v: Vec<Box<dyn Force>> = vec![
        Box::new(NonreciprocalMoment { zeta: 2.5 }),
        Box::new(BendingViscosity { eta: 1.5 }),
        Box::new(ElasticBending {
            rigidity: 1.0,
            spontaneous_curvature: 0.4,
        }),
    ];
    if closed {
        v.push(Box::new(Pressure {
            chi: 2.0,
            target_area: 0.3,
        }));
    }
    // Thick enough that the jittered shapes have contacts.
    v.push(Box::new(SelfContact::new(0.6, 3.0)));
    v
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn internal_forces_are_force_and_torque_free(s in sample(true), open in sample(false)) {
        for sample in [&s, &open] {
            for force in internal(sample.polyline.is_closed()) {
                let (total, torque, scale) = net(force.as_ref(), sample);
                prop_assert!(total.norm() <= 1e-13 * scale, "{}: net force {total:?} (scale {scale:e})", force.name());
                prop_assert!(torque.abs() <= 1e-13 * scale, "{}: net torque {torque:e} (scale {scale:e})", force.name());
            }
        }
    }

    #[test]
    fn friction_exerts_a_net_force(s in sample(true)) {
        let (total, _, _) = net(&SubstrateFriction::isotropic(1.0), &s);
        let mean_v: Vec2 = s.velocities.iter().sum();
        prop_assume!(mean_v.norm() > 0.1);
        prop_assert!(total.norm() > 1e-3);
    }
}
