//! Everything of the paper in one run: plant figures, PD tolerance, the learning experiments,
//! the test scenario, the "40 mm question" variants, and the claim-by-claim comparison.
//! The CLI renders the result as figures, `REPORT.md` and `summary.json`.

use biped_core::control::sarsa::QTable;
use biped_core::control::trial::TrialStart;
use biped_core::gait::{sample_cycle, CycleSample, LimitCycle};
use biped_core::sim::presets::Preset;
use biped_core::sim::presets::Semantics;
use biped_core::sim::simulation::{nominal_cycle, SimConfig, SimulationError};
use biped_core::study::analysis::{
    grid, stability_map_gain, stability_maps, MapGain, MapGrid, PdWalker, StabilityPoint, SurvivalRule, PAPER_HEIGHTS,
};
use biped_core::study::experiments::{
    check_policy, check_policy_until, feedback_rule_policy, millimetre_heights, run_scenario, LearningCurve,
    LearningExperiment, Policy, PolicyCheck, Scenario, ScenarioResult,
};
use biped_core::study::{
    judge, promises_of, pulse_bound, recommend, ship_by_promises, variant, Protocol, PulseBound, PulseCheck,
    StudyVariant, VariantResult,
};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Counts and sizes of a reproduction run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReproduceOptions {
    /// Base seed of every experiment.
    pub seed: u64,
    /// Experiments per learning figure (paper: 20).
    pub experiments: u32,
    /// Trials of the fixed-step experiment (paper: 20; exploration off for the last quarter).
    pub trials_fixed: u32,
    /// Trials of the random-step experiment (paper: 150; exploration off after 130/150 of them).
    pub trials_random: u32,
    /// Grid points per axis of the Fig. 4 map.
    pub map_steps: usize,
    /// Experiments per variant of the learning study.
    pub variant_experiments: u32,
}

impl Default for ReproduceOptions {
    fn default() -> Self {
        Self { seed: 1, experiments: 20, trials_fixed: 20, trials_random: 150, map_steps: 30, variant_experiments: 10 }
    }
}

/// One claim of the paper against our number.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    /// The claim.
    pub claim: String,
    /// The paper's number or statement.
    pub paper: String,
    /// Ours.
    pub ours: String,
    /// Whether it holds in our reproduction.
    pub holds: bool,
    /// Ours with the recommended variant.
    pub recommended: String,
    /// Whether it holds with the recommended variant.
    pub recommended_holds: bool,
}

/// Wall time of a phase.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PhaseTime {
    /// Phase name.
    pub phase: String,
    /// Seconds.
    pub seconds: f64,
}

/// One column of the claim table: a configuration with its learning figures and checks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Column {
    /// `faithful` or the recommended variant's name.
    pub name: String,
    /// The configuration whose Fig. 9 protocol trains the policies (preset, learning options,
    /// trial set-up); Fig. 8 uses it with single-drop trials from the cycle.
    pub config: SimConfig,
    /// Training heights of Fig. 9, m.
    pub heights: Vec<f64>,
    /// Nominal gait.
    pub cycle: LimitCycle,
    /// PD-only tolerance by bisection, m.
    pub pd_tolerance: f64,
    /// PD-only outcome on the paper's heights.
    pub pd_heights: PolicyCheck,
    /// Fig. 8 learning curve.
    pub fixed: LearningCurve,
    /// Fig. 8 with PD alone.
    pub fixed_baseline: LearningCurve,
    /// Fig. 9 learning curve.
    pub random: LearningCurve,
    /// Fig. 9 with PD alone.
    pub random_baseline: LearningCurve,
    /// Index of the Fig. 9 experiment whose policy is used for the test scenario.
    pub scenario_policy_index: u32,
    /// The policy used for the test scenario.
    pub scenario_policy: QTable,
    /// Its check on the paper's heights.
    pub scenario_policy_check: PolicyCheck,
    /// The test scenario with the learned policy (Figs. 10–12).
    pub scenario: ScenarioResult,
    /// The test scenario with PD alone.
    pub scenario_pd: ScenarioResult,
    /// How many of the Fig. 9 policies walk the whole scenario.
    pub scenario_passes: u32,
    /// How many of the Fig. 9 policies overcome every height 1–40 mm (1 mm steps) and return
    /// to the cycle after each.
    pub all_heights_passes: u32,
    /// Flat-floor walk with the learned policy (natural gait).
    pub flat_learned: ScenarioResult,
    /// Flat-floor walk with PD alone.
    pub flat_pd: ScenarioResult,
    /// Energy on disturbed walks: heights (m) that PD alone and the scenario policy both
    /// overcome, and their mean hip work per metre, J/m (learned, PD).
    pub disturbed_energy: (Vec<f64>, f64, f64),
    /// How the scenario policy (the one behind the scenario, flat-floor and energy rows) was
    /// chosen among the Fig. 9 experiments, in words.
    pub selection: String,
    /// What the step-downs of 1–40 mm force on any policy over this column's state.
    pub pulse_bound: PulseBound,
    /// Where the scenario policy pulses after the step-downs PD alone overcomes.
    pub pulses: PulseCheck,
}

