//! The offline trial runners: trials on a walker of their own, run by the trial state machine
//! ([`crate::control::trial::Trial`]) inside a [`LearningController`].

use crate::control::learning::LearningController;
use crate::control::trial::{TrialEnd, TrialPlan, TrialSetup, TrialStart, TrialSummary};
use crate::gait::SectionState;
use crate::physics::dynamics::Joint;
use crate::physics::params::{PdParams, SimOptions, WalkerParams};
use crate::physics::terrain::Terrain;
use crate::physics::walker::{Event, SimError, Walker};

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

    /// A walker on the nominal cycle just after a heel strike at t = 0.
    pub fn start_walker(&self) -> Result<Walker, SimError> {
        Walker::new(self.walker, self.pd, self.options, Terrain::flat(), self.start_joint())
    }

    /// Runs one trial with a step-down of `drop` metres; the controller learns if in learning mode.
    pub fn run(&self, controller: &mut LearningController, drop: f64, index: u32) -> Result<TrialSummary, SimError> {
        let mut walker = self.start_walker()?;
        self.run_on(&mut walker, controller, TrialPlan::single(drop), index)
    }

    /// Runs one trial with `plan` on a given walker (on the cycle, or where the previous
    /// trial left it); the walker is left where the trial ended.
    pub fn run_on(
        &self,
        walker: &mut Walker,
        controller: &mut LearningController,
        plan: TrialPlan,
        index: u32,
    ) -> Result<TrialSummary, SimError> {
        let first_drop = plan.heights.first().copied().unwrap_or(0.0);
        controller.begin_trial(plan, &self.setup, true);
        let mut events = Vec::new();
        loop {
            if let Some(h) = controller.trial_mut().take_due_drop() {
                schedule_drop(walker, h)?;
            }
            if walker.fallen().is_some() {
                // `run_on` was given a walker that had already fallen: it takes no more steps.
                controller.fail_trial(walker.time());
                break;
            }
            events.clear();
            walker.run_steps(1, self.options.step_time_limit * 1.01, controller, &mut events)?;
            if let Some(Event::Failure(f)) = events.iter().find(|e| matches!(e, Event::Failure(_))) {
                controller.fail_trial(f.time);
                break;
            }
            if controller.trial().end().is_some() {
                break;
            }
        }
        let failure = walker.fallen().map(|f| f.kind);
        let trial = controller.trial();
        Ok(TrialSummary {
            index,
            drop: first_drop,
            steps: trial.steps(),
            average_reward: trial.average_reward(),
            failure,
            converged: trial.end() == Some(TrialEnd::Converged),
        })
    }
}

/// Runs trial after trial for one experiment: each on a fresh walker on the cycle, or, with
/// [`TrialStart::WhereLeft`], where the previous one left the walker unless it fell.
#[derive(Debug, Clone)]
pub struct TrialRunner {
    ctx: TrialContext,
    walker: Option<Walker>,
}

impl TrialRunner {
    /// A runner for `ctx`.
    pub fn new(ctx: TrialContext) -> Self {
        Self { ctx, walker: None }
    }

    /// Runs one trial with `plan`.
    pub fn run(
        &mut self,
        controller: &mut LearningController,
        plan: TrialPlan,
        index: u32,
    ) -> Result<TrialSummary, SimError> {
        let mut walker = match (self.ctx.setup.start, self.walker.take()) {
            (TrialStart::WhereLeft, Some(w)) if w.fallen().is_none() => w,
            _ => self.ctx.start_walker()?,
        };
        let summary = self.ctx.run_on(&mut walker, controller, plan, index)?;
        self.walker = Some(walker);
        Ok(summary)
    }
}

/// Schedules a plan height: a step-down of `h` m, or for `h` < 0 (signed drops) a step-up of
/// −`h` m under the next landing foot.
pub fn schedule_drop(walker: &mut Walker, h: f64) -> Result<(), crate::physics::params::ParamError> {
    if h < 0.0 {
        walker.schedule_floor_step(-h)
    } else {
        walker.schedule_step_down(h)
    }
}
