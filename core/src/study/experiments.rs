//! The paper's learning experiments (§IV): a fixed 36 mm step-down (Fig. 8), random step-downs
//! (Fig. 9), the test scenario of increasing step-downs (Figs. 10–12), the PD baseline, and the
//! ceiling of a learned policy ("the 40 mm question").
//!
//! Experiments run in parallel (rayon, via `analysis::par_map`); every experiment draws from its
//! own seeded generators, so the results are bit-identical for any number of threads.

use crate::control::agent::Agent;
use crate::control::learning::{AgentMode, LearningController};
use crate::control::linear_sarsa::LinearWeights;
use crate::control::runner::{TrialContext, TrialRunner};
use crate::control::sarsa::QTable;
use crate::control::trial::{StepRecord, TrialSummary};
use crate::gait::LimitCycle;
use crate::physics::walker::FailureKind;
use crate::sim::simulation::{nominal_cycle, ControllerMode, SimConfig, SimEvent, Simulation, SimulationError};
use crate::study::analysis::{par_map, PdWalker, SurvivalRule, PAPER_HEIGHTS};
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

/// A learning experiment: `experiments` independent runs of `trials` trials each.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearningExperiment {
    /// Walker, PD, learning and trial parameters.
    pub config: SimConfig,
    /// Number of independent experiments (paper: 20).
    pub experiments: u32,
    /// Trials per experiment (paper: 20 for Fig. 8, 150 for Fig. 9).
    pub trials: u32,
    /// Exploration ε is set to 0 from this trial on (paper: after 15 of 20, 130 of 150).
    pub explore_trials: u32,
    /// Step-down heights, m: one value is a fixed step, several are drawn uniformly per trial.
    pub heights: Vec<f64>,
    /// Base seed; experiment `e` uses seeds derived from (seed, e).
    pub seed: u64,
    /// The agent's behaviour (Learning for the paper's runs, Off for the PD baseline).
    pub mode: AgentMode,
}

impl LearningExperiment {
    /// Fig. 8: a fixed 36 mm step-down, 20 × 20 trials, exploration off after trial 15.
    pub fn fixed_step(config: SimConfig, seed: u64) -> Self {
        Self {
            config,
            experiments: 20,
            trials: 20,
            explore_trials: 15,
            heights: vec![0.036],
            seed,
            mode: AgentMode::Learning,
        }
    }

    /// Fig. 9: random heights from {12, 16, …, 40} mm, 20 × 150 trials, exploration off after 130.
    pub fn random_steps(config: SimConfig, seed: u64) -> Self {
        Self {
            config,
            experiments: 20,
            trials: 150,
            explore_trials: 130,
            heights: PAPER_HEIGHTS.to_vec(),
            seed,
            mode: AgentMode::Learning,
        }
    }

    /// The same scenario with the PD controller alone (the baseline).
    pub fn baseline(&self) -> Self {
        Self { mode: AgentMode::Off, ..self.clone() }
    }

    /// Runs every experiment (in parallel) and aggregates the learning curve.
    pub fn run(&self) -> Result<LearningCurve, SimulationError> {
        self.run_reusing(None)
    }

    /// [`run`](Self::run), taking from `known` — the curve of an experiment that differs from
    /// this one at most in its count of experiments — the runs the two share: experiment `e`
    /// depends only on the configuration, the trials, the heights, the base seed, the mode and
    /// `e`, so a shared run has the same bits. Any other `known` is ignored.
    pub fn run_reusing(
        &self,
        known: Option<(&LearningExperiment, &LearningCurve)>,
    ) -> Result<LearningCurve, SimulationError> {
        self.config.validate()?;
        let nominal = nominal_cycle(&self.config)?;
        let shared: &[ExperimentRun] = match known {
            Some((exp, curve)) if LearningExperiment { experiments: self.experiments, ..exp.clone() } == *self => {
                &curve.runs
            }
            _ => &[],
        };
        let reused = |e: u32| shared.iter().find(|r| r.index == e);
        let missing: Vec<u32> = (0..self.experiments).filter(|e| reused(*e).is_none()).collect();
        let mut computed = par_map(&missing, |e| self.run_one(&nominal, *e)).into_iter();
        let mut experiments = Vec::with_capacity(self.experiments as usize);
        for e in 0..self.experiments {
            match reused(e) {
                Some(r) => experiments.push(r.clone()),
                None => experiments.push(computed.next().expect("one computed run per missing index")?),
            }
        }
        Ok(LearningCurve::from_runs(experiments, nominal.omega_st))
    }

