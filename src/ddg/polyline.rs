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
            Closure::Closed => Some(((i + n - 1) % n, (i + 1) % n)),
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
            Closure::Closed => Some(j.rem_euclid(n) as usize),
            Closure::Open => (0..n).contains(&j).then_some(j as usize),
        }
    }

    /// The vertices that carry a turning angle, in increasing order.
    pub fn hinges(self) -> impl Iterator<Item = usize> {
        let (start, end) = match self.closure {
            Closure::Closed => (0, self.vertices),
            Closure::Open => (1, self.vertices.saturating_sub(1)),
        };
        start..end
    }
}
