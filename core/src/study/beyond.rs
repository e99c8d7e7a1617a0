//! Beyond the paper: function approximation (issue 25). The recommended table agent and the
//! linear tile-coding agent over three feature subsets, trained on the same seeds by the same
//! protocols and judged by what the paper promises:
//!
//! - learning curves (P per trial, mean and 95 % band) for Fig. 8 (36 mm every trial) and
//!   Fig. 9 (the recommended variant's training: five chained drops of 1–40 mm per trial);
//! - the share of seeds whose greedy policy keeps both promises (walks the test scenario, and
//!   overcomes every height of 1–40 mm with a return to the cycle) after N trials of five
//!   chained drops, for every N of [`BeyondOptions::checkpoints`], separately for the seeds
//!   held out from tuning;
//! - Fig. 8: the first trial from which the greedy policy overcomes 36 mm in ≥ 95 % of the
//!   experiments and stays there;
//! - hidden heights: trained on every 4 mm, tested on every mm of 1–40 and of 41–60 mm;
//! - seed groups: the same settings on other base seeds against group 1;
//! - cost: the agent's work per heel strike (timed by the caller, [`agent_steps`]) and the
//!   size of the table or the weights.
//!
//! Every experiment draws from its own seeded generators (as [`LearningExperiment`] does), so
//! the results are bit-identical for any number of threads.

use crate::control::agent::{Agent, AgentError, AgentKind, AgentState};
use crate::control::features::{Feature, FeatureSet, Measured};
use crate::sim::simulation::{nominal_cycle, SimConfig, SimulationError};
use crate::study::analysis::par_map;
use crate::study::experiments::{
    check_policy_of, explore_off, millimetre_heights, run_scenario_of, LearningCurve, LearningExperiment, Policy,
    PolicyCheck, Scenario,
};
use crate::study::shipping::shipped_variant;
use crate::study::terrain::{FloorWalker, LearnedPolicy, RoughStudy};
use crate::study::variants::{experiment, StudyVariant, PROMISE_HEIGHT};
use crate::util::draw::uniform01;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};

/// Fig. 8's step-down, m.
pub const FIG8_HEIGHT: f64 = 0.036;
/// Share of the experiments whose greedy policy must overcome Fig. 8's drop (issue 25: 95 %).
pub const FIG8_SHARE: f64 = 0.95;
/// Highest height of the generalisation test, mm (the heights above the promise: 41–60 mm).
pub const TEST_MAX_MM: u32 = 60;
/// Spacing of the training heights of the hidden-height test, mm (4, 8, …, 40).
pub const HIDDEN_STEP_MM: u32 = 4;
/// How far another seed group's share may lie from group 1's (issue 25: 10 points).
pub const GROUP_TOLERANCE: f64 = 0.10;
/// The base seeds of the seed groups compared with group 1 (issue 25: groups 2–6 and 8–12).
pub const OTHER_GROUPS: [u64; 10] = [2, 3, 4, 5, 6, 8, 9, 10, 11, 12];

/// The feature subsets of the linear agent the study compares (issue 25, model notes §9).
pub const FEATURE_SUBSETS: [&[Feature]; 3] =
    [&[Feature::OmegaDv], &[Feature::OmegaDv, Feature::StepDuration], &[Feature::OmegaDv, Feature::InterLegAngle]];

/// What the study runs: seeds, trials and checkpoints.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BeyondOptions {
    /// Base seed of the main study (seed group 1).
    pub seed: u64,
    /// Experiments (seeds) of the main study, the Fig. 8 runs and the hidden-height test.
    pub seeds: u32,
    /// The first this many experiments of the main study were used for tuning; the others are
    /// held out.
    pub tuning_seeds: u32,
    /// Trial counts N at which the greedy policies are judged (ascending; the last is the
    /// length of the training, whose exploration stops at 130/150 of it as in Fig. 9).
    pub checkpoints: Vec<u32>,
    /// Trials of the Fig. 8 protocol (paper: 20, exploration off after 15).
    pub fig8_trials: u32,
    /// Experiments per seed group.
    pub group_seeds: u32,
    /// Base seeds of the seed groups compared with group 1 (none: no group test).
    pub groups: Vec<u64>,
    /// Checkpoints (a subset of `checkpoints`) at which the seed groups are compared.
    pub group_checkpoints: Vec<u32>,
    /// Run the hidden-height test.
    pub hidden: bool,
    /// Rough-floor ceilings of the first this many fully trained policies (0: none), on the
    /// terrain study's floors ([`RoughStudy::default`]: 20 floors, steps every 0.2–0.6 m).
    #[serde(default)]
    pub ceiling_policies: u32,
}