    /// Runs experiment number `e` alone.
    pub fn run_one(&self, nominal: &LimitCycle, e: u32) -> Result<ExperimentRun, SimulationError> {
        let mut trials = Vec::with_capacity(self.trials as usize);
        let (seed, agent) = self.for_each_trial(nominal, e, |summary, _| trials.push(summary))?;
        // A linear agent has no table: its `q` is the empty one, its policy the weights.
        let (q, weights) = (agent.q().clone(), agent.weights().cloned());
        Ok(ExperimentRun { index: e, seed, trials, q, weights })
    }

    /// Runs experiment number `e` trial by trial, handing each trial's summary and the
    /// controller after it to `each` (so a long run keeps only what it needs); returns the
    /// experiment's seed and its final Q-table.
    pub fn for_each_trial(
        &self,
        nominal: &LimitCycle,
        e: u32,
        mut each: impl FnMut(TrialSummary, &LearningController),
    ) -> Result<(u64, Agent), SimulationError> {
        let seed = derive_seed(self.seed, e);
        let mut controller = LearningController::new(self.config.learning, nominal.omega_st, self.mode, seed)?;
        let mut heights_rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x6865_6967_6874);
        let setup = self.config.trial;
        let mut runner = TrialRunner::new(TrialContext {
            walker: self.config.walker,
            pd: self.config.pd,
            options: self.config.options,
            nominal: nominal.section,
            setup,
        });
        for k in 0..self.trials {
            if k == self.explore_trials {
                controller.set_epsilon(0.0).map_err(|e| SimulationError::Policy(e.to_string()))?;
            }
            let plan = setup.plan(&self.heights, &mut heights_rng);
            let summary = runner.run(&mut controller, plan, k)?;
            each(summary, &controller);
        }
        Ok((seed, controller.agent().clone()))
    }
}

/// The explore-off trial for a run of `trials` trials, scaled from the paper's `paper_off/paper_n`.
pub fn explore_off(trials: u32, paper_off: u32, paper_n: u32) -> u32 {
    ((f64::from(trials) * f64::from(paper_off) / f64::from(paper_n)).round() as u32).min(trials)
}

/// Seed of experiment `e` of a run with base seed `seed` (SplitMix64 step, portable).
pub fn derive_seed(seed: u64, e: u32) -> u64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15u64.wrapping_mul(u64::from(e) + 1));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// One experiment's trials and final policy.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExperimentRun {
    /// Experiment number.
    pub index: u32,
    /// Its seed.
    pub seed: u64,
    /// Its trials.
    pub trials: Vec<TrialSummary>,
    /// The linear agent's weights at the end (agent_kind linear; then `q` is empty).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights: Option<LinearWeights>,
    /// The Q-table at the end.
    pub q: QTable,
}

impl ExperimentRun {
    /// The learned policy: the weights of a linear agent, else the Q-table.
    pub fn policy(&self) -> Policy<'_> {
        self.weights.as_ref().map_or(Policy::Table(&self.q), Policy::Linear)
    }
}

