//! Signed turning angles and their derivatives.
//!
//! With `a = x_i − x_{i−1}` and `b = x_{i+1} − x_i`, the turning angle at vertex `i` is
//! `φ_i = atan2(a × b, a · b) ∈ (−π, π]`, robust for any angle. Writing `θ(a)` for the
//! polar angle of `a`, `φ = θ(b) − θ(a)` locally, and
//!
//! * `∇θ(a) = J a / |a|²`,
//! * `∇²θ(a) = J / |a|² − 2 (J a) aᵀ / |a|⁴` (symmetric).

use super::{cross, perp};
use crate::{Mat2, Vec2};

/// The signed turning angle from edge vector `a` to edge vector `b` (radians).
///
/// Evaluated as the `libm` crate's `atan2` (FreeBSD's msun, accurate to < 1 ulp), not
/// the platform's: it runs at every hinge in every Newton iteration, where it is about
/// twice as fast as glibc's correctly rounded one (measured: 14 vs 25 ns per call), and
/// it gives the same angles on every platform, whatever its math library. Angles below
/// atan(7/16) ≈ 24° — nearly every hinge of a resolved filament — take msun's own path
/// for them inlined (`small_atan2`), with the same operations and so the same result,
/// without the call and the special-case tests; the rest call `libm::atan2`.
#[inline]
pub fn turning_angle(a: Vec2, b: Vec2) -> f64 {
    let (y, x) = (cross(a, b), a.dot(&b));
    small_atan2(y, x).unwrap_or_else(|| libm::atan2(y, x))
}

/// msun's `atan2(y, x)` (FreeBSD `e_atan2.c` and `s_atan.c`, as in the `libm` crate) for
/// `x > 0` and `|y/x| < 7/16`, where it is `± atan(|y/x|)` from the odd polynomial
/// `t − t³ (a₁ + t² (a₂ + …))` (the identity below 2⁻²⁷); `None` elsewhere (including
/// NaN and infinite arguments).
#[inline]
fn small_atan2(y: f64, x: f64) -> Option<f64> {
    let t = (y / x).abs();
    if x > 0.0 && t < 0.4375 {
        let atan = if t < TWO_TO_MINUS_27 {
            t
        } else {
            // msun's evaluation order, in its odd and even halves.
            let z = t * t;
            let w = z * z;
            let s1 =
                z * (AT[0] + w * (AT[2] + w * (AT[4] + w * (AT[6] + w * (AT[8] + w * AT[10])))));
            let s2 = w * (AT[1] + w * (AT[3] + w * (AT[5] + w * (AT[7] + w * AT[9]))));
            t - t * (s1 + s2)
        };
        Some(atan.copysign(y))
    } else {
        None
    }
}

/// `2⁻²⁷`, below which msun's `atan(t)` is `t`.
const TWO_TO_MINUS_27: f64 = f64::from_bits(0x3E40_0000_0000_0000);

/// msun's coefficients `a₁ … a₁₁` of `atan(t) = t − t³ (a₁ + t² (a₂ + …))` on `[0, 7/16]`
/// (`s_atan.c`'s `aT`, by their bit patterns).
const AT: [f64; 11] = [
    f64::from_bits(0x3FD5_5555_5555_550D),
    f64::from_bits(0xBFC9_9999_9998_EBC4),
    f64::from_bits(0x3FC2_4924_9200_83FF),
    f64::from_bits(0xBFBC_71C6_FE23_1671),
    f64::from_bits(0x3FB7_45CD_C54C_206E),
    f64::from_bits(0xBFB3_B0F2_AF74_9A6D),
    f64::from_bits(0x3FB1_0D66_A0D0_3D51),
    f64::from_bits(0xBFAD_DE2D_52DE_FD9A),
    f64::from_bits(0x3FA9_7B4B_2476_0DEB),
    f64::from_bits(0xBFA2_B444_2C6A_6C2F),
    f64::from_bits(0x3F90_AD3A_E322_DA11),
];

/// Gradient of the polar angle of `a`: `∇θ(a) = J a / |a|²` (1/length).
#[inline]
pub fn angle_gradient(a: Vec2) -> Vec2 {
    perp(a) / a.norm_squared()
}

/// Hessian of the polar angle of `a`: `J/|a|² − 2 (J a) aᵀ/|a|⁴` (1/length²).
#[inline]
pub fn angle_hessian(a: Vec2) -> Mat2 {
    let a2 = a.norm_squared();
    let j = Mat2::new(0.0, -1.0, 1.0, 0.0);
    j / a2 - perp(a) * a.transpose() * (2.0 / (a2 * a2))
}

