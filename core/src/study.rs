//! The learning study: variants of the paper's open learning choices (the value of a trial's
//! end, untriggered steps, the reward, greedy ties), training protocols (the paper's 8 heights,
//! every millimetre of a range, chained drops) and presets, each trained with the Fig. 9
//! protocol over several seeds and judged by what the paper promises: greedy trials without
//! falls, every step-down from 1 to 40 mm overcome, the test scenario walked.
//!
//! [`recommend`] picks the recommended variant by a documented rule.

use crate::analysis::{PdWalker, SurvivalRule, PAPER_HEIGHTS};
use crate::experiments::{check_policy, millimetre_heights, run_scenario, LearningCurve, LearningExperiment, Scenario};
use crate::learning::{ChainedEpisode, ConvergedValue, RewardDeviation, Truncation, Untriggered};
use crate::presets::Preset;
use crate::sarsa::QTable;
use crate::sarsa::TieBreak;
use crate::simulation::{nominal_cycle, SimConfig, SimulationError};
use crate::trial::TrialStart;
use serde::{Deserialize, Serialize};

/// Heights up to which a policy must overcome every millimetre (the paper's 40 mm), m.
pub const PROMISE_HEIGHT: f64 = 0.040;

/// One variant of the study: a configuration and the heights its training draws from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyVariant {
    /// Short name (`preset/semantics/protocol`).
    pub name: String,
    /// What differs from the faithful default.
    pub description: String,
    /// The configuration (walker, PD, learning, trial set-up).
    pub config: SimConfig,
    /// Training heights, m (drawn uniformly per drop).
    pub heights: Vec<f64>,
}

/// How far a variant's learned policies get.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VariantResult {
    /// Short name.
    pub name: String,
    /// What differs from the faithful default.
    pub description: String,
    /// Experiments (seeds) trained.
    pub experiments: u32,
    /// PD-only tolerance of this variant's walker, m.
    pub pd_tolerance: f64,
    /// Mean P over the first 20 trials (exploring).
    pub early_p: f64,
    /// Mean P over the greedy trials of the random-step protocol.
    pub greedy_p: f64,
    /// Fraction of greedy trials that fell.
    pub greedy_fell: f64,
    /// Ceiling (1 mm resolution) of each experiment's greedy policy, m.
    pub ceilings: Vec<f64>,
    /// Ceiling (1 mm resolution) for "walks on without falling", per experiment, m.
    pub ceilings_no_fall: Vec<f64>,
    /// Median ceiling, m.
    pub median_ceiling: f64,
    /// Median no-fall ceiling, m.
    pub median_ceiling_no_fall: f64,
    /// Best no-fall ceiling, m.
    pub best_ceiling_no_fall: f64,
    /// Best ceiling, m.
    pub best_ceiling: f64,
    /// Experiments whose greedy policy overcomes every paper height 12–40 mm.
    pub all_paper_heights: u32,
    /// Experiments whose greedy policy overcomes every height 1–40 mm (1 mm steps) and returns
    /// to the cycle after each.
    pub all_heights_to_40: u32,
    /// Experiments whose greedy policy walks the whole test scenario.
    pub scenario_passes: u32,
    /// Experiments that do both.
    pub both: u32,
    /// Falls of the greedy policies on the paper's heights: (failure kind, step after the
    /// landing on the lower floor at which it happened, count).
    pub falls: Vec<(String, u32, u32)>,
}

impl VariantResult {
    /// Whether the variant keeps every promise: ≤ 2 % greedy falls, ≥ 90 % of the policies
    /// overcome 1–40 mm and walk the scenario.
    pub fn keeps_promise(&self) -> bool {
        let need = (0.9 * f64::from(self.experiments)).ceil() as u32;
        self.greedy_fell <= 0.02 && self.all_heights_to_40 >= need && self.scenario_passes >= need
    }
}