/// A learned policy of either agent kind, as a greedy controller acts on it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Policy<'a> {
    /// A Q-table (agent_kind table).
    Table(&'a QTable),
    /// Linear weights (agent_kind linear).
    Linear(&'a LinearWeights),
}

impl Policy<'_> {
    /// Loads the policy into a simulation of the matching agent kind.
    pub fn load(self, sim: &mut Simulation) -> Result<(), SimulationError> {
        match self {
            Policy::Table(q) => sim.load_policy(q.clone()),
            Policy::Linear(w) => sim.load_weights(w.clone()),
        }
    }

    /// A controller of `config`'s learning parameters acting on the policy in `mode`.
    pub fn controller(
        self,
        config: &SimConfig,
        omega_star: f64,
        mode: AgentMode,
    ) -> Result<LearningController, SimulationError> {
        let mut c = LearningController::new(config.learning, omega_star, mode, config.seed)?;
        match self {
            Policy::Table(q) => {
                c.set_q_table(q.clone(), config.seed).map_err(|e| SimulationError::Policy(e.to_string()))
            }
            Policy::Linear(w) => c.set_weights(w.clone(), config.seed).map_err(SimulationError::Policy),
        }?;
        Ok(c)
    }
}

/// P per trial over the experiments (paper eq. 7) with a 95 % confidence band.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LearningCurve {
    /// ω*_st of the nominal gait, rad/s.
    pub omega_star: f64,
    /// Mean over experiments of the average reward per step, per trial (P).
    pub mean: Vec<f64>,
    /// Half-width of the 95 % confidence interval of the mean (Student t), per trial.
    pub ci95: Vec<f64>,
    /// Fraction of experiments whose trial ended in a fall, per trial.
    pub fell_fraction: Vec<f64>,
    /// The runs.
    pub runs: Vec<ExperimentRun>,
}

/// Two-sided 97.5 % quantile of Student's t for `dof` degrees of freedom.
fn t975(dof: usize) -> f64 {
    const TABLE: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160, 2.145, 2.131,
        2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
    ];
    match dof {
        0 => f64::NAN,
        d if d <= 30 => TABLE[d - 1],
        _ => 1.96,
    }
}

impl LearningCurve {
    fn from_runs(runs: Vec<ExperimentRun>, omega_star: f64) -> Self {
        let n_trials = runs.iter().map(|r| r.trials.len()).min().unwrap_or(0);
        let n = runs.len();
        let mut mean = Vec::with_capacity(n_trials);
        let mut ci95 = Vec::with_capacity(n_trials);
        let mut fell = Vec::with_capacity(n_trials);
        for k in 0..n_trials {
            let xs: Vec<f64> = runs.iter().map(|r| r.trials[k].average_reward).collect();
            let m = xs.iter().sum::<f64>() / n as f64;
            let var = if n > 1 { xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1) as f64 } else { 0.0 };
            mean.push(m);
            ci95.push(if n > 1 { t975(n - 1) * (var / n as f64).sqrt() } else { 0.0 });
            fell.push(runs.iter().filter(|r| r.trials[k].fell()).count() as f64 / n as f64);
        }
        Self { omega_star, mean, ci95, fell_fraction: fell, runs }
    }

    /// Mean of P over trials `from..to` (0-based, half-open).
    pub fn mean_over(&self, from: usize, to: usize) -> f64 {
        mean_of_range(&self.mean, from, to)
    }

    /// Fraction of all trials in `from..to` that fell.
    pub fn fell_over(&self, from: usize, to: usize) -> f64 {
        mean_of_range(&self.fell_fraction, from, to)
    }
}

/// Mean of `xs[from..to]` (clamped to the slice; NaN when empty).
fn mean_of_range(xs: &[f64], from: usize, to: usize) -> f64 {
    let s = &xs[from.min(xs.len())..to.min(xs.len())];
    if s.is_empty() {
        f64::NAN
    } else {
        s.iter().sum::<f64>() / s.len() as f64
    }
}

