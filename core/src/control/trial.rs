//! One learning trial (paper §III-B) as a state machine fed by step events: start on the
//! nominal limit cycle, walk a few steps, meet one step-down (or several, chained), and end on a
//! failure, on convergence (10 steps with |ω_dv| < 0.1) or at a step cap.
//!
//! The machine is the one place that knows the trial's rules: the offline runner
//! ([`crate::control::runner::TrialContext::run`]), the running [`crate::Simulation`] (FMU, wasm) and through them the
//! Python studies all follow it. It is owned by the [`crate::control::learning::LearningController`], which feeds it every
//! heel strike and failure.

use crate::physics::params::{check, ParamError};
use crate::physics::walker::FailureKind;
use crate::util::draw::{pick, uniform01};
use crate::util::spec as table;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

/// Where a trial following a fall-free trial starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrialStart {
    /// Every trial starts on the nominal limit cycle (the paper's reading).
    #[default]
    OnCycle,
    /// A trial starts where the previous one ended; only a fall restarts on the cycle.
    WhereLeft,
}

/// How a trial is set up (the paper's open choices, as named parameters).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrialSetup {
    /// Heel strikes on the level floor before the landing on the lowered floor (open; 2).
    pub steps_before_drop: u32,
    /// A trial that neither falls nor converges ends after this many steps (counted as not fallen).
    pub max_steps: u32,
    /// In a running simulation that learns online, exploration ε is set to 0 once this many
    /// trials have finished (paper: 15 of 20, 130 of 150); 0 keeps exploring.
    pub explore_trials: u32,
    /// Step-downs per trial (paper: 1). With more, each further drop is scheduled at the first
    /// heel strike at least a drawn gap after the previous landing, from whatever state the
    /// walker is in ("chained drops").
    pub drops_per_trial: u32,
    /// Shortest gap between a landing on a lowered floor and the scheduling of the next drop, s.
    pub drop_gap_min: f64,
    /// Longest such gap, s (drawn uniformly in [min, max]).
    pub drop_gap_max: f64,
    /// Where a trial starts after a trial that did not fall.
    pub start: TrialStart,
    /// Mixed floors (extension): each drawn drop is a step-down or, with probability ½, a
    /// step-up of the same height (a negative plan height); false: the paper's step-downs.
    pub signed_drops: bool,
}

impl Default for TrialSetup {
    fn default() -> Self {
        Self {
            steps_before_drop: 2,
            max_steps: 200,
            explore_trials: 0,
            drops_per_trial: 1,
            drop_gap_min: 1.5,
            drop_gap_max: 3.0,
            start: TrialStart::OnCycle,
            signed_drops: false,
        }
    }
}

impl TrialSetup {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ParamError> {
        table::STEPS_BEFORE_DROP.check_count(self.steps_before_drop)?;
        table::MAX_STEPS.check_count(self.max_steps)?;
        table::EXPLORE_TRIALS.check_count(self.explore_trials)?;
        table::DROPS_PER_TRIAL.check_count(self.drops_per_trial)?;
        table::DROP_GAP_MIN.check(self.drop_gap_min)?;
        table::DROP_GAP_MAX.check(self.drop_gap_max)?;
        check("drop_gap_max", self.drop_gap_max, self.drop_gap_max >= self.drop_gap_min, "must be >= drop_gap_min")?;
        Ok(())
    }

    /// Draws a trial's plan from `rng`: `drops_per_trial` heights picked from `heights`, then
    /// the gaps between them (a single-drop trial draws no gap).
    pub fn plan(&self, heights: &[f64], rng: &mut Xoshiro256PlusPlus) -> TrialPlan {
        let mut drops: Vec<f64> = (0..self.drops_per_trial).map(|_| pick(heights, rng)).collect();
        let span = self.drop_gap_max - self.drop_gap_min;
        let gaps = (1..self.drops_per_trial).map(|_| self.drop_gap_min + span * uniform01(rng)).collect();
        if self.signed_drops {
            for h in &mut drops {
                if uniform01(rng) < 0.5 {
                    *h = -*h;
                }
            }
        }
        TrialPlan { heights: drops, gaps }
    }
}

/// The drops of one trial.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialPlan {
    /// Step-down heights in order, m (0: a drop that lowers nothing; < 0: a step-up of −h, with
    /// [`TrialSetup::signed_drops`]).
    pub heights: Vec<f64>,
    /// Gap before each drop after the first, s (one fewer than `heights`).
    pub gaps: Vec<f64>,
}

impl TrialPlan {
    /// One step-down of `height` m.
    pub fn single(height: f64) -> Self {
        Self { heights: vec![height], gaps: Vec::new() }
    }
}