/// Trains `exp` and judges its policies (heights 1–60 mm singly, the paper's heights, the test
/// scenario). `NoGait` when the variant's walker has no stable gait.
pub fn evaluate(
    name: &str,
    description: &str,
    exp: &LearningExperiment,
) -> Result<(VariantResult, LearningCurve), SimulationError> {
    let config = &exp.config;
    let curve = exp.run()?;
    let cycle = nominal_cycle(config)?;
    let pdw = PdWalker { walker: config.walker, pd: config.pd, options: config.options, cycle };
    let pd_tolerance = pdw.tolerance(&SurvivalRule::of(config), 0.05, 0.0005);
    // Every millimetre 1–50: the ceilings, the promise (1–40) and the paper's heights (12, 16, …).
    let heights = millimetre_heights(50);
    let to_40 = heights.iter().filter(|h| **h <= PROMISE_HEIGHT + 1e-12).count();
    let paper_index: Vec<usize> =
        PAPER_HEIGHTS.iter().filter_map(|p| heights.iter().position(|h| (h - p).abs() < 1e-9)).collect();
    let sc = Scenario::default();
    let mut r = VariantResult {
        name: name.to_string(),
        description: description.to_string(),
        experiments: curve.runs.len() as u32,
        pd_tolerance,
        early_p: curve.mean_over(0, 20),
        greedy_p: f64::NAN,
        greedy_fell: f64::NAN,
        ceilings: Vec::new(),
        ceilings_no_fall: Vec::new(),
        median_ceiling: 0.0,
        median_ceiling_no_fall: 0.0,
        best_ceiling_no_fall: 0.0,
        best_ceiling: 0.0,
        all_paper_heights: 0,
        all_heights_to_40: 0,
        scenario_passes: 0,
        both: 0,
        falls: Vec::new(),
    };
    for run in &curve.runs {
        let chk = check_policy(config, Some(&run.q), &heights)?;
        r.ceilings.push(chk.ceiling);
        r.ceilings_no_fall.push(chk.ceiling_no_fall);
        let all_40 = chk.survived[..to_40].iter().all(|s| *s);
        r.all_heights_to_40 += u32::from(all_40);
        r.all_paper_heights += u32::from(paper_index.iter().all(|&i| chk.survived[i]));
        for &i in &paper_index {
            if let Some(kind) = chk.failures[i] {
                // Steps are counted from the trial start; the landing is step steps_before + 1.
                let after = chk.steps[i].saturating_sub(config.trial.steps_before_drop + 1);
                let key =
                    serde_json::to_value(kind).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default();
                match r.falls.iter_mut().find(|f| f.0 == key && f.1 == after) {
                    Some(f) => f.2 += 1,
                    None => r.falls.push((key, after, 1)),
                }
            }
        }
        let walked = run_scenario(config, Some(&run.q), &sc)?.passed();
        r.scenario_passes += u32::from(walked);
        r.both += u32::from(walked && all_40);
    }
    r.falls.sort();
    (r.median_ceiling, r.best_ceiling) = median_and_max(&r.ceilings);
    (r.median_ceiling_no_fall, r.best_ceiling_no_fall) = median_and_max(&r.ceilings_no_fall);
    let n = curve.mean.len();
    let from = exp.explore_trials as usize;
    r.greedy_p = curve.mean_over(from, n);
    r.greedy_fell = curve.fell_over(from, n);
    Ok((r, curve))
}

fn median_and_max(xs: &[f64]) -> (f64, f64) {
    let mut sorted = xs.to_vec();
    sorted.sort_by(f64::total_cmp);
    (sorted.get(sorted.len() / 2).copied().unwrap_or(0.0), sorted.last().copied().unwrap_or(0.0))
}

/// Width of the ω_dv bins of [`Semantics::WalkOnChainedCoarse`], rad/s.
pub const COARSE_STATE_STEP: f64 = 0.25;
/// Learning rate α of [`Semantics::WalkOnChainedCoarse`].
pub const COARSE_ALPHA: f64 = 0.3;

