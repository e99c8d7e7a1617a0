//! `biped terrain`: ceilings on uneven floors for PD alone and for the shipped learned policy
//! (the paper's walker and the recommended preset): single step-down and step-up tolerances
//! under both contact rules, the slope range of the nominal gait by continuation (and why the
//! uphill branch stops), and first-passage times and the ceiling on seeded rough floors.

use crate::args::{ParamArgs, Resolved};
use crate::commands::tolerance::{pd_walker, Bisection};
use crate::error::CliError;
use crate::output::{emit, Global};
use crate::table::TextTable;
use biped_core::control::learning::Actuator;
use biped_core::control::sarsa::QTable;
use biped_core::physics::params::ContactRule;
use biped_core::study::terrain::{
    bisect_tolerance, slope_range, FirstPassage, FloorStepRule, FloorWalker, MixedTraining, RoughStudy, SlopeRange,
};
use biped_core::util::files::{read_text, FileKind};
use clap::Args;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Flags of `biped terrain`.
#[derive(Debug, Clone, Args)]
#[command(after_help = "\
The walker starts on its limit cycle with the stance foot at x = 0; the floor steps up or down
half a nominal step ahead, so the first swing lands beyond the step. A run survives when it takes
--steps heel strikes without a fall ([options] step_time_limit, 3 s by default, bounds a step).
Contact rules: footholds (faces ignored; the floor counts where a foot lands) and faces (a swing
sole passing a step-up's face below its top trips). The tolerance is found by bisection between 0
and --upper to --resolution; it assumes survival is monotone in the height.
Rough floors: steps uniform in ±h every 0.2–0.6 m (slopes in ±--rough-slope), seeds --seed,
--seed+1, … (--floors of them). The mean first-passage time (MFPT) is the censoring-aware
estimate Σ steps / falls (geometric first passage, runs capped at --cap counted as censored).
The ceiling is the largest h (bisection to --resolution) at which ≥ 90 % of the floors are walked
for --ceiling-steps. The learned policies are the shipped ones, trained here (seed
--policy-seed) unless --policy-paper / --policy-recommended give their Q-table JSON.")]
pub struct TerrainArgs {
    /// Parameters.
    #[command(flatten)]
    pub params: ParamArgs,
    /// The bisections.
    #[command(flatten)]
    pub bisection: Bisection,
    /// Heel strikes a run must take without a fall.
    #[arg(long, value_name = "N", default_value_t = 25)]
    pub steps: u32,
    /// Rough floors per height.
    #[arg(long, value_name = "N", default_value_t = 20, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub floors: u32,
    /// Base seed of the rough floors.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub seed: u64,
    /// Cap of a first-passage run, steps.
    #[arg(long, value_name = "N", default_value_t = 1000, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub cap: u32,
    /// Heights h of the MFPT curve, mm (comma-separated).
    #[arg(long, value_name = "MM,...", value_delimiter = ',', default_values_t = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0])]
    pub heights: Vec<f64>,
    /// Steps a rough floor must be walked for the ceiling.
    #[arg(long, value_name = "N", default_value_t = 250, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub ceiling_steps: u32,
    /// Upper end of the rough-floor ceiling bisection, m.
    #[arg(long, value_name = "M", default_value_t = 0.02)]
    pub ceiling_upper: f64,
    /// Segment slopes of the rough floors in ±S rad (0: level segments).
    #[arg(long, value_name = "RAD", default_value_t = 0.0)]
    pub rough_slope: f64,
    /// Base seed of the Fig. 9 protocols whose policies ship (when not given as files).
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub policy_seed: u64,
    /// The paper walker's learned policy (Q-table JSON) instead of training it.
    #[arg(long, value_name = "FILE")]
    pub policy_paper: Option<PathBuf>,
    /// The recommended preset's learned policy (Q-table JSON) instead of training it.
    #[arg(long, value_name = "FILE")]
    pub policy_recommended: Option<PathBuf>,
    /// Also train the table agent on mixed floors (symmetric trigger, signed chained drops) for
    /// the paper walker and report its rough-floor ceilings and MFPT.
    #[arg(long)]
    pub train_mixed: bool,
    /// Experiments of the mixed-floor training.
    #[arg(long, value_name = "N", default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub mixed_experiments: u32,
    /// Trials per experiment of the mixed-floor training.
    #[arg(long, value_name = "N", default_value_t = 150, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub mixed_trials: u32,
    /// Signed drops per trial of the mixed-floor training.
    #[arg(long, value_name = "N", default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub mixed_drops: u32,
    /// Drop heights of the mixed-floor training, mm (each a step-down or a step-up).
    #[arg(long, value_name = "MM,...", value_delimiter = ',', default_values_t = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0])]
    pub mixed_heights: Vec<f64>,
    /// What the mixed-floor training's action drives: `hip_pulse` (the paper's) or `push_off`
    /// (an impulse along the trailing leg just before the next heel strike).
    #[arg(long, value_name = "NAME", default_value = "hip_pulse", value_parser = crate::args::coded_parser::<Actuator>())]
    pub mixed_actuator: Actuator,
    /// Constant push-offs along the trailing leg at every heel strike to measure with PD alone
    /// (paper walker), N·s (comma-separated).
    #[arg(long, value_name = "NS,...", value_delimiter = ',', default_values_t = [0.1, 0.3, 0.5])]
    pub push_offs: Vec<f64>,
    /// Skip the constant push-off rows.
    #[arg(long)]
    pub no_push_offs: bool,
    /// Skip the slope continuations.
    #[arg(long)]
    pub no_slopes: bool,
    /// Directory for terrain.json, terrain.md and the figures (none when absent).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// One bisection's result.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Tolerance {
    /// `step_down` or `step_up`.
    pub direction: String,
    /// `footholds` or `faces`.
    pub contact_rule: String,
    /// Largest height survived, m.
    pub survived_m: f64,
    /// Smallest height failed, m (= survived_m when --upper is survived).
    pub failed_m: f64,
}

/// What `biped terrain` measures of one controller on a walker.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FloorMeasures {
    /// Step-down and step-up tolerances under each contact rule.
    pub steps: Vec<Tolerance>,
    /// First-passage times on rough floors, one per height.
    pub mfpt: Vec<FirstPassage>,
    /// Rough-floor ceiling (largest h passed, smallest failed), m.
    pub ceiling_m: (f64, f64),
}

