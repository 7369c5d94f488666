//! Parameter changes during a run (`[[protocol]]` entries).

use super::ProtocolStep;

/// The parameters a protocol may set; each is owned by one force model.
pub const PROTOCOL_PARAMETERS: &[&str] = &[
    "zeta",
    "bending",
    "kappa0",
    "viscosity",
    "friction",
    "chi",
    "target_area",
];

/// The pending protocol steps of a run, in time order.
#[derive(Clone, Debug, Default)]
pub struct Protocol {
    steps: Vec<ProtocolStep>,
    next: usize,
}

impl Protocol {
    /// A protocol from scenario steps (sorted by time, stable for equal times).
    pub fn new(steps: &[ProtocolStep]) -> Self {
        let mut steps = steps.to_vec();
        steps.sort_by(|a, b| a.at.total_cmp(&b.at));
        Self { steps, next: 0 }
    }

    /// The steps due before the step that starts at `time` (those with
    /// `at < time + dt/2`), each returned once.
    pub fn due(&mut self, time: f64, dt: f64) -> Vec<ProtocolStep> {
        let start = self.next;
        while self.next < self.steps.len() && self.steps[self.next].at < time + 0.5 * dt {
            self.next += 1;
        }
        self.steps[start..self.next].to_vec()
    }
}