crate::coded_enum! {
    /// How a trial ended (FMU output `trial_end`: code 0 means no trial has ended).
    pub enum TrialEnd (none = "none") {
        /// The walker fell (terminated).
        Fell = 1 => "fell": "the walker fell",
        /// Back on the limit cycle after the last drop (terminated, or valued as walking on).
        Converged = 2 => "converged": "back on the limit cycle",
        /// The step cap was reached (truncated: the trial was cut, not finished).
        Truncated = 3 => "truncated": "cut at the step cap (trial_max_steps)",
    }
}

/// The result of one trial.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrialSummary {
    /// Trial number in its experiment (0-based).
    pub index: u32,
    /// The (first) step-down of this trial, m.
    pub drop: f64,
    /// Steps taken (rewards received, including the failure).
    pub steps: u32,
    /// Average reward per step r̄_a (paper eq. 6).
    pub average_reward: f64,
    /// How it fell, if it did.
    pub failure: Option<FailureKind>,
    /// Whether it converged back to the limit cycle.
    pub converged: bool,
}

impl TrialSummary {
    /// Whether the trial ended in a fall.
    pub fn fell(&self) -> bool {
        self.failure.is_some()
    }

    /// How the trial ended.
    pub fn end(&self) -> TrialEnd {
        match (self.failure, self.converged) {
            (Some(_), _) => TrialEnd::Fell,
            (None, true) => TrialEnd::Converged,
            (None, false) => TrialEnd::Truncated,
        }
    }
}

/// One step's record in a trial.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    /// Heel-strike time, s.
    pub time: f64,
    /// ω_dv just after this heel strike, rad/s (NaN for the failure, null in JSON).
    #[serde(with = "nan_as_null")]
    pub omega_dv: f64,
    /// Reward of the step that ended here.
    pub reward: f64,
    /// Action taken at this heel strike (None: not triggered).
    pub action: Option<u32>,
    /// φ_act applied after this heel strike, rad.
    pub phi_act: f64,
    /// State interval of ω_dv when triggered.
    pub state: Option<u32>,
}

/// What a heel strike did to the trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrikeOutcome {
    /// The step's reward.
    pub reward: f64,
    /// The trial ended here (converged or truncated); None: it goes on.
    pub end: Option<TrialEnd>,
    /// The walker returned to the cycle after its latest drop while more drops are to come.
    pub segment_converged: bool,
    /// A chained drop (not the trial's first) was handed out at this heel strike: the next
    /// landing meets it.
    pub chained_drop: bool,
}

/// The trial state machine: step count, records, convergence streak, the drop schedule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Trial {
    plan: TrialPlan,
    steps_before_drop: u32,
    max_steps: u32,
    converge_steps: u32,
    converge_threshold: f64,
    /// Whether convergence and the step cap end the trial (learning); otherwise only a fall does.
    ends_without_fall: bool,
    records: Vec<StepRecord>,
    converged_streak: u32,
    /// Drops handed out for scheduling so far.
    scheduled: u32,
    /// Heel-strike number (in the trial) at which the latest drop was scheduled.
    scheduled_at: u32,
    /// Time of the latest landing on a lowered floor, s.
    landed_at: Option<f64>,
    /// A drop to be scheduled on the walker now.
    due: Option<f64>,
    segment_closed: bool,
    end: Option<TrialEnd>,
}

impl Trial {
    /// A trial with `plan`; `ends_without_fall` makes convergence and the step cap end it.
    pub fn new(
        plan: TrialPlan,
        setup: &TrialSetup,
        converge_steps: u32,
        converge_threshold: f64,
        ends_without_fall: bool,
    ) -> Self {
        let mut t = Self {
            plan,
            steps_before_drop: setup.steps_before_drop,
            max_steps: setup.max_steps,
            converge_steps,
            converge_threshold,
            ends_without_fall,
            records: Vec::new(),
            converged_streak: 0,
            scheduled: 0,
            scheduled_at: 0,
            landed_at: None,
            due: None,
            segment_closed: false,
            end: None,
        };
        if t.steps_before_drop == 0 {
            t.hand_out_drop();
        }
        t
    }

    /// A trial that never ends except by a fall, with no drops (a plain walk).
    pub fn walk(converge_steps: u32, converge_threshold: f64) -> Self {
        Self::new(TrialPlan::default(), &TrialSetup::default(), converge_steps, converge_threshold, false)
    }

