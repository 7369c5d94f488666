//! `[[obstacle]]` tables: walls, discs and polygons, their keys and their validation.

use serde::{Deserialize, Serialize};

use super::{ScenarioError, bad, finite, non_negative, pair, positive};
use crate::Vec2;
use crate::forces::{Disc, Obstacle, Polygon, Wall};

/// Kinds of obstacle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ObstacleShape {
    /// A half-plane: `point` on its edge, `normal` out of it.
    Wall,
    /// A disc: `center` and `radius`.
    Disc,
    /// A simple polygon: its corners `points`.
    Polygon,
}

impl ObstacleShape {
    /// The name a scenario gives it.
    fn name(self) -> &'static str {
        match self {
            Self::Wall => "wall",
            Self::Disc => "disc",
            Self::Polygon => "polygon",
        }
    }

    /// The keys this shape needs (all others are refused).
    fn keys(self) -> &'static [&'static str] {
        match self {
            Self::Wall => &["point", "normal"],
            Self::Disc => &["center", "radius"],
            Self::Polygon => &["points"],
        }
    }
}

/// `[[obstacle]]`: a rigid, fixed obstacle, kept out by the contact barrier
/// (`environment.contact`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// `"wall"`, `"disc"` or `"polygon"`.
    pub shape: ObstacleShape,
    /// A wall's point on its edge `[x, y]`.
    #[serde(
        default,
        deserialize_with = "pair::optional",
        skip_serializing_if = "Option::is_none"
    )]
    pub point: Option<[f64; 2]>,
    /// A wall's normal `[nx, ny]`, pointing out of it to the filament's side (any
    /// length but zero).
    #[serde(
        default,
        deserialize_with = "pair::optional",
        skip_serializing_if = "Option::is_none"
    )]
    pub normal: Option<[f64; 2]>,
    /// A disc's center `[x, y]`.
    #[serde(
        default,
        deserialize_with = "pair::optional",
        skip_serializing_if = "Option::is_none"
    )]
    pub center: Option<[f64; 2]>,
    /// A disc's radius (positive).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// A polygon's corners `[[x, y], …]` in order, either way round (at least three; the
    /// boundary may not cross itself).
    #[serde(
        default,
        deserialize_with = "pair::optional_list",
        skip_serializing_if = "Option::is_none"
    )]
    pub points: Option<Vec<[f64; 2]>>,
    /// The velocity `[vx, vy]` the obstacle moves at, rigidly (default at rest; its other
    /// coordinates are those of time 0). A wall moving along itself is a conveyor's belt.
    #[serde(
        default,
        deserialize_with = "pair::optional",
        skip_serializing_if = "Option::is_none"
    )]
    pub velocity: Option<[f64; 2]>,
    /// Or the path it moves along: `[[t, dx, dy], …]`, its displacements reached at
    /// increasing times after 0, followed piecewise linearly from none at t = 0 and held
    /// after the last.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<Vec<[f64; 3]>>,
    /// Coulomb friction coefficient `μ` with the filament (default 0).
    #[serde(default)]
    pub friction: f64,
}

fn vec([x, y]: [f64; 2]) -> Vec2 {
    Vec2::new(x, y)
}

impl ObstacleSpec {
    /// The obstacle (of a validated spec).
    pub fn obstacle(&self) -> Obstacle {
        let at = |p: Option<[f64; 2]>| vec(p.unwrap_or([f64::NAN; 2]));
        let motion = super::motion(
            self.velocity.unwrap_or([0.0; 2]),
            None,
            self.path.as_deref(),
        );
        match self.shape {
            ObstacleShape::Wall => Obstacle::Wall(Wall {
                motion,
                ..Wall::new(at(self.point), at(self.normal))
            }),
            ObstacleShape::Disc => Obstacle::Disc(Disc {
                center: at(self.center),
                radius: self.radius.unwrap_or(f64::NAN),
                motion,
            }),
            ObstacleShape::Polygon => Obstacle::Polygon(Polygon {
                corners: self.points.iter().flatten().copied().map(vec).collect(),
                motion,
            }),
        }
    }

