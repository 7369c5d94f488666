//! Reusing a factorisation across Newton iterations and steps: when to refresh it, and
//! the contraction rate it shows.

/// Corrections shrinking at the rate of the last two need `ln(floor/last) / ln(rate)`
/// more to reach the noise floor; a factorisation of an earlier step is refreshed when
/// that is more than this many. A factorisation costs about ten corrections at 128
/// vertices (measured on a tension-dominated chain: 1.5 M instructions against 0.16 M),
/// and a refreshed one also serves the steps after, hence fewer.
pub(in crate::integrator) const LAGGED_REFRESH_AFTER: f64 = 6.0;

/// The same for a factorisation made in this step, which serves only its own remaining
/// corrections (and, if kept, the next steps').
const FRESH_REFRESH_AFTER: f64 = 12.0;

/// Whether corrections `before_last`, `last` shrink so slowly that refactorising is
/// cheaper than continuing to the noise `floor` (see [`LAGGED_REFRESH_AFTER`]), or would
/// not get there within the `budget` of iterations left.
pub(in crate::integrator) fn worth_refreshing(
    last: f64,
    before_last: f64,
    floor: f64,
    fresh: bool,
    budget: usize,
) -> bool {
    if !before_last.is_finite() || last <= floor {
        return false;
    }
    let rate = last / before_last;
    let remaining = if rate >= 1.0 {
        f64::INFINITY
    } else {
        (floor / last).ln() / rate.ln()
    };
    let worth = if fresh {
        FRESH_REFRESH_AFTER
    } else {
        LAGGED_REFRESH_AFTER
    };
    remaining > worth.min(budget as f64)
}

/// After this many consecutive steps in which the lagged factorisation converged too
/// slowly and was refreshed anyway, steps refresh it after their first correction (see
/// [`LaggedFactorization`]).
const SLOW_STREAK: usize = 2;

/// Steps refreshing early between two tries of the lagged factorisation alone, at first
/// and at most (doubling while the tries keep failing).
const PROBE_INTERVAL: (usize, usize) = (4, 32);

/// When a step refreshes the factorisation it started from (one of an earlier step).
///
/// A lagged factorisation is the cheap start while it still contracts well. In a strongly
/// nonlinear regime — a saturated travelling wave, where the moment term changes at every
/// vertex as the wave passes — it is refreshed in every step anyway, after lagged
/// corrections that contract too slowly (the second and third of the reference
/// problem's five per step). Once [`SLOW_STREAK`] consecutive steps refreshed for slow
/// convergence, steps refresh right after their first correction (which still contracts
/// well); every [`PROBE_INTERVAL`] steps one tries the lagged factorisation alone again,
/// which ends the regime as soon as it converges without a refresh.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(in crate::integrator) struct LaggedFactorization {
    /// Consecutive steps on the lagged factorisation alone that refreshed it for slow
    /// convergence.
    slow_streak: usize,
    /// Steps still to refresh early before the next try of the lagged factorisation.
    until_probe: usize,
    /// The current interval between tries.
    probe_interval: usize,
}

impl Default for LaggedFactorization {
    fn default() -> Self {
        Self {
            slow_streak: 0,
            until_probe: 0,
            probe_interval: PROBE_INTERVAL.0,
        }
    }
}

impl LaggedFactorization {
    /// Whether the step about to start refreshes early (counting it as one of the
    /// interval).
    pub fn begin_step(&mut self) -> bool {
        if self.until_probe > 0 {
            self.until_probe -= 1;
            return true;
        }
        false
    }

    /// Records how a step on the lagged factorisation alone ended: refreshed for slow
    /// convergence or not.
    pub fn record(&mut self, refreshed: bool) {
        if !refreshed {
            *self = Self::default();
            return;
        }
        self.slow_streak += 1;
        if self.slow_streak > SLOW_STREAK {
            // A failed try: wait longer before the next.
            self.probe_interval = (2 * self.probe_interval).min(PROBE_INTERVAL.1);
        }
        if self.slow_streak >= SLOW_STREAK {
            self.until_probe = self.probe_interval;
        }
    }
}

/// Steps for which the contraction rates observed on a lagged factorisation are trusted
/// to stop after a step's first correction (see [`ObservedRate`]).
pub(in crate::integrator) const RATE_LIFETIME: usize = 16;

/// Rates are observed, and used, only on corrections within this factor of the noise
/// floor: the ratio of a larger correction to the next understates the rate (the
/// predictor's error lies partly in quickly contracting directions).
pub(in crate::integrator) const RATE_RANGE: f64 = 64.0;

/// The contraction rate of the chord iteration on the current factorisation: the largest
/// ratio of two consecutive corrections near the noise floor (within [`RATE_RANGE`])
/// observed in the steps since `age` steps ago.
///
/// Near equilibrium, in slow motion and in a travelling wave predicted in its own frame,
/// the predictor is so good that a step's first correction is a few ulps — often just
/// above the round-off bound, so that a second, noise-level correction was computed only
/// to show convergence. With the rate known, the second correction is predicted as
/// `rate × first` and is not computed once that is below the noise floor. (Unlike a
/// step's first ratio, which the Newton iteration's prediction margin guards, rates
/// observed this close to the floor overstate the contraction, if anything: noise
/// shrinks by less.) The rate is
/// forgotten with the factorisation and after [`RATE_LIFETIME`] steps, so that it is
/// measured again while the motion changes. (Under a cyclic shift the rate varies from
/// step to step with the fraction of a vertex the shift is off by, hence the largest.)
#[derive(Clone, Copy, Debug, PartialEq)]
pub(in crate::integrator) struct ObservedRate {
    pub rate: f64,
    pub age: usize,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two slow steps in a row start early refreshing; a failed try of the lagged
    /// factorisation doubles the wait for the next; a try that needs no refresh ends the
    /// regime; isolated slow steps never start it.
    #[test]
    fn early_refreshing_starts_after_a_slow_streak_and_ends_when_lagging_suffices() {
        let mut lagging = LaggedFactorization::default();
        for _ in 0..SLOW_STREAK {
            assert!(!lagging.begin_step());
            lagging.record(true);
        }
        let (first, _) = PROBE_INTERVAL;
        for interval in [first, 2 * first, 4 * first] {
            for _ in 0..interval {
                assert!(lagging.begin_step());
            }
            assert!(!lagging.begin_step(), "a try after {interval} steps");
            lagging.record(true);
        }
        for _ in 0..8 * first {
            assert!(lagging.begin_step());
        }
        assert!(!lagging.begin_step());
        lagging.record(false);
        assert_eq!(lagging, LaggedFactorization::default());
        for refreshed in [true, false, true, false, true] {
            assert!(!lagging.begin_step());
            lagging.record(refreshed);
        }
        assert!(!lagging.begin_step());
    }
}