    fn hand_out_drop(&mut self) {
        if let Some(&h) = self.plan.heights.get(self.scheduled as usize) {
            self.scheduled += 1;
            self.scheduled_at = self.steps();
            self.segment_closed = false;
            if h > 0.0 {
                self.due = Some(h);
            }
        }
    }

    /// The drop to schedule on the walker now, m (taken once).
    pub fn take_due_drop(&mut self) -> Option<f64> {
        self.due.take()
    }

    /// The plan of the trial.
    pub fn plan(&self) -> &TrialPlan {
        &self.plan
    }

    /// Steps taken (heel strikes and the failure, if any).
    pub fn steps(&self) -> u32 {
        self.records.len() as u32
    }

    /// The steps of the trial.
    pub fn records(&self) -> &[StepRecord] {
        &self.records
    }

    /// Consecutive steps with |ω_dv| below the threshold.
    pub fn converged_streak(&self) -> u32 {
        self.converged_streak
    }

    /// Whether the walker is back on the cycle (enough consecutive quiet steps).
    pub fn converged(&self) -> bool {
        self.converged_streak >= self.converge_steps
    }

    /// How the trial ended, if it has.
    pub fn end(&self) -> Option<TrialEnd> {
        self.end
    }

    /// Mean reward per step (paper eq. 6).
    pub fn average_reward(&self) -> f64 {
        if self.records.is_empty() {
            return 0.0;
        }
        self.records.iter().map(|s| s.reward).sum::<f64>() / self.records.len() as f64
    }

    /// Whether every drop has been scheduled and the step after the latest has been taken.
    fn drops_done(&self) -> bool {
        self.scheduled as usize >= self.plan.heights.len() && self.steps() > self.scheduled_at
    }

    /// Records a heel strike at `time` with `omega_dv` and `reward`; the action is filled in by
    /// [`Trial::record_action`]. Decides the trial's end and the next drop.
    pub fn heel_strike(&mut self, time: f64, omega_dv: f64, reward: f64) -> StrikeOutcome {
        if omega_dv.abs() < self.converge_threshold {
            self.converged_streak += 1;
        } else {
            self.converged_streak = 0;
        }
        self.records.push(StepRecord { time, omega_dv, reward, action: None, phi_act: 0.0, state: None });
        let steps = self.steps();
        if self.scheduled > 0 && steps == self.scheduled_at + 1 {
            self.landed_at = Some(time);
        }
        let mut outcome = StrikeOutcome { reward, end: None, segment_converged: false, chained_drop: false };
        if self.ends_without_fall {
            if self.drops_done() && self.converged() {
                outcome.end = Some(TrialEnd::Converged);
            } else if steps >= self.max_steps {
                outcome.end = Some(TrialEnd::Truncated);
            }
            self.end = outcome.end;
        }
        if outcome.end.is_none() {
            let more = (self.scheduled as usize) < self.plan.heights.len();
            if more && self.scheduled > 0 && steps > self.scheduled_at && self.converged() && !self.segment_closed {
                self.segment_closed = true;
                outcome.segment_converged = true;
            }
            if more {
                let due = if self.scheduled == 0 {
                    steps == self.steps_before_drop
                } else {
                    let gap = self.plan.gaps.get(self.scheduled as usize - 1).copied().unwrap_or(0.0);
                    steps > self.scheduled_at && self.landed_at.is_some_and(|t| time >= t + gap)
                };
                if due {
                    outcome.chained_drop = self.scheduled > 0;
                    self.hand_out_drop();
                }
            }
        }
        outcome
    }

    /// Fills in the action chosen at the latest heel strike.
    pub fn record_action(&mut self, state: Option<u32>, action: Option<u32>, phi_act: f64) {
        if let Some(r) = self.records.last_mut() {
            r.state = state;
            r.action = action;
            r.phi_act = phi_act;
        }
    }

    /// Records the failure at `time` with its reward; the trial has ended.
    pub fn fail(&mut self, time: f64, reward: f64) {
        self.records.push(StepRecord { time, omega_dv: f64::NAN, reward, action: None, phi_act: 0.0, state: None });
        self.end = Some(TrialEnd::Fell);
    }

    /// Makes convergence and the step cap end the trial (learning) or not (a plain walk).
    pub fn set_ends_without_fall(&mut self, ends: bool) {
        self.ends_without_fall = ends;
    }
}

/// JSON has no NaN: a NaN float is written as null and read back as NaN.
mod nan_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        // `Some`, not a bare f64, so that the written form is the `Option<f64>` that is read
        // (the same JSON; a binary encoding such as the wasm snapshot's needs the match).
        if x.is_nan() {
            s.serialize_none()
        } else {
            s.serialize_some(x)
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}