/// A policy's ability to overcome each height of a set, with the greedy policy and no learning.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PolicyCheck {
    /// Heights tried, m.
    pub heights: Vec<f64>,
    /// Whether each was overcome: back on the limit cycle without falling.
    pub survived: Vec<bool>,
    /// Whether the walker at least walked on without falling (up to the trial's step cap),
    /// possibly in another, pulsed gait instead of the nominal cycle.
    pub walked_on: Vec<bool>,
    /// Failure kind for the heights that were not overcome.
    pub failures: Vec<Option<FailureKind>>,
    /// Steps taken in each trial (including the failing one).
    pub steps: Vec<u32>,
    /// Largest set-point pulse φ_act given in each trial, rad (0: the controller never acted).
    pub largest_pulse: Vec<f64>,
    /// Largest height h such that every tried height ≤ h was overcome, m (0 if none).
    pub ceiling: f64,
    /// The same for "walked on without falling", m.
    pub ceiling_no_fall: f64,
}

/// Tries a Q-table's greedy policy (or the PD controller alone when `q` is None) on each height.
pub fn check_policy(config: &SimConfig, q: Option<&QTable>, heights: &[f64]) -> Result<PolicyCheck, SimulationError> {
    check_policy_of(config, q.map(Policy::Table), heights)
}

/// [`check_policy`] for a policy of either agent kind.
pub fn check_policy_of(
    config: &SimConfig,
    policy: Option<Policy<'_>>,
    heights: &[f64],
) -> Result<PolicyCheck, SimulationError> {
    let nominal = nominal_cycle(config)?;
    let w = PdWalker { walker: config.walker, pd: config.pd, options: config.options, cycle: nominal.clone() };
    let rule = SurvivalRule::of(config);
    let outcomes = par_map(heights, |h| {
        let mut c = match policy {
            Some(p) => Some(p.controller(config, nominal.omega_st, AgentMode::Greedy)?),
            None => None,
        };
        Ok::<_, SimulationError>(w.step_down(*h, &rule, c.as_mut()))
    });
    let mut survived = Vec::new();
    let mut walked_on = Vec::new();
    let mut failures = Vec::new();
    let mut steps = Vec::new();
    let mut largest_pulse = Vec::new();
    for o in outcomes {
        let o = o?;
        steps.push(o.steps);
        largest_pulse.push(o.largest_pulse);
        survived.push(o.survived);
        walked_on.push(o.failure.is_none());
        failures.push(o.failure);
    }
    let ceiling_of = |flags: &[bool]| {
        let mut c = 0.0;
        for (h, s) in heights.iter().zip(flags) {
            if *s {
                c = *h;
            } else {
                break;
            }
        }
        c
    };
    let (ceiling, ceiling_no_fall) = (ceiling_of(&survived), ceiling_of(&walked_on));
    Ok(PolicyCheck {
        heights: heights.to_vec(),
        survived,
        walked_on,
        failures,
        steps,
        largest_pulse,
        ceiling,
        ceiling_no_fall,
    })
}

/// Heights walked side by side by [`check_policy_until`] before it looks whether to go on.
const CHECK_CHUNK: usize = 5;

