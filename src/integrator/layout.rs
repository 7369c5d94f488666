//! The band ordering of the Newton unknowns.

use super::kkt::BandLayout;
use crate::constraints::EdgeLengths;
use crate::ddg::Polyline;
use crate::forces::JACOBIAN_BAND;

/// The ordering of the Newton unknowns `(V, λ)` that makes the matrix banded: vertex by
/// vertex, `V_i` followed by the multipliers of the edges whose other vertex comes later
/// (on an open rod, the edge leaving vertex `i`). A vertex's tangential velocity has a
/// weak diagonal and, in stiff steps, takes its edge constraint's row as pivot: two
/// places down, that exchange widens `U` by two super-diagonals, where a multiplier
/// after the later of its vertices would be eight down. Forces couple
/// vertices at most [`JACOBIAN_BAND`] apart along the rod, so an open rod's matrix has
/// about `3 (JACOBIAN_BAND + 1)` sub- and super-diagonals. A ring is visited zig-zag,
/// `0, n−1, 1, n−2, …`, which keeps its periodic wrap inside a band twice as wide
/// (rather than in a dense border, whose Schur complement loses digits to the soft
/// modes of the cut-open ring); a periodic filament the same way, after its period
/// vector; several filaments one after another. `None` with gauge rows, which couple
/// every vertex.
pub(super) fn band_layout(
    polyline: Polyline,
    constraints: &EdgeLengths,
    gauge: usize,
) -> Option<BandLayout> {
    let vertices = polyline.vertices;
    if gauge > 0 || polyline.filament_vertices() < 4 * JACOBIAN_BAND {
        return None;
    }
    let (n, m) = (polyline.entries(), constraints.len());
    // A periodic filament's period vector couples only to the vertices at its seam,
    // where the zig-zag starts: it goes first.
    // Filament by filament, each ring zig-zag within its own vertices.
    let per = polyline.filament_vertices();
    let visits: Vec<usize> = polyline
        .period_index()
        .into_iter()
        .chain((0..vertices).map(|i| {
            let (start, k) = (i - i % per, i % per);
            start
                + match (polyline.is_cyclic(), k % 2) {
                    (false, _) => k,
                    (true, 0) => k / 2,
                    (true, _) => per - 1 - k / 2,
                }
        }))
        .collect();
    let mut visited_at = vec![0; n];
    for (k, &i) in visits.iter().enumerate() {
        visited_at[i] = k;
    }
    // Each multiplier follows the first visited of its edge's two vertices.
    let mut multipliers_after = vec![Vec::new(); n];
    for j in 0..m {
        let (a, b) = constraints.vertices(j);
        let first = if visited_at[b] < visited_at[a] { b } else { a };
        multipliers_after[first].push(j);
    }
    let mut order = vec![0; 2 * n + m];
    let mut next = 0;
    for &i in &visits {
        for unknown in [2 * i, 2 * i + 1]
            .into_iter()
            .chain(multipliers_after[i].iter().map(|j| 2 * n + j))
        {
            order[unknown] = next;
            next += 1;
        }
    }
    Some(BandLayout { order })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every unknown has one place; each edge's multiplier comes right after the
    /// velocity of the first visited of its two vertices (on a ring, after the zig-zag's
    /// earlier vertex on either side), and every coupling of neighbouring vertices stays
    /// within the band.
    #[test]
    fn each_multiplier_follows_the_first_of_its_vertices() {
        for polyline in [Polyline::ring(40), Polyline::ring(41), Polyline::open(40)] {
            let n = polyline.vertices;
            let points = crate::shapes::ring(1.0, n, &[]);
            let constraints =
                EdgeLengths::new(&crate::rod::RestShape::from_points(polyline, &points), &[]);
            let order = band_layout(polyline, &constraints, 0)
                .expect("banded")
                .order;
            let mut places = order.clone();
            places.sort_unstable();
            assert_eq!(places, (0..order.len()).collect::<Vec<_>>());
            for j in 0..constraints.len() {
                let (a, b) = constraints.vertices(j);
                let (first, second) = (
                    order[2 * a].min(order[2 * b]),
                    order[2 * a].max(order[2 * b]),
                );
                let place = order[2 * n + j];
                assert!(
                    place > first + 1 && place <= first + 3,
                    "{polyline:?} edge {j}"
                );
                assert!(place < second, "{polyline:?} edge {j}");
                assert!(
                    second - first <= 7,
                    "{polyline:?} edge {j}: {first}, {second}"
                );
            }
        }
    }
}
