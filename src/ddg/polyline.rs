//! Topology of a polyline: how many vertices, whether it closes into a ring or repeats
//! periodically, which of its vertices are hinges (carry a turning angle), and how many
//! filaments of that topology it holds.

/// Whether the polyline closes on itself.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Closure {
    /// A ring: edge `N − 1` joins vertex `N − 1` back to vertex 0.
    Closed,
    /// An open filament with two ends, vertex 0 and vertex `N − 1`.
    Open,
    /// A periodic filament: vertex `N` is vertex 0 one period along, `x_0 + W` with the
    /// period vector `W = (P, 0)`, so edge `N − 1` joins vertex `N − 1` to `x_0 + W`. Its
    /// topology is a ring's; the period is an unknown like a vertex, carried as one more
    /// entry of the vertex arrays ([`Polyline::period_index`]), with no mass and its `y`
    /// held at 0.
    Periodic,
}

/// The topology of a planar polyline of `vertices` points.
///
/// A ring has `N` edges and a turning angle at every vertex; an open filament has
/// `N − 1` edges and turning angles at its `N − 2` interior vertices ("hinges"), and at
/// an end whose tangent is held (a clamp): that end vertex turns from the held tangent,
/// a fixed "ghost" edge before vertex 0 or after vertex `N − 1`, to its own edge.
///
/// It may hold several filaments of one topology ([`repeated`](Self::repeated)): `F`
/// rings, or `F` free open filaments, of `n = N/F` vertices each, one after another in
/// the vertex arrays (filament `f` at vertices `f n … f n + n − 1`, its edges likewise
/// after the edges of the filaments before it). Neighbours, offsets, edges and hinges
/// stay within a filament.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Polyline {
    /// Number of vertices `N` (of all its filaments).
    pub vertices: usize,
    /// Ring or open filament.
    pub closure: Closure,
    /// Whether the tangent is held at the start (vertex 0) and at the end (vertex
    /// `N − 1`) of an open filament, making the end vertex a hinge. Never on a ring.
    pub held_tangents: [bool; 2],
    /// Number of filaments `F` (1 unless [`repeated`](Self::repeated)); 32 bits, so that
    /// the topology, passed by value everywhere, stays two machine words.
    filaments: u32,
}

impl Polyline {
    /// A closed polyline (ring) of `n` vertices.
    pub fn ring(n: usize) -> Self {
        Self {
            vertices: n,
            closure: Closure::Closed,
            held_tangents: [false; 2],
            filaments: 1,
        }
    }

    /// A periodic polyline of `n` vertices per period (its vertex arrays hold `n + 1`
    /// entries: the vertices and the period vector).
    pub fn periodic(n: usize) -> Self {
        Self {
            vertices: n,
            closure: Closure::Periodic,
            held_tangents: [false; 2],
            filaments: 1,
        }
    }

    /// An open polyline of `n` vertices, free to turn at both ends.
    pub fn open(n: usize) -> Self {
        Self {
            vertices: n,
            closure: Closure::Open,
            held_tangents: [false; 2],
            filaments: 1,
        }
    }

    /// Number of filaments `F`.
    #[inline]
    pub fn filaments(self) -> usize {
        self.filaments as usize
    }

    /// `count` filaments of this topology, one after another in the vertex arrays.
    ///
    /// # Panics
    /// On a periodic filament, on one with held tangents, or on one already repeated.
    pub fn repeated(self, count: usize) -> Self {
        assert!(
            !self.is_periodic() && !self.held_tangents.contains(&true) && self.filaments == 1,
            "only free rings and open filaments repeat"
        );
        assert!(count >= 1, "at least one filament");
        let vertices = self.vertices * count;
        assert!(
            u32::try_from(vertices).is_ok(),
            "fewer than 2³² vertices in all"
        );
        Self {
            vertices,
            filaments: count as u32,
            ..self
        }
    }

    /// Vertices per filament, `n = N/F`.
    #[inline]
    pub fn filament_vertices(self) -> usize {
        // In 32 bits, which divide several times faster (no filament has 2³² vertices).
        (self.vertices as u32 / self.filaments) as usize
    }

