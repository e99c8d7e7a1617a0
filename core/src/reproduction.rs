//! Everything of the paper in one run: plant figures, PD tolerance, the learning experiments,
//! the test scenario, the "40 mm question" variants, and the claim-by-claim comparison.
//! The CLI renders the result as figures, `REPORT.md` and `summary.json`.

use crate::analysis::{grid, stability_map, PdWalker, StabilityPoint, SurvivalRule, PAPER_HEIGHTS};
use crate::experiments::{
    check_policy, feedback_rule_policy, millimetre_heights, run_scenario, LearningCurve, LearningExperiment,
    PolicyCheck, Scenario, ScenarioResult,
};
use crate::gait::{sample_cycle, CycleSample, LimitCycle};
use crate::presets::Preset;
use crate::sarsa::{QTable, TieBreak};
use crate::simulation::{nominal_cycle, SimConfig, SimulationError};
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
    /// Experiments per variant of the 40 mm question.
    pub variant_experiments: u32,
}

impl Default for ReproduceOptions {
    fn default() -> Self {
        Self { seed: 1, experiments: 20, trials_fixed: 20, trials_random: 150, map_steps: 30, variant_experiments: 10 }
    }
}

/// A variant of the open choices and how far its learned policies get.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VariantResult {
    /// Short name.
    pub name: String,
    /// What differs from the faithful default.
    pub description: String,
    /// PD-only tolerance of this variant's walker, m.
    pub pd_tolerance: f64,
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
    /// Experiments whose greedy policy walks the whole test scenario.
    pub scenario_passes: u32,
    /// Falls of the greedy policies on the paper's heights: (failure kind, step after the
    /// landing on the lower floor at which it happened, count).
    pub falls: Vec<(String, u32, u32)>,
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
}

/// Wall time of a phase.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PhaseTime {
    /// Phase name.
    pub phase: String,
    /// Seconds.
    pub seconds: f64,
}

/// All results of a reproduction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reproduction {
    /// Options used.
    pub options: ReproduceOptions,
    /// The configuration (faithful defaults).
    pub config: SimConfig,
    /// Nominal gait.
    pub cycle: LimitCycle,
    /// One stride of the nominal gait (Fig. 5).
    pub stride: Vec<CycleSample>,
    /// The Fig. 4 map.
    pub map: Vec<StabilityPoint>,
    /// φ_d values of the map.
    pub map_phi_d: Vec<f64>,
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
    /// Flat-floor walk with the learned policy (energy use and natural gait).
    pub flat_learned: ScenarioResult,
    /// Flat-floor walk with PD alone.
    pub flat_pd: ScenarioResult,
    /// Ceiling of the hand feedback rule (model notes §4), m.
    pub rule_ceiling: f64,
    /// The variants of the 40 mm question.
    pub variants: Vec<VariantResult>,
    /// The claim table.
    pub claims: Vec<Claim>,
    /// Wall time per phase.
    pub timings: Vec<PhaseTime>,
}

/// The explore-off trial for a run of `trials` trials, scaled from the paper's `paper_off/paper_n`.
pub fn explore_off(trials: u32, paper_off: u32, paper_n: u32) -> u32 {
    ((f64::from(trials) * f64::from(paper_off) / f64::from(paper_n)).round() as u32).min(trials)
}

/// The paper's experiment with other counts; exploration stops at the same fraction of the trials.
fn scaled(paper: LearningExperiment, experiments: u32, trials: u32) -> LearningExperiment {
    let explore_trials = explore_off(trials, paper.explore_trials, paper.trials);
    LearningExperiment { experiments, trials, explore_trials, ..paper }
}