/// One walker with one controller.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ControllerReport {
    /// `paper` or `recommended`.
    pub walker: String,
    /// `pd` or `learned`.
    pub controller: String,
    /// What was measured.
    #[serde(flatten)]
    pub measures: FloorMeasures,
}

/// PD alone (paper walker) with a constant push-off at every heel strike.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PushOffReport {
    /// The push-off along the trailing leg, N·s.
    pub impulse: f64,
    /// What was measured.
    #[serde(flatten)]
    pub measures: FloorMeasures,
}

/// The slope range of one walker's nominal gait.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SlopeReport {
    /// `paper` or `recommended`.
    pub walker: String,
    /// The branches.
    pub range: SlopeRange,
}

/// The mixed-floor training's policies on the rough floors (paper walker).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MixedReport {
    /// How they were trained.
    pub training: MixedTraining,
    /// Each experiment's rough-floor ceiling (largest passed, smallest failed), m.
    pub ceilings_m: Vec<(f64, f64)>,
    /// The experiment with the highest ceiling (first of ties).
    pub best: usize,
    /// Its first-passage times at the report's heights.
    pub best_mfpt: Vec<FirstPassage>,
    /// The paper PD walker's ceiling, m, for the ratio.
    pub pd_ceiling_m: (f64, f64),
    /// Best ceiling / PD's (largest passed heights).
    pub ratio: f64,
}