    /// Edges per filament: a ring's vertices, one fewer on an open filament.
    #[inline]
    fn filament_edges(self) -> usize {
        let n = self.filament_vertices();
        match self.closure {
            Closure::Open => n.saturating_sub(1),
            _ => n,
        }
    }

    /// The filament vertex `i` belongs to.
    #[inline]
    pub fn filament_of(self, i: usize) -> usize {
        self.local(i).0
    }

    /// The vertices of filament `f`.
    pub fn filament_range(self, f: usize) -> std::ops::Range<usize> {
        let n = self.filament_vertices();
        f * n..(f + 1) * n
    }

    /// The edges of filament `f`.
    pub fn filament_edge_range(self, f: usize) -> std::ops::Range<usize> {
        let m = self.filament_edges();
        f * m..(f + 1) * m
    }

    /// This polyline, if it holds one filament, as such: its indexing then skips the
    /// test for several (the compiler sees the count), which is what keeps the hot loops
    /// of one filament as fast as before there could be several.
    #[inline(always)]
    pub fn one_filament(self) -> Option<Self> {
        (self.filaments == 1).then_some(Self {
            filaments: 1,
            ..self
        })
    }

    /// The same topology as one filament of `n = N/F` vertices.
    pub fn single(self) -> Self {
        Self {
            vertices: self.filament_vertices(),
            filaments: 1,
            ..self
        }
    }

    /// This open polyline with its tangent held at the start and/or the end (clamps).
    ///
    /// # Panics
    /// On a ring or a periodic filament, or with fewer than two vertices.
    pub fn holding_tangents(self, held: [bool; 2]) -> Self {
        assert!(
            !held.contains(&true) || (!self.is_cyclic() && self.vertices >= 2),
            "only an open polyline of two or more vertices has ends to hold"
        );
        Self {
            held_tangents: held,
            ..self
        }
    }

    /// Whether this is a ring.
    pub fn is_closed(self) -> bool {
        self.closure == Closure::Closed
    }

    /// Whether this is a periodic filament.
    pub fn is_periodic(self) -> bool {
        self.closure == Closure::Periodic
    }

    /// Whether the vertex indices wrap around (a ring or a periodic filament): every
    /// vertex has two neighbours and is a hinge.
    #[inline]
    pub fn is_cyclic(self) -> bool {
        self.closure != Closure::Open
    }

    /// The entry of the vertex arrays that holds the period vector `W = (P, 0)` of a
    /// periodic filament (its position; its velocity `(Ṗ, 0)`): `N`, after the vertices.
    #[inline]
    pub fn period_index(self) -> Option<usize> {
        self.is_periodic().then_some(self.vertices)
    }

    /// Entries of the vertex arrays (positions, velocities, forces): the vertices, and
    /// the period vector of a periodic filament.
    #[inline]
    pub fn entries(self) -> usize {
        self.vertices + usize::from(self.is_periodic())
    }

    /// The vertices among the entries `x` of a vertex array: all of them but a periodic
    /// filament's period vector, which is no point of the plane.
    #[inline]
    pub fn vertices_of<T>(self, x: &[T]) -> &[T] {
        &x[..self.vertices]
    }

    /// The vertices among the entries `x` of a vertex array, to change (see
    /// [`vertices_of`](Self::vertices_of)).
    #[inline]
    pub fn vertices_of_mut<T>(self, x: &mut [T]) -> &mut [T] {
        &mut x[..self.vertices]
    }

    /// Number of edges: `N` on a ring or per period, `N − 1` on an open filament (`N − F`
    /// on `F` of them).
    pub fn edge_count(self) -> usize {
        match self.closure {
            Closure::Closed | Closure::Periodic => self.vertices,
            Closure::Open => self.vertices.saturating_sub(self.filaments()),
        }
    }

    /// How many periods along the image of vertex `i + offset` that a term anchored at
    /// vertex `i` touches lies (`⌊(i + offset)/N⌋`): on a periodic filament, `−1` for
    /// `x_{N−1} − W` seen from vertex 0, `+1` for `x_0 + W` seen from vertex `N − 1`; 0
    /// everywhere on rings and open filaments. Every term of a force is a function of
    /// the positions around its anchor, unwrapped this way; its gradient with respect to
    /// the period vector is the sum of its gradients at the images, times their images.
    #[inline(always)]
    pub fn image(self, i: usize, offset: isize) -> f64 {
        if !self.is_periodic() {
            return 0.0;
        }
        let j = i as isize + offset;
        let n = self.vertices as isize;
        if j < 0 {
            -1.0
        } else if j >= n {
            1.0
        } else {
            0.0
        }
    }

