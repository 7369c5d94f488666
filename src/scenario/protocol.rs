//! Parameter changes during a run: steps (`set`) and linear ramps (`ramp … until`).

use serde::{Deserialize, Serialize};

use super::ProtocolStep;

/// A ramp in progress: `name` goes linearly from `from` at `start` to `to` at `end`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct Ramp {
    name: String,
    from: f64,
    to: f64,
    start: f64,
    end: f64,
}

/// The protocol of a run: pending events in time order and the ramps in progress.
/// Serialisable, so that a resumed run continues it exactly.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Protocol {
    events: Vec<ProtocolStep>,
    next: usize,
    ramps: Vec<Ramp>,
}

impl Protocol {
    /// A protocol from scenario steps (sorted by time, stable for equal times).
    pub fn new(steps: &[ProtocolStep]) -> Self {
        let mut events = steps.to_vec();
        events.sort_by(|a, b| a.at.total_cmp(&b.at));
        Self {
            events,
            next: 0,
            ramps: Vec::new(),
        }
    }

    /// The parameter values to use for the step from `t` to `t + dt`.
    ///
    /// Events are due once their time is before the step's midpoint `t + dt/2`; a step
    /// change applies from that step on, a ramp starts from the parameter's value then
    /// (`current(name)`), and ramps in progress are evaluated at the step's midpoint.
    pub fn changes(
        &mut self,
        t: f64,
        dt: f64,
        current: impl Fn(&str) -> f64,
    ) -> Vec<(String, f64)> {
        let mid = t + 0.5 * dt;
        let mut out = Vec::new();
        while self.next < self.events.len() && self.events[self.next].at < mid {
            let e = &self.events[self.next];
            for (name, &value) in &e.set {
                self.ramps.retain(|r| &r.name != name);
                out.push((name.clone(), value));
            }
            if let Some(until) = e.until {
                for (name, &to) in &e.ramp {
                    self.ramps.retain(|r| &r.name != name);
                    let from = out
                        .iter()
                        .rev()
                        .find(|(n, _)| n == name)
                        .map_or_else(|| current(name), |c| c.1);
                    self.ramps.push(Ramp {
                        name: name.clone(),
                        from,
                        to,
                        start: e.at,
                        end: until,
                    });
                }
            }
            self.next += 1;
        }
        for r in &self.ramps {
            let s = ((mid - r.start) / (r.end - r.start)).clamp(0.0, 1.0);
            out.push((r.name.clone(), r.from + (r.to - r.from) * s));
        }
        self.ramps.retain(|r| mid < r.end);
        out
    }
}