/// How a column chooses the policy of its scenario, flat-floor and energy rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Selection {
    /// The paper's "one of the experiments": the most robust on the paper's heights.
    MostRobust,
    /// The policy the FMU and the demo ship (`study::ship_from`): keeps both promises and
    /// pulses least where the pulse bound allows none, then after any step-down PD alone
    /// overcomes; the most robust when none keeps both.
    Shipped,
}

/// All results of a reproduction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reproduction {
    /// Options used.
    pub options: ReproduceOptions,
    /// The faithful configuration.
    pub config: SimConfig,
    /// Nominal gait of the faithful configuration.
    pub cycle: LimitCycle,
    /// One stride of the nominal gait (Fig. 5).
    pub stride: Vec<CycleSample>,
    /// The Fig. 4 map.
    pub map: Vec<StabilityPoint>,
    /// φ_d values of the map.
    pub map_phi_d: Vec<f64>,
    /// Per panel: stable points of the continuation map against the fixed-guess map.
    pub map_gain: Vec<MapGain>,
    /// The paper's open choices read faithfully.
    pub faithful: Column,
    /// The variant recommended by the learning study.
    pub recommended: Column,
    /// Ceiling of the hand feedback rule (model notes §4) on the faithful walker, m.
    pub rule_ceiling: f64,
    /// The steeper hand rule φ_act = round₀.₁(clip(1.5 (ω_dv − 0.1), 0, 2)) on the recommended
    /// walker: whether a policy over ω_dv alone can keep both promises there.
    pub recommended_rule: RuleCheck,
    /// The learning study (faithful variant first).
    pub study: Vec<VariantResult>,
    /// Index of the recommended variant in `study`.
    pub recommended_index: usize,
    /// The claim table.
    pub claims: Vec<Claim>,
    /// Wall time per phase, s (Fig. 4 runs beside the study, the two columns beside each other:
    /// each phase its own wall time).
    pub timings: Vec<PhaseTime>,
}

pub use biped_core::study::experiments::explore_off;

/// A hand feedback rule tried on both promises.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RuleCheck {
    /// Gain of the rule, rad per rad/s.
    pub gain: f64,
    /// Whether it walks the test scenario.
    pub scenario_walked: bool,
    /// Of the heights 1–40 mm (1 mm steps), how many it overcomes with a return to the cycle.
    pub heights_overcome: usize,
}

/// The paper's experiment with other counts; exploration stops at the same fraction of the trials.
fn scaled(paper: LearningExperiment, experiments: u32, trials: u32) -> LearningExperiment {
    let explore_trials = explore_off(trials, paper.explore_trials, paper.trials);
    LearningExperiment { experiments, trials, explore_trials, ..paper }
}

/// The study run by `reproduce`: presets A/B/C × {faithful, walk-on, walk-on chained with coarse
/// ω_dv bins} × {the paper's heights, every mm of 1–40, five chained drops of 1–40 mm 2–6 s
/// apart}. The full grid (also the full semantics, and the step-duration feature) is
/// `biped learning-study`.
pub fn reproduce_study_variants(base: &SimConfig) -> Vec<StudyVariant> {
    let mut out = Vec::new();
    for preset in [Preset::Paper, Preset::B, Preset::C] {
        for semantics in [Semantics::Faithful, Semantics::WalkOn, Semantics::WalkOnChainedCoarse] {
            for protocol in [Protocol::PaperHeights, Protocol::MillimetresFrom1, Protocol::ChainedLongFrom1] {
                out.push(variant(base, preset, semantics, protocol));
            }
        }
    }
    out
}

