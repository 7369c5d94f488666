//! Self-intersection of a polyline (a diagnostic: without self-contact, strong activity
//! can drive a filament through itself).

use super::{Polyline, cross};
use crate::Vec2;

/// Whether two closed segments `[a, b]` and `[c, d]` intersect (touching counts).
pub fn segments_intersect(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let side = |p: Vec2, q: Vec2, r: Vec2| cross(q - p, r - p);
    let (d1, d2) = (side(c, d, a), side(c, d, b));
    let (d3, d4) = (side(a, b, c), side(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |p: Vec2, q: Vec2, r: Vec2, s: f64| {
        s == 0.0
            && r.x >= p.x.min(q.x)
            && r.x <= p.x.max(q.x)
            && r.y >= p.y.min(q.y)
            && r.y <= p.y.max(q.y)
    };
    on(c, d, a, d1) || on(c, d, b, d2) || on(a, b, c, d3) || on(a, b, d, d4)
}

/// Whether any two edges that do not share a vertex intersect. Edges are sorted by
/// their lowest x so that each is compared only with edges whose x-ranges overlap. A
/// periodic filament's edges are compared with each other and with their images one
/// period to either side (which is where a buckled filament meets its neighbours).
pub fn self_intersects(polyline: Polyline, points: &[Vec2]) -> bool {
    let m = polyline.edge_count();
    let edge = |k: usize| {
        let start = points[polyline.edge_vertices(k).0];
        (start, start + super::edge(polyline, points, k))
    };
    match polyline.period_index() {
        None => {
            let segments: Vec<(Vec2, Vec2)> = (0..m).map(edge).collect();
            any_crossing(&segments, |k, l| {
                let (a, b) = polyline.edge_vertices(k);
                let (c, d) = polyline.edge_vertices(l);
                a == c || a == d || b == c || b == d
            })
            .is_some()
        }
        Some(w) => {
            // Edges of the periods −1, 0 and 1, unwrapped index `u = k + (c + 1) m`.
            let segments: Vec<(Vec2, Vec2)> = (-1..=1)
                .flat_map(|c| {
                    (0..m).map(move |k| {
                        let (a, b) = edge(k);
                        let shift = points[w] * f64::from(c);
                        (a + shift, b + shift)
                    })
                })
                .collect();
            let central = m..2 * m;
            any_crossing(&segments, |u, v| {
                u.abs_diff(v) <= 1 || !(central.contains(&u) || central.contains(&v))
            })
            .is_some()
        }
    }
}

/// Whether any two of `segments` cross or touch, other than pairs `skip(k, l)` says
/// not to compare.
fn any_crossing(
    segments: &[(Vec2, Vec2)],
    skip: impl Fn(usize, usize) -> bool,
) -> Option<(usize, usize)> {
    let mut ranges: Vec<(f64, f64, usize)> = segments
        .iter()
        .enumerate()
        .map(|(k, (a, b))| (a.x.min(b.x), a.x.max(b.x), k))
        .collect();
    ranges.sort_by(|p, q| p.0.total_cmp(&q.0));
    for (i, &(_, hi, k)) in ranges.iter().enumerate() {
        let (a, b) = segments[k];
        for &(lo2, _, l) in &ranges[i + 1..] {
            if lo2 > hi {
                break;
            }
            let (c, d) = segments[l];
            if !skip(k, l) && segments_intersect(a, b, c, d) {
                return Some((k, l));
            }
        }
    }
    None
}

/// The first two of several filaments (of `polyline`, at `points`) that cross or touch
/// each other, if any (their own crossings aside).
pub fn crossing_filaments(polyline: Polyline, points: &[Vec2]) -> Option<(usize, usize)> {
    let segments: Vec<(Vec2, Vec2)> = (0..polyline.edge_count())
        .map(|k| {
            let (a, b) = polyline.edge_vertices(k);
            (points[a], points[b])
        })
        .collect();
    let filament = |k: usize| polyline.filament_of(polyline.edge_vertices(k).0);
    let (k, l) = any_crossing(&segments, |k, l| filament(k) == filament(l))?;
    let (a, b) = (filament(k), filament(l));
    Some((a.min(b), a.max(b)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figure_eight_intersects_and_circle_does_not() {
        let n = 64;
        let circle: Vec<Vec2> = (0..n)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / n as f64;
                Vec2::new(t.cos(), t.sin())
            })
            .collect();
        assert!(!self_intersects(Polyline::ring(n), &circle));
        let eight: Vec<Vec2> = (0..n)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / n as f64;
                Vec2::new(t.sin(), (2.0 * t).sin() * 0.5)
            })
            .collect();
        assert!(self_intersects(Polyline::ring(n), &eight));
        assert!(segments_intersect(
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 0.0)
        ));
        assert!(!segments_intersect(
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 1.0)
        ));
    }
}