/// Runs the whole reproduction; `phase` is told the name of each phase as it starts.
pub fn reproduce(options: &ReproduceOptions, phase: &mut dyn FnMut(&str)) -> Result<Reproduction, SimulationError> {
    let config = SimConfig::default();
    let mut timings = Vec::new();
    let mut clock = Instant::now();
    let lap = |name: &str, timings: &mut Vec<PhaseTime>, clock: &mut Instant| {
        timings.push(PhaseTime { phase: name.to_string(), seconds: clock.elapsed().as_secs_f64() });
        *clock = Instant::now();
    };

    phase("plant: limit cycle and Fig. 5");
    let cycle = nominal_cycle(&config)?;
    let stride = sample_cycle(&config.walker, &config.pd, &config.options, &cycle.section, 2, 0.002)
        .map_err(|e| SimulationError::NoGait(e.to_string()))?;
    lap("plant", &mut timings, &mut clock);

    phase("Fig. 4: stable (kp, kd) region");
    let map_phi_d = vec![0.3, 0.5, 1.0];
    let kps = grid(0.5, 20.0, options.map_steps);
    let kds = grid(0.05, 2.0, options.map_steps);
    let map = stability_map(&config.walker, &config.options, &map_phi_d, &kps, &kds, &|| {});
    lap("fig4", &mut timings, &mut clock);

    phase("PD step-down tolerance");
    let pdw = PdWalker { walker: config.walker, pd: config.pd, options: config.options, cycle: cycle.clone() };
    let pd_tolerance = pdw.tolerance(&SurvivalRule::default(), 0.05, 0.0005);
    let pd_heights = check_policy(&config, None, &PAPER_HEIGHTS)?;
    lap("pd-tolerance", &mut timings, &mut clock);

    phase("Fig. 8: fixed 36 mm step-down");
    let fixed_exp =
        scaled(LearningExperiment::fixed_step(config.clone(), options.seed), options.experiments, options.trials_fixed);
    let (fixed, fixed_baseline) = (fixed_exp.run()?, fixed_exp.baseline().run()?);
    lap("fig8", &mut timings, &mut clock);

    phase("Fig. 9: random step-downs");
    let random_exp = scaled(
        LearningExperiment::random_steps(config.clone(), options.seed),
        options.experiments,
        options.trials_random,
    );
    let (random, random_baseline) = (random_exp.run()?, random_exp.baseline().run()?);
    lap("fig9", &mut timings, &mut clock);

    phase("test scenario (Figs. 10-12)");
    let (scenario_policy, scenario_policy_index, scenario_policy_check) =
        crate::experiments::select_best_policy(&config, &random)?;
    let sc = Scenario::default();
    let scenario = run_scenario(&config, Some(&scenario_policy), &sc)?;
    let scenario_pd = run_scenario(&config, None, &sc)?;
    let mut scenario_passes = 0;
    for run in &random.runs {
        if run_scenario(&config, Some(&run.q), &sc)?.passed() {
            scenario_passes += 1;
        }
    }
    let flat = Scenario { heights: Vec::new(), first: 0.0, interval: 0.0, tail: 20.0, sample_dt: 0.01 };
    let flat_learned = run_scenario(&config, Some(&scenario_policy), &flat)?;
    let flat_pd = run_scenario(&config, None, &flat)?;
    lap("scenario", &mut timings, &mut clock);

    phase("the 40 mm question: variants");
    let rule_ceiling =
        check_policy(&config, Some(&feedback_rule_policy(&config, 1.25)), &millimetre_heights(60))?.ceiling;
    let variants = forty_mm_variants(&config, options)?;
    lap("variants", &mut timings, &mut clock);

    let mut rep = Reproduction {
        options: options.clone(),
        config,
        cycle,
        stride,
        map,
        map_phi_d,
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
        flat_learned,
        flat_pd,
        rule_ceiling,
        variants,
        claims: Vec::new(),
        timings,
    };
    rep.claims = claims(&rep);
    Ok(rep)
}

