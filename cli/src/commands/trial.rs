//! `biped trial`: one step-down trial of the paper's protocol (no learning), step by step.

use crate::args::{param_error, ParamArgs, Resolved};
use crate::error::CliError;
use crate::output::{emit, Global};
use crate::table::TextTable;
use biped_core::control::sarsa::QTable;
use biped_core::control::trial::StepRecord;
use biped_core::physics::walker::FailureKind;
use biped_core::study::experiments::policy_trial;
use biped_core::util::files::{read_text, FileKind};
use biped_core::SimulationError;
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;

/// Flags of `biped trial`.
#[derive(Debug, Clone, Args)]
#[command(after_help = "\
The trial starts on the nominal limit cycle just after a heel strike at t = 0. The floor under
the K-th landing foot (--at-step K) is --step-down lower. It ends when the walker falls (reward
-100), when it is back on the cycle (10 consecutive heel strikes with |ω_dv| < 0.1 after the
step-down: converged) or at --max-steps (truncated). Each heel strike's reward is
5 - φ_act(k-1) - ω_dv(k). The hip is driven by the PD controller alone, or with --policy by the
greedy policy of a Q-table (format biped-rl/q-table), which acts when ω_dv > 0.1 rad/s.
--json lists every step; this is the native reference of the Gymnasium environment.")]
pub struct TrialArgs {
    /// Parameters.
    #[command(flatten)]
    pub params: ParamArgs,
    /// Height of the step-down, m (0: level floor).
    #[arg(long, value_name = "M", default_value_t = 0.036, allow_negative_numbers = true)]
    pub step_down: f64,
    /// The heel strike (1, 2, ...) that lands on the lowered floor.
    #[arg(long, value_name = "K", default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub at_step: u32,
    /// Step cap: a trial that neither falls nor converges ends (truncated) after this many steps.
    #[arg(long, value_name = "N", default_value_t = 200, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub max_steps: u32,
    /// Q-table JSON whose greedy policy adds the set-point pulses (default: PD alone).
    #[arg(long, value_name = "FILE")]
    pub policy: Option<PathBuf>,
    /// Seed of the greedy policy's random tie-breaks.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub seed: u64,
}

/// The JSON result of `biped trial`.
#[derive(Debug, Clone, Serialize)]
pub struct TrialReport {
    /// Step-down height, m.
    pub step_down_m: f64,
    /// Heel strike landing on the lowered floor.
    pub at_step: u32,
    /// `fell`, `converged` or `truncated`.
    pub end: &'static str,
    /// How it fell, if it did.
    pub failure: Option<&'static str>,
    /// Steps (rewards, the failure included).
    pub steps: u32,
    /// Average reward per step (paper eq. 6), P.
    pub average_reward: f64,
    /// Every step: heel-strike (or fall) time, ω_dv (null for the fall), reward, action, φ_act.
    pub records: Vec<StepRecord>,
    /// The policy file, if any.
    pub policy: Option<String>,
    /// The parameters used.
    pub params: Resolved,
}

/// Runs `biped trial`.
pub fn run(args: &TrialArgs, global: &Global) -> Result<(), CliError> {
    let resolved = args.params.resolve()?;
    crate::args::check_flag("--step-down", biped_core::sim::spec::SCHEDULED_STEP_DOWN, args.step_down)?;
    let mut config = resolved.config.clone();
    config.trial.steps_before_drop = args.at_step - 1;
    config.trial.max_steps = args.max_steps;
    config.seed = args.seed;
    let q = match &args.policy {
        Some(path) => {
            let text = read_text(path, FileKind::Policy).map_err(|e| CliError::Usage(format!("--policy: {e}")))?;
            Some(QTable::from_json(&text).map_err(|e| CliError::Usage(format!("--policy `{}`: {e}", path.display())))?)
        }
        None => None,
    };
    let (summary, records) = policy_trial(&config, q.as_ref(), args.step_down).map_err(|e| match e {
        SimulationError::Param(p) => param_error(&p),
        SimulationError::Policy(m) => CliError::Usage(format!("--policy: {m}")),
        e => CliError::Runtime(e.to_string()),
    })?;
    let end = match summary.end() {
        biped_core::control::trial::TrialEnd::Fell => "fell",
        biped_core::control::trial::TrialEnd::Converged => "converged",
        biped_core::control::trial::TrialEnd::Truncated => "truncated",
    };
    let report = TrialReport {
        step_down_m: args.step_down,
        at_step: args.at_step,
        end,
        failure: summary.failure.map(FailureKind::name),
        steps: summary.steps,
        average_reward: summary.average_reward,
        records,
        policy: args.policy.as_ref().map(|p| p.display().to_string()),
        params: resolved,
    };
    emit(global, &report, || human(&report))
}

fn human(r: &TrialReport) -> String {
    let by = r.policy.as_ref().map_or("the PD controller alone".to_string(), |p| format!("the greedy policy {p}"));
    let mut out =
        format!("Trial with a {:.1} mm step-down at heel strike {}, driven by {by}\n", 1e3 * r.step_down_m, r.at_step);
    let mut t = TextTable::with_header(["step", "t [s]", "ω_dv [rad/s]", "φ_act [rad]", "reward"])
        .align_right(0)
        .align_right(1)
        .align_right(2)
        .align_right(3)
        .align_right(4);
    for (k, s) in r.records.iter().enumerate() {
        let omega = if s.omega_dv.is_nan() { "fall".to_string() } else { format!("{:+.4}", s.omega_dv) };
        t.row([
            (k + 1).to_string(),
            format!("{:.4}", s.time),
            omega,
            format!("{:.1}", s.phi_act),
            format!("{:+.3}", s.reward),
        ]);
    }
    out.push_str(&t.render(2));
    out.push_str(&format!("{} after {} steps, P = {:+.3}\n", r.end, r.steps, r.average_reward));
    out
}
