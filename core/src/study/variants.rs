//! The study's variants: presets × learning semantics × training protocols, each trained with
//! the Fig. 9 protocol over several seeds and judged by what the paper promises; [`recommend`]
//! picks the recommended variant by a documented rule.

use crate::control::trial::TrialStart;
use crate::sim::presets::{Preset, Semantics};
use crate::sim::simulation::{nominal_cycle, SimConfig, SimulationError};
use crate::study::analysis::{PdWalker, SurvivalRule, PAPER_HEIGHTS};
use crate::study::experiments::{
    check_policy_until, millimetre_heights, run_scenario_of, LearningCurve, LearningExperiment, Scenario,
};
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
    let curve = exp.run()?;
    let (result, _) = judge(name, description, exp, &curve)?;
    Ok((result, curve))
}

/// Judges the policies of `curve`, the learning curve of `exp` ([`evaluate`] without the
/// training). Also returns, per experiment, the promises its greedy policy keeps: (every
/// step-down 1–40 mm overcome with a return to the cycle, the test scenario walked) — for a
/// Q-table agent what [`crate::study::keeps_promises`] finds, without walking them again.
pub fn judge(
    name: &str,
    description: &str,
    exp: &LearningExperiment,
    curve: &LearningCurve,
) -> Result<(VariantResult, Vec<(bool, bool)>), SimulationError> {
    let config = &exp.config;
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
    // Each policy's walks in parallel (they are independent), read in experiment order.
    let walks = crate::study::analysis::par_map(&curve.runs, |run| {
        // Walked until the first fall (and on the paper's heights): none of the flags read below
        // changes; a height not walked counts as neither survived nor walked on.
        let chk = check_policy_until(config, run.policy(), &heights, &paper_index, |_, walked_on| !walked_on)?;
        let walked = run_scenario_of(config, Some(run.policy()), &sc)?.passed();
        Ok::<_, SimulationError>((chk, walked))
    });
    let mut promises = Vec::with_capacity(walks.len());
    for walk in walks {
        let (chk, walked) = walk?;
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
        r.scenario_passes += u32::from(walked);
        r.both += u32::from(walked && all_40);
        promises.push((all_40, walked));
    }
    r.falls.sort();
    (r.median_ceiling, r.best_ceiling) = median_and_max(&r.ceilings);
    (r.median_ceiling_no_fall, r.best_ceiling_no_fall) = median_and_max(&r.ceilings_no_fall);
    let n = curve.mean.len();
    let from = exp.explore_trials as usize;
    r.greedy_p = curve.mean_over(from, n);
    r.greedy_fell = curve.fell_over(from, n);
    Ok((r, promises))
}

fn median_and_max(xs: &[f64]) -> (f64, f64) {
    let mut sorted = xs.to_vec();
    sorted.sort_by(f64::total_cmp);
    (sorted.get(sorted.len() / 2).copied().unwrap_or(0.0), sorted.last().copied().unwrap_or(0.0))
}

crate::coded_enum! {
    /// Training protocols of the study.
    pub enum Protocol {
        /// One drop per trial from the paper's heights {12, 16, …, 40} mm.
        PaperHeights = 0 => "paper-heights": "the paper's 8 heights",
        /// One drop per trial from every millimetre of 12–40 mm.
        Millimetres = 1 => "every-mm": "every mm of 12–40",
        /// One drop per trial from every millimetre of 1–40 mm.
        MillimetresFrom1 = 2 => "every-mm-from-1": "every mm of 1–40",
        /// Chained drops from every millimetre of 12–40 mm: five per trial, each scheduled 1.5–3 s
        /// after the previous landing, the next trial going on from where the last one ended.
        Chained = 3 => "chained": "5 chained drops of 12–40 mm per trial, 1.5–3 s apart",
        /// The same from every millimetre of 1–40 mm.
        ChainedFrom1 = 4 => "chained-from-1": "5 chained drops of 1–40 mm per trial, 1.5–3 s apart",
        /// Five chained drops of 1–40 mm per trial, 2–6 s apart (time to settle, or not).
        ChainedLongFrom1 = 5 => "chained-long-from-1": "5 chained drops of 1–40 mm per trial, 2–6 s apart",
    }
}

impl Protocol {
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
    let explore_trials = crate::study::experiments::explore_off(trials, paper.explore_trials, paper.trials);
    LearningExperiment { experiments, trials, explore_trials, heights: v.heights.clone(), ..paper }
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