impl Default for BeyondOptions {
    /// The full study of issue 25: 60 seeds (the first 20 for tuning), N = 25, 50, 100, 150,
    /// 20 seeds in each of the groups 2–6 and 8–12.
    fn default() -> Self {
        Self {
            seed: 1,
            seeds: 60,
            tuning_seeds: 20,
            checkpoints: vec![25, 50, 100, 150],
            fig8_trials: 20,
            group_seeds: 20,
            groups: OTHER_GROUPS.to_vec(),
            group_checkpoints: vec![50, 150],
            hidden: true,
            ceiling_policies: 0,
        }
    }
}

impl BeyondOptions {
    /// Checks the counts and that the checkpoints ascend; the error says which option is wrong.
    pub fn validate(&self) -> Result<(), String> {
        if self.seeds == 0 || self.fig8_trials == 0 {
            return Err("seeds and fig8_trials must be at least 1".into());
        }
        if self.checkpoints.is_empty() || self.checkpoints.windows(2).any(|w| w[0] >= w[1]) || self.checkpoints[0] == 0
        {
            return Err(format!("checkpoints must ascend from 1 on, got {:?}", self.checkpoints));
        }
        let missing = self.group_checkpoints.iter().find(|n| !self.checkpoints.contains(n));
        if let (Some(n), false) = (missing, self.groups.is_empty()) {
            return Err(format!("group checkpoint {n} is not one of the checkpoints {:?}", self.checkpoints));
        }
        if !self.groups.is_empty() && (self.group_seeds == 0 || self.group_seeds > self.seeds) {
            return Err(format!(
                "group_seeds must be 1 to seeds ({}): group 1 is the first experiments of the main study",
                self.seeds
            ));
        }
        Ok(())
    }

    /// Length of the main training (the last checkpoint).
    pub fn trials(&self) -> u32 {
        self.checkpoints.last().copied().unwrap_or(0)
    }
}

/// One agent of the comparison: a name and the recommended variant's configuration with its
/// agent set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Contender {
    /// Short name (`table`, `linear omega_dv+step_duration`, …).
    pub name: String,
    /// The recommended variant (walker, learning, five chained drops) with this agent.
    pub variant: StudyVariant,
}

impl Contender {
    /// The agent kind.
    pub fn kind(&self) -> AgentKind {
        self.variant.config.learning.agent_kind
    }
}

/// The name of a linear contender over `features`.
pub fn linear_name(features: FeatureSet) -> String {
    format!("linear {}", features.names().replace(',', "+"))
}

/// The recommended variant with the linear agent over `features` (tiling from the defaults).
pub fn linear_contender(features: FeatureSet) -> Contender {
    let mut variant = shipped_variant();
    variant.config.learning.agent_kind = AgentKind::Linear;
    variant.config.learning.linear.features = features;
    variant.name = format!("{}/linear", variant.name);
    Contender { name: linear_name(features), variant }
}

/// The study's contenders: the recommended table, then the linear agent over each subset of
/// [`FEATURE_SUBSETS`].
pub fn contenders() -> Vec<Contender> {
    let mut out = vec![Contender { name: "table".into(), variant: shipped_variant() }];
    out.extend(FEATURE_SUBSETS.iter().map(|f| linear_contender(FeatureSet::of(f))));
    out
}