/// The JSON result of `biped terrain`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TerrainReport {
    /// Step-down and step-up under each contact rule (PD alone, the given parameters).
    pub pd: Vec<Tolerance>,
    /// PD and learned, paper walker and recommended preset.
    pub controllers: Vec<ControllerReport>,
    /// Slope ranges (PD gait; a policy that never fires on the cycle walks the same gait).
    pub slopes: Vec<SlopeReport>,
    /// PD with constant push-offs (paper walker).
    #[serde(default)]
    pub push_off: Vec<PushOffReport>,
    /// The mixed-floor training (with --train-mixed).
    pub mixed: Option<MixedReport>,
    /// The rough floors.
    pub rough: RoughStudy,
    /// Cap of a first-passage run, steps.
    pub cap: u32,
    /// Steps for the ceiling.
    pub ceiling_steps: u32,
    /// Bisection resolution, m.
    pub resolution_m: f64,
    /// Upper end of the bisections, m.
    pub upper_m: f64,
    /// Heel strikes a run must take.
    pub steps: u32,
    /// Parameters used.
    pub params: Resolved,
}

fn policy(file: &Option<PathBuf>, train: impl FnOnce() -> Result<QTable, CliError>) -> Result<QTable, CliError> {
    match file {
        Some(p) => {
            let text = read_text(p, FileKind::Policy).map_err(|e| CliError::Usage(format!("policy: {e}")))?;
            QTable::from_json(&text).map_err(|e| CliError::Usage(format!("invalid policy {}: {e}", p.display())))
        }
        None => train(),
    }
}

fn runtime(e: impl std::fmt::Display) -> CliError {
    CliError::Runtime(e.to_string())
}