/// The study's variants with a stable gait, their results and their training, in list order.
type Study = (Vec<StudyVariant>, Vec<VariantResult>, Vec<Trained>);

/// A study variant's training and judgement, kept for the columns to reuse.
struct Trained {
    /// The variant's Fig. 9 experiment.
    experiment: LearningExperiment,
    /// Its learning curve.
    curve: LearningCurve,
    /// The promises each run's policy keeps ([`judge`]).
    promises: Vec<(bool, bool)>,
}

/// Runs one column: Figs. 8 and 9, the test scenario, the policies' checks, energy. The Fig. 9
/// experiments and policy checks that `known` (the study's run of the same experiment with
/// fewer experiments) already holds are taken from it: the same bits, not computed again.
fn column(
    name: &str,
    config: &SimConfig,
    heights: &[f64],
    options: &ReproduceOptions,
    selection: Selection,
    known: Option<&Trained>,
) -> Result<Column, SimulationError> {
    let cycle = nominal_cycle(config)?;
    let pdw = PdWalker { walker: config.walker, pd: config.pd, options: config.options, cycle: cycle.clone() };
    // Fig. 8 is defined by its protocol: one 36 mm drop per trial, every trial from the cycle.
    let mut single = config.clone();
    single.trial.drops_per_trial = 1;
    single.trial.start = TrialStart::OnCycle;
    let fixed_exp =
        scaled(LearningExperiment::fixed_step(single, options.seed), options.experiments, options.trials_fixed);
    let random_exp = LearningExperiment {
        heights: heights.to_vec(),
        ..scaled(
            LearningExperiment::random_steps(config.clone(), options.seed),
            options.experiments,
            options.trials_random,
        )
    };
    // The four learning runs and the PD checks are independent: run side by side.
    let ((pd_tolerance, pd_heights), ((fixed, fixed_baseline), (random, random_baseline))) = rayon::join(
        || (pdw.tolerance(&SurvivalRule::of(config), 0.05, 0.0005), check_policy(config, None, &PAPER_HEIGHTS)),
        || {
            rayon::join(
                || rayon::join(|| fixed_exp.run(), || fixed_exp.baseline().run()),
                || {
                    rayon::join(
                        || random_exp.run_reusing(known.map(|k| (&k.experiment, &k.curve))),
                        || random_exp.baseline().run(),
                    )
                },
            )
        },
    );
    let (pd_heights, fixed, fixed_baseline, random, random_baseline) =
        (pd_heights?, fixed?, fixed_baseline?, random?, random_baseline?);
    let known_promises = known.map(|k| (&k.experiment.config, &k.curve.runs[..], &k.promises[..]));
    let promises = promises_of(config, &random.runs, known_promises)?;
    let shipped = match selection {
        Selection::Shipped => ship_by_promises(config, &random, &promises)?,
        Selection::MostRobust => None,
    };
    // The shipped choice was judged by the pulse bound; the most robust one is checked here.
    let (scenario_policy, scenario_policy_index, scenario_policy_check, selection, judged) = match shipped {
        Some(s) => {
            let check = check_policy(config, Some(&s.q), &PAPER_HEIGHTS)?;
            let why = format!(
                "the shipped one: of the {} of {} policies that keep both promises, the one that pulses least \
                 where the pulse bound allows none ({:.1} rad), then least after any step-down PD alone \
                 overcomes ({:.1} rad)",
                s.keeping,
                random.runs.len(),
                s.pulses.largest_avoidable,
                s.pulses.largest
            );
            (s.q, s.experiment, check, why, Some((s.bound, s.pulses)))
        }
        None => {
            let (q, i, check) = biped_core::study::experiments::select_best_policy(config, &random)?;
            let why = match selection {
                Selection::MostRobust => "the most robust on the paper's heights".to_string(),
                Selection::Shipped => {
                    "no policy keeps both promises: the most robust on the paper's heights".to_string()
                }
            };
            (q, i, check, why, None)
        }
    };
    let mut scenario_passes = 0;
    let mut all_heights_passes = 0;
    for (heights, scenario) in &promises {
        all_heights_passes += u32::from(*heights);
        scenario_passes += u32::from(*scenario);
    }
    let sc = Scenario::default();
    let flat = Scenario { heights: Vec::new(), first: 0.0, interval: 0.0, tail: 20.0, sample_dt: 0.01 };
    // The scenario policy's walks, PD's and the pulse bound are independent: run side by side.
    let walk = |policy: Option<&QTable>, sc: &Scenario| run_scenario(config, policy, sc);
    let ((scenario, scenario_pd), ((flat_learned, flat_pd), (disturbed_energy, judged))) = rayon::join(
        || rayon::join(|| walk(Some(&scenario_policy), &sc), || walk(None, &sc)),
        || {
            rayon::join(
                || rayon::join(|| walk(Some(&scenario_policy), &flat), || walk(None, &flat)),
                || {
                    rayon::join(
                        || disturbed_energy(config, &scenario_policy, &millimetre_heights(40)),
                        || match judged {
                            Some(judged) => Ok::<_, SimulationError>(judged),
                            None => {
                                let bound = pulse_bound(config)?;
                                let pulses = bound.check(config, &scenario_policy)?;
                                Ok((bound, pulses))
                            }
                        },
                    )
                },
            )
        },
    );
    let (scenario, scenario_pd, flat_learned, flat_pd) = (scenario?, scenario_pd?, flat_learned?, flat_pd?);
    let (disturbed_energy, (pulse_bound, pulses)) = (disturbed_energy?, judged?);
    Ok(Column {
        name: name.to_string(),
        config: config.clone(),
        heights: heights.to_vec(),
        cycle,
        pd_tolerance,
        pd_heights,
        fixed,
        fixed_baseline,
        random,
        random_baseline,
        scenario_policy_index,
        scenario_policy,
        scenario_policy_check,
        scenario,
        scenario_pd,
        scenario_passes,
        all_heights_passes,
        flat_learned,
        flat_pd,
        disturbed_energy,
        selection,
        pulse_bound,
        pulses,
    })
}