/// Learning semantics of the study, from the faithful reading to the full set of corrections.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Semantics {
    /// The paper's reading: terminal convergence, skipped untriggered steps, random ties.
    Faithful,
    /// Convergence valued as walking on; the step cap bootstraps.
    WalkOn,
    /// Walk-on plus untriggered steps chained into semi-Markov transitions.
    WalkOnChained,
    /// Walk-on chained, |ω_dv| in the reward, unvisited rows leave PD alone.
    Full,
    /// Walk-on with the step duration as a second state feature (3 bins: < 0.40, 0.40–0.47,
    /// > 0.47 s) — a named extension beyond the paper's state.
    WalkOnDuration,
    /// Full with the step-duration feature.
    FullDuration,
    /// Walk-on chained with a coarser state: ω_dv in bins of 0.25 rad/s (16 over ±2 rad/s; the
    /// paper's are 0.1 rad/s, 40 bins) and learning rate α = 0.3 (the paper's 0.5) — a named
    /// extension: each state is visited 2.5 times as often in the same trials, so the greedy
    /// policy settles.
    WalkOnChainedCoarse,
}

impl Semantics {
    /// Every semantics, faithful first.
    pub const ALL: [Semantics; 7] = [
        Self::Faithful,
        Self::WalkOn,
        Self::WalkOnChained,
        Self::Full,
        Self::WalkOnDuration,
        Self::FullDuration,
        Self::WalkOnChainedCoarse,
    ];

    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Faithful => "faithful",
            Self::WalkOn => "walk-on",
            Self::WalkOnChained => "walk-on-chained",
            Self::Full => "full",
            Self::WalkOnDuration => "walk-on-duration",
            Self::FullDuration => "full-duration",
            Self::WalkOnChainedCoarse => "walk-on-chained-coarse",
        }
    }

    /// Sets the learning options of `config`.
    pub fn apply(self, config: &mut SimConfig) {
        let l = &mut config.learning;
        let walk_on = self != Self::Faithful;
        l.converged_value = if walk_on { ConvergedValue::WalkOn } else { ConvergedValue::Terminal };
        l.truncation = if walk_on { Truncation::Bootstrap } else { Truncation::Terminal };
        let full = matches!(self, Self::Full | Self::FullDuration);
        let chained = matches!(self, Self::WalkOnChained | Self::WalkOnChainedCoarse);
        l.untriggered = if full || chained { Untriggered::Chain } else { Untriggered::Skip };
        l.reward_deviation = if full { RewardDeviation::Absolute } else { RewardDeviation::Signed };
        l.sarsa.tie_break = if full { TieBreak::UnvisitedZero } else { TieBreak::Random };
        l.chained_episode = if walk_on { ChainedEpisode::Drop } else { ChainedEpisode::Trial };
        if matches!(self, Self::WalkOnDuration | Self::FullDuration) {
            (l.duration_bins, l.duration_min, l.duration_step) = (3, 0.40, 0.07);
        }
        if self == Self::WalkOnChainedCoarse {
            (l.state_step, l.sarsa.alpha) = (COARSE_STATE_STEP, COARSE_ALPHA);
        }
    }

    fn description(self) -> &'static str {
        match self {
            Self::Faithful => "terminal convergence, untriggered steps skipped, random ties",
            Self::WalkOn => "convergence worth walking on, step cap and chained drops bootstrapped",
            Self::WalkOnChained => "walk-on, untriggered steps chained (semi-Markov)",
            Self::Full => "walk-on chained, |ω_dv| in the reward, unvisited rows leave PD alone",
            Self::WalkOnDuration => "walk-on, the step duration as a second state feature (3 bins)",
            Self::FullDuration => "full, the step duration as a second state feature (3 bins)",
            Self::WalkOnChainedCoarse => "walk-on chained, ω_dv in 0.25 rad/s bins (16, not 40), α = 0.3",
        }
    }
}

/// Training protocols of the study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Protocol {
    /// One drop per trial from the paper's heights {12, 16, …, 40} mm.
    PaperHeights,
    /// One drop per trial from every millimetre of 12–40 mm.
    Millimetres,
    /// One drop per trial from every millimetre of 1–40 mm.
    MillimetresFrom1,
    /// Chained drops from every millimetre of 12–40 mm: five per trial, each scheduled 1.5–3 s
    /// after the previous landing, the next trial going on from where the last one ended.
    Chained,
    /// The same from every millimetre of 1–40 mm.
    ChainedFrom1,
    /// Five chained drops of 1–40 mm per trial, 2–6 s apart (time to settle, or not).
    ChainedLongFrom1,
}

