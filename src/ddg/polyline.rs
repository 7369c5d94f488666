//! Topology of a polyline: how many vertices, and whether it closes into a ring.

/// Whether the polyline closes on itself.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Closure {
    /// A ring: edge `N − 1` joins vertex `N − 1` back to vertex 0.
    Closed,
    /// An open filament with two ends, vertex 0 and vertex `N − 1`.
    Open,
}

/// The topology of a planar polyline of `vertices` points.
///
/// A ring has `N` edges and a turning angle at every vertex; an open filament has
/// `N − 1` edges and turning angles at its `N − 2` interior vertices ("hinges").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Polyline {
    /// Number of vertices `N`.
    pub vertices: usize,
    /// Ring or open filament.
    pub closure: Closure,
}

impl Polyline {
    /// A closed polyline (ring) of `n` vertices.
    pub fn ring(n: usize) -> Self {
        Self {
            vertices: n,
            closure: Closure::Closed,
        }
    }

    /// An open polyline of `n` vertices.
    pub fn open(n: usize) -> Self {
        Self {
            vertices: n,
            closure: Closure::Open,
        }
    }

    /// Whether this is a ring.
    pub fn is_closed(self) -> bool {
        self.closure == Closure::Closed
    }

    /// Number of edges: `N` on a ring, `N − 1` on an open filament.
    pub fn edge_count(self) -> usize {
        match self.closure {
            Closure::Closed => self.vertices,
            Closure::Open => self.vertices.saturating_sub(1),
        }
    }

    /// The two vertices `(k, k + 1)` of edge `k` (modulo `N` on a ring).
    #[inline]
    pub fn edge_vertices(self, k: usize) -> (usize, usize) {
        let next = if k + 1 == self.vertices { 0 } else { k + 1 };
        (k, next)
    }

    /// The edge that ends at vertex `i`, if any.
    #[inline]
    pub fn edge_before(self, i: usize) -> Option<usize> {
        match (self.closure, i) {
            (Closure::Open, 0) => None,
            (Closure::Closed, 0) => Some(self.vertices - 1),
            _ => Some(i - 1),
        }
    }

    /// The edge that starts at vertex `i`, if any.
    #[inline]
    pub fn edge_after(self, i: usize) -> Option<usize> {
        if self.closure == Closure::Open && i + 1 == self.vertices {
            None
        } else {
            Some(i)
        }
    }

    /// The previous and next vertex of `i`, if `i` is a hinge (has both).
    #[inline]
    pub fn neighbours(self, i: usize) -> Option<(usize, usize)> {
        let n = self.vertices;
        match self.closure {
            // Comparisons rather than `%`: an integer division costs tens of cycles, and
            // this runs several times per hinge per force evaluation.
            Closure::Closed => Some((
                if i == 0 { n - 1 } else { i - 1 },
                if i + 1 == n { 0 } else { i + 1 },
            )),
            Closure::Open if i == 0 || i + 1 >= n => None,
            Closure::Open => Some((i - 1, i + 1)),
        }
    }

    /// Vertex `i + offset`, wrapped on a ring; `None` past the ends of an open filament.
    #[inline]
    pub fn offset(self, i: usize, offset: isize) -> Option<usize> {
        let n = self.vertices as isize;
        let j = i as isize + offset;
        match self.closure {
            // One wrap each way without an integer division (offsets are small).
            Closure::Closed => Some(match j {
                j if j < -n || j >= 2 * n => j.rem_euclid(n),
                j if j < 0 => j + n,
                j if j >= n => j - n,
                j => j,
            } as usize),
            Closure::Open => (0..n).contains(&j).then_some(j as usize),
        }
    }

    /// The vertices that carry a turning angle, in increasing order.
    pub fn hinges(self) -> std::ops::Range<usize> {
        let (start, end) = match self.closure {
            Closure::Closed => (0, self.vertices),
            Closure::Open => (1, self.vertices.saturating_sub(1)),
        };
        start..end
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Neighbours and offsets wrap on a ring exactly as modular arithmetic does, for
    /// offsets within one turn (the division-free branches) and beyond.
    #[test]
    fn ring_indices_wrap_modulo_n() {
        for n in [1usize, 2, 3, 5, 8] {
            let ring = Polyline::ring(n);
            for i in 0..n {
                let expected = ((i + n - 1) % n, (i + 1) % n);
                assert_eq!(ring.neighbours(i), Some(expected), "n = {n}, i = {i}");
                for offset in -3 * n as isize..=3 * n as isize {
                    let j = (i as isize + offset).rem_euclid(n as isize) as usize;
                    assert_eq!(ring.offset(i, offset), Some(j), "n = {n}, {i} + {offset}");
                }
            }
            let open = Polyline::open(n);
            assert_eq!(open.offset(0, -1), None);
            assert_eq!(open.offset(n - 1, 1), None);
        }
    }
}