    /// Vertex `i + offset` and its image as a term anchored at vertex `i` sees it (see
    /// [`image`](Self::image)); `None` past the ends of an open filament.
    #[inline(always)]
    pub fn imaged(self, i: usize, offset: isize) -> Option<(usize, f64)> {
        Some((self.offset(i, offset)?, self.image(i, offset)))
    }

    /// The value of a vertex field (positions or velocities) at vertex `i + offset` as a
    /// term anchored at vertex `i` sees it: `u_j + image · u_W` (see
    /// [`image`](Self::image)); `None` past the ends of an open filament.
    #[inline]
    pub fn unwrapped(self, u: &[crate::Vec2], i: usize, offset: isize) -> Option<crate::Vec2> {
        let (j, image) = self.imaged(i, offset)?;
        Some(self.at_image(u, j, image))
    }

    /// Vertex `j`'s value of a vertex field seen `image` periods along, `u_j + image · u_W`
    /// (`u_j` on rings and open filaments, whose images are 0).
    #[inline]
    pub fn at_image(self, u: &[crate::Vec2], j: usize, image: f64) -> crate::Vec2 {
        match self.period_index() {
            Some(w) if image != 0.0 => u[j] + u[w] * image,
            _ => u[j],
        }
    }

    /// The two vertices `(k, k + 1)` of edge `k` (modulo `N` on a ring; within its
    /// filament on several).
    #[inline(always)]
    pub fn edge_vertices(self, k: usize) -> (usize, usize) {
        if self.filaments > 1 {
            return self.filament_edge_vertices(k);
        }
        let next = if k + 1 == self.vertices { 0 } else { k + 1 };
        (k, next)
    }

    /// [`edge_vertices`](Self::edge_vertices) on several filaments (out of line, so that
    /// one filament's indexing stays as short as it is without them).
    #[cold]
    #[inline(never)]
    fn filament_edge_vertices(self, k: usize) -> (usize, usize) {
        let (n, m) = (self.filament_vertices(), self.filament_edges() as u32);
        let (f, j) = ((k as u32 / m) as usize, (k as u32 % m) as usize);
        let start = f * n;
        (start + j, start + if j + 1 == n { 0 } else { j + 1 })
    }

    /// The edge that ends at vertex `i`, if any.
    #[inline(always)]
    pub fn edge_before(self, i: usize) -> Option<usize> {
        if self.filaments > 1 {
            return self.filament_edge(i, Self::edge_before_one);
        }
        self.edge_before_one(i)
    }

    /// [`edge_before`](Self::edge_before) on one filament.
    #[inline(always)]
    fn edge_before_one(self, i: usize) -> Option<usize> {
        match (self.closure, i) {
            (Closure::Open, 0) => None,
            (_, 0) => Some(self.vertices - 1),
            _ => Some(i - 1),
        }
    }

    /// The edge that starts at vertex `i`, if any.
    #[inline(always)]
    pub fn edge_after(self, i: usize) -> Option<usize> {
        if self.filaments > 1 {
            return self.filament_edge(i, Self::edge_after_one);
        }
        self.edge_after_one(i)
    }

    /// [`edge_after`](Self::edge_after) on one filament.
    #[inline(always)]
    fn edge_after_one(self, i: usize) -> Option<usize> {
        if self.closure == Closure::Open && i + 1 == self.vertices {
            None
        } else {
            Some(i)
        }
    }

    /// The edges that end and that start at vertex `i`, if any ([`edge_before`],
    /// [`edge_after`]).
    ///
    /// [`edge_before`]: Self::edge_before
    /// [`edge_after`]: Self::edge_after
    #[inline(always)]
    pub fn edges_around(self, i: usize) -> (Option<usize>, Option<usize>) {
        if self.filaments > 1 {
            return (self.edge_before(i), self.edge_after(i));
        }
        (self.edge_before_one(i), self.edge_after_one(i))
    }