impl Protocol {
    /// Every protocol, the paper's first.
    pub const ALL: [Protocol; 6] = [
        Self::PaperHeights,
        Self::Millimetres,
        Self::MillimetresFrom1,
        Self::Chained,
        Self::ChainedFrom1,
        Self::ChainedLongFrom1,
    ];

    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            Self::PaperHeights => "paper-heights",
            Self::Millimetres => "every-mm",
            Self::MillimetresFrom1 => "every-mm-from-1",
            Self::Chained => "chained",
            Self::ChainedFrom1 => "chained-from-1",
            Self::ChainedLongFrom1 => "chained-long-from-1",
        }
    }

    /// The training heights, m, and the trial set-up changes of `config`.
    pub fn apply(self, config: &mut SimConfig) -> Vec<f64> {
        let mm = |lo: u32| (lo..=40).map(|mm| f64::from(mm) * 1e-3).collect::<Vec<f64>>();
        let mut chain = |gap_min: f64, gap_max: f64| {
            config.trial.drops_per_trial = 5;
            config.trial.drop_gap_min = gap_min;
            config.trial.drop_gap_max = gap_max;
            config.trial.start = TrialStart::WhereLeft;
        };
        match self {
            Self::PaperHeights => PAPER_HEIGHTS.to_vec(),
            Self::Millimetres => mm(12),
            Self::MillimetresFrom1 => mm(1),
            Self::Chained => {
                chain(1.5, 3.0);
                mm(12)
            }
            Self::ChainedFrom1 => {
                chain(1.5, 3.0);
                mm(1)
            }
            Self::ChainedLongFrom1 => {
                chain(2.0, 6.0);
                mm(1)
            }
        }
    }

    fn description(self) -> &'static str {
        match self {
            Self::PaperHeights => "the paper's 8 heights",
            Self::Millimetres => "every mm of 12–40",
            Self::MillimetresFrom1 => "every mm of 1–40",
            Self::Chained => "5 chained drops of 12–40 mm per trial, 1.5–3 s apart",
            Self::ChainedFrom1 => "5 chained drops of 1–40 mm per trial, 1.5–3 s apart",
            Self::ChainedLongFrom1 => "5 chained drops of 1–40 mm per trial, 2–6 s apart",
        }
    }
}

/// A variant of the study from its three dimensions.
pub fn variant(base: &SimConfig, preset: Preset, semantics: Semantics, protocol: Protocol) -> StudyVariant {
    let mut config = preset.on(base);
    semantics.apply(&mut config);
    let heights = protocol.apply(&mut config);
    StudyVariant {
        name: format!("{}/{}/{}", preset.name(), semantics.name(), protocol.name()),
        description: format!("preset {}; {}; {}", preset.name(), semantics.description(), protocol.description()),
        config,
        heights,
    }
}

/// The study's grid: presets A (paper), B, C × every semantics × every protocol.
pub fn study_variants(base: &SimConfig) -> Vec<StudyVariant> {
    let mut out = Vec::new();
    for preset in [Preset::Paper, Preset::B, Preset::C] {
        for semantics in Semantics::ALL {
            for protocol in Protocol::ALL {
                out.push(variant(base, preset, semantics, protocol));
            }
        }
    }
    out
}

/// The learning experiment of a variant: the Fig. 9 protocol with `experiments` × `trials`.
pub fn experiment(v: &StudyVariant, experiments: u32, trials: u32, seed: u64) -> LearningExperiment {
    let paper = LearningExperiment::random_steps(v.config.clone(), seed);
    let explore_trials = crate::experiments::explore_off(trials, paper.explore_trials, paper.trials);
    LearningExperiment { experiments, trials, explore_trials, heights: v.heights.clone(), ..paper }
}