/// [`check_policy_of`] on `heights` (ascending), walking no more than a reader of the flags up to
/// a first failure needs: the heights in order, a chunk at a time, until one for which
/// `stop(survived, walked_on)` holds; above it only those of `always`. A height not walked counts
/// as neither survived nor walked on (failure None, 0 steps, no pulse), so every flag up to the
/// first stop and at `always` is that of the full check, and so are both ceilings when `stop`
/// holds wherever a height is not walked on.
pub fn check_policy_until(
    config: &SimConfig,
    policy: Policy<'_>,
    heights: &[f64],
    always: &[usize],
    stop: impl Fn(bool, bool) -> bool,
) -> Result<PolicyCheck, SimulationError> {
    let n = heights.len();
    let mut chk = PolicyCheck {
        heights: heights.to_vec(),
        survived: vec![false; n],
        walked_on: vec![false; n],
        failures: vec![None; n],
        steps: vec![0; n],
        largest_pulse: vec![0.0; n],
        ceiling: 0.0,
        ceiling_no_fall: 0.0,
    };
    let fill = |chk: &mut PolicyCheck, idx: &[usize]| -> Result<(), SimulationError> {
        let hs: Vec<f64> = idx.iter().map(|&i| heights[i]).collect();
        let part = check_policy_of(config, Some(policy), &hs)?;
        for (k, &i) in idx.iter().enumerate() {
            chk.survived[i] = part.survived[k];
            chk.walked_on[i] = part.walked_on[k];
            chk.failures[i] = part.failures[k];
            chk.steps[i] = part.steps[k];
            chk.largest_pulse[i] = part.largest_pulse[k];
        }
        Ok(())
    };
    let mut next = 0;
    while next < n {
        let chunk: Vec<usize> = (next..(next + CHECK_CHUNK).min(n)).collect();
        fill(&mut chk, &chunk)?;
        next += chunk.len();
        if chunk.iter().any(|&i| stop(chk.survived[i], chk.walked_on[i])) {
            break;
        }
    }
    let rest: Vec<usize> = always.iter().copied().filter(|&i| i >= next).collect();
    if !rest.is_empty() {
        fill(&mut chk, &rest)?;
    }
    let ceiling_of =
        |flags: &[bool]| flags.iter().zip(heights).take_while(|(f, _)| **f).last().map_or(0.0, |(_, h)| *h);
    (chk.ceiling, chk.ceiling_no_fall) = (ceiling_of(&chk.survived), ceiling_of(&chk.walked_on));
    Ok(chk)
}

/// One trial of the paper's protocol with no learning: on the nominal cycle, level steps
/// (`config.trial.steps_before_drop`), a step-down of `drop` m, ending on a fall, on
/// convergence or at the step cap; driven by a Q-table's greedy policy (`q`) or by the PD
/// controller alone. Returns its summary and every step's record (ω_dv, action, φ_act, reward):
/// the reference a host-side controller's episode is compared with.
pub fn policy_trial(
    config: &SimConfig,
    q: Option<&QTable>,
    drop: f64,
) -> Result<(TrialSummary, Vec<StepRecord>), SimulationError> {
    // A step-down height as the walker accepts it, named as this function's argument.
    crate::util::spec::SCHEDULED_STEP_DOWN
        .check(drop)
        .map_err(|e| crate::physics::params::ParamError { name: "step_down", ..e })?;
    let nominal = nominal_cycle(config)?;
    let mode = if q.is_some() { AgentMode::Greedy } else { AgentMode::Off };
    let mut controller = LearningController::new(config.learning, nominal.omega_st, mode, config.seed)?;
    if let Some(q) = q {
        controller.set_q_table(q.clone(), config.seed).map_err(|e| SimulationError::Policy(e.to_string()))?;
    }
    let ctx = TrialContext {
        walker: config.walker,
        pd: config.pd,
        options: config.options,
        nominal: nominal.section,
        setup: config.trial,
    };
    let summary = ctx.run(&mut controller, drop, 0)?;
    Ok((summary, controller.trial().records().to_vec()))
}

/// Heights 0, 1, …, `max_mm` mm, for ceilings at 1 mm resolution.
pub fn millimetre_heights(max_mm: u32) -> Vec<f64> {
    (1..=max_mm).map(|mm| f64::from(mm) * 1e-3).collect()
}

/// The paper's hand-checkable feedback rule of model notes §4 as a Q-table:
/// φ_act = round₀.₁(clip(gain (ω_dv − 0.1), 0, 2)) evaluated at each state's centre.
pub fn feedback_rule_policy(config: &SimConfig, gain: f64) -> QTable {
    feedback_rule_policy_from(config, gain, 0.1)
}

/// The feedback rule φ_act = round₀.₁(clip(gain (ω_dv − offset), 0, 2)) as a Q-table (gain in
/// rad per rad/s, offset in rad/s).
pub fn feedback_rule_policy_from(config: &SimConfig, gain: f64, offset: f64) -> QTable {
    let p = &config.learning;
    let n_s = p.n_states();
    let mut values = vec![0.0; (n_s * p.n_actions) as usize];
    for s in 0..n_s {
        let w = p.state_centre(s);
        let act = (gain * (w - offset)).clamp(0.0, p.action_step * f64::from(p.n_actions - 1));
        let a = libm::round(act / p.action_step.max(1e-12)) as u32;
        values[(s * p.n_actions + a.min(p.n_actions - 1)) as usize] = 1.0;
    }
    QTable::from_values(n_s, p.n_actions, values).expect("shape matches the learning parameters")
}