/// Mean hip work per metre over single step-downs (at t = 2 s, 8 s of walking) that both PD
/// alone and the policy overcome: (heights, learned J/m, PD J/m).
fn disturbed_energy(config: &SimConfig, q: &QTable, heights: &[f64]) -> Result<(Vec<f64>, f64, f64), SimulationError> {
    let (pd, learned) = rayon::join(|| check_policy(config, None, heights), || check_policy(config, Some(q), heights));
    let (pd, learned) = (pd?, learned?);
    let both: Vec<f64> = heights
        .iter()
        .zip(pd.survived.iter().zip(&learned.survived))
        .filter(|(_, (a, b))| **a && **b)
        .map(|(h, _)| *h)
        .collect();
    let works = biped_core::study::analysis::par_map(&both, |h| {
        let sc = Scenario { heights: vec![*h], first: 2.0, interval: 0.0, tail: 8.0, sample_dt: 0.01 };
        Ok::<_, SimulationError>((
            run_scenario(config, Some(q), &sc)?.work_per_metre(),
            run_scenario(config, None, &sc)?.work_per_metre(),
        ))
    });
    // Summed in the order of the heights, as one walk after the other.
    let (mut wl, mut wp) = (0.0, 0.0);
    for w in works {
        let (l, p) = w?;
        wl += l;
        wp += p;
    }
    let n = both.len().max(1) as f64;
    Ok((both, wl / n, wp / n))
}

/// `f`'s result with its wall time, s.
fn timed<T>(f: impl FnOnce() -> Result<T, SimulationError>) -> Result<(T, f64), SimulationError> {
    let t = Instant::now();
    f().map(|r| (r, t.elapsed().as_secs_f64()))
}