/// The variant whose policy the FMU (`resources/policy.json`, its default) and the web demo
/// (`policy_recommended.json`) ship besides the faithful one: preset C, convergence valued as walking on, untriggered steps
/// chained, ω_dv in 0.25 rad/s bins with α = 0.3, five chained drops of 1–40 mm per trial 2–6 s
/// apart. It is the one `reproduce`'s study recommended when it was fixed here; the report says
/// whether it still does.
pub fn shipped_variant() -> StudyVariant {
    variant(&SimConfig::default(), Preset::C, Semantics::WalkOnChainedCoarse, Protocol::ChainedLongFrom1)
}

/// The configuration a host starts from when it ships the recommended variant (the FMU's start
/// values, `resources/recommended.json`): the shipped variant's walker, controller and learning
/// options, with the paper's trial set-up (one drop per trial, each trial from the cycle), because
/// such a host sets each trial's drop itself.
pub fn recommended_config() -> SimConfig {
    SimConfig { trial: SimConfig::default().trial, ..shipped_variant().config }
}

/// The two promises a greedy policy `q` keeps on `config`'s walker: (every step-down 1–40 mm
/// (1 mm steps) overcome with a return to the cycle, the test scenario walked).
pub fn keeps_promises(config: &SimConfig, q: &QTable) -> Result<(bool, bool), SimulationError> {
    let heights = check_policy(config, Some(q), &millimetre_heights(40))?.survived.iter().all(|s| *s);
    let scenario = run_scenario(config, Some(q), &Scenario::default())?.passed();
    Ok((heights, scenario))
}

/// Which of the heights 1–40 mm (1 mm steps) PD alone overcomes on `config`'s walker.
fn absorbed_by_pd(config: &SimConfig) -> Result<Vec<bool>, SimulationError> {
    Ok(check_policy(config, None, &millimetre_heights(40))?.survived)
}

/// Where a greedy policy pulses after the step-downs PD alone overcomes, judged by a
/// [`PulseBound`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PulseCheck {
    /// The absorbed heights after which it pulses, m.
    pub pulsed: Vec<f64>,
    /// Of them, those after which the bound shows a pulse is avoidable, m.
    pub avoidable: Vec<f64>,
    /// Its largest pulse after any absorbed height, rad.
    pub largest: f64,
    /// Its largest pulse after the avoidable ones, rad (0: it pulses only where every policy
    /// over its state must).
    pub largest_avoidable: f64,
}

impl PulseCheck {
    /// Whether the policy pulses after step-downs PD alone overcomes only where every policy over
    /// its state must: "after disturbances PD absorbs, it does not pulse", as far as the state
    /// allows. The shipped policy must (`cargo xtask fmu` refuses another); the report says which.
    pub fn pulses_only_where_forced(&self) -> bool {
        self.avoidable.is_empty()
    }
}

/// What the step-downs of 1–40 mm (1 mm steps) force on any greedy policy over `config`'s
/// learning state that overcomes them all, read off PD alone's heel strikes.
///
/// Where PD alone falls right after the first heel strike that triggers the agent, the policy
/// must pulse in that strike's state: until its first pulse the walk is PD's, so without one it
/// falls too. Such *forced* states are then also met after some step-downs PD alone overcomes,
/// and there every such policy pulses as well: those pulses are *unavoidable* for this state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PulseBound {
    /// Heights tried, m (1–40 mm).
    pub heights: Vec<f64>,
    /// Whether PD alone overcomes each (back on the cycle without falling).
    pub absorbed: Vec<bool>,
    /// States in which such a policy must pulse, ascending.
    pub forced_states: Vec<u32>,
    /// Whether each height is absorbed by PD yet meets a forced state at a triggered heel strike.
    pub unavoidable: Vec<bool>,
    /// ω_dv at the first triggering heel strike after the highest absorbed height and after the
    /// lowest height PD alone does not overcome, rad/s: a policy over ω_dv that pulses after
    /// the one and not after the other needs a bin edge between them.
    pub closest_pair: Option<(f64, f64)>,
}

impl PulseBound {
    /// Absorbed heights at which a pulse is unavoidable, m.
    pub fn unavoidable_heights(&self) -> Vec<f64> {
        self.pick(&self.unavoidable)
    }

    /// Absorbed heights, m.
    pub fn absorbed_heights(&self) -> Vec<f64> {
        self.pick(&self.absorbed)
    }

