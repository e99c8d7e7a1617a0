//! One learning trial (paper §III-B): start on the nominal limit cycle, walk a few steps, meet a
//! step-down, and end on a failure, on convergence (10 steps with |ω_dv| < 0.1) or at a step cap.

use crate::dynamics::Joint;
use crate::gait::SectionState;
use crate::learning::LearningController;
use crate::params::{check, ParamError, PdParams, SimOptions, WalkerParams};
use crate::terrain::Terrain;
use crate::walker::{Event, FailureKind, SimError, Walker};
use serde::{Deserialize, Serialize};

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
}

impl Default for TrialSetup {
    fn default() -> Self {
        Self { steps_before_drop: 2, max_steps: 200, explore_trials: 0 }
    }
}

impl TrialSetup {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ParamError> {
        check(
            "steps_before_drop",
            f64::from(self.steps_before_drop),
            self.steps_before_drop <= 1000,
            "must be <= 1000",
        )?;
        check(
            "max_steps",
            f64::from(self.max_steps),
            (1..=100_000).contains(&self.max_steps),
            "must be in 1..=100000",
        )?;
        Ok(())
    }
}

/// The result of one trial.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrialSummary {
    /// Trial number in its experiment (0-based).
    pub index: u32,
    /// The step-down of this trial, m.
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
}

/// Everything a trial needs besides the controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialContext {
    /// Walker parameters.
    pub walker: WalkerParams,
    /// PD gains.
    pub pd: PdParams,
    /// Simulation options.
    pub options: SimOptions,
    /// The nominal limit cycle's section state (start of every trial).
    pub nominal: SectionState,
    /// Trial set-up.
    pub setup: TrialSetup,
}

impl TrialContext {
    /// The nominal start state just after a heel strike.
    pub fn start_joint(&self) -> Joint {
        Joint { q1: self.nominal[0], q2: -self.nominal[0], q1d: self.nominal[1], q2d: self.nominal[2] }
    }

    /// Runs one trial with a step-down of `drop` metres; the controller learns if in learning mode.
    pub fn run(&self, controller: &mut LearningController, drop: f64, index: u32) -> Result<TrialSummary, SimError> {
        let mut walker = Walker::new(self.walker, self.pd, self.options, Terrain::flat(), self.start_joint())?;
        self.run_on(&mut walker, controller, drop, index)
    }

    /// Runs one trial on a given walker (already at the start of the trial).
    pub fn run_on(
        &self,
        walker: &mut Walker,
        controller: &mut LearningController,
        drop: f64,
        index: u32,
    ) -> Result<TrialSummary, SimError> {
        controller.begin_trial();
        let mut events = Vec::new();
        let start_steps = walker.state().steps;
        if self.setup.steps_before_drop == 0 && drop > 0.0 {
            walker.schedule_step_down(drop)?;
        }
        let mut failure = None;
        let mut converged = false;
        loop {
            events.clear();
            walker.run_steps(1, self.options.step_time_limit * 1.01, controller, &mut events)?;
            let taken = walker.state().steps - start_steps;
            if let Some(Event::Failure(f)) = events.iter().find(|e| matches!(e, Event::Failure(_))) {
                controller.fail_trial(f.time);
                failure = Some(f.kind);
                break;
            }
            if walker.fallen().is_some() {
                // `run_on` was given a walker that had already fallen: it takes no more steps.
                failure = walker.fallen().map(|f| f.kind);
                controller.fail_trial(walker.time());
                break;
            }
            if taken == self.setup.steps_before_drop && drop > 0.0 {
                walker.schedule_step_down(drop)?;
            }
            let past_drop = taken > self.setup.steps_before_drop;
            if past_drop && controller.converged() {
                converged = true;
                controller.finish_trial();
                break;
            }
            if taken >= self.setup.max_steps {
                controller.finish_trial();
                break;
            }
        }
        Ok(TrialSummary {
            index,
            drop,
            steps: controller.trial_steps.len() as u32,
            average_reward: controller.average_reward(),
            failure,
            converged,
        })
    }
}