/// A learning curve without its runs: P per trial, its 95 % band and the falls.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurveSummary {
    /// Mean P per trial.
    pub mean: Vec<f64>,
    /// Half-width of the 95 % confidence interval of the mean, per trial.
    pub ci95: Vec<f64>,
    /// Fraction of experiments whose trial fell, per trial.
    pub fell_fraction: Vec<f64>,
    /// Exploration stops at this trial (0-based).
    pub explore_off: u32,
}

impl CurveSummary {
    fn of(curve: &LearningCurve, explore_off: u32) -> Self {
        Self {
            mean: curve.mean.clone(),
            ci95: curve.ci95.clone(),
            fell_fraction: curve.fell_fraction.clone(),
            explore_off,
        }
    }

    /// Fraction of the greedy trials (from `explore_off` on) that fell (NaN if none).
    pub fn greedy_fell(&self) -> f64 {
        let s = &self.fell_fraction[(self.explore_off as usize).min(self.fell_fraction.len())..];
        if s.is_empty() {
            f64::NAN
        } else {
            s.iter().sum::<f64>() / s.len() as f64
        }
    }
}

/// The two promises for one experiment's greedy policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Promises {
    /// Walks the test scenario.
    pub scenario: bool,
    /// Overcomes every height of 1–40 mm (1 mm steps) with a return to the cycle.
    pub heights: bool,
    /// Heights of 1–40 mm at which it fell.
    pub falls: u32,
}

impl Promises {
    /// Both promises kept.
    pub fn both(&self) -> bool {
        self.scenario && self.heights
    }
}

/// The greedy policies after N trials.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Trials trained, N.
    pub trials: u32,
    /// Each experiment's promises.
    pub experiments: Vec<Promises>,
    /// How many of the experiments were used for tuning (the first ones).
    pub tuning_seeds: u32,
}

impl Checkpoint {
    fn count(xs: &[Promises], f: impl Fn(&Promises) -> bool) -> u32 {
        xs.iter().filter(|p| f(p)).count() as u32
    }

    fn share(xs: &[Promises], f: impl Fn(&Promises) -> bool) -> f64 {
        if xs.is_empty() {
            f64::NAN
        } else {
            f64::from(Self::count(xs, f)) / xs.len() as f64
        }
    }

    /// The experiments held out from tuning.
    pub fn held_out(&self) -> &[Promises] {
        &self.experiments[(self.tuning_seeds as usize).min(self.experiments.len())..]
    }

    /// Share of all experiments keeping both promises.
    pub fn both(&self) -> f64 {
        Self::share(&self.experiments, Promises::both)
    }

    /// Share of the held-out experiments keeping both promises.
    pub fn both_held_out(&self) -> f64 {
        Self::share(self.held_out(), Promises::both)
    }

    /// Share of the first `n` experiments keeping both promises (a seed group's figure).
    pub fn both_first(&self, n: u32) -> f64 {
        Self::share(&self.experiments[..(n as usize).min(self.experiments.len())], Promises::both)
    }

    /// Share walking the scenario.
    pub fn scenario(&self) -> f64 {
        Self::share(&self.experiments, |p| p.scenario)
    }

    /// Share overcoming every height of 1–40 mm.
    pub fn heights(&self) -> f64 {
        Self::share(&self.experiments, |p| p.heights)
    }

    /// Falls of the greedy policies on the heights 1–40 mm, per experiment.
    pub fn falls_per_experiment(&self) -> f64 {
        let n = self.experiments.len().max(1) as f64;
        f64::from(self.experiments.iter().map(|p| p.falls).sum::<u32>()) / n
    }
}

/// Fig. 8 with the greedy policy tried after every trial.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Fig8 {
    /// P per trial.
    pub curve: CurveSummary,
    /// Share of the experiments whose greedy policy overcomes 36 mm after k + 1 trials.
    pub greedy_overcome: Vec<f64>,
    /// The first trial count k (1-based) from which that share is ≥ [`FIG8_SHARE`] for every
    /// later trial count of the run (None: not reached, or not kept).
    pub first_95: Option<u32>,
}