    /// The edge `edge` (of one filament's topology) gives for vertex `i` within its
    /// filament, numbered among all the edges.
    #[cold]
    #[inline(never)]
    fn filament_edge(self, i: usize, edge: fn(Self, usize) -> Option<usize>) -> Option<usize> {
        let (f, j) = self.local(i);
        edge(self.single(), j).map(|k| k + f * self.filament_edges())
    }

    /// [`neighbours`](Self::neighbours) on several filaments.
    #[cold]
    #[inline(never)]
    fn filament_neighbours(self, i: usize) -> Option<(usize, usize)> {
        let (start, j) = self.located(i);
        let (p, q) = self.single().neighbours(j)?;
        Some((start + p, start + q))
    }

    /// [`offset`](Self::offset) on several filaments.
    #[cold]
    #[inline(never)]
    fn filament_offset(self, i: usize, offset: isize) -> Option<usize> {
        let (start, j) = self.located(i);
        self.single().offset(j, offset).map(|k| start + k)
    }

    /// [`is_hinge`](Self::is_hinge) on several filaments.
    #[cold]
    #[inline(never)]
    fn filament_is_hinge(self, i: usize) -> bool {
        i < self.vertices && self.single().is_hinge(self.local(i).1)
    }

    /// Vertex `i`'s filament and its index within it.
    #[inline]
    fn local(self, i: usize) -> (usize, usize) {
        let n = self.filament_vertices() as u32;
        ((i as u32 / n) as usize, (i as u32 % n) as usize)
    }

    /// The first vertex of vertex `i`'s filament, and `i`'s index within it.
    #[inline]
    fn located(self, i: usize) -> (usize, usize) {
        let (f, j) = self.local(i);
        (f * self.filament_vertices(), j)
    }

    /// The previous and next vertex of `i`, if it has both.
    #[inline(always)]
    pub fn neighbours(self, i: usize) -> Option<(usize, usize)> {
        if self.filaments > 1 {
            return self.filament_neighbours(i);
        }
        self.neighbours_one(i)
    }

    /// [`neighbours`](Self::neighbours) on one filament.
    #[inline(always)]
    fn neighbours_one(self, i: usize) -> Option<(usize, usize)> {
        let n = self.vertices;
        match self.closure {
            // Comparisons rather than `%`: an integer division costs tens of cycles, and
            // this runs several times per hinge per force evaluation.
            Closure::Closed | Closure::Periodic => Some((
                if i == 0 { n - 1 } else { i - 1 },
                if i + 1 == n { 0 } else { i + 1 },
            )),
            Closure::Open if i == 0 || i + 1 >= n => None,
            Closure::Open => Some((i - 1, i + 1)),
        }
    }

    /// Vertex `i + offset`, wrapped on a ring or a periodic filament; `None` past the
    /// ends of an open filament (within its filament on several).
    #[inline(always)]
    pub fn offset(self, i: usize, offset: isize) -> Option<usize> {
        if self.filaments > 1 {
            return self.filament_offset(i, offset);
        }
        self.offset_one(i, offset)
    }

    /// [`offset`](Self::offset) on one filament.
    #[inline(always)]
    fn offset_one(self, i: usize, offset: isize) -> Option<usize> {
        let n = self.vertices as isize;
        let j = i as isize + offset;
        match self.closure {
            // One wrap each way without an integer division (offsets are small).
            Closure::Closed | Closure::Periodic => Some(match j {
                j if j < -n || j >= 2 * n => j.rem_euclid(n),
                j if j < 0 => j + n,
                j if j >= n => j - n,
                j => j,
            } as usize),
            Closure::Open => (0..n).contains(&j).then_some(j as usize),
        }
    }

    /// The vertices that carry a turning angle, in increasing order: every vertex of a
    /// ring or a periodic filament; the interior vertices of an open filament, and its
    /// ends whose tangents are held.
    pub fn hinges(self) -> impl Iterator<Item = usize> + Clone {
        self.hinge_ranges().flatten()
    }

    /// The hinges as runs of consecutive vertices, in increasing order: one per open
    /// filament, one for all rings.
    pub fn hinge_ranges(self) -> impl Iterator<Item = std::ops::Range<usize>> + Clone {
        let (runs, n) = match self.closure {
            Closure::Open => (self.filaments(), self.filament_vertices()),
            _ => (1, self.vertices),
        };
        let one = self.single_hinges(n);
        (0..runs).map(move |f| one.start + f * n..one.end + f * n)
    }