/// The learning study of `reproduce` ([`reproduce_study_variants`]), its variants trained and
/// judged side by side: the variants with a stable gait, their results (in the order of the
/// list) and what the columns may reuse.
fn learning_study(config: &SimConfig, options: &ReproduceOptions) -> Result<Study, SimulationError> {
    let all = reproduce_study_variants(config);
    let outcomes = biped_core::study::analysis::par_map(&all, |v| {
        let experiment =
            biped_core::study::experiment(v, options.variant_experiments, options.trials_random, options.seed);
        let curve = experiment.run()?;
        let (result, promises) = judge(&v.name, &v.description, &experiment, &curve)?;
        Ok((result, Trained { experiment, curve, promises }))
    });
    let (mut variants, mut study, mut trained) = (Vec::new(), Vec::new(), Vec::new());
    for (v, outcome) in all.into_iter().zip(outcomes) {
        match outcome {
            Ok((r, t)) => {
                variants.push(v);
                study.push(r);
                trained.push(t);
            }
            Err(SimulationError::NoGait(_)) => continue,
            Err(e) => return Err(e),
        }
    }
    Ok((variants, study, trained))
}

/// Runs the whole reproduction; `phase` is told the name of each phase as it starts.
pub fn reproduce(options: &ReproduceOptions, phase: &mut dyn FnMut(&str)) -> Result<Reproduction, SimulationError> {
    let config = SimConfig::default();
    phase("plant: limit cycle and Fig. 5");
    let ((cycle, stride), plant_time) = timed(|| {
        let cycle = nominal_cycle(&config)?;
        let stride = sample_cycle(&config.walker, &config.pd, &config.options, &cycle.section, 2, 0.002)
            .map_err(|e| SimulationError::NoGait(e.to_string()))?;
        Ok((cycle, stride))
    })?;

    // The Fig. 4 map and the learning study are independent, and so are the two columns once the
    // study is known: each pair runs side by side (every result is computed by the same code as
    // one after the other, so the same bits). A phase's time is its own wall time.
    phase("Fig. 4 and the learning study");
    let map_phi_d = vec![0.3, 0.5, 1.0];
    let kps = grid(0.5, 20.0, options.map_steps);
    let kds = grid(0.05, 2.0, options.map_steps);
    let (w, o) = (&config.walker, &config.options);
    let ((map, fixed_map, fig4_time), study) = rayon::join(
        || {
            let t = Instant::now();
            let grid = MapGrid { walker: w, options: o, phi_ds: &map_phi_d, kps: &kps, kds: &kds };
            let (map, fixed_map) = stability_maps(grid);
            (map, fixed_map, t.elapsed().as_secs_f64())
        },
        || timed(|| learning_study(&config, options)),
    );
    let map_gain = stability_map_gain(&fixed_map, &map);
    let ((variants, study, trained), study_time) = study?;
    let recommended_index = recommend(&study).unwrap_or(0);

    phase("faithful and recommended columns: PD tolerance, Figs. 8-12");
    let rv = &variants[recommended_index];
    // The study's run of the faithful configuration (if any) and of the recommended variant.
    let faithful_known = variants.iter().position(|v| v.config == config && v.heights == PAPER_HEIGHTS);
    let (faithful, recommended) = rayon::join(
        || {
            timed(|| {
                let known = faithful_known.map(|i| &trained[i]);
                let faithful = column("faithful", &config, &PAPER_HEIGHTS, options, Selection::MostRobust, known)?;
                let rule = feedback_rule_policy(&config, 1.25);
                // The ceiling: walked until the first height not overcome.
                let heights = millimetre_heights(60);
                let rule_ceiling = check_policy_until(&config, Policy::Table(&rule), &heights, &[], |s, _| !s)?.ceiling;
                Ok((faithful, rule_ceiling))
            })
        },
        || {
            timed(|| {
                let known = Some(&trained[recommended_index]);
                let recommended = column(&rv.name, &rv.config, &rv.heights, options, Selection::Shipped, known)?;
                let rule = feedback_rule_policy(&rv.config, 1.5);
                let (scenario, heights) = rayon::join(
                    || run_scenario(&rv.config, Some(&rule), &Scenario::default()),
                    || check_policy(&rv.config, Some(&rule), &millimetre_heights(40)),
                );
                let recommended_rule = RuleCheck {
                    gain: 1.5,
                    scenario_walked: scenario?.passed(),
                    heights_overcome: heights?.survived.iter().filter(|s| **s).count(),
                };
                Ok((recommended, recommended_rule))
            })
        },
    );
    let (((faithful, rule_ceiling), faithful_time), ((recommended, recommended_rule), recommended_time)) =
        (faithful?, recommended?);
    let timings = [
        ("plant", plant_time),
        ("fig4", fig4_time),
        ("faithful", faithful_time),
        ("study", study_time),
        ("recommended", recommended_time),
    ]
    .into_iter()
    .map(|(phase, seconds)| PhaseTime { phase: phase.to_string(), seconds })
    .collect();

    let mut rep = Reproduction {
        options: options.clone(),
        config,
        cycle,
        stride,
        map,
        map_phi_d,
        map_gain,
        faithful,
        recommended,
        rule_ceiling,
        recommended_rule,
        study,
        recommended_index,
        claims: Vec::new(),
        timings,
    };
    rep.claims = claims(&rep);
    Ok(rep)
}