/// The share of heights a set of policies overcomes, by kind of height.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HeightShares {
    /// Experiments.
    pub experiments: u32,
    /// Experiments whose policy overcomes every height of 1–40 mm.
    pub all_to_40: u32,
    /// Mean share of the trained heights of 1–40 mm overcome.
    pub trained: f64,
    /// Mean share of the untrained (hidden) heights of 1–40 mm overcome (NaN: none hidden).
    pub hidden: f64,
    /// Mean share of the heights 41–60 mm overcome.
    pub above: f64,
    /// Median over the experiments of the ceiling (every height up to it overcome), m.
    pub median_ceiling: f64,
    /// Best ceiling, m.
    pub best_ceiling: f64,
}

impl HeightShares {
    /// The shares of `checks` (each over 1–60 mm), with `trained` the training heights, m.
    pub fn of(checks: &[PolicyCheck], trained: &[f64]) -> Self {
        let is_trained = |h: f64| trained.iter().any(|t| (t - h).abs() < 1e-9);
        let mean_share = |pick: &dyn Fn(f64) -> bool| {
            let shares: Vec<f64> = checks
                .iter()
                .filter_map(|c| {
                    let flags: Vec<bool> =
                        c.heights.iter().zip(&c.survived).filter(|(h, _)| pick(**h)).map(|(_, s)| *s).collect();
                    (!flags.is_empty()).then(|| flags.iter().filter(|s| **s).count() as f64 / flags.len() as f64)
                })
                .collect();
            if shares.is_empty() {
                f64::NAN
            } else {
                shares.iter().sum::<f64>() / shares.len() as f64
            }
        };
        let to_40 = |h: f64| h <= PROMISE_HEIGHT + 1e-9;
        let mut ceilings: Vec<f64> = checks.iter().map(|c| c.ceiling).collect();
        ceilings.sort_by(f64::total_cmp);
        Self {
            experiments: checks.len() as u32,
            all_to_40: checks
                .iter()
                .filter(|c| c.heights.iter().zip(&c.survived).all(|(h, s)| !to_40(*h) || *s))
                .count() as u32,
            trained: mean_share(&|h| to_40(h) && is_trained(h)),
            hidden: mean_share(&|h| to_40(h) && !is_trained(h)),
            above: mean_share(&|h| !to_40(h)),
            median_ceiling: ceilings.get(ceilings.len() / 2).copied().unwrap_or(0.0),
            best_ceiling: ceilings.last().copied().unwrap_or(0.0),
        }
    }
}

/// Hidden heights: trained on every 4 mm, against trained on every mm (the main study's policies
/// after its full training), both tested on every mm of 1–60.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Generalisation {
    /// Trained on 4, 8, …, 40 mm.
    pub every_4_mm: HeightShares,
    /// Trained on every mm of 1–40 (the main study).
    pub every_mm: HeightShares,
}

/// One seed group's share keeping both promises, per group checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedGroup {
    /// Base seed (group number).
    pub base_seed: u64,
    /// Share keeping both promises at each of [`BeyondOptions::group_checkpoints`].
    pub both: Vec<f64>,
}

/// The table or weights a contender learns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct PolicySize {
    /// Values (Q-table entries or weights).
    pub values: u64,
    /// Their size as f64, bytes.
    pub bytes: u64,
}

/// Everything measured of one contender.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContenderResult {
    /// Short name.
    pub name: String,
    /// The configuration's learning parameters, as trained.
    pub config: SimConfig,
    /// Fig. 8.
    pub fig8: Fig8,
    /// Fig. 9's protocol with the recommended training (five chained drops of 1–40 mm).
    pub fig9: CurveSummary,
    /// The greedy policies at each checkpoint.
    pub checkpoints: Vec<Checkpoint>,
    /// The hidden-height test (if run).
    pub generalisation: Option<Generalisation>,
    /// Seed group 1 (base seed of the study, its first `group_seeds` experiments), then the others.
    pub groups: Vec<SeedGroup>,
    /// Table or weights size.
    pub size: PolicySize,
    /// Rough-floor ceilings of the first fully trained policies (if measured).
    #[serde(default)]
    pub rough_ceilings: Option<RoughCeilings>,
}

