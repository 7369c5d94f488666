//! The continuum linear theory (DESIGN §4): closed forms against numerical root
//! finding of the dispersion polynomials, and the paper's ring thresholds and
//! most-unstable modes.

use num_complex::Complex64;
use oddrod::linear::*;

fn paper(zeta: f64, beta: f64) -> Parameters {
    Parameters {
        zeta,
        friction: beta,
        ..Default::default()
    }
}

/// Bisection for a sign change of `f` on `[lo, hi]`.
fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    assert!(f(lo) * f(hi) < 0.0, "no sign change on [{lo}, {hi}]");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(lo) * f(mid) <= 0.0 {
            hi = mid
        } else {
            lo = mid
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn roots_solve_their_polynomials() {
    for (z, b, t) in [
        (0.0, 0.0, 0.0),
        (2.0, 0.0, 0.0),
        (1.5, 10.0, -0.5),
        (-3.0, 30.0, 1.0),
    ] {
        let p = paper(z, b);
        for q in [0.1, 0.7, 1.3, 2.9] {
            let roots = flat_roots(&p, t, q);
            assert_eq!(roots.len(), 2);
            assert!(roots[0].re >= roots[1].re);
            for l in &roots {
                let q4 = q.powi(4);
                let residual =
                    l * l + (b + q4) * l + q4 + t * q * q + Complex64::new(0.0, z * q4 * q);
                assert!(
                    residual.norm() < 1e-10 * (1.0 + q4 * q4),
                    "flat residual {residual}"
                );
            }
        }
        for m in 2..=8 {
            for r in [0.5, 1.0, 1.5] {
                for l in ring_roots(&p, r, m) {
                    let mf = f64::from(m);
                    let residual = (mf - mf.powi(3)).powi(2) * Complex64::new(r, z * mf)
                        + b * l * (mf * mf + 1.0) * r.powi(5)
                        + l * l * (mf * mf + 1.0) * r.powi(5)
                        + l * mf * mf * (mf * mf - 1.0).powi(2) * r;
                    assert!(
                        residual.norm() < 1e-9 * (1.0 + mf.powi(8)),
                        "ring residual {residual}"
                    );
                }
            }
        }
    }
}

#[test]
fn marginal_wavenumber_is_zeta() {
    for z in [0.5, 1.0, 2.0, 3.5] {
        let p = paper(z, 0.0);
        let numeric = bisect(|q| flat_roots(&p, 0.0, q)[0].re, 0.5 * z, 2.0 * z);
        assert!((numeric - z).abs() < 1e-9, "ζ = {z}: {numeric}");
        assert!((marginal_wavenumber(&p) - z).abs() < 1e-15);
        // Unstable inside the band, stable outside.
        assert!(flat_roots(&p, 0.0, 0.5 * z)[0].re > 0.0);
        assert!(flat_roots(&p, 0.0, 1.5 * z)[0].re < 0.0);
    }
}

#[test]
fn friction_threshold_matches_the_onset_of_instability() {
    for beta in [1.0, 10.0, 30.0] {
        let p = paper(0.0, beta);
        let (q_star, zeta_star) = friction_threshold(&p);
        assert!((q_star - (3.0 * beta).powf(0.25)).abs() < 1e-14);
        assert!((q_star - 0.75 * zeta_star).abs() < 1e-12);
        // Numerically: the smallest ζ with max_q Re λ₊ > 0, and where that happens.
        let peak = |z: f64| flat_peak(&paper(z, beta), 0.0, 4.0 * q_star).1;
        let zeta_num = bisect(peak, 0.5 * zeta_star, 1.5 * zeta_star);
        let q_num = flat_peak(&paper(zeta_num * (1.0 + 1e-9), beta), 0.0, 4.0 * q_star).0;
        assert!(
            (zeta_num - zeta_star).abs() < 1e-6 * zeta_star,
            "ζ*: {zeta_num} vs {zeta_star}"
        );
        assert!(
            (q_num - q_star).abs() < 1e-2 * q_star,
            "q*: {q_num} vs {q_star}"
        );
    }
}

#[test]
fn buckling_band_edge_is_root_of_the_growth_rate() {
    let p = paper(0.0, 0.0);
    for t in [-0.5, -2.0] {
        let edge = buckling_band(&p, t).unwrap();
        let numeric = bisect(|q| flat_roots(&p, t, q)[0].re, 0.1 * edge, 2.0 * edge);
        assert!((numeric - edge).abs() < 1e-9);
        assert!(
            flat_roots(&p, t, 0.5 * edge)[0].im.abs() < 1e-12,
            "reciprocal buckling does not travel"
        );
    }
    assert_eq!(buckling_band(&p, 1.0), None);
}

#[test]
fn ring_thresholds_and_frequencies() {
    let z2 = ring_threshold(&paper(0.0, 0.0), 1.0, 2);
    assert!((z2 - 3.0 / 5f64.sqrt()).abs() < 1e-10, "ζ_c(2) = {z2}");
    for r in [0.5, 1.0, 1.5] {
        for m in 2..=6 {
            let zc = ring_threshold(&paper(0.0, 0.0), r, m);
            let numeric = bisect(
                |z| ring_roots(&paper(z, 0.0), r, m)[0].re,
                0.5 * zc,
                2.0 * zc,
            );
            assert!(
                (numeric - zc).abs() < 1e-9 * zc,
                "r={r} m={m}: {numeric} vs {zc}"
            );
            let omega = ring_roots(&paper(zc, 0.0), r, m)[0].im;
            let expected = ring_threshold_frequency(&paper(0.0, 0.0), r, m);
            assert!(
                (omega.abs() - expected).abs() < 1e-8 * expected,
                "frequency {omega} vs {expected}"
            );
            assert!(omega < 0.0, "ζ > 0 waves travel towards increasing θ");
        }
    }
    assert!((ring_base_tension(&paper(0.0, 0.0), 2.0, 0.0) - 0.125).abs() < 1e-15);
}

#[test]
fn most_unstable_modes_at_zeta_four() {
    assert_eq!(most_unstable_mode(&paper(4.0, 15.0), 1.0), 3);
    assert_eq!(most_unstable_mode(&paper(4.0, 0.0), 1.0), 2);
    assert_eq!(
        most_unstable_mode(&paper(1.0, 0.0), 1.0),
        0,
        "below ζ_c(2) the ring is stable"
    );
    let map = phase_map(
        &Parameters::default(),
        1.0,
        "0:4:5".parse().unwrap(),
        "0:15:2".parse().unwrap(),
    );
    assert_eq!(map.len(), 10);
    assert_eq!(map[4], (4.0, 0.0, 2));
    assert_eq!(map[9], (4.0, 15.0, 3));
}

#[test]
fn grids_parse_and_reject_bad_ranges() {
    let g: Grid = "0:1:5".parse().unwrap();
    assert_eq!(g.values(), vec![0.0, 0.25, 0.5, 0.75, 1.0]);
    assert_eq!("2:2:1".parse::<Grid>().unwrap().values(), vec![2.0]);
    for bad in [
        "1:0:5", "0:1:0", "0:1", "a:1:3", "0:1:2.5", "0:nan:3", "1:1:3",
    ] {
        assert!(bad.parse::<Grid>().is_err(), "{bad} should be refused");
    }
}