    /// Checks obstacle `k`'s keys and values (`periodic`: beside a periodic filament).
    pub(super) fn validate(&self, k: usize, periodic: bool) -> Result<(), ScenarioError> {
        let key = |field: &str| format!("obstacle[{k}].{field}");
        let shape = self.shape.name();
        let given = [
            ("point", self.point.is_some()),
            ("normal", self.normal.is_some()),
            ("center", self.center.is_some()),
            ("radius", self.radius.is_some()),
            ("points", self.points.is_some()),
        ];
        for (field, given) in given {
            let needed = self.shape.keys().contains(&field);
            if needed && !given {
                return Err(bad(format!("{}: a {shape} needs it", key(field))));
            }
            if given && !needed {
                return Err(bad(format!("{}: a {shape} has none", key(field))));
            }
        }
        let pairs = [
            ("point".to_string(), self.point),
            ("normal".to_string(), self.normal),
            ("center".to_string(), self.center),
            ("velocity".to_string(), self.velocity),
        ]
        .into_iter()
        .chain(
            self.points
                .iter()
                .flatten()
                .enumerate()
                .map(|(i, &p)| (format!("points[{i}]"), Some(p))),
        );
        for (field, pair) in pairs {
            if let Some([x, y]) = pair {
                finite(&key(&format!("{field}[0]")), x)?;
                finite(&key(&format!("{field}[1]")), y)?;
            }
        }
        non_negative(&key("friction"), self.friction)?;
        if let Some(path) = &self.path {
            if self.velocity.is_some() {
                return Err(bad(format!("{}: a path replaces velocity", key("path"))));
            }
            super::check_path(&key("path"), "[t, dx, dy]", path)?;
        }
        if let Some(r) = self.radius {
            positive(&key("radius"), r)?;
        }
        if self.normal == Some([0.0, 0.0]) {
            return Err(bad(format!(
                "{}: a wall's normal cannot be zero",
                key("normal")
            )));
        }
        if let Some(points) = &self.points {
            polygon_is_simple(points).map_err(|why| bad(format!("{}: {why}", key("points"))))?;
        }
        if periodic {
            if self.shape != ObstacleShape::Wall {
                return Err(bad(format!(
                    "{}: a {shape} would meet one period of a periodic filament only; \
                     obstacles beside one are walls along it",
                    key("shape")
                )));
            }
            if self.normal.is_some_and(|n| n[0] != 0.0) {
                return Err(bad(format!(
                    "{}: a wall beside a periodic filament runs along it, normal = [0, ±1] \
                     (one across it would cut every period)",
                    key("normal")
                )));
            }
        }
        Ok(())
    }
}

/// Why a polygon's corners do not make a simple polygon: too few, two the same in a row,
/// a boundary crossing itself, or no area.
fn polygon_is_simple(points: &[[f64; 2]]) -> Result<(), String> {
    let m = points.len();
    if m < 3 {
        return Err(format!("a polygon needs at least three corners, not {m}"));
    }
    let corners: Vec<Vec2> = points.iter().copied().map(vec).collect();
    if let Some(k) = (0..m).find(|&k| corners[k] == corners[(k + 1) % m]) {
        return Err(format!(
            "corners {k} and {} are the same point (a side of length zero)",
            (k + 1) % m
        ));
    }
    if crate::ddg::self_intersects(crate::ddg::Polyline::ring(m), &corners) {
        return Err("the polygon's boundary crosses itself".into());
    }
    let area = crate::ddg::area(&corners).abs();
    let size = corners.iter().map(|c| c.norm()).fold(0.0, f64::max);
    if area <= 1e-12 * size * size {
        return Err(format!("the polygon encloses no area ({area:.3e})"));
    }
    Ok(())
}
