//! The parameters a force owns, declared once by the force: what protocols may set and
//! ramp, what checkpoints save, and what values validation accepts.

/// The values a parameter may take.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Range {
    /// Any finite number.
    Finite,
    /// A finite number ≥ 0.
    NonNegative,
    /// A finite number > 0.
    Positive,
}

impl Range {
    /// Whether `value` is in the range.
    pub fn contains(self, value: f64) -> bool {
        value.is_finite()
            && match self {
                Self::Finite => true,
                Self::NonNegative => value >= 0.0,
                Self::Positive => value > 0.0,
            }
    }

    /// The range in words, for error messages.
    fn describe(self) -> &'static str {
        match self {
            Self::Finite => "a finite number",
            Self::NonNegative => "≥ 0",
            Self::Positive => "> 0",
        }
    }
}

/// A named parameter of a force (see [`Force::parameters`](super::Force::parameters)).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Parameter {
    /// The name protocols use (`zeta`).
    pub name: &'static str,
    /// Its unit, in the scenario's units (`energy·length`).
    pub unit: &'static str,
    /// The values it may take.
    pub range: Range,
}

impl Parameter {
    /// A parameter.
    pub const fn new(name: &'static str, unit: &'static str, range: Range) -> Self {
        Self { name, unit, range }
    }

    /// `Ok` if `value` is in the range; else the error, naming the value by `key`.
    pub fn check(&self, key: &str, value: f64) -> Result<(), String> {
        if self.range.contains(value) {
            Ok(())
        } else {
            Err(format!(
                "{key} must be {}, got {value}",
                self.range.describe()
            ))
        }
    }
}

/// The parameters of every force a scenario can build (each force's own declaration).
pub fn built_in() -> impl Iterator<Item = &'static Parameter> {
    use super::*;
    [
        ElasticBending::PARAMETERS,
        NonreciprocalMoment::PARAMETERS,
        BendingViscosity::PARAMETERS,
        SubstrateFriction::PARAMETERS,
        Pressure::PARAMETERS,
        ExternalField::PARAMETERS,
        SelfContact::PARAMETERS,
        AppliedTension::PARAMETERS,
    ]
    .into_iter()
    .flatten()
}

/// The declaration of `name` among the parameters `forces` own, or an error that names
/// the parameters they do own.
pub fn declared<'a>(
    forces: &'a [Box<dyn super::Force>],
    name: &str,
) -> Result<&'a Parameter, String> {
    let mut owned = forces.iter().flat_map(|f| f.parameters());
    owned.clone().find(|p| p.name == name).ok_or_else(|| {
        let mut names: Vec<&str> = owned.by_ref().map(|p| p.name).collect();
        names.dedup();
        format!(
            "unknown parameter `{name}` (this model's: {})",
            names.join(", ")
        )
    })
}
