//! The contact barrier shared by self-contact and obstacles.

/// The barrier of incremental-potential contact, `b(r) = −(r − 1)² ln r` for `r < 1` and 0
/// beyond (r a distance in units of the thickness), and its first two derivatives: C² at
/// `r = 1`, infinite as `r → 0`.
pub(crate) fn barrier(r: f64) -> (f64, f64, f64) {
    if r >= 1.0 {
        return (0.0, 0.0, 0.0);
    }
    let (u, l) = (r - 1.0, r.ln());
    (
        -u * u * l,
        -2.0 * u * l - u * u / r,
        -2.0 * l - 4.0 * u / r + u * u / (r * r),
    )
}