/// The variants of the open choices, each trained with the random-step protocol.
fn forty_mm_variants(base: &SimConfig, options: &ReproduceOptions) -> Result<Vec<VariantResult>, SimulationError> {
    let mut list: Vec<(&str, &str, SimConfig)> = Vec::new();
    list.push(("faithful", "the paper-faithful defaults (D = 0.1 s, γ = 0.9, random ties)", base.clone()));
    let mut c = base.clone();
    c.learning.pulse_duration = 0.05;
    list.push(("pulse-0.05", "pulse duration D = 0.05 s", c));
    let mut c = base.clone();
    c.learning.pulse_duration = 0.2;
    list.push(("pulse-0.2", "pulse duration D = 0.2 s", c));
    let mut c = base.clone();
    c.learning.pulse_duration = 0.0;
    list.push(("pulse-until-strike", "pulse held until the next heel strike", c));
    let mut c = base.clone();
    c.learning.sarsa.gamma = 0.5;
    list.push(("gamma-0.5", "discount γ = 0.5", c));
    let mut c = base.clone();
    c.learning.sarsa.gamma = 0.99;
    list.push(("gamma-0.99", "discount γ = 0.99", c));
    let mut c = base.clone();
    c.learning.sarsa.tie_break = TieBreak::LowestIndex;
    list.push(("ties-lowest", "greedy ties broken towards φ_act = 0 (unvisited states leave PD alone)", c));
    list.push(("preset-b", "preset B: c 0.10 m, M_h 3.0 kg, kp 3, kd 0.2, D 0.05 s", Preset::B.on(base)));
    list.push(("preset-c", "preset C: c 0.05 m, M_h 0, kp 2, kd 0.25, D 0.1 s", Preset::C.on(base)));
    let heights = millimetre_heights(60);
    let sc = Scenario::default();
    let mut out = Vec::new();
    for (name, description, config) in list {
        let exp = scaled(
            LearningExperiment::random_steps(config.clone(), options.seed),
            options.variant_experiments,
            options.trials_random,
        );
        let curve = match exp.run() {
            Ok(c) => c,
            Err(SimulationError::NoGait(_)) => continue,
            Err(e) => return Err(e),
        };
        let cycle = nominal_cycle(&config)?;
        let pdw = PdWalker { walker: config.walker, pd: config.pd, options: config.options, cycle };
        let pd_tolerance = pdw.tolerance(&SurvivalRule::default(), 0.05, 0.0005);
        let mut ceilings = Vec::new();
        let mut ceilings_no_fall = Vec::new();
        let mut all_paper = 0;
        let mut passes = 0;
        let mut falls: Vec<(String, u32, u32)> = Vec::new();
        for run in &curve.runs {
            let chk = check_policy(&config, Some(&run.q), &heights)?;
            ceilings.push(chk.ceiling);
            ceilings_no_fall.push(chk.ceiling_no_fall);
            let paper = check_policy(&config, Some(&run.q), &PAPER_HEIGHTS)?;
            if paper.survived.iter().all(|s| *s) {
                all_paper += 1;
            }
            for (kind, steps) in paper.failures.iter().zip(&paper.steps) {
                if let Some(kind) = kind {
                    // Steps are counted from the trial start; the landing is step steps_before + 1.
                    let after = steps.saturating_sub(config.trial.steps_before_drop + 1);
                    let key = format!("{kind:?}");
                    match falls.iter_mut().find(|f| f.0 == key && f.1 == after) {
                        Some(f) => f.2 += 1,
                        None => falls.push((key, after, 1)),
                    }
                }
            }
            if run_scenario(&config, Some(&run.q), &sc)?.passed() {
                passes += 1;
            }
        }
        let (median_ceiling, best_ceiling) = median_and_max(&ceilings);
        let (median_ceiling_no_fall, best_ceiling_no_fall) = median_and_max(&ceilings_no_fall);
        let n = curve.mean.len();
        let from = exp.explore_trials as usize;
        out.push(VariantResult {
            name: name.to_string(),
            description: description.to_string(),
            pd_tolerance,
            greedy_p: curve.mean_over(from, n),
            greedy_fell: curve.fell_over(from, n),
            ceilings,
            ceilings_no_fall,
            median_ceiling,
            median_ceiling_no_fall,
            best_ceiling_no_fall,
            best_ceiling,
            all_paper_heights: all_paper,
            scenario_passes: passes,
            falls: {
                falls.sort();
                falls
            },
        });
    }
    Ok(out)
}

fn median_and_max(xs: &[f64]) -> (f64, f64) {
    let mut sorted = xs.to_vec();
    sorted.sort_by(f64::total_cmp);
    (sorted.get(sorted.len() / 2).copied().unwrap_or(0.0), sorted.last().copied().unwrap_or(0.0))
}

/// A length in m as millimetres with one decimal.
pub fn mm(x: f64) -> String {
    format!("{:.1} mm", x * 1e3)
}