    fn pick(&self, flags: &[bool]) -> Vec<f64> {
        self.heights.iter().zip(flags).filter(|(_, f)| **f).map(|(h, _)| *h).collect()
    }

    /// Where greedy policy `q` pulses after the absorbed heights (one walk per height).
    pub fn check(&self, config: &SimConfig, q: &QTable) -> Result<PulseCheck, SimulationError> {
        let pulses = check_policy(config, Some(q), &self.heights)?.largest_pulse;
        let pulsed: Vec<bool> = self.absorbed.iter().zip(&pulses).map(|(a, p)| *a && *p > 0.0).collect();
        let avoidable: Vec<bool> = pulsed.iter().zip(&self.unavoidable).map(|(p, u)| *p && !*u).collect();
        let largest_where =
            |flags: &[bool]| pulses.iter().zip(flags).filter(|(_, f)| **f).map(|(p, _)| *p).fold(0.0, f64::max);
        Ok(PulseCheck {
            largest: largest_where(&pulsed),
            largest_avoidable: largest_where(&avoidable),
            pulsed: self.pick(&pulsed),
            avoidable: self.pick(&avoidable),
        })
    }
}

/// Heights as millimetre ranges, e.g. "7–13 mm" or "3, 5–6 mm" ("no height" when empty).
pub fn millimetre_list(heights: &[f64]) -> String {
    let mm: Vec<i64> = heights.iter().map(|h| libm::round(h * 1e3) as i64).collect();
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < mm.len() {
        let mut j = i;
        while j + 1 < mm.len() && mm[j + 1] == mm[j] + 1 {
            j += 1;
        }
        parts.push(if j > i { format!("{}–{}", mm[i], mm[j]) } else { mm[i].to_string() });
        i = j + 1;
    }
    if parts.is_empty() {
        "no height".to_string()
    } else {
        format!("{} mm", parts.join(", "))
    }
}

/// The states of the heel strikes that trigger the agent in a PD-alone trial after a step-down
/// of `height` m, and whether the trial ended in a fall.
fn pd_triggered_states(config: &SimConfig, height: f64) -> Result<(Vec<(u32, f64)>, bool), SimulationError> {
    // Action 0 everywhere is PD alone, and the records then carry the triggered states.
    let never = crate::experiments::feedback_rule_policy_from(config, 0.0, 0.0);
    let (summary, records) = crate::experiments::policy_trial(config, Some(&never), height)?;
    let states = records.iter().filter_map(|r| r.state.map(|s| (s, r.omega_dv))).collect();
    Ok((states, summary.end() == crate::trial::TrialEnd::Fell))
}

/// The [`PulseBound`] of `config`'s walker and learning state.
pub fn pulse_bound(config: &SimConfig) -> Result<PulseBound, SimulationError> {
    let heights = millimetre_heights(40);
    let absorbed = absorbed_by_pd(config)?;
    let traces = crate::analysis::par_map(&heights, |h| pd_triggered_states(config, *h));
    let traces = traces.into_iter().collect::<Result<Vec<_>, _>>()?;
    let mut forced_states: Vec<u32> = Vec::new();
    for ((states, fell), absorbed) in traces.iter().zip(&absorbed) {
        if let ([(s, _)], true, false) = (states.as_slice(), *fell, *absorbed) {
            if !forced_states.contains(s) {
                forced_states.push(*s);
            }
        }
    }
    forced_states.sort_unstable();
    let unavoidable = traces
        .iter()
        .zip(&absorbed)
        .map(|((states, _), a)| *a && states.iter().any(|(s, _)| forced_states.contains(s)))
        .collect();
    let first_omega = |i: usize| traces[i].0.first().map(|(_, w)| *w);
    let last_absorbed = absorbed.iter().rposition(|a| *a);
    let first_not = absorbed.iter().position(|a| !*a);
    let closest_pair = match (last_absorbed.and_then(first_omega), first_not.and_then(first_omega)) {
        (Some(a), Some(b)) => Some((a, b)),
        _ => None,
    };
    Ok(PulseBound { heights, absorbed, forced_states, unavoidable, closest_pair })
}

