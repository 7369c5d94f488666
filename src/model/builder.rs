//! Assembling a model in code: a rod and its ends' supports, then forces — the
//! material's and the environment's, or one's own — contact and rigid obstacles.

use super::Model;
use crate::constraints::{Boundary, EndCondition};
use crate::forces::{Force, Obstacle, ObstacleFriction, Obstacles, SelfContact};
use crate::rod::Rod;

/// How a filament repels itself and obstacles: a log barrier over the thickness `h`
/// (length) of stiffness `k` (energy/length²), and the slip velocity `ε` (length/time)
/// below which obstacle friction is smoothed (see [`ObstacleFriction`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Thickness `h`.
    pub thickness: f64,
    /// Barrier stiffness `k`.
    pub stiffness: f64,
    /// Slip velocity `ε` of obstacle friction.
    pub slip_velocity: f64,
}

/// A model assembled in code, its forces in the order they are added (the order in
/// which they are summed):
///
/// ```
/// use oddrod::constraints::Boundary;
/// use oddrod::ddg::Polyline;
/// use oddrod::forces::{ElasticBending, NonreciprocalMoment, Obstacle, SubstrateFriction, Wall};
/// use oddrod::model::{Contact, Model};
/// use oddrod::rod::Rod;
/// use oddrod::{Vec2, shapes};
///
/// let rod = Rod::at_rest(Polyline::ring(64), shapes::ring(0.5, 64, &[]), 1.0);
/// let floor = Obstacle::Wall(Wall::new(Vec2::new(0.0, -0.6), Vec2::new(0.0, 1.0)));
/// let model = Model::builder(rod, Boundary::default())
///     .force(ElasticBending { rigidity: 1.0, spontaneous_curvature: 0.0 })
///     .force(NonreciprocalMoment { zeta: 2.0 })
///     .force(SubstrateFriction { tangential: 0.1, normal: 0.1 })
///     .contact(Contact { thickness: 0.05, stiffness: 8000.0, slip_velocity: 1e-3 })
///     .obstacles(vec![(floor, 0.3)])
///     .build()
///     .unwrap();
/// // With the self-contact, the floor and its friction.
/// assert_eq!(model.forces.len(), 6);
/// ```
#[derive(Debug)]
pub struct ModelBuilder {
    rod: Rod,
    boundary: Boundary,
    forces: Vec<Box<dyn Force>>,
    contact: Option<Contact>,
    /// The first thing refused, reported by [`build`](Self::build).
    refused: Option<String>,
}

impl Model {
    /// A builder of the model of `rod` held by `boundary` (for a ring the default, all
    /// free), without forces yet.
    pub fn builder(rod: Rod, boundary: Boundary) -> ModelBuilder {
        ModelBuilder {
            rod,
            boundary,
            forces: Vec::new(),
            contact: None,
            refused: None,
        }
    }
}

impl ModelBuilder {
    /// Adds a force.
    pub fn force(self, force: impl Force + 'static) -> Self {
        self.boxed_force(Box::new(force))
    }

    /// Adds a boxed force.
    pub fn boxed_force(mut self, force: Box<dyn Force>) -> Self {
        self.forces.push(force);
        self
    }

    /// Turns on contact: the filament's self-contact, and the barrier of the obstacles
    /// added after it.
    pub fn contact(mut self, contact: Contact) -> Self {
        self.contact = Some(contact);
        self.force(SelfContact::new(contact.thickness, contact.stiffness))
    }

    /// Adds rigid obstacles, each with its Coulomb friction coefficient μ (0: none),
    /// which push the filament through [`contact`](Self::contact)'s barrier. Refused (by
    /// [`build`](Self::build)) without contact, or where the filament starts inside
    /// one (`obstacle[k]`, its index in `obstacles`).
    pub fn obstacles(mut self, obstacles: Vec<(Obstacle, f64)>) -> Self {
        let Some(contact) = self.contact else {
            return self.refuse("obstacles need contact (a thickness and a stiffness)".into());
        };
        let polyline = self.rod.polyline();
        for (k, (o, _)) in obstacles.iter().enumerate() {
            if let Some((element, depth)) = o.penetration(polyline, &self.rod.positions) {
                return self.refuse(format!(
                    "obstacle[{k}]: the filament starts inside it ({element}, {depth:.3e} deep)"
                ));
            }
        }
        if obstacles.iter().any(|(_, mu)| *mu > 0.0) {
            self.forces.push(Box::new(ObstacleFriction {
                obstacles: obstacles.clone(),
                thickness: contact.thickness,
                stiffness: contact.stiffness,
                slip_velocity: contact.slip_velocity,
            }));
        }
        self.force(Obstacles {
            obstacles: obstacles.into_iter().map(|(o, _)| o).collect(),
            thickness: contact.thickness,
            stiffness: contact.stiffness,
        })
    }

    /// Several filaments start free, apart: none crosses another, and with contact
    /// none comes within the thickness of another.
    fn check_filaments_apart(&self) -> Result<(), String> {
        let (polyline, x) = (self.rod.polyline(), &self.rod.positions);
        let (start, end) = (self.boundary.start.condition, self.boundary.end.condition);
        if start != EndCondition::Free || end != EndCondition::Free {
            return Err(
                "several filaments are free: a boundary holds a single filament's ends".into(),
            );
        }
        if let Some((a, b)) = crate::ddg::crossing_filaments(polyline, x) {
            return Err(format!(
                "filament[{a}] and filament[{b}] cross at the start"
            ));
        }
        if let Some(c) = self.contact {
            let contacts = SelfContact::new(c.thickness, c.stiffness).contacts(
                polyline,
                x,
                &self.rod.rest.edge_lengths,
            );
            // The filaments of each contact's vertex and segment.
            let mut between = contacts.iter().map(|t| {
                let segment = polyline.edge_vertices(t.segment).0;
                (
                    polyline.filament_of(t.vertex),
                    polyline.filament_of(segment),
                    t,
                )
            });
            if let Some((a, b, touch)) = between.find(|(a, b, _)| a != b) {
                return Err(format!(
                    "filament[{}] and filament[{}] start closer than the contact thickness \
                     ({:.3e} < {})",
                    a.min(b),
                    a.max(b),
                    touch.distance,
                    c.thickness
                ));
            }
        }
        Ok(())
    }

    fn refuse(mut self, why: String) -> Self {
        self.refused.get_or_insert(why);
        self
    }

    /// The model, or the first thing refused: an obstacle, or a boundary that does not
    /// hold the rod's ends as its rest shape says (whether a clamp holds each tangent).
    pub fn build(self) -> Result<Model, String> {
        if let Some(why) = self.refused {
            return Err(why);
        }
        let polyline = self.rod.polyline();
        let held = self.boundary.polyline(polyline.vertices).held_tangents;
        if !polyline.is_cyclic() && held != polyline.held_tangents {
            return Err(format!(
                "the boundary holds the end tangents {held:?}, the rod's rest shape {:?}: \
                 build the rod on the boundary's polyline (Boundary::polyline)",
                polyline.held_tangents
            ));
        }
        if polyline.filaments() > 1 {
            self.check_filaments_apart()?;
        }
        let supports = self.boundary.supports(polyline, &self.rod.positions);
        Ok(Model {
            rod: self.rod,
            forces: self.forces,
            supports,
        })
    }
}
