//! `biped terrain`: the PD walker's tolerance of a single step-down and a single step-up on the
//! general floor, under both contact rules (bisection to --resolution).

use crate::args::{ParamArgs, Resolved};
use crate::commands::tolerance::{pd_walker, Bisection};
use crate::error::CliError;
use crate::output::{emit, Global};
use crate::table::TextTable;
use biped_core::physics::params::ContactRule;
use biped_core::study::terrain::FloorStepRule;
use clap::Args;
use serde::Serialize;

/// Flags of `biped terrain`.
#[derive(Debug, Clone, Args)]
#[command(after_help = "\
The walker starts on its limit cycle with the stance foot at x = 0; the floor steps up or down
half a nominal step ahead, so the first swing lands beyond the step. A run survives when it takes
--steps heel strikes without a fall ([options] step_time_limit, 3 s by default, bounds a step).
Contact rules: footholds (faces ignored; the floor counts where a foot lands) and faces (a swing
sole passing a step-up's face below its top trips). The tolerance is found by bisection between 0
and --upper to --resolution; it assumes survival is monotone in the height.")]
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
}

/// One bisection's result.
#[derive(Debug, Clone, Serialize)]
pub struct Tolerance {
    /// `step_down` or `step_up`.
    pub direction: &'static str,
    /// `footholds` or `faces`.
    pub contact_rule: &'static str,
    /// Largest height survived, m.
    pub survived_m: f64,
    /// Smallest height failed, m (= survived_m when --upper is survived).
    pub failed_m: f64,
}

/// The JSON result of `biped terrain`.
#[derive(Debug, Clone, Serialize)]
pub struct TerrainReport {
    /// Step-down and step-up under each contact rule (PD alone).
    pub pd: Vec<Tolerance>,
    /// Bisection resolution, m.
    pub resolution_m: f64,
    /// Upper end of the bisections, m.
    pub upper_m: f64,
    /// Heel strikes a run must take.
    pub steps: u32,
    /// Parameters used.
    pub params: Resolved,
}

/// Runs `biped terrain`.
pub fn run(args: &TerrainArgs, global: &Global) -> Result<(), CliError> {
    let resolved = args.params.resolve()?;
    let Bisection { upper, resolution } = args.bisection;
    args.bisection.check(&biped_core::sim::spec::SEGMENT_RISE, "a floor segment's rise")?;
    if args.steps == 0 {
        return Err(CliError::Usage("invalid --steps 0: must be ≥ 1".into()));
    }
    let walker = pd_walker(&resolved.config)?;
    let cases: Vec<(f64, &'static str, ContactRule)> =
        ContactRule::ALL.iter().flat_map(|&rule| [(-1.0, "step_down", rule), (1.0, "step_up", rule)]).collect();
    let results = biped_core::study::analysis::par_map(&cases, |&(sign, _, contact)| {
        walker.floor_tolerance(sign, &FloorStepRule { steps: args.steps, contact }, upper, resolution)
    });
    let pd = cases
        .iter()
        .zip(results)
        .map(|(&(_, direction, rule), (survived_m, failed_m))| Tolerance {
            direction,
            contact_rule: rule.name(),
            survived_m,
            failed_m,
        })
        .collect();
    let report = TerrainReport { pd, resolution_m: resolution, upper_m: upper, steps: args.steps, params: resolved };
    emit(global, &report, || human(&report))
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
        let mm = |x: f64| format!("{:.2} mm", 1e3 * x);
        t.row([p.direction.replace('_', "-"), p.contact_rule.to_string(), mm(p.survived_m), mm(p.failed_m)]);
    }
    out.push_str(&t.render(2));
    out
}
