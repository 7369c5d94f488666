//! Free, pinned and clamped ends of an open filament.

use crate::ddg::Polyline;

/// The condition at one end of an open filament (scenario files spell it `"free"`,
/// `"pinned"`, `"clamped"`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EndCondition {
    /// No force and no moment at the end (default).
    #[default]
    Free,
    /// The end vertex is held in place; the filament turns freely about it.
    Pinned,
    /// The end vertex and the direction of the end edge are held (the first two
    /// vertices are fixed).
    Clamped,
}

impl EndCondition {
    /// How many vertices from the end this condition fixes.
    pub fn fixed_vertex_count(self) -> usize {
        match self {
            Self::Free => 0,
            Self::Pinned => 1,
            Self::Clamped => 2,
        }
    }
}

/// Conditions at the two ends (`start` at vertex 0, `end` at vertex `N − 1`) of an open
/// filament; a ring has none.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Boundary {
    /// Condition at `s = 0`.
    pub start: EndCondition,
    /// Condition at `s = L`.
    pub end: EndCondition,
}

impl Boundary {
    /// The vertices held fixed, in increasing order.
    pub fn fixed_vertices(&self, polyline: Polyline) -> Vec<usize> {
        if polyline.is_closed() {
            return Vec::new();
        }
        let n = polyline.vertices;
        let mut fixed: Vec<usize> = (0..self.start.fixed_vertex_count()).collect();
        for i in n - self.end.fixed_vertex_count()..n {
            if !fixed.contains(&i) {
                fixed.push(i);
            }
        }
        fixed
    }
}