pub use crate::describe::mm;

/// The failure kind's one name (`fell_forward`, …).
fn kind_name(kind: biped_core::physics::walker::FailureKind) -> &'static str {
    kind.name()
}

/// Greedy trials that may fall for "every time" to count as kept (issue-set criterion).
pub const GREEDY_FALL_LIMIT: f64 = 0.02;
/// Share of the Fig. 9 policies that must walk the scenario / overcome 1–40 mm.
pub const POLICY_SHARE: f64 = 0.9;
/// Largest increase of hip work per metre on disturbed walks counted as "not excessive".
pub const ENERGY_LIMIT: f64 = 0.10;
/// Share of experiments that must fall in trial 1 for "falls nearly every time".
pub const FIRST_TRIAL_FALLS: f64 = 0.8;

/// One claim judged on a column: (our number, holds).
type Judge<'a> = dyn Fn(&Column) -> (String, bool) + 'a;

fn claim(claim: &str, paper: &str, r: &Reproduction, judge: &Judge<'_>) -> Claim {
    let (ours, holds) = judge(&r.faithful);
    let (recommended, recommended_holds) = judge(&r.recommended);
    Claim { claim: claim.into(), paper: paper.into(), ours, holds, recommended, recommended_holds }
}

/// The share of greedy trials (from trial `explore_off` on) that fell, against [`GREEDY_FALL_LIMIT`].
fn greedy_falls(curve: &LearningCurve, explore_off: usize) -> (String, bool) {
    let fell = curve.fell_over(explore_off, curve.mean.len());
    (format!("{:.1} % of greedy trials fell", 100.0 * fell), fell <= GREEDY_FALL_LIMIT)
}

