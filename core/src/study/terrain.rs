//! Step tolerances of the PD walker on the general floor: a single step-down or step-up, met
//! from the nominal limit cycle, under either contact rule (model notes §8's measure).
//!
//! The walker starts on its limit cycle just after a heel strike with the stance foot at x = 0.
//! The floor changes by `rise` half a nominal step ahead, so the first swing lands beyond the
//! change (as a scheduled step-down lands). A run survives when it takes [`FloorStepRule::steps`]
//! heel strikes without a fall (step time limit: the options', 3 s by default).

use crate::control::sarsa::QTable;
use crate::gait::continuation::{continue_gait, BifurcationKind, ContinuationOptions, ContinuationParam};
use crate::gait::SectionState;
use crate::physics::dynamics::Joint;
use crate::physics::params::ContactRule;
use crate::physics::terrain::{RoughFloor, Segment, Terrain};
use crate::physics::walker::{Event, FailureKind, NoPulse, Walker};
use crate::sim::simulation::{nominal_cycle, ControllerMode, SimConfig, Simulation, SimulationError};
use crate::study::analysis::{par_map, PdWalker};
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

/// Tolerance by bisection of a predicate monotone in the height: (largest passed, smallest
/// failed) between 0 and `upper` to `resolution` (`upper` twice when even `upper` passes).
pub fn bisect_tolerance(upper: f64, resolution: f64, mut passes: impl FnMut(f64) -> bool) -> (f64, f64) {
    if passes(upper) {
        return (upper, upper);
    }
    let (mut lo, mut hi) = (0.0, upper);
    while hi - lo > resolution {
        let mid = 0.5 * (lo + hi);
        if passes(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo, hi)
}

/// A greedy learned policy of either agent kind (owned; [`crate::study::experiments::Policy`]
/// borrows).
#[derive(Debug, Clone, PartialEq)]
pub enum LearnedPolicy {
    /// A Q-table (agent_kind table).
    Table(QTable),
    /// Linear weights (agent_kind linear).
    Linear(crate::control::linear_sarsa::LinearWeights),
}

/// A walker with its controller, walking through [`Simulation`] on a given floor: PD alone
/// (no policy) or PD plus a greedy learned policy ([`ControllerMode::Learned`]).
#[derive(Debug, Clone)]
pub struct FloorWalker {
    /// The configuration (walker, PD, options, learning); its floor, terrain, drops and mode
    /// are replaced on every walk.
    pub config: SimConfig,
    /// The learned policy (None: PD alone).
    pub policy: Option<LearnedPolicy>,
    /// The nominal step length, m (where the first floor change is put: half of it ahead).
    pub step_length: f64,
    /// A constant push-off along the trailing leg at every heel strike, N·s (0: none; see
    /// [`FloorWalker::with_push_off`]).
    pub push_off: f64,
}

/// How a walk over a floor ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FloorWalkOutcome {
    /// Heel strikes taken before the fall or the cap.
    pub steps: u32,
    /// How it fell, if it did (None: the cap was reached).
    pub failure: Option<FailureKind>,
}

impl FloorWalker {
    /// Prepares `config` (with `policy`, if any); fails when it has no nominal cycle or the
    /// policy does not fit its learning parameters.
    pub fn new(config: &SimConfig, policy: Option<QTable>) -> Result<Self, SimulationError> {
        Self::with_policy(config, policy.map(LearnedPolicy::Table))
    }

    /// [`FloorWalker::new`] with a policy of either agent kind (it must be `config`'s kind).
    pub fn with_policy(config: &SimConfig, policy: Option<LearnedPolicy>) -> Result<Self, SimulationError> {
        let mut config = config.clone();
        config.terrain.clear();
        config.floor.clear();
        config.trial_drops.clear();
        config.restart_after_fall = false;
        config.end_trials = false;
        config.mode = if policy.is_some() { ControllerMode::Learned } else { ControllerMode::Pd };
        let step_length = nominal_cycle(&config)?.step_length;
        let w = Self { config, policy, step_length, push_off: 0.0 };
        w.simulation(Vec::new(), ContactRule::Footholds)?;
        Ok(w)
    }

    /// The same walker pushing off with `impulse` N·s at every heel strike (the walker's input;
    /// a policy with `learning.actuator` push_off replaces it at each step). Its first step
    /// starts from the cycle without push-off, which the push-off then leaves.
    pub fn with_push_off(mut self, impulse: f64) -> Result<Self, SimulationError> {
        self.push_off = impulse;
        self.simulation(Vec::new(), ContactRule::Footholds)?;
        Ok(self)
    }