fn step_tolerances(
    upper: f64,
    resolution: f64,
    steps: u32,
    survives: &(dyn Fn(f64, &FloorStepRule) -> bool + Sync),
) -> Vec<Tolerance> {
    let cases: Vec<(f64, &'static str, ContactRule)> =
        ContactRule::ALL.iter().flat_map(|&rule| [(-1.0, "step_down", rule), (1.0, "step_up", rule)]).collect();
    let results = biped_core::study::analysis::par_map(&cases, |&(sign, _, contact)| {
        let rule = FloorStepRule { steps, contact };
        bisect_tolerance(upper, resolution, |h| survives(sign * h, &rule))
    });
    cases
        .iter()
        .zip(results)
        .map(|(&(_, direction, rule), (survived_m, failed_m))| Tolerance {
            direction: direction.to_string(),
            contact_rule: rule.name().to_string(),
            survived_m,
            failed_m,
        })
        .collect()
}

/// Runs `biped terrain`.
pub fn run(args: &TerrainArgs, global: &Global) -> Result<(), CliError> {
    let resolved = args.params.resolve()?;
    let Bisection { upper, resolution } = args.bisection;
    args.bisection.check(&biped_core::sim::spec::SEGMENT_RISE, "a floor segment's rise")?;
    if args.steps == 0 {
        return Err(CliError::Usage("invalid --steps 0: must be ≥ 1".into()));
    }
    if let Some(h) = args.heights.iter().find(|h| !(h.is_finite() && **h >= 0.0 && **h <= 500.0)) {
        return Err(CliError::Usage(format!("invalid --heights {h}: each must be in [0, 500] mm")));
    }
    if !(args.ceiling_upper > resolution && biped_core::sim::spec::SEGMENT_RISE.admits(args.ceiling_upper)) {
        return Err(CliError::Usage(format!(
            "invalid --ceiling-upper {}: must be > --resolution and a valid rise",
            args.ceiling_upper
        )));
    }
    if !(args.rough_slope >= 0.0 && biped_core::sim::spec::SEGMENT_SLOPE.admits(args.rough_slope)) {
        return Err(CliError::Usage(format!(
            "invalid --rough-slope {}: must be ≥ 0 and a valid segment slope",
            args.rough_slope
        )));
    }
    if let Some(p) = args.push_offs.iter().find(|p| !biped_core::sim::spec::PUSH_OFF.admits(**p)) {
        return Err(CliError::Usage(format!("invalid --push-offs {p}: each must be a push-off in [0, 1] N·s")));
    }
    let walker = pd_walker(&resolved.config)?;
    let pd = step_tolerances(upper, resolution, args.steps, &|rise, rule| walker.floor_step(rise, rule).survived);

    let paper_config = resolved.config.clone();
    let recommended = biped_core::sim::presets::recommended_config();
    let seed = args.policy_seed;
    let paper_q = policy(&args.policy_paper, || biped_core::study::experiments::default_policy(seed).map_err(runtime))?;
    let rec_q = policy(&args.policy_recommended, || {
        let v = biped_core::study::shipped_variant();
        biped_core::study::shipped_policy(&v, seed)
            .map_err(runtime)?
            .map(|s| s.q)
            .ok_or_else(|| CliError::Runtime(format!("no experiment of `{}` (seed {seed}) is fit to ship", v.name)))
    })?;
    let study = RoughStudy { floors: args.floors, seed: args.seed, slope: args.rough_slope, ..RoughStudy::default() };
    let heights: Vec<f64> = args.heights.iter().map(|h| h * 1e-3).collect();
    // Single steps, first passages and the ceiling, as every controller row has them.
    let measure = |w: &FloorWalker| -> Result<FloorMeasures, CliError> {
        Ok(FloorMeasures {
            steps: step_tolerances(upper, resolution, args.steps, &|rise, rule| w.survives_step(rise, rule)),
            mfpt: w.first_passage(&study, &heights, args.cap).map_err(runtime)?,
            ceiling_m: w
                .rough_ceiling(&study, args.ceiling_steps, 0.9, args.ceiling_upper, resolution)
                .map_err(runtime)?,
        })
    };
    let mut controllers = Vec::new();
    for (name, config, q) in [("paper", &paper_config, paper_q), ("recommended", &recommended, rec_q)] {
        for (controller, q) in [("pd", None), ("learned", Some(q))] {
            let measures = measure(&FloorWalker::new(config, q).map_err(runtime)?)?;
            let (walker, controller) = (name.to_string(), controller.to_string());
            controllers.push(ControllerReport { walker, controller, measures });
        }
    }
    let mixed = if args.train_mixed {
        if let Some(h) = args.mixed_heights.iter().find(|h| !(h.is_finite() && **h >= 0.0 && **h <= 100.0)) {
            return Err(CliError::Usage(format!("invalid --mixed-heights {h}: each must be in [0, 100] mm")));
        }
        let training = MixedTraining {
            experiments: args.mixed_experiments,
            trials: args.mixed_trials,
            drops: args.mixed_drops,
            heights: args.mixed_heights.iter().map(|h| h * 1e-3).collect(),
            seed: args.policy_seed,
            actuator: args.mixed_actuator,
        };
        let config = training.config(&paper_config);
        let policies = training.train(&paper_config).map_err(runtime)?;
        let walkers = policies
            .into_iter()
            .map(|q| FloorWalker::new(&config, Some(q)))
            .collect::<Result<Vec<_>, _>>()
            .map_err(runtime)?;
        let ceilings_m = biped_core::study::analysis::par_map(&walkers, |w| {
            w.rough_ceiling(&study, args.ceiling_steps, 0.9, args.ceiling_upper, resolution)
        })
        .into_iter()
        .collect::<Result<Vec<_>, _>>()
        .map_err(runtime)?;
        let best = (0..ceilings_m.len()).fold(0, |b, i| if ceilings_m[i].0 > ceilings_m[b].0 { i } else { b });
        let best_mfpt = walkers[best].first_passage(&study, &heights, args.cap).map_err(runtime)?;
        let pd_ceiling_m = controllers[0].measures.ceiling_m;
        let ratio = ceilings_m[best].0 / pd_ceiling_m.0.max(1e-12);
        Some(MixedReport { training, ceilings_m, best, best_mfpt, pd_ceiling_m, ratio })
    } else {
        None
    };
    let mut push_off = Vec::new();
    for &impulse in if args.no_push_offs { &[][..] } else { &args.push_offs[..] } {
        let w = FloorWalker::new(&paper_config, None).and_then(|w| w.with_push_off(impulse)).map_err(runtime)?;
        push_off.push(PushOffReport { impulse, measures: measure(&w)? });
    }
    let mut slopes = Vec::new();
    if !args.no_slopes {
        for (name, config) in [("paper", &paper_config), ("recommended", &recommended)] {
            let range = slope_range(config, config.walker.slope - 0.05, config.walker.slope + 0.06).map_err(runtime)?;
            slopes.push(SlopeReport { walker: name.to_string(), range });
        }
    }
    let report = TerrainReport {
        pd,
        controllers,
        slopes,
        push_off,
        mixed,
        rough: study,
        cap: args.cap,
        ceiling_steps: args.ceiling_steps,
        resolution_m: resolution,
        upper_m: upper,
        steps: args.steps,
        params: resolved,
    };
    if let Some(dir) = &args.out {
        crate::figures::terrain::write(dir, &report, &paper_config)?;
    }
    emit(global, &report, || human(&report))
}

fn mm(x: f64) -> String {
    format!("{:.2} mm", 1e3 * x)
}

/// The report as Markdown (terrain.md).
pub fn markdown(r: &TerrainReport) -> String {
    format!("## Uneven floors (`biped terrain`)\n\n{}", markdown_body(r))
}

/// The report's Markdown below its heading (terrain.md; `biped reproduce --terrain` quotes it in
/// a section of its own).
pub fn markdown_body(r: &TerrainReport) -> String {
    let mut out = String::new();
    out.push_str(&format!(
        "Single steps: bisection 0–{} mm to {} mm, {} heel strikes to survive. Rough floors: {} floors \
         (seeds {}…), steps in ±h every {}–{} m, slopes in ±{} rad, contact `{}`; MFPT = Σ steps / falls \
         (runs capped at {} steps are censored); ceiling = largest h with ≥ 90 % of the floors walked for {} steps.\n\n",
        1e3 * r.upper_m,
        1e3 * r.resolution_m,
        r.steps,
        r.rough.floors,
        r.rough.seed,
        r.rough.spacing.0,
        r.rough.spacing.1,
        r.rough.slope,
        r.rough.contact.name(),
        r.cap,
        r.ceiling_steps
    ));
    out.push_str("| walker | controller | step-down footholds | step-up footholds | step-down faces | step-up faces | rough ceiling |\n|---|---|---|---|---|---|---|\n");
    for c in &r.controllers {
        out.push_str(&format!("| {} | {} | {} |\n", c.walker, c.controller, step_cells(&c.measures)));
    }
    out.push_str("\nMean first-passage time (steps; `≥ cap` when no floor was fallen on):\n\n| h (mm) |");
    for c in &r.controllers {
        out.push_str(&format!(" {} {} |", c.walker, c.controller));
    }
    out.push_str("\n|---|");
    out.push_str(&"---|".repeat(r.controllers.len()));
    out.push('\n');
    if let Some(first) = r.controllers.first() {
        for (i, p) in first.measures.mfpt.iter().enumerate() {
            out.push_str(&format!("| {:.1} |", 1e3 * p.h));
            for c in &r.controllers {
                out.push_str(&format!(" {} |", mfpt_cell(&c.measures.mfpt[i])));
            }
            out.push('\n');
        }
    }
    if !r.push_off.is_empty() {
        out.push_str(
            "\n**PD with a constant push-off** along the trailing leg at every heel strike (paper walker, \
             `--push-offs`):\n\n| push-off | step-down footholds | step-up footholds | step-down faces | step-up faces | rough ceiling | MFPT |\n|---|---|---|---|---|---|---|\n",
        );
        for p in &r.push_off {
            let mfpt: Vec<_> =
                p.measures.mfpt.iter().map(|f| format!("{:.1} mm: {}", 1e3 * f.h, mfpt_cell(f))).collect();
            out.push_str(&format!("| {:.2} N·s | {} | {} |\n", p.impulse, step_cells(&p.measures), mfpt.join("; ")));
        }
    }
    if let Some(m) = &r.mixed {
        out.push_str(&format!(
            "\n**Mixed-floor training** (paper walker, action `{}`, symmetric trigger, {} signed drops per trial of {:?} mm, {} experiments × {} trials): ceilings {} mm; the best (experiment {}) {:.2} mm = {:.2}× PD's {:.2} mm. Its MFPT: {}.\n",
            m.training.actuator.name(),
            m.training.drops,
            m.training.heights.iter().map(|h| 1e3 * h).collect::<Vec<_>>(),
            m.training.experiments,
            m.training.trials,
            m.ceilings_m.iter().map(|c| format!("{:.2}", 1e3 * c.0)).collect::<Vec<_>>().join(", "),
            m.best + 1,
            1e3 * m.ceilings_m[m.best].0,
            m.ratio,
            1e3 * m.pd_ceiling_m.0,
            m.best_mfpt
                .iter()
                .map(|p| format!("{:.1} mm: {}", 1e3 * p.h, p.mfpt.map_or(format!("≥ {}", p.cap), |v| format!("{v:.0}"))))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    for s in &r.slopes {
        out.push_str(&format!("\n**Slope range, {} walker.** ", s.walker));
        for (dir, b) in [("Uphill", &s.range.uphill), ("Downhill", &s.range.downhill)] {
            out.push_str(&format!(
                "{dir}: stable to {:.4} rad, branch to {:.4} rad{}; it ends: {}. ",
                b.stable_to,
                b.reached,
                if b.folds.is_empty() { String::new() } else { format!(", folds at {:?} rad", b.folds) },
                b.end
            ));
        }
        if let (Some(first), Some(last)) = (s.range.uphill.gait.first(), s.range.uphill.gait.last()) {
            out.push_str(&format!(
                "Along the uphill branch from {:.4} to {:.4} rad: the smallest stance rate in a step {:.3} → {:.3} rad/s, the step {:.3} → {:.3} s, the hip angle above φ_min at the strike {:.3} → {:.3} rad, the scuff {:.2} → {:.2} mm.\n",
                first.slope, last.slope, first.min_stance_rate, last.min_stance_rate, first.step_duration, last.step_duration,
                first.strike_margin, last.strike_margin, 1e3 * first.scuff_depth, 1e3 * last.scuff_depth
            ));
        }
    }
    out
}

/// The step tolerance cells (both directions under both rules) and the rough ceiling of a row.
fn step_cells(m: &FloorMeasures) -> String {
    let (steps, ceiling_m) = (&m.steps, m.ceiling_m);
    let t = |d: &str, rule: &str| {
        steps
            .iter()
            .find(|s| s.direction == d && s.contact_rule == rule)
            .map_or(String::new(), |s| format!("{:.2}–{:.2} mm", 1e3 * s.survived_m, 1e3 * s.failed_m))
    };
    format!(
        "{} | {} | {} | {} | {:.2}–{:.2} mm",
        t("step_down", "footholds"),
        t("step_up", "footholds"),
        t("step_down", "faces"),
        t("step_up", "faces"),
        1e3 * ceiling_m.0,
        1e3 * ceiling_m.1
    )
}

/// An MFPT cell: the mean, or `≥ cap` when no floor was fallen on.
fn mfpt_cell(f: &FirstPassage) -> String {
    match f.mfpt {
        Some(m) => format!("{m:.0} ({} censored)", f.censored),
        None => format!("≥ {}", f.cap),
    }
}

fn human(r: &TerrainReport) -> String {
    let mut out = format!(
        "PD step tolerances (bisection 0–{} mm to {} mm, {} steps to survive)\n",
        1e3 * r.upper_m,
        1e3 * r.resolution_m,
        r.steps
    );
    let mut t = TextTable::with_header(["step", "contact rule", "survived", "failed"]).align_right(2).align_right(3);
    for p in &r.pd {
        t.row([p.direction.replace('_', "-"), p.contact_rule.to_string(), mm(p.survived_m), mm(p.failed_m)]);
    }
    out.push_str(&t.render(2));
    out.push('\n');
    out.push_str(&markdown(r));
    out
}
