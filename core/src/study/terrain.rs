//! Step tolerances of the PD walker on the general floor: a single step-down or step-up, met
//! from the nominal limit cycle, under either contact rule (model notes §8's measure).
//!
//! The walker starts on its limit cycle just after a heel strike with the stance foot at x = 0.
//! The floor changes by `rise` half a nominal step ahead, so the first swing lands beyond the
//! change (as a scheduled step-down lands). A run survives when it takes [`FloorStepRule::steps`]
//! heel strikes without a fall (step time limit: the options', 3 s by default).

use crate::gait::SectionState;
use crate::physics::dynamics::Joint;
use crate::physics::params::ContactRule;
use crate::physics::terrain::{Segment, Terrain};
use crate::physics::walker::{Event, FailureKind, NoPulse, Walker};
use crate::study::analysis::PdWalker;
use serde::{Deserialize, Serialize};

/// What a run over one floor step must do to survive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FloorStepRule {
    /// Heel strikes to take without a fall.
    pub steps: u32,
    /// The contact rule of step-up faces.
    pub contact: ContactRule,
}

impl Default for FloorStepRule {
    fn default() -> Self {
        Self { steps: 25, contact: ContactRule::Footholds }
    }
}

/// The outcome of one run over a floor step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FloorStepOutcome {
    /// The step, m (> 0 up, < 0 down).
    pub rise: f64,
    /// Whether the walker took the rule's steps without falling.
    pub survived: bool,
    /// How it fell, if it did.
    pub failure: Option<FailureKind>,
    /// Heel strikes taken.
    pub steps: u32,
}

fn start_joint(x: &SectionState) -> Joint {
    Joint { q1: x[0], q2: -x[0], q1d: x[1], q2d: x[2] }
}

impl PdWalker {
    /// Walks from the limit cycle over a floor that changes by `rise` m half a step ahead.
    pub fn floor_step(&self, rise: f64, rule: &FloorStepRule) -> FloorStepOutcome {
        let failed = FloorStepOutcome { rise, survived: false, failure: None, steps: 0 };
        let face = 0.5 * self.cycle.step_length;
        let Ok(floor) = Terrain::from_segments(vec![Segment { start: face, rise, slope: 0.0 }]) else {
            return failed;
        };
        let options = crate::physics::params::SimOptions { contact_rule: rule.contact, ..self.options };
        let Ok(mut w) = Walker::new(self.walker, self.pd, options, floor, start_joint(&self.cycle.section)) else {
            return failed;
        };
        let mut events = Vec::new();
        let t_max = f64::from(rule.steps) * options.step_time_limit;
        if w.run_steps(rule.steps, t_max, &mut NoPulse, &mut events).is_err() {
            return failed;
        }
        let steps = events.iter().filter(|e| matches!(e, Event::HeelStrike(_))).count() as u32;
        let failure = w.fallen().map(|f| f.kind);
        FloorStepOutcome { rise, survived: failure.is_none() && steps == rule.steps, failure, steps }
    }

    /// The largest step survived in the direction `sign` (+1 up, −1 down), by bisection to
    /// `resolution` m between 0 and `upper` m: (largest survived, smallest failed) (`upper`
    /// twice when even `upper` is survived). It assumes survival is monotone in the height.
    pub fn floor_tolerance(&self, sign: f64, rule: &FloorStepRule, upper: f64, resolution: f64) -> (f64, f64) {
        if self.floor_step(sign * upper, rule).survived {
            return (upper, upper);
        }
        let (mut lo, mut hi) = (0.0, upper);
        while hi - lo > resolution {
            let mid = 0.5 * (lo + hi);
            if self.floor_step(sign * mid, rule).survived {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        (lo, hi)
    }
}