/// A policy chosen for shipping, with why.
#[derive(Debug, Clone, PartialEq)]
pub struct ShippedPolicy {
    /// The greedy policy's Q-table.
    pub q: QTable,
    /// Its experiment index among the 20 of the Fig. 9 protocol.
    pub experiment: u32,
    /// How many of the 20 keep both promises.
    pub keeping: u32,
    /// How many of those pulse after step-downs PD alone overcomes only where every policy over
    /// their state must ([`PulseCheck::pulses_only_where_forced`]).
    pub forced_only: u32,
    /// Where it pulses after step-downs PD alone overcomes.
    pub pulses: PulseCheck,
    /// The bound on the walker and state it was judged by.
    pub bound: PulseBound,
}

/// The policy shipped for a variant: of the 20 experiments of its Fig. 9 protocol (base seed
/// `seed`), the one [`ship_from`] chooses; None when no experiment keeps both promises.
pub fn shipped_policy(v: &StudyVariant, seed: u64) -> Result<Option<ShippedPolicy>, SimulationError> {
    ship_from(&v.config, &experiment(v, 20, 150, seed).run()?)
}

/// Of a learning curve's experiments, among those whose greedy policy keeps both promises
/// ([`keeps_promises`]), the one that pulses least after the step-downs PD alone overcomes where a
/// pulse is avoidable ([`PulseBound`]), then least after any of them (ties to the earlier
/// experiment); None when none keeps both promises.
pub fn ship_from(config: &SimConfig, curve: &LearningCurve) -> Result<Option<ShippedPolicy>, SimulationError> {
    let bound = pulse_bound(config)?;
    let mut best: Option<ShippedPolicy> = None;
    let (mut keeping, mut forced_only) = (0, 0);
    for run in &curve.runs {
        if keeps_promises(config, &run.q)? != (true, true) {
            continue;
        }
        keeping += 1;
        let pulses = bound.check(config, &run.q)?;
        forced_only += u32::from(pulses.pulses_only_where_forced());
        let key = |p: &PulseCheck| (p.largest_avoidable, p.largest);
        if best.as_ref().is_none_or(|b| key(&pulses) < key(&b.pulses)) {
            best = Some(ShippedPolicy {
                q: run.q.clone(),
                experiment: run.index,
                keeping: 0,
                forced_only: 0,
                pulses,
                bound: bound.clone(),
            });
        }
    }
    Ok(best.map(|b| ShippedPolicy { keeping, forced_only, ..b }))
}

/// The recommended variant: among those keeping every promise, else among all, the one with
/// the most policies that both overcome 1–40 mm and walk the scenario; ties go to fewer greedy
/// falls, then to the earlier (simpler) variant of the list.
pub fn recommend(results: &[VariantResult]) -> Option<usize> {
    let key = |r: &VariantResult| (r.keeps_promise(), r.both, std::cmp::Reverse(ordered(r.greedy_fell)));
    let mut best: Option<usize> = None;
    for (i, r) in results.iter().enumerate() {
        if best.is_none_or(|b| key(r) > key(&results[b])) {
            best = Some(i);
        }
    }
    best
}