/// Rough-floor ceilings (trained on step-downs only): the largest h (steps in ±h) at which
/// ≥ 90 % of the terrain study's 20 floors are walked for [`CEILING_STEPS`] heel strikes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RoughCeilings {
    /// PD alone on the same walker, m (largest walked).
    pub pd: f64,
    /// Each policy's ceiling, m (largest walked), in experiment order.
    pub policies: Vec<f64>,
}

impl RoughCeilings {
    /// The median of the policies' ceilings, m.
    pub fn median(&self) -> f64 {
        let mut v = self.policies.clone();
        v.sort_by(f64::total_cmp);
        match v.len() {
            0 => f64::NAN,
            n if n % 2 == 1 => v[n / 2],
            n => 0.5 * (v[n / 2 - 1] + v[n / 2]),
        }
    }
}

/// Heel strikes a rough floor must be walked for to count (the terrain study's).
pub const CEILING_STEPS: u32 = 250;
/// Bisection of the rough-floor ceilings: between 0 and this, m ...
const CEILING_UPPER: f64 = 0.012;
/// ... to this resolution, m.
const CEILING_RESOLUTION: f64 = 0.25e-3;

/// The rough-floor ceilings of PD alone and of `agents`' greedy policies on `config`'s walker.
pub fn rough_ceilings(config: &SimConfig, agents: &[Agent]) -> Result<RoughCeilings, SimulationError> {
    let study = RoughStudy::default();
    let ceiling = |policy: Option<LearnedPolicy>| {
        FloorWalker::with_policy(config, policy)?
            .rough_ceiling(&study, CEILING_STEPS, 0.9, CEILING_UPPER, CEILING_RESOLUTION)
            .map(|(walked, _)| walked)
    };
    let pd = ceiling(None)?;
    let policies = agents
        .iter()
        .map(|a| {
            ceiling(Some(match a.weights() {
                Some(w) => LearnedPolicy::Linear(w.clone()),
                None => LearnedPolicy::Table(a.q().clone()),
            }))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(RoughCeilings { pd, policies })
}

impl ContenderResult {
    /// The checkpoint after `n` trials, if measured.
    pub fn at(&self, n: u32) -> Option<&Checkpoint> {
        self.checkpoints.iter().find(|c| c.trials == n)
    }

    /// Whether every other seed group lies within [`GROUP_TOLERANCE`] of group 1 at every group
    /// checkpoint (None without groups).
    pub fn groups_within_tolerance(&self) -> Option<bool> {
        let (first, others) = self.groups.split_first()?;
        if others.is_empty() {
            return None;
        }
        Some(
            others
                .iter()
                .all(|g| g.both.iter().zip(&first.both).all(|(x, y)| (x - y).abs() <= GROUP_TOLERANCE + 1e-12)),
        )
    }

    /// The largest distance of another group from group 1, in points of share (0–1).
    pub fn group_spread(&self) -> f64 {
        let Some((first, others)) = self.groups.split_first() else { return 0.0 };
        others.iter().flat_map(|g| g.both.iter().zip(&first.both).map(|(x, y)| (x - y).abs())).fold(0.0, f64::max)
    }
}

/// The comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BeyondReport {
    /// What was run.
    pub options: BeyondOptions,
    /// Each contender's figures, the table first.
    pub contenders: Vec<ContenderResult>,
    /// The recommended linear contender ([`recommend_linear`]).
    pub recommended: Option<String>,
}

/// The promises of one greedy policy (with the 1–40 mm check's falls).
fn promises(config: &SimConfig, policy: Policy<'_>) -> Result<Promises, SimulationError> {
    let chk = check_policy_of(config, Some(policy), &millimetre_heights(40))?;
    let scenario = run_scenario_of(config, Some(policy), &Scenario::default())?.passed();
    Ok(Promises {
        scenario,
        heights: chk.survived.iter().all(|s| *s),
        falls: chk.walked_on.iter().filter(|w| !**w).count() as u32,
    })
}

/// The greedy policy of an agent.
fn policy_of(agent: &Agent) -> Policy<'_> {
    agent.weights().map_or(Policy::Table(agent.q()), Policy::Linear)
}

