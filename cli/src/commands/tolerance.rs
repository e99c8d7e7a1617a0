//! `biped tolerance`: the PD controller's step-down tolerance and its outcome on the paper's
//! heights (the paper: PD alone overcomes only the 12 mm step-down).

use crate::args::{ParamArgs, Resolved};
use crate::error::CliError;
use crate::output::{emit, Global};
use crate::table::TextTable;
use biped_core::physics::walker::FailureKind;
use biped_core::sim::spec::ParamSpec;
use biped_core::study::analysis::{par_map, PdWalker, SurvivalRule, PAPER_HEIGHTS};
use biped_core::SimConfig;
use clap::Args;
use serde::Serialize;

/// Flags of `biped tolerance`.
#[derive(Debug, Clone, Args)]
#[command(after_help = "\
A step-down trial starts on the nominal limit cycle, walks [trial] steps_before_drop heel strikes
(default 2) on the level floor, lands on the lowered floor and survives when it returns to the
cycle ([learning] converge_steps = 10 consecutive steps with |ω_dv| < converge_threshold = 0.1
rad/s) within [trial] max_steps (200) steps without failing. The tolerance is the largest height
survived, by bisection between 0 and --upper to --resolution (it assumes survival is monotone in
the height; the table of the paper's heights is the check).")]
pub struct ToleranceArgs {
    /// Parameters.
    #[command(flatten)]
    pub params: ParamArgs,
    /// The bisection.
    #[command(flatten)]
    pub bisection: Bisection,
}

/// The bisection flags of a tolerance command (`tolerance`, `terrain`).
#[derive(Debug, Clone, Copy, Args)]
pub struct Bisection {
    /// Upper end of the bisection, m.
    #[arg(long, value_name = "M", default_value_t = 0.05, allow_negative_numbers = true)]
    pub upper: f64,
    /// Resolution of the bisection, m.
    #[arg(long, value_name = "M", default_value_t = 0.0005, allow_negative_numbers = true)]
    pub resolution: f64,
}

impl Bisection {
    /// Checks `--upper` (> 0 and admitted by `heights`, whose kind `what` names) and
    /// `--resolution` (in [1e-6 m, --upper)).
    pub fn check(&self, heights: &ParamSpec, what: &str) -> Result<(), CliError> {
        if !(self.upper > 0.0 && heights.admits(self.upper)) {
            let rule = format!("must be > 0 and {} ({what})", heights.rule());
            return Err(CliError::Usage(format!("invalid --upper {}: {rule}", self.upper)));
        }
        if !(self.resolution.is_finite() && self.resolution >= 1e-6 && self.resolution < self.upper) {
            return Err(CliError::Usage(format!(
                "invalid --resolution {}: must be in [1e-6 m, --upper)",
                self.resolution
            )));
        }
        Ok(())
    }
}

/// The outcome at one height.
#[derive(Debug, Clone, Serialize)]
pub struct HeightOutcome {
    /// Step-down height, m.
    pub height_m: f64,
    /// Whether the walker returned to the limit cycle.
    pub survived: bool,
    /// `fell_forward`, `fell_backward`, `flight`, or null.
    pub failure: Option<&'static str>,
    /// Steps walked in the trial.
    pub steps: u32,
}

/// The JSON result of `biped tolerance`.
#[derive(Debug, Clone, Serialize)]
pub struct ToleranceReport {
    /// Largest step-down survived, m.
    pub tolerance_m: f64,
    /// Bisection resolution, m.
    pub resolution_m: f64,
    /// Upper end of the bisection, m.
    pub upper_m: f64,
    /// The outcome at each of the paper's heights 12, 16, …, 40 mm.
    pub heights: Vec<HeightOutcome>,
    /// PD survives 12 mm.
    pub survives_12mm: bool,
    /// PD fails every height of 16–40 mm.
    pub fails_16_to_40mm: bool,
    /// Nominal ω*_st, rad/s.
    pub omega_st: f64,
    /// Parameters used.
    pub params: Resolved,
}

/// The PD walker of a configuration, or a runtime error when it has no stable gait.
pub fn pd_walker(c: &SimConfig) -> Result<PdWalker, CliError> {
    PdWalker::new(c.walker, c.pd, c.options)
        .ok_or_else(|| CliError::Runtime("no stable period-1 walking cycle for these parameters".into()))
}

/// Runs `biped tolerance`.
pub fn run(args: &ToleranceArgs, global: &Global) -> Result<(), CliError> {
    let resolved = args.params.resolve()?;
    let Bisection { upper, resolution } = args.bisection;
    args.bisection.check(biped_core::sim::spec::SCHEDULED_STEP_DOWN, "a step-down height")?;
    let c = &resolved.config;
    let walker = pd_walker(c)?;
    let rule = SurvivalRule::of(c);
    let (tolerance_m, outcomes) = rayon::join(
        || walker.tolerance(&rule, upper, resolution),
        || par_map(&PAPER_HEIGHTS, |h| walker.step_down(*h, &rule, None)),
    );
    let heights: Vec<HeightOutcome> = outcomes
        .iter()
        .map(|o| HeightOutcome {
            height_m: o.height,
            survived: o.survived,
            failure: o.failure.map(FailureKind::name),
            steps: o.steps,
        })
        .collect();
    let report = ToleranceReport {
        tolerance_m,
        resolution_m: resolution,
        upper_m: upper,
        survives_12mm: heights[0].survived,
        fails_16_to_40mm: heights[1..].iter().all(|h| !h.survived),
        heights,
        omega_st: walker.cycle.omega_st,
        params: resolved,
    };
    emit(global, &report, || human(&report))
}

fn human(r: &ToleranceReport) -> String {
    let mut out = format!(
        "PD-only step-down tolerance: {:.1} mm (bisection 0–{} mm to {} mm)\n",
        1e3 * r.tolerance_m,
        1e3 * r.upper_m,
        1e3 * r.resolution_m
    );
    let mut t = TextTable::with_header(["height", "outcome", "steps"]).align_right(0).align_right(2);
    for h in &r.heights {
        let outcome = match (h.survived, h.failure) {
            (true, _) => "survived (back on the limit cycle)".to_string(),
            (false, Some(f)) => format!("failed: {}", f.replace('_', " ")),
            (false, None) => "did not return to the cycle within the step cap".to_string(),
        };
        t.row([format!("{:.0} mm", 1e3 * h.height_m), outcome, h.steps.to_string()]);
    }
    out.push_str(&t.render(2));
    let yes = |b: bool| if b { "yes" } else { "no" };
    out.push_str(&format!(
        "paper's fact (PD survives 12 mm: {}, fails every height 16–40 mm: {}): {}\n",
        yes(r.survives_12mm),
        yes(r.fails_16_to_40mm),
        if r.survives_12mm && r.fails_16_to_40mm { "reproduced" } else { "NOT reproduced" }
    ));
    out
}