fn claims(r: &Reproduction) -> Vec<Claim> {
    let off8 = explore_off(r.options.trials_fixed, 15, 20) as usize;
    let off9 = explore_off(r.options.trials_random, 130, 150) as usize;
    // (the claim, what the paper shows, how a column is judged on it)
    let judged: [(&str, &str, &Judge<'_>); 11] = [
        (
            "PD alone overcomes only the 12 mm step-down of {12, 16, …, 40} mm (calibrated: the open mass distribution and gains were chosen to meet it)",
            "survives 12 mm, fails 16–40 mm",
            &|c| {
                let fails_rest = c.pd_heights.survived[1..].iter().all(|s| !s);
                (
                    format!("survives 12 mm: {}; fails 16–40 mm: {}; tolerance {}", c.pd_heights.survived[0], fails_rest, mm(c.pd_tolerance)),
                    c.pd_heights.survived[0] && fails_rest,
                )
            },
        ),
        ("the tuned PD gait lies in the stable region of Fig. 4", "stable", &|c| {
            (
                format!(
                    "kp {} kd {} φ_d {}: largest Floquet modulus {:.3}, speed {:.3} m/s",
                    c.config.pd.kp, c.config.pd.kd, c.config.pd.phi_d, c.cycle.floquet_moduli[0], c.cycle.speed
                ),
                c.cycle.stable,
            )
        }),
        (
            "Fig. 8: at the start P is negative and the biped falls nearly every time",
            "P < 0, falls nearly each time (criterion: ≥ 80 % of experiments fall in trial 1)",
            &|c| {
                let f = &c.fixed;
                (
                    format!(
                        "trial 1: P = {:.1}, {:.0} % fell (PD alone: P = {:.1})",
                        f.mean[0],
                        100.0 * f.fell_fraction[0],
                        c.fixed_baseline.mean[0]
                    ),
                    f.mean[0] < 0.0 && f.fell_fraction[0] >= FIRST_TRIAL_FALLS,
                )
            },
        ),
        (
            "Fig. 8: once exploration is off (after trial 15) P stays positive",
            "P > 0 for trials 16–20",
            &|c| {
                let f = &c.fixed;
                let n8 = f.mean.len();
                let min_after = f.mean[off8.min(n8)..].iter().copied().fold(f64::INFINITY, f64::min);
                (format!("min P over trials {}–{}: {:.2}", off8 + 1, n8, min_after), min_after > 0.0)
            },
        ),
        (
            "Fig. 8: after learning the biped overcomes the 36 mm step-down every time",
            "every time (criterion: ≤ 2 % of the greedy trials fall)",
            &|c| greedy_falls(&c.fixed, off8),
        ),
        (
            "Fig. 9: random step-downs: P rises from negative to positive once exploration is off",
            "P < 0 early, P > 0 after trial 130",
            &|c| {
                let r9 = &c.random;
                let n9 = r9.mean.len();
                (
                    format!(
                        "mean P trials 1–20: {:.2}; trials {}–{}: {:.2} (PD alone {:.2})",
                        r9.mean_over(0, 20),
                        off9 + 1,
                        n9,
                        r9.mean_over(off9, n9),
                        c.random_baseline.mean_over(off9, n9)
                    ),
                    r9.mean_over(0, 20) < 0.0 && r9.mean_over(off9, n9) > 0.0,
                )
            },
        ),
        (
            "Fig. 9: the learned controller overcomes random step-downs of 12–40 mm",
            "overcomes them (criterion: ≤ 2 % of the greedy trials fall)",
            &|c| greedy_falls(&c.random, off9),
        ),
        (
            "test scenario: learned policies walk over 15 increasing step-downs (12→40 mm, every 2 s)",
            "all step-downs overcome (criterion: ≥ 90 % of the Fig. 9 policies walk it)",
            &|c| {
                let n = c.random.runs.len() as u32;
                (
                    format!(
                        "{} of {} policies walk it; the selected one (experiment {}) met {} of {}{}",
                        c.scenario_passes,
                        n,
                        c.scenario_policy_index + 1,
                        c.scenario.drops_met,
                        c.scenario.drops_total,
                        c.scenario
                            .fall
                            .map_or(String::new(), |(t, k)| format!(", fell ({}) at t = {t:.2} s", kind_name(k)))
                    ),
                    f64::from(c.scenario_passes) >= POLICY_SHARE * f64::from(n),
                )
            },
        ),
        (
            "learning makes the biped robust to step-downs up to 40 mm (10 % of leg length)",
            "40 mm (criterion: ≥ 90 % of the Fig. 9 policies overcome every height 1–40 mm and return to the cycle)",
            &|c| {
                let n = c.random.runs.len() as u32;
                (
                    format!("{} of {} policies overcome every height 1–40 mm", c.all_heights_passes, n),
                    f64::from(c.all_heights_passes) >= POLICY_SHARE * f64::from(n),
                )
            },
        ),
        (
            "the learning controller keeps the natural gait of the PD controller on an even floor",
            "natural gait kept (criterion: the policy never acts in 20 s on a flat floor)",
            &|c| {
                (
                    format!("on a flat floor the policy acted {} times in 20 s", c.flat_learned.actions),
                    c.flat_learned.actions == 0,
                )
            },
        ),
        (
            "energy use is not increased excessively by learning",
            "not excessively increased (criterion: ≤ +10 % hip work per metre on step-downs both controllers overcome)",
            &|c| {
                let (hs, wl, wp) = &c.disturbed_energy;
                let ok = !hs.is_empty() && *wl <= (1.0 + ENERGY_LIMIT) * wp;
                (
                    format!(
                        "{} step-downs both overcome (up to {}): learned {:.3} J/m, PD {:.3} J/m ({:+.1} %); test scenario (learned) {:.3} J/m",
                        hs.len(),
                        mm(hs.last().copied().unwrap_or(0.0)),
                        wl,
                        wp,
                        100.0 * (wl / wp - 1.0),
                        c.scenario.work_per_metre()
                    ),
                    ok,
                )
            },
        ),
    ];
    judged.iter().map(|(text, paper, judge)| claim(text, paper, r, *judge)).collect()
}