/// The policy shipped with the FMU and the web demo: of the 20 experiments of the Fig. 9
/// protocol (base seed `seed`), the one whose greedy policy walks on without falling after the
/// most of the paper's heights, then returns to the nominal cycle after the most (ties: the
/// lowest experiment number) — the paper also picked "one of the experiments".
pub fn default_policy(seed: u64) -> Result<QTable, SimulationError> {
    let config = SimConfig::default();
    let curve = LearningExperiment::random_steps(config.clone(), seed).run()?;
    select_best_policy(&config, &curve).map(|(q, _, _)| q)
}

/// Picks the experiment whose greedy policy overcomes most of the paper's heights.
/// Returns its Q-table, its index and its check.
pub fn select_best_policy(
    config: &SimConfig,
    curve: &LearningCurve,
) -> Result<(QTable, u32, PolicyCheck), SimulationError> {
    let checks = par_map(&curve.runs, |r| check_policy(config, Some(&r.q), &PAPER_HEIGHTS));
    let mut best: Option<(QTable, u32, PolicyCheck, usize)> = None;
    for (run, check) in curve.runs.iter().zip(checks) {
        let check = check?;
        // Heights walked on without a fall count most, then returns to the nominal cycle.
        let score =
            100 * check.walked_on.iter().filter(|s| **s).count() + check.survived.iter().filter(|s| **s).count();
        if best.as_ref().is_none_or(|b| score > b.3) {
            best = Some((run.q.clone(), run.index, check, score));
        }
    }
    best.map(|(q, i, c, _)| (q, i, c)).ok_or_else(|| SimulationError::Policy("no experiments".into()))
}

/// The test scenario (paper §IV-D): step-downs of increasing height at fixed times.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// Heights in order, m. Paper: 12 → 40 mm by 2 mm, which is 15 heights (the paper says
    /// "16 steps" and "the subsequent 13"; we take the heights as the definition).
    pub heights: Vec<f64>,
    /// Time of the first step-down, s (paper: 2).
    pub first: f64,
    /// Interval between step-downs, s (paper: 2).
    pub interval: f64,
    /// Walking time after the last step-down, s.
    pub tail: f64,
    /// Sampling interval of the recorded trajectory, s.
    pub sample_dt: f64,
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            heights: (0..15).map(|i| 0.012 + 0.002 * f64::from(i)).collect(),
            first: 2.0,
            interval: 2.0,
            tail: 4.0,
            sample_dt: 0.005,
        }
    }
}

/// One heel strike of the scenario (Figs. 10 and 11).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ScenarioStrike {
    /// Time, s.
    pub time: f64,
    /// Contact point (x, y), m.
    pub contact: [f64; 2],
    /// ω_dv, rad/s.
    pub omega_dv: f64,
    /// Centre of the discretized input interval when the agent was triggered, rad/s.
    pub state_centre: Option<f64>,
    /// φ_act chosen, rad.
    pub phi_act: f64,
    /// Drop of the floor at this landing, m.
    pub drop: f64,
}

/// The recorded scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScenarioResult {
    /// Sample times, s.
    pub time: Vec<f64>,
    /// Set-point φ_d + φ_act, rad (Fig. 12).
    pub set_point: Vec<f64>,
    /// Hip angle, rad.
    pub hip_angle: Vec<f64>,
    /// Hip height, m.
    pub hip_y: Vec<f64>,
    /// Heel strikes.
    pub strikes: Vec<ScenarioStrike>,
    /// The fall, if any: (time, kind).
    pub fall: Option<(f64, FailureKind)>,
    /// Step-downs met before the end or the fall.
    pub drops_met: u32,
    /// Step-downs scheduled.
    pub drops_total: u32,
    /// Absolute mechanical work of the hip over the walk, J.
    pub hip_work: f64,
    /// Distance walked by the hip, m.
    pub distance: f64,
    /// Steps at which the learning controller acted (φ_act > 0).
    pub actions: u32,
}