/// Trains experiment `e` of `exp` and keeps a copy of the agent after each of `checkpoints` trials.
fn agents_at(
    exp: &LearningExperiment,
    nominal: &crate::gait::LimitCycle,
    e: u32,
    checkpoints: &[u32],
) -> Result<Vec<Agent>, SimulationError> {
    let mut out = Vec::with_capacity(checkpoints.len());
    exp.for_each_trial(nominal, e, |summary, c| {
        if checkpoints.contains(&(summary.index + 1)) {
            out.push(c.agent().clone());
        }
    })?;
    Ok(out)
}

/// The promises of experiments `0..experiments` of `v`'s training (base seed `seed`) at each
/// of `checkpoints`, and the agents after the full training.
pub fn checkpoints_of(
    v: &StudyVariant,
    experiments: u32,
    checkpoints: &[u32],
    seed: u64,
    tuning_seeds: u32,
) -> Result<(Vec<Checkpoint>, Vec<Agent>), SimulationError> {
    let trials = checkpoints.last().copied().unwrap_or(0);
    let exp = experiment(v, experiments, trials, seed);
    let nominal = nominal_cycle(&v.config)?;
    let indices: Vec<u32> = (0..experiments).collect();
    let per_seed = par_map(&indices, |e| {
        let agents = agents_at(&exp, &nominal, *e, checkpoints)?;
        let kept = agents.iter().map(|a| promises(&v.config, policy_of(a))).collect::<Result<Vec<_>, _>>()?;
        Ok::<_, SimulationError>((kept, agents.last().cloned()))
    });
    let mut out: Vec<Checkpoint> = checkpoints
        .iter()
        .map(|&n| Checkpoint { trials: n, experiments: Vec::new(), tuning_seeds: tuning_seeds.min(experiments) })
        .collect();
    let mut finals = Vec::new();
    for r in per_seed {
        let (kept, last) = r?;
        for (c, p) in out.iter_mut().zip(kept) {
            c.experiments.push(p);
        }
        finals.extend(last);
    }
    Ok((out, finals))
}

/// Fig. 8 for `config` (one 36 mm drop per trial, each from the cycle): the curve, and the
/// greedy policy tried on 36 mm after every trial.
pub fn fig8(config: &SimConfig, experiments: u32, trials: u32, seed: u64) -> Result<Fig8, SimulationError> {
    let mut single = config.clone();
    single.trial.drops_per_trial = 1;
    single.trial.start = crate::control::trial::TrialStart::OnCycle;
    let paper = LearningExperiment::fixed_step(single.clone(), seed);
    let exp = LearningExperiment {
        experiments,
        trials,
        explore_trials: explore_off(trials, paper.explore_trials, paper.trials),
        ..paper
    };
    let nominal = nominal_cycle(&single)?;
    let indices: Vec<u32> = (0..experiments).collect();
    let per_seed = par_map(&indices, |e| {
        let mut overcome = Vec::with_capacity(trials as usize);
        let mut error = None;
        exp.for_each_trial(&nominal, *e, |_, c| {
            match check_policy_of(&single, Some(policy_of(c.agent())), &[FIG8_HEIGHT]) {
                Ok(chk) => overcome.push(chk.survived[0]),
                Err(e) => error = Some(e),
            }
        })?;
        error.map_or(Ok(overcome), Err)
    });
    let mut counts = vec![0u32; trials as usize];
    for r in per_seed {
        for (c, o) in counts.iter_mut().zip(r?) {
            *c += u32::from(o);
        }
    }
    let greedy_overcome: Vec<f64> = counts.iter().map(|c| f64::from(*c) / f64::from(experiments)).collect();
    let first_95 = first_kept(&greedy_overcome, FIG8_SHARE);
    let curve = CurveSummary::of(&exp.run()?, exp.explore_trials);
    Ok(Fig8 { curve, greedy_overcome, first_95 })
}