    /// The hinges of one filament of `n` vertices.
    fn single_hinges(self, n: usize) -> std::ops::Range<usize> {
        let (start, end) = match self.closure {
            Closure::Closed | Closure::Periodic => (0, n),
            Closure::Open => (
                usize::from(!self.held_tangents[0]),
                n.saturating_sub(usize::from(!self.held_tangents[1])),
            ),
        };
        start..end.max(start)
    }

    /// Whether vertex `i` carries a turning angle.
    #[inline(always)]
    pub fn is_hinge(self, i: usize) -> bool {
        if self.filaments > 1 {
            return self.filament_is_hinge(i);
        }
        self.is_hinge_one(i)
    }

    /// [`is_hinge`](Self::is_hinge) on one filament.
    #[inline(always)]
    fn is_hinge_one(self, i: usize) -> bool {
        i < self.vertices
            && match self.closure {
                Closure::Closed | Closure::Periodic => true,
                Closure::Open => {
                    (i > 0 || self.held_tangents[0])
                        && (i + 1 < self.vertices || self.held_tangents[1])
                }
            }
    }

    /// The vertices `(before, i, after)` whose positions the turning angle at hinge `i`
    /// depends on; at a held end the end vertex stands in for the missing neighbour
    /// (the ghost edge is fixed, so the angle does not depend on it). `None` if `i` is
    /// not a hinge.
    #[inline(always)]
    pub fn hinge_stencil(self, i: usize) -> Option<[usize; 3]> {
        if self.filaments > 1 {
            return self.filament_hinge_stencil(i);
        }
        if let Some((p, n)) = self.neighbours_one(i) {
            return Some([p, i, n]);
        }
        if !self.is_hinge_one(i) {
            return None;
        }
        // An end whose tangent is held, with a neighbour on one side (two or more vertices).
        Some(if i == 0 { [0, 0, 1] } else { [i - 1, i, i] })
    }

    /// The nearest hinges on either side of hinge `i` (`i` itself on a side without
    /// one): the stencil of a central difference of a hinge field, one-sided at the
    /// first and last hinges of an open filament.
    #[inline(always)]
    pub fn hinge_neighbours(self, i: usize) -> (usize, usize) {
        if self.filaments > 1 {
            return self.filament_hinge_neighbours(i);
        }
        let prev = self
            .offset_one(i, -1)
            .filter(|&p| self.is_hinge_one(p))
            .unwrap_or(i);
        let next = self
            .offset_one(i, 1)
            .filter(|&n| self.is_hinge_one(n))
            .unwrap_or(i);
        (prev, next)
    }

    /// [`hinge_stencil`](Self::hinge_stencil) on several filaments.
    #[cold]
    #[inline(never)]
    fn filament_hinge_stencil(self, i: usize) -> Option<[usize; 3]> {
        let (start, j) = self.located(i);
        let [a, b, c] = self.single().hinge_stencil(j)?;
        Some([start + a, start + b, start + c])
    }