/// A total order key for a fraction in [0, 1] (NaN last).
fn ordered(x: f64) -> u64 {
    if x.is_nan() {
        u64::MAX
    } else {
        (x * 1e9) as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn learning(semantics: Semantics) -> crate::learning::LearningParams {
        let mut c = SimConfig::default();
        semantics.apply(&mut c);
        c.learning
    }

    /// The duration semantics are their base semantics plus the step-duration feature and
    /// nothing else (a "full-duration" that silently lost the chaining once went unnoticed).
    #[test]
    fn a_duration_semantics_is_its_base_plus_the_duration_feature() {
        for (with, base) in [(Semantics::WalkOnDuration, Semantics::WalkOn), (Semantics::FullDuration, Semantics::Full)]
        {
            let (mut w, b) = (learning(with), learning(base));
            assert_eq!(w.duration_bins, 3, "{}", with.name());
            assert_eq!(b.duration_bins, 1, "{}", base.name());
            (w.duration_bins, w.duration_min, w.duration_step) = (b.duration_bins, b.duration_min, b.duration_step);
            assert_eq!(w, b, "{} differs from {} beyond the duration feature", with.name(), base.name());
        }
    }

    #[test]
    fn full_semantics_chain_untriggered_steps_and_reward_the_absolute_deviation() {
        for s in [Semantics::Full, Semantics::FullDuration] {
            let l = learning(s);
            assert_eq!(l.untriggered, Untriggered::Chain, "{}", s.name());
            assert_eq!(l.reward_deviation, RewardDeviation::Absolute, "{}", s.name());
            assert_eq!(l.sarsa.tie_break, TieBreak::UnvisitedZero, "{}", s.name());
        }
        let f = learning(Semantics::Faithful);
        assert_eq!((f.untriggered, f.converged_value), (Untriggered::Skip, ConvergedValue::Terminal));
    }

    /// A policy that pulses in the forced states and nowhere else pulses after exactly the
    /// absorbed heights the bound calls unavoidable (the bound's PD traces and the checks' walks
    /// agree), and one that overcomes every height pulses after each of them (it is a bound).
    #[test]
    fn the_pulse_bound_is_met_exactly_by_pulsing_only_in_forced_states() {
        let v = shipped_variant();
        let b = pulse_bound(&v.config).unwrap();
        assert!(!b.forced_states.is_empty());
        assert!(b.unavoidable.iter().zip(&b.absorbed).all(|(u, a)| !u || *a));
        let (ns, na) = (v.config.learning.n_states(), v.config.learning.n_actions);
        let values = (0..ns * na)
            .map(|i| {
                let pulse = if b.forced_states.contains(&(i / na)) { 4 } else { 0 };
                if i % na == pulse {
                    1.0
                } else {
                    0.0
                }
            })
            .collect();
        let forced_only = QTable::from_values(ns, na, values).unwrap();
        let check = b.check(&v.config, &forced_only).unwrap();
        assert_eq!(check.pulsed, b.unavoidable_heights());
        assert!(check.avoidable.is_empty() && check.largest_avoidable == 0.0 && check.largest > 0.0);
        assert!(check.pulses_only_where_forced());
        let rule = crate::experiments::feedback_rule_policy_from(&v.config, 1.5, 0.1);
        let rule_check = check_policy(&v.config, Some(&rule), &b.heights).unwrap();
        assert!(rule_check.survived.iter().all(|s| *s), "the hand rule overcomes 1–40 mm on this walker");
        for (i, u) in b.unavoidable.iter().enumerate() {
            assert!(!u || rule_check.largest_pulse[i] > 0.0, "{} m", b.heights[i]);
        }
        assert_eq!(millimetre_list(&[0.003, 0.005, 0.006, 0.007]), "3, 5–7 mm");
        assert_eq!(millimetre_list(&[]), "no height");
        let (lo, hi) = b.closest_pair.unwrap();
        assert!(lo < hi, "a higher step-down lands faster");
    }

    /// A policy that never pulses leaves every absorbed step-down to PD; one that always pulses
    /// 0.3 rad above the trigger shows that pulse.
    #[test]
    fn pulse_check_reports_the_largest_pulse_on_heights_pd_overcomes() {
        let v = shipped_variant();
        let (ns, na) = (v.config.learning.n_states(), v.config.learning.n_actions);
        let table = |action: u32| {
            let values = (0..ns * na).map(|i| if i % na == action { 1.0 } else { 0.0 }).collect();
            QTable::from_values(ns, na, values).unwrap()
        };
        let b = pulse_bound(&v.config).unwrap();
        assert_eq!(b.check(&v.config, &table(0)).unwrap().largest, 0.0);
        let always = b.check(&v.config, &table(3)).unwrap();
        assert!((always.largest - 0.3).abs() < 1e-12, "{}", always.largest);
        // Pulsing wherever it is triggered, it also pulses where no policy needs to.
        assert!(!always.avoidable.is_empty() && (always.largest_avoidable - 0.3).abs() < 1e-12, "{always:?}");
        assert!(!always.pulses_only_where_forced());
        assert!(b.check(&v.config, &table(0)).unwrap().pulses_only_where_forced());
    }
}