fn claims(r: &Reproduction) -> Vec<Claim> {
    let mut v = Vec::new();
    let pd_fact = r.pd_heights.survived[0] && r.pd_heights.survived[1..].iter().all(|s| !s);
    v.push(Claim {
        claim: "PD alone overcomes only the 12 mm step-down of {12, 16, …, 40} mm".into(),
        paper: "survives 12 mm, fails 16–40 mm".into(),
        ours: format!(
            "survives 12 mm: {}; fails 16–40 mm: {}; tolerance {}",
            r.pd_heights.survived[0],
            r.pd_heights.survived[1..].iter().all(|s| !s),
            mm(r.pd_tolerance)
        ),
        holds: pd_fact,
    });
    let stable_default = r.cycle.stable;
    v.push(Claim {
        claim: "the tuned PD gait at φ_d = 0.5 rad lies in the stable region of Fig. 4".into(),
        paper: "stable".into(),
        ours: format!(
            "kp {} kd {}: largest Floquet modulus {:.3}, speed {:.3} m/s",
            r.config.pd.kp, r.config.pd.kd, r.cycle.floquet_moduli[0], r.cycle.speed
        ),
        holds: stable_default,
    });
    let f = &r.fixed;
    let n8 = f.mean.len();
    let off8 = explore_off(r.options.trials_fixed, 15, 20) as usize;
    v.push(Claim {
        claim: "Fig. 8: at the start P is negative and the biped falls nearly every time".into(),
        paper: "P < 0, falls nearly each time".into(),
        ours: format!(
            "trial 1: P = {:.1}, {:.0} % fell (PD alone: P = {:.1})",
            f.mean[0],
            100.0 * f.fell_fraction[0],
            r.fixed_baseline.mean[0]
        ),
        holds: f.mean[0] < 0.0 && f.fell_fraction[0] >= 0.5,
    });
    let min_after = f.mean[off8.min(n8)..].iter().copied().fold(f64::INFINITY, f64::min);
    v.push(Claim {
        claim: "Fig. 8: once exploration is off (after trial 15) P stays positive".into(),
        paper: "P > 0 for trials 16–20".into(),
        ours: format!("min P over trials {}–{}: {:.2}", off8 + 1, n8, min_after),
        holds: min_after > 0.0,
    });
    let fell_after = f.fell_over(off8, n8);
    v.push(Claim {
        claim: "Fig. 8: after learning the biped overcomes the 36 mm step-down every time".into(),
        paper: "every time (no falls after trial 15)".into(),
        ours: format!("{:.1} % of greedy trials fell", 100.0 * fell_after),
        holds: fell_after == 0.0,
    });
    let r9 = &r.random;
    let n9 = r9.mean.len();
    let off9 = explore_off(r.options.trials_random, 130, 150) as usize;
    v.push(Claim {
        claim: "Fig. 9: random step-downs: P rises from negative to positive once exploration is off".into(),
        paper: "P < 0 early, P > 0 after trial 130".into(),
        ours: format!(
            "mean P trials 1–20: {:.2}; trials {}–{}: {:.2} (PD alone {:.2})",
            r9.mean_over(0, 20),
            off9 + 1,
            n9,
            r9.mean_over(off9, n9),
            r.random_baseline.mean_over(off9, n9)
        ),
        holds: r9.mean_over(0, 20) < 0.0 && r9.mean_over(off9, n9) > 0.0,
    });
    v.push(Claim {
        claim: "Fig. 9: the learned controller overcomes random step-downs of 12–40 mm".into(),
        paper: "overcomes them (implied every time)".into(),
        ours: format!("{:.1} % of greedy trials fell", 100.0 * r9.fell_over(off9, n9)),
        holds: r9.fell_over(off9, n9) == 0.0,
    });
    v.push(Claim {
        claim: "test scenario: one learned policy walks over 15 increasing step-downs (12→40 mm, every 2 s)".into(),
        paper: "all step-downs overcome".into(),
        ours: format!(
            "policy of experiment {}: {} of {} step-downs met{}; {} of {} policies pass",
            r.scenario_policy_index + 1,
            r.scenario.drops_met,
            r.scenario.drops_total,
            r.scenario.fall.map_or(String::new(), |(t, k)| format!(", fell ({k:?}) at t = {t:.2} s")),
            r.scenario_passes,
            r.random.runs.len()
        ),
        holds: r.scenario.passed(),
    });
    let best = r.variants.iter().find(|v| v.name == "faithful");
    v.push(Claim {
        claim: "learning makes the biped robust to step-downs up to 40 mm (10 % of leg length)".into(),
        paper: "40 mm".into(),
        ours: best.map_or("n/a".into(), |b| {
            format!(
                "every height up to the ceiling survived without a fall: median {}, best {}; and back on the limit cycle: median {}, best {} (hand rule {})",
                mm(b.median_ceiling_no_fall),
                mm(b.best_ceiling_no_fall),
                mm(b.median_ceiling),
                mm(b.best_ceiling),
                mm(r.rule_ceiling)
            )
        }),
        holds: best.is_some_and(|b| b.median_ceiling_no_fall >= 0.040),
    });
    let natural = r.flat_learned.actions == 0;
    v.push(Claim {
        claim: "the learning controller keeps the natural gait of the PD controller on an even floor".into(),
        paper: "natural gait kept".into(),
        ours: format!("on a flat floor the policy acted {} times in 20 s", r.flat_learned.actions),
        holds: natural,
    });
    let e_flat = r.flat_pd.work_per_metre();
    let e_learned = r.flat_learned.work_per_metre();
    v.push(Claim {
        claim: "energy use is not increased excessively by learning".into(),
        paper: "not excessively increased".into(),
        ours: format!(
            "hip work on flat floor: PD {:.3} J/m, learned {:.3} J/m; in the test scenario (learned): {:.3} J/m",
            e_flat,
            e_learned,
            r.scenario.work_per_metre()
        ),
        holds: (e_learned - e_flat).abs() <= 1e-9 * e_flat.abs().max(1.0),
    });
    v
}