    /// [`hinge_neighbours`](Self::hinge_neighbours) on several filaments.
    #[cold]
    #[inline(never)]
    fn filament_hinge_neighbours(self, i: usize) -> (usize, usize) {
        let (start, j) = self.located(i);
        let (p, n) = self.single().hinge_neighbours(j);
        (start + p, start + n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Vec2;

    fn hinges(p: Polyline) -> Vec<usize> {
        p.hinges().collect()
    }

    /// Several filaments: each keeps its neighbours, offsets, edges and hinges to itself.
    #[test]
    fn repeated_filaments_keep_to_themselves() {
        let rings = Polyline::ring(4).repeated(3);
        assert_eq!((rings.vertices, rings.edge_count()), (12, 12));
        assert_eq!(rings.neighbours(4), Some((7, 5)));
        assert_eq!(rings.neighbours(11), Some((10, 8)));
        assert_eq!(rings.offset(9, -2), Some(11));
        assert_eq!(rings.edge_vertices(7), (7, 4));
        assert_eq!(
            (rings.edge_before(8), rings.edge_after(8)),
            (Some(11), Some(8))
        );
        assert_eq!(hinges(rings), (0..12).collect::<Vec<_>>());
        let lines = Polyline::open(4).repeated(3);
        assert_eq!(lines.edge_count(), 9);
        assert_eq!(lines.edge_vertices(3), (4, 5));
        assert_eq!(lines.edge_vertices(5), (6, 7));
        assert_eq!((lines.edge_before(4), lines.edge_after(4)), (None, Some(3)));
        assert_eq!((lines.edge_before(7), lines.edge_after(7)), (Some(5), None));
        assert_eq!(lines.neighbours(4), None);
        assert_eq!(lines.neighbours(5), Some((4, 6)));
        assert_eq!(lines.offset(5, -2), None);
        assert_eq!(hinges(lines), vec![1, 2, 5, 6, 9, 10]);
        assert!(!lines.is_hinge(8) && lines.is_hinge(9));
        assert_eq!(
            lines.hinge_ranges().collect::<Vec<_>>(),
            vec![1..3, 5..7, 9..11]
        );
        assert_eq!((lines.filament_of(7), lines.filament_range(2)), (1, 8..12));
    }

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

    /// Held tangents add the end vertices to the hinges, with the end vertex standing
    /// in for its missing neighbour; central differences become one-sided at the ends.
    #[test]
    fn held_ends_are_hinges() {
        let free = Polyline::open(5);
        assert_eq!(hinges(free), (1..4).collect::<Vec<_>>());
        assert_eq!(free.hinge_stencil(0), None);
        assert_eq!(free.hinge_neighbours(1), (1, 2));
        let start = free.holding_tangents([true, false]);
        assert_eq!(hinges(start), (0..4).collect::<Vec<_>>());
        assert_eq!(start.hinge_stencil(0), Some([0, 0, 1]));
        assert_eq!(start.hinge_neighbours(0), (0, 1));
        assert_eq!(start.hinge_neighbours(1), (0, 2));
        assert_eq!(start.hinge_neighbours(3), (2, 3));
        let both = free.holding_tangents([true, true]);
        assert_eq!(hinges(both), (0..5).collect::<Vec<_>>());
        assert_eq!(both.hinge_stencil(4), Some([3, 4, 4]));
        assert_eq!(
            hinges(Polyline::open(2).holding_tangents([true, true])),
            (0..2).collect::<Vec<_>>()
        );
        assert_eq!(hinges(Polyline::open(3)), (1..2).collect::<Vec<_>>());
        assert_eq!(Polyline::open(3).hinge_neighbours(1), (1, 1));
        assert_eq!(hinges(Polyline::open(1)), (1..1).collect::<Vec<_>>());
        assert_eq!(Polyline::ring(4).hinge_neighbours(0), (3, 1));
    }

    /// A periodic filament has a ring's topology, one more entry (the period vector) in
    /// its arrays, and images across the seam only.
    #[test]
    fn periodic_filaments_wrap_with_images() {
        let p = Polyline::periodic(6);
        assert_eq!(
            (p.edge_count(), p.entries(), p.period_index()),
            (6, 7, Some(6))
        );
        assert_eq!(hinges(p), (0..6).collect::<Vec<_>>());
        assert!(!p.is_hinge(6) && p.is_cyclic() && !p.is_closed());
        assert_eq!(p.neighbours(0), Some((5, 1)));
        assert_eq!(p.edge_vertices(5), (5, 0));
        assert_eq!(
            (p.image(0, -1), p.image(0, 0), p.image(5, 1)),
            (-1.0, 0.0, 1.0)
        );
        assert_eq!(
            (p.image(1, -2), p.image(4, 2), p.image(3, 2)),
            (-1.0, 1.0, 0.0)
        );
        let u: Vec<Vec2> = (0..7).map(|i| Vec2::new(i as f64, 0.5)).collect();
        assert_eq!(p.unwrapped(&u, 0, -1), Some(Vec2::new(5.0 - 6.0, 0.0)));
        assert_eq!(p.unwrapped(&u, 5, 1), Some(Vec2::new(6.0, 1.0)));
        assert_eq!(Polyline::ring(6).image(0, -1), 0.0);
        assert_eq!(Polyline::ring(6).entries(), 6);
    }
}