impl ScenarioResult {
    /// Whether every step-down was met and the walk ended standing.
    pub fn passed(&self) -> bool {
        self.fall.is_none() && self.drops_met == self.drops_total
    }

    /// Hip work per metre walked, J/m.
    pub fn work_per_metre(&self) -> f64 {
        self.hip_work / self.distance
    }
}

/// Walks the scenario with the greedy policy of `q` (or PD alone when `q` is None).
pub fn run_scenario(
    config: &SimConfig,
    q: Option<&QTable>,
    scenario: &Scenario,
) -> Result<ScenarioResult, SimulationError> {
    run_scenario_of(config, q.map(Policy::Table), scenario)
}

/// [`run_scenario`] for a policy of either agent kind.
pub fn run_scenario_of(
    config: &SimConfig,
    policy: Option<Policy<'_>>,
    scenario: &Scenario,
) -> Result<ScenarioResult, SimulationError> {
    let mode = if policy.is_some() { ControllerMode::Learned } else { ControllerMode::Pd };
    let mut sim =
        Simulation::new(SimConfig { mode, restart_after_fall: false, trial_drops: Vec::new(), ..config.clone() })?;
    if let Some(p) = policy {
        p.load(&mut sim)?;
    }
    let phi_d = config.pd.phi_d;
    let end = scenario.first + scenario.interval * scenario.heights.len().saturating_sub(1) as f64 + scenario.tail;
    let mut out = ScenarioResult {
        time: Vec::new(),
        set_point: Vec::new(),
        hip_angle: Vec::new(),
        hip_y: Vec::new(),
        strikes: Vec::new(),
        fall: None,
        drops_met: 0,
        drops_total: scenario.heights.len() as u32,
        hip_work: 0.0,
        distance: 0.0,
        actions: 0,
    };
    let x_start = sim.observe().hip[0];
    let mut next_drop = 0usize;
    let mut events = Vec::new();
    let lp = config.learning;
    while sim.time() < end - 1e-12 {
        if next_drop < scenario.heights.len() {
            let t_drop = scenario.first + scenario.interval * next_drop as f64;
            if sim.time() >= t_drop - 1e-12 {
                sim.schedule_step_down(scenario.heights[next_drop])?;
                next_drop += 1;
            }
        }
        events.clear();
        sim.advance_into(scenario.sample_dt, &mut events)?;
        for ev in &events {
            match ev {
                SimEvent::HeelStrike { strike, omega_dv, phi_act } => {
                    if strike.drop > 0.0 {
                        out.drops_met += 1;
                    }
                    let triggered = policy.is_some() && lp.triggers(*omega_dv);
                    if *phi_act > 0.0 {
                        out.actions += 1;
                    }
                    out.strikes.push(ScenarioStrike {
                        time: strike.time,
                        contact: strike.contact,
                        omega_dv: *omega_dv,
                        state_centre: triggered.then(|| lp.state_centre(lp.state_of(*omega_dv))),
                        phi_act: *phi_act,
                        drop: strike.drop,
                    });
                }
                SimEvent::Fall(f) => out.fall = Some((f.time, f.kind)),
                SimEvent::TrialEnded(_) => {}
            }
        }
        let o = sim.observe();
        out.time.push(o.time);
        out.set_point.push(phi_d + o.phi_act);
        out.hip_angle.push(o.hip_angle);
        out.hip_y.push(o.hip[1]);
        if out.fall.is_some() {
            break;
        }
    }
    let o = sim.observe();
    out.hip_work = sim.hip_work().1;
    out.distance = o.hip[0] - x_start;
    Ok(out)
}