    fn simulation(&self, floor: Vec<Segment>, contact: ContactRule) -> Result<Simulation, SimulationError> {
        let mut c = self.config.clone();
        c.floor = floor;
        c.options.contact_rule = contact;
        let mut sim = Simulation::new(c)?;
        match &self.policy {
            Some(LearnedPolicy::Table(q)) => sim.load_policy(q.clone())?,
            Some(LearnedPolicy::Linear(w)) => sim.load_weights(w.clone())?,
            None => {}
        }
        sim.set_push_off(self.push_off)?;
        Ok(sim)
    }

    /// Walks from the limit cycle (stance foot at x = 0) over `floor` until `cap` heel strikes
    /// or a fall (each step bounded by the options' step time limit).
    pub fn walk(
        &self,
        floor: Vec<Segment>,
        contact: ContactRule,
        cap: u32,
    ) -> Result<FloorWalkOutcome, SimulationError> {
        let mut sim = self.simulation(floor, contact)?;
        let mut out = Vec::new();
        while sim.walker().fallen().is_none() && sim.observe().heel_strikes < u64::from(cap) {
            out.clear();
            sim.advance_to_next_step(1.0, &mut out)?;
        }
        let o = sim.observe();
        Ok(FloorWalkOutcome {
            steps: o.heel_strikes.min(u64::from(cap)) as u32,
            failure: sim.walker().fallen().map(|f| f.kind),
        })
    }

    /// Whether a single floor step of `rise` m half a nominal step ahead is walked for
    /// `rule.steps` heel strikes.
    pub fn survives_step(&self, rise: f64, rule: &FloorStepRule) -> bool {
        let floor = vec![Segment { start: 0.5 * self.step_length, rise, slope: 0.0 }];
        self.walk(floor, rule.contact, rule.steps).is_ok_and(|o| o.failure.is_none() && o.steps >= rule.steps)
    }

    /// The rough floor of seed `seed` for a walk of `cap` steps: steps in ±`h` m every
    /// `spacing` m, slopes in ±`s` rad, from half a nominal step ahead.
    pub fn rough_floor(
        &self,
        h: f64,
        s: f64,
        spacing: (f64, f64),
        cap: u32,
        seed: u64,
    ) -> Result<Vec<Segment>, SimulationError> {
        let length = 2.0 * f64::from(cap) * self.step_length + 1.0;
        let floor = RoughFloor::new(0.5 * self.step_length, length, h, spacing, s).generate(seed)?;
        Ok(floor.segments().to_vec())
    }
}

/// The rough floors of a study: steps in ±h every `spacing` m, slopes in ±`slope` rad, seeds
/// `seed`, `seed + 1`, … (one per floor).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RoughStudy {
    /// Floors per height.
    pub floors: u32,
    /// Base seed of the floors.
    pub seed: u64,
    /// Segment lengths, m (a step at each segment's start).
    pub spacing: (f64, f64),
    /// Slopes in ±`slope` rad (0: level segments).
    pub slope: f64,
    /// The contact rule.
    pub contact: ContactRule,
}

impl Default for RoughStudy {
    fn default() -> Self {
        Self { floors: 20, seed: 1, spacing: (0.2, 0.6), slope: 0.0, contact: ContactRule::Footholds }
    }
}

/// First-passage times on rough floors of one height.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FirstPassage {
    /// Step height h, m (steps uniform in ±h).
    pub h: f64,
    /// Heel strikes before the fall on each floor, capped at `cap`.
    pub steps: Vec<u32>,
    /// Floors walked to the cap (censored).
    pub censored: u32,
    /// The cap, steps.
    pub cap: u32,
    /// Mean of the capped times, steps (a lower bound of the MFPT).
    pub mean_capped: f64,
    /// The censoring-aware estimate: the maximum-likelihood mean of a geometric first-passage
    /// time with right-censored runs, Σ steps / falls (Byl & Tedrake's metastable model: a
    /// constant fall probability per step); None when no floor was fallen on.
    pub mfpt: Option<f64>,
}

impl FirstPassage {
    /// Summarises the capped first-passage times `steps` at height `h`.
    pub fn of(h: f64, steps: Vec<u32>, cap: u32) -> Self {
        let censored = steps.iter().filter(|&&s| s >= cap).count() as u32;
        let total: f64 = steps.iter().map(|&s| f64::from(s)).sum();
        let falls = steps.len() as u32 - censored;
        let mean_capped = if steps.is_empty() { 0.0 } else { total / steps.len() as f64 };
        let mfpt = (falls > 0).then(|| total / f64::from(falls));
        Self { h, steps, censored, cap, mean_capped, mfpt }
    }
}