/// Gradient of `φ_i` with respect to `(x_{i−1}, x_i, x_{i+1})`:
/// `(∇θ(a), −∇θ(a) − ∇θ(b), ∇θ(b))`.
#[inline]
pub fn turning_angle_gradient(a: Vec2, b: Vec2) -> [Vec2; 3] {
    let ga = angle_gradient(a);
    let gb = angle_gradient(b);
    [ga, -ga - gb, gb]
}

/// Hessian of `φ_i` as 3×3 blocks over `(x_{i−1}, x_i, x_{i+1})`:
/// `[[−Hₐ, Hₐ, 0], [Hₐ, −Hₐ + H_b, −H_b], [0, −H_b, H_b]]` with `H = ∇²θ`.
#[inline]
pub fn turning_angle_hessian(a: Vec2, b: Vec2) -> [[Mat2; 3]; 3] {
    let ha = angle_hessian(a);
    let hb = angle_hessian(b);
    let zero = Mat2::zeros();
    [[-ha, ha, zero], [ha, hb - ha, -hb], [zero, -hb, hb]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The inlined path is msun's `atan2` to the bit: its coefficients are those of
    /// `libm`, whose decimal constants they match.
    #[test]
    #[expect(
        clippy::excessive_precision,
        reason = "libm's constants as its source writes them"
    )]
    fn the_coefficients_are_libms() {
        let decimal = [
            3.33333333333329318027e-01,
            -1.99999999998764832476e-01,
            1.42857142725034663711e-01,
            -1.11111104054623557880e-01,
            9.09088713343650656196e-02,
            -7.69187620504482999495e-02,
            6.66107313738753120669e-02,
            -5.83357013379057348645e-02,
            4.97687799461593236017e-02,
            -3.65315727442169155270e-02,
            1.62858201153657823623e-02,
        ];
        for (a, d) in AT.iter().zip(decimal) {
            assert_eq!(a.to_bits(), f64::to_bits(d));
        }
        assert_eq!(TWO_TO_MINUS_27, 2f64.powi(-27));
    }

    /// Edge cases of the inlined range: its bounds, signed zeros, tiny, subnormal and
    /// infinite arguments, NaN.
    #[test]
    fn small_turning_angles_are_libms_at_the_edges() {
        let just_below = f64::from_bits(0.4375f64.to_bits() - 1);
        let cases = [
            (0.0, 1.0),
            (-0.0, 1.0),
            (0.4375, 1.0),
            (just_below, 1.0),
            (-just_below, 1.0),
            (just_below * 3.0, 3.0),
            (TWO_TO_MINUS_27, 1.0),
            (-TWO_TO_MINUS_27 * 0.999, 1.0),
            (1e-300, 1e10),
            (5e-324, 1.0),
            (1.0, f64::INFINITY),
            (-1.0, f64::INFINITY),
            (f64::INFINITY, f64::INFINITY),
            (1.0, f64::NAN),
            (f64::NAN, 1.0),
            (0.1, 0.0),
            (0.1, -0.0),
            (0.1, -1.0),
            (0.2, 1.0),
        ];
        for (y, x) in cases {
            let fast = small_atan2(y, x).unwrap_or_else(|| libm::atan2(y, x));
            let reference = libm::atan2(y, x);
            assert!(
                fast.to_bits() == reference.to_bits() || (fast.is_nan() && reference.is_nan()),
                "atan2({y:e}, {x:e}): {fast:e} vs {reference:e}"
            );
        }
    }

    proptest! {
        /// Across all turning angles (and scales), bit for bit.
        #[test]
        fn turning_angles_are_libms_atan2(
            angle in -3.2f64..3.2,
            scale in -30i32..30,
            la in 0.1f64..10.0,
            tilt in 0.0f64..6.3,
        ) {
            let a = Vec2::new(tilt.cos(), tilt.sin()) * la * 2f64.powi(scale);
            let b = Vec2::new((tilt + angle).cos(), (tilt + angle).sin()) * 2f64.powi(scale);
            let reference = libm::atan2(cross(a, b), a.dot(&b));
            prop_assert_eq!(turning_angle(a, b).to_bits(), reference.to_bits());
        }

        /// Small angles over the whole inlined range, bit for bit.
        #[test]
        fn small_angles_are_libms_atan2(t in 0.0f64..0.44, x in 1e-3f64..1e3, negative: bool) {
            let y = if negative { -t * x } else { t * x };
            let reference = libm::atan2(y, x);
            let fast = small_atan2(y, x).unwrap_or_else(|| libm::atan2(y, x));
            prop_assert_eq!(fast.to_bits(), reference.to_bits());
        }
    }
}
