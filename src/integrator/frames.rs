//! Co-rotating vertex frames, in which the Newton matrix is factorised and applied.

use super::kkt::KktSolver;
use crate::constraints::Support;
use crate::ddg::Polyline;
use crate::{Mat2, Vec2};

/// Per-vertex frames `R_i = [t_i, J t_i]` with `t_i` the unit bisector of the edges at
/// vertex `i`.
///
/// The Newton matrix is factorised in these frames, `J_loc = Dᵀ J D` with `D` the
/// block-diagonal frame rotations, and applied with the frames of the current iterate.
/// Every force and constraint is rotation-equivariant, so `J_loc` is unchanged by rigid
/// motions and barely changed by local rotations of the filament: a factorisation stays
/// a good approximate inverse while the rod translates, spins or carries travelling
/// waves, and is refreshed far less often than a matrix kept in the lab frame.
pub(super) fn update_frames(
    polyline: Polyline,
    edges: &[Vec2],
    supports: &[Support],
    frames: &mut [Mat2],
) {
    for (i, frame) in frames.iter_mut().enumerate() {
        // Held vertices keep lab-fixed frames whose second axis is the held direction.
        match supports[i] {
            Support::Free => {}
            Support::Fixed { .. } => {
                *frame = Mat2::identity();
                continue;
            }
            Support::Across { normal } => {
                *frame = Mat2::new(normal.y, normal.x, -normal.x, normal.y);
                continue;
            }
        }
        let (before, after) = polyline.edges_around(i);
        let (before, after) = (before.map(|k| edges[k]), after.map(|k| edges[k]));
        let mut t = before.unwrap_or_default() + after.unwrap_or_default();
        let mut length_squared = t.norm_squared();
        if length_squared <= f64::MIN_POSITIVE {
            t = after.or(before).unwrap_or_else(Vec2::x);
            length_squared = t.norm_squared();
        }
        // One division for both components.
        let t = t * (1.0 / length_squared.sqrt());
        *frame = Mat2::new(t.x, -t.y, t.y, t.x);
    }
}

/// The Newton right-hand side `−r` in the vertex frames: `−R_iᵀ r_i` for each vertex's
/// components of the residual `r`, the multiplier components negated (they are scalars).
pub(super) fn negate_into_frames(r: &mut [f64], frames: &[Mat2]) {
    let (vertices, multipliers) = r.split_at_mut(2 * frames.len());
    for (v, frame) in vertices.chunks_exact_mut(2).zip(frames) {
        let w = frame.transpose() * -Vec2::new(v[0], v[1]);
        (v[0], v[1]) = (w.x, w.y);
    }
    for x in multipliers {
        *x = -*x;
    }
}

/// Rotates each vertex's components of a correction out of its frame (`R_i d_i`), and
/// returns the largest of them in magnitude.
pub(super) fn rotate_out_of_frames(r: &mut [f64], frames: &[Mat2]) -> f64 {
    let mut largest: f64 = 0.0;
    for (v, frame) in r.chunks_exact_mut(2).zip(frames) {
        let w = frame * Vec2::new(v[0], v[1]);
        (v[0], v[1]) = (w.x, w.y);
        largest = largest.max(w.amax());
    }
    largest
}

/// The local DOFs a support holds (in its vertex frame): both for a fixed vertex, the
/// second (the held direction) for one held across a direction.
pub(super) fn held_local_dofs(s: &Support) -> [bool; 2] {
    match s {
        Support::Free => [false, false],
        Support::Fixed { .. } => [true, true],
        Support::Across { .. } => [false, true],
    }
}

/// Pushes Newton-matrix entries transformed into the vertex frames (`Dᵀ J D`), leaving
/// out the rows of held local DOFs (which get identity rows instead).
pub(super) struct FramedAssembly<'a> {
    pub kkt: &'a mut KktSolver,
    pub frames: &'a [Mat2],
    pub held: &'a [[bool; 2]],
}

impl FramedAssembly<'_> {
    /// A 2×2 block coupling vertex rows `a` to vertex columns `b`: `R_aᵀ B R_b`.
    pub fn block(&mut self, a: usize, b: usize, block: Mat2) {
        let local = self.frames[a].transpose() * block * self.frames[b];
        for (r, c) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            if !self.held[a][r] {
                self.kkt.push(2 * a + r, 2 * b + c, local[(r, c)]);
            }
        }
    }

    /// A column `v` of vertex rows `a` in a multiplier column: `R_aᵀ v`.
    pub fn column(&mut self, a: usize, col: usize, v: Vec2) {
        let local = self.frames[a].transpose() * v;
        for (r, value) in [local.x, local.y].into_iter().enumerate() {
            if !self.held[a][r] {
                self.kkt.push(2 * a + r, col, value);
            }
        }
    }

    /// A row `w` of a multiplier row over vertex columns `b`: `(R_bᵀ w)ᵀ`.
    pub fn row(&mut self, row: usize, b: usize, w: Vec2) {
        let local = self.frames[b].transpose() * w;
        self.kkt.push(row, 2 * b, local.x);
        self.kkt.push(row, 2 * b + 1, local.y);
    }
}