impl FloorWalker {
    /// First-passage times on the study's floors at each height of `heights`, capped at `cap`
    /// steps (floors walked in parallel).
    pub fn first_passage(
        &self,
        study: &RoughStudy,
        heights: &[f64],
        cap: u32,
    ) -> Result<Vec<FirstPassage>, SimulationError> {
        let cases: Vec<(f64, u64)> =
            heights.iter().flat_map(|&h| (0..study.floors).map(move |i| (h, study.seed + u64::from(i)))).collect();
        let runs = par_map(&cases, |&(h, seed)| {
            let floor = self.rough_floor(h, study.slope, study.spacing, cap, seed)?;
            self.walk(floor, study.contact, cap).map(|o| o.steps)
        });
        let runs = runs.into_iter().collect::<Result<Vec<_>, _>>()?;
        Ok(heights
            .iter()
            .zip(runs.chunks(study.floors as usize))
            .map(|(&h, s)| FirstPassage::of(h, s.to_vec(), cap))
            .collect())
    }

    /// How many of the study's floors of height `h` are walked for `steps` heel strikes.
    pub fn floors_walked(&self, study: &RoughStudy, h: f64, steps: u32) -> Result<u32, SimulationError> {
        let fp = self.first_passage(study, &[h], steps)?;
        Ok(fp[0].censored)
    }

    /// The rough-floor ceiling: the largest h (bisection between 0 and `upper` to
    /// `resolution` m) at which at least `share` of the study's floors are walked for `steps`
    /// heel strikes. It assumes that share falls with h.
    pub fn rough_ceiling(
        &self,
        study: &RoughStudy,
        steps: u32,
        share: f64,
        upper: f64,
        resolution: f64,
    ) -> Result<(f64, f64), SimulationError> {
        let mut err = None;
        let need = share * f64::from(study.floors);
        let r = bisect_tolerance(upper, resolution, |h| match self.floors_walked(study, h, steps) {
            Ok(n) => f64::from(n) >= need - 1e-9,
            Err(e) => {
                err.get_or_insert(e);
                false
            }
        });
        err.map_or(Ok(r), Err)
    }
}

/// One point of the slope continuation, with what one step of its gait does.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SlopeGaitPoint {
    /// Slope, rad (> 0 downhill).
    pub slope: f64,
    /// Largest Floquet modulus.
    pub max_modulus: f64,
    /// Step duration, s.
    pub step_duration: f64,
    /// Smallest stance rate q̇1 during the step, rad/s (0: the stance leg stalls and falls back).
    pub min_stance_rate: f64,
    /// Hip angle at the heel strike minus φ_min, rad (0: the strike guard's φ condition).
    pub strike_margin: f64,
    /// Deepest swing-sole scuff during the step, m.
    pub scuff_depth: f64,
}

/// The gait's one step from a continuation point's section state on a level floor of `slope`.
pub fn slope_gait_point(
    config: &SimConfig,
    slope: f64,
    section: &SectionState,
    max_modulus: f64,
) -> Option<SlopeGaitPoint> {
    let walker = crate::physics::params::WalkerParams { slope, ..config.walker };
    let mut w = Walker::new(walker, config.pd, config.options, Terrain::flat(), start_joint(section)).ok()?;
    let mut min_rate = f64::INFINITY;
    let dt = 1e-3;
    let limit = config.options.step_time_limit;
    while w.time() < limit + dt {
        let events = w.advance_pd(dt).ok()?;
        min_rate = min_rate.min(w.state().joint.q1d);
        match events.first() {
            Some(Event::HeelStrike(hs)) => {
                return Some(SlopeGaitPoint {
                    slope,
                    max_modulus,
                    step_duration: hs.step_duration,
                    min_stance_rate: min_rate,
                    strike_margin: hs.pre.hip_angle() - config.options.phi_min,
                    scuff_depth: hs.scuff_depth,
                })
            }
            Some(Event::Failure(_)) => return None,
            None => {}
        }
    }
    None
}

/// One direction of the slope continuation of the nominal gait.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlopeBranch {
    /// Where the continuation was asked to go, rad.
    pub to: f64,
    /// The last slope of the period-1 branch, rad.
    pub reached: f64,
    /// The last slope at which the period-1 gait is stable, rad.
    pub stable_to: f64,
    /// Folds found on the branch, rad.
    pub folds: Vec<f64>,
    /// Why the branch ends (the continuation's words).
    pub end: String,
    /// The gait's step at each branch point, in order along the branch.
    pub gait: Vec<SlopeGaitPoint>,
}

/// The slope range of the nominal gait: the period-1 branch followed from the configuration's
/// slope to `uphill` and to `downhill` rad.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlopeRange {
    /// Towards uphill (slopes below the configuration's).
    pub uphill: SlopeBranch,
    /// Towards downhill.
    pub downhill: SlopeBranch,
}