/// The first trial count k (1-based) from which every share is ≥ `level` (None if the last is not).
pub fn first_kept(shares: &[f64], level: f64) -> Option<u32> {
    let tail = shares.iter().rev().take_while(|s| **s >= level - 1e-12).count();
    (tail > 0).then(|| (shares.len() - tail + 1) as u32)
}

/// Hidden heights for `v`: trained on 4, 8, …, 40 mm (five chained drops per trial, `trials`
/// trials), tested on every mm of 1–60.
pub fn hidden_heights(
    v: &StudyVariant,
    experiments: u32,
    trials: u32,
    seed: u64,
) -> Result<HeightShares, SimulationError> {
    let heights: Vec<f64> = (1..=40 / HIDDEN_STEP_MM).map(|k| f64::from(k * HIDDEN_STEP_MM) * 1e-3).collect();
    let sparse = StudyVariant { heights: heights.clone(), ..v.clone() };
    let curve = experiment(&sparse, experiments, trials, seed).run()?;
    let checks = test_heights(&v.config, curve.runs.iter().map(|r| r.policy()).collect())?;
    Ok(HeightShares::of(&checks, &heights))
}

/// Each policy tried on every mm of 1–60.
fn test_heights(config: &SimConfig, policies: Vec<Policy<'_>>) -> Result<Vec<PolicyCheck>, SimulationError> {
    let heights = millimetre_heights(TEST_MAX_MM);
    policies.into_iter().map(|p| check_policy_of(config, Some(p), &heights)).collect()
}

/// The size of an agent's table or weights.
pub fn policy_size(agent: &Agent) -> PolicySize {
    let values = agent.weights().map_or(agent.q().values().len(), |w| w.values().len()) as u64;
    PolicySize { values, bytes: values * std::mem::size_of::<f64>() as u64 }
}

/// `n` heel-strike states for the cost measurement: ω_dv uniform over the triggered range
/// (0.1–2 rad/s) and the other features uniform over their coding ranges (seeded, portable).
pub fn cost_states(config: &SimConfig, n: usize, seed: u64) -> Vec<AgentState> {
    let lp = config.learning;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut uniform = |(lo, hi): (f64, f64)| lo + (hi - lo) * uniform01(&mut rng);
    (0..n)
        .map(|_| {
            let range = |f: Feature| f.range(lp.omega_grid());
            let m = Measured {
                omega_dv: uniform((lp.trigger, lp.state_max)),
                step_duration: uniform(range(Feature::StepDuration)),
                stance_angle: uniform(range(Feature::StanceAngle)),
                inter_leg_angle: uniform(range(Feature::InterLegAngle)),
                hip_rate: uniform(range(Feature::HipRate)),
            };
            lp.agent_state(&m)
        })
        .collect()
}

/// Triggered heel strikes per episode in the cost measurement: a recovery from a step-down
/// takes a handful of them before the walker is back on the cycle and the episode closes.
pub const COST_EPISODE: usize = 8;

/// The learning agent's work at `states.len()` heel strikes: one Sarsa(λ) step (update and
/// Max-Boltzmann choice) per state, as a learning controller does at a triggered heel strike,
/// in episodes of [`COST_EPISODE`] strikes, each closed towards `reward`. Returns the sum of the
/// actions chosen (so that the work cannot be optimised away); the caller times it.
pub fn agent_steps(agent: &mut Agent, states: &[AgentState], reward: f64, discount: f64) -> Result<u64, AgentError> {
    let mut sum = 0;
    for episode in states.chunks(COST_EPISODE) {
        agent.begin_episode();
        sum += u64::from(agent.start(&episode[0])?);
        for s in &episode[1..] {
            sum += u64::from(agent.step_discounted(reward, discount, s)?);
        }
        agent.close_with(reward, 0.0, discount)?;
    }
    Ok(sum)
}

/// The recommended linear contender: the most seeds keeping both promises summed over the
/// checkpoints (the area under the promise curve, so that early learning counts as much as
/// late), ties to the earlier contender (fewer features).
pub fn recommend_linear(results: &[ContenderResult]) -> Option<usize> {
    let key = |r: &ContenderResult| {
        r.checkpoints.iter().map(|c| c.experiments.iter().filter(|p| p.both()).count()).sum::<usize>()
    };
    let mut best: Option<usize> = None;
    for (i, r) in results.iter().enumerate() {
        if r.config.learning.agent_kind == AgentKind::Linear && best.is_none_or(|b| key(r) > key(&results[b])) {
            best = Some(i);
        }
    }
    best
}

/// Runs every part of the study for one contender; `progress` is told each part.
pub fn run_contender(
    c: &Contender,
    o: &BeyondOptions,
    progress: &mut dyn FnMut(&str),
) -> Result<ContenderResult, SimulationError> {
    let v = &c.variant;
    progress(&format!("{}: Fig. 8", c.name));
    let fig8 = fig8(&v.config, o.seeds, o.fig8_trials, o.seed)?;
    progress(&format!("{}: Fig. 9 curve", c.name));
    let fig9_exp = experiment(v, o.seeds, o.trials(), o.seed);
    let fig9 = CurveSummary::of(&fig9_exp.run()?, fig9_exp.explore_trials);
    progress(&format!("{}: promises at N = {:?}", c.name, o.checkpoints));
    let (checkpoints, finals) = checkpoints_of(v, o.seeds, &o.checkpoints, o.seed, o.tuning_seeds)?;
    let generalisation = if o.hidden {
        progress(&format!("{}: hidden heights", c.name));
        let every_4_mm = hidden_heights(v, o.seeds, o.trials(), o.seed)?;
        let checks = test_heights(&v.config, finals.iter().map(policy_of).collect())?;
        Some(Generalisation { every_4_mm, every_mm: HeightShares::of(&checks, &v.heights) })
    } else {
        None
    };
    let mut groups = Vec::new();
    if !o.groups.is_empty() {
        let pick = |cps: &[Checkpoint], n: u32| {
            o.group_checkpoints
                .iter()
                .map(|g| cps.iter().find(|c| c.trials == *g).map_or(f64::NAN, |c| c.both_first(n)))
                .collect::<Vec<f64>>()
        };
        groups.push(SeedGroup { base_seed: o.seed, both: pick(&checkpoints, o.group_seeds) });
        for &g in &o.groups {
            progress(&format!("{}: seed group {g}", c.name));
            let (cps, _) = checkpoints_of(v, o.group_seeds, &o.group_checkpoints, g, 0)?;
            groups.push(SeedGroup { base_seed: g, both: pick(&cps, o.group_seeds) });
        }
    }
    let size = policy_size(&v.config.learning.new_agent(o.seed).map_err(SimulationError::from)?);
    let rough_ceilings = if o.ceiling_policies > 0 {
        progress(&format!("{}: rough-floor ceilings", c.name));
        let n = (o.ceiling_policies as usize).min(finals.len());
        Some(rough_ceilings(&v.config, &finals[..n])?)
    } else {
        None
    };
    Ok(ContenderResult {
        name: c.name.clone(),
        config: v.config.clone(),
        fig8,
        fig9,
        checkpoints,
        generalisation,
        groups,
        size,
        rough_ceilings,
    })
}

/// The whole comparison over `contenders` (see the module docs).
pub fn run_beyond(
    contenders: &[Contender],
    o: &BeyondOptions,
    progress: &mut dyn FnMut(&str),
) -> Result<BeyondReport, SimulationError> {
    o.validate().map_err(SimulationError::Policy)?;
    let mut results = Vec::with_capacity(contenders.len());
    for c in contenders {
        results.push(run_contender(c, o, progress)?);
    }
    let recommended = recommend_linear(&results).map(|i| results[i].name.clone());
    Ok(BeyondReport { options: o.clone(), contenders: results, recommended })
}