/// Follows the nominal gait of `config` in slope from its slope to `to` rad (period 1 only).
pub fn slope_branch(config: &SimConfig, start: &SectionState, to: f64) -> Result<SlopeBranch, SimulationError> {
    let mut copts = ContinuationOptions::new(ContinuationParam::Slope, config.walker.slope, to);
    copts.doublings = 0;
    copts.max_points = 300;
    let r = continue_gait(&config.walker, &config.pd, &config.options, *start, &copts)
        .map_err(|e| SimulationError::NoGait(e.to_string()))?;
    let b = r
        .branches
        .into_iter()
        .find(|b| b.period == 1)
        .ok_or_else(|| SimulationError::NoGait("no period-1 branch".into()))?;
    let reached = b.points.last().map_or(config.walker.slope, |p| p.param);
    let stable_to = b.points.iter().take_while(|p| p.stable).last().map_or(config.walker.slope, |p| p.param);
    let folds =
        r.bifurcations.iter().filter(|x| x.kind == BifurcationKind::Fold && x.period == 1).map(|x| x.param).collect();
    let gait = b.points.iter().filter_map(|p| slope_gait_point(config, p.param, &p.section, p.max_modulus)).collect();
    Ok(SlopeBranch { to, reached, stable_to, folds, end: b.end, gait })
}

/// [`slope_branch`] uphill to `uphill` and downhill to `downhill` rad, from the nominal gait.
pub fn slope_range(config: &SimConfig, uphill: f64, downhill: f64) -> Result<SlopeRange, SimulationError> {
    let start = nominal_cycle(config)?.section;
    Ok(SlopeRange { uphill: slope_branch(config, &start, uphill)?, downhill: slope_branch(config, &start, downhill)? })
}

/// One frame of a walk: hip, stance foot and swing foot positions (slope frame, m).
pub type WalkFrame = [[f64; 2]; 3];

impl FloorWalker {
    /// The walk over `floor` sampled every `dt` s for at most `steps` heel strikes (until a
    /// fall), for drawing.
    pub fn trace(
        &self,
        floor: Vec<Segment>,
        contact: ContactRule,
        steps: u32,
        dt: f64,
    ) -> Result<Vec<WalkFrame>, SimulationError> {
        let mut sim = self.simulation(floor, contact)?;
        let mut frames = Vec::new();
        let mut out = Vec::new();
        let limit = f64::from(steps) * self.config.options.step_time_limit;
        while sim.walker().fallen().is_none() && sim.observe().heel_strikes < u64::from(steps) && sim.time() < limit {
            let o = sim.observe();
            frames.push([
                [o.hip[0], o.hip[1]],
                [o.stance_foot[0], o.stance_foot[1]],
                [o.swing_foot[0], o.swing_foot[1]],
            ]);
            out.clear();
            sim.advance_into(dt, &mut out)?;
        }
        Ok(frames)
    }
}

/// Training on mixed floors: the tabular agent of `config` with the symmetric trigger
/// ([`crate::control::learning::LearningParams::symmetric_trigger`]) learns through the trial
/// machine from trials of `drops` chained signed drops ([`crate::control::trial::TrialSetup::signed_drops`])
/// of the heights `heights` m; `experiments` experiments of `trials` trials (exploration off
/// after 130/150 of them), base seed `seed`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MixedTraining {
    /// Experiments.
    pub experiments: u32,
    /// Trials per experiment.
    pub trials: u32,
    /// Drops per trial.
    pub drops: u32,
    /// Drop heights, m (each a step-down or a step-up).
    pub heights: Vec<f64>,
    /// Base seed.
    pub seed: u64,
    /// What the learned action drives (the hip pulse, or the push-off along the trailing leg).
    #[serde(default)]
    pub actuator: crate::control::learning::Actuator,
}

impl MixedTraining {
    /// The configuration it trains and walks: `config` with the symmetric trigger, signed chained
    /// drops and the actuator.
    pub fn config(&self, config: &SimConfig) -> SimConfig {
        let mut c = config.clone();
        c.learning.symmetric_trigger = true;
        c.trial.signed_drops = true;
        c.trial.drops_per_trial = self.drops;
        c.learning.actuator = self.actuator;
        c
    }

    /// The greedy policies of the experiments, in order.
    pub fn train(&self, config: &SimConfig) -> Result<Vec<QTable>, SimulationError> {
        let exp = crate::study::experiments::LearningExperiment {
            config: self.config(config),
            experiments: self.experiments,
            trials: self.trials,
            explore_trials: crate::study::experiments::explore_off(self.trials, 130, 150),
            heights: self.heights.clone(),
            seed: self.seed,
            mode: crate::control::learning::AgentMode::Learning,
        };
        Ok(exp.run()?.runs.into_iter().map(|r| r.q).collect())
    }
}
