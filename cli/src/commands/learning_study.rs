//! `biped learning-study`: presets A/B/C × learning semantics × training protocols, each trained
//! with the Fig. 9 protocol over several seeds and judged by the paper's promises; names the
//! recommended variant.

use crate::args::{apply_flag_values, AgentArgs};
use crate::error::CliError;
use crate::output::{emit, Global};
use crate::paper::reproduction::mm;
use biped_core::study::experiments::derive_seed;
use biped_core::study::{evaluate, experiment, recommend, study_variants, VariantResult};
use biped_core::SimConfig;
use clap::Args;
use std::fmt::Write as _;

/// Flags of `biped learning-study`.
#[derive(Debug, Clone, Args)]
#[command(after_help = "\
Every variant trains --experiments independent experiments (seeds derived from --seed) of
--trials trials, exploration off after 130/150 of them. Each greedy policy is then tried on every
step-down from 1 to 60 mm (1 mm steps, back on the cycle within the trial's step cap) and on the
test scenario (15 drops of 12 → 40 mm every 2 s). The recommended variant keeps every promise
(≤ 2 % greedy falls, ≥ 90 % of the policies overcome 1–40 mm and walk the scenario) with the most
policies doing both; ties: fewer greedy falls, then the earlier variant.")]
pub struct LearningStudyArgs {
    /// Experiments (seeds) per variant.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub experiments: u32,
    /// Trials per experiment.
    #[arg(long, default_value_t = 150, value_parser = clap::value_parser!(u32).range(2..=100_000))]
    pub trials: u32,
    /// Base seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Only variants whose name contains this (e.g. `c/` or `chained`).
    #[arg(long)]
    pub only: Option<String>,
    /// Seed groups: the study is repeated with this many base seeds (seeds as a dimension).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=100))]
    pub seed_groups: u32,
    /// A params file (TOML or JSON, shaped like `SimConfig`) laid over every variant after its
    /// preset, semantics and protocol, e.g. `[learning.sarsa] gamma = 0.8`.
    #[arg(long, value_name = "FILE")]
    pub overlay: Option<std::path::PathBuf>,
    /// The agent (`--agent-kind table|linear`) and the linear agent's features and tiling,
    /// laid over every variant after the overlay (flags from the core's parameter table).
    #[command(flatten)]
    pub agent: AgentArgs,
}

/// Runs the study and prints its table.
pub fn run(args: &LearningStudyArgs, global: &Global) -> Result<(), CliError> {
    let base = SimConfig::default();
    let overlay = args.overlay.as_deref().map(crate::params_file::read).transpose()?;
    let mut variants: Vec<_> =
        study_variants(&base).into_iter().filter(|v| args.only.as_deref().is_none_or(|o| v.name.contains(o))).collect();
    if let Some(doc) = &overlay {
        for v in &mut variants {
            v.config = crate::params_file::overlay(&v.config, doc)
                .and_then(|c| c.validate().map(|()| c).map_err(|e| e.to_string()))
                .map_err(|e| CliError::Usage(format!("--overlay: {e}")))?;
        }
    }
    for v in &mut variants {
        apply_flag_values(&args.agent.flags, &mut v.config)?;
        v.config.validate().map_err(|e| crate::args::param_error(&e))?;
        // The agent is a dimension of the study: a linear variant says so in its name.
        let kind = v.config.learning.agent_kind;
        if kind != biped_core::control::agent::AgentKind::Table {
            v.name = format!("{}/{}", v.name, kind.name());
        }
    }
    if variants.is_empty() {
        return Err(CliError::Usage(format!("no variant matches `{}`", args.only.clone().unwrap_or_default())));
    }
    let mut results: Vec<VariantResult> = Vec::new();
    for v in &variants {
        for g in 0..args.seed_groups {
            let seed = if g == 0 { args.seed } else { derive_seed(args.seed, 1000 + g) };
            let exp = experiment(v, args.experiments, args.trials, seed);
            match evaluate(&v.name, &v.description, &exp) {
                Ok((r, _)) => {
                    if !global.json && !global.quiet {
                        eprintln!("{}", row(&r));
                    }
                    results.push(r);
                }
                Err(biped_core::SimulationError::NoGait(e)) => eprintln!("{}: no gait ({e})", v.name),
                Err(e) => return Err(CliError::Runtime(e.to_string())),
            }
        }
    }
    let best = recommend(&results);
    emit(
        global,
        &serde_json::json!({ "variants": results, "recommended": best.map(|i| results[i].name.clone()) }),
        || {
            let mut s =
                String::from("variant | greedy P | greedy fell | cycle ceiling median | 1–40 mm | scenario | both\n");
            for r in &results {
                let _ = writeln!(s, "{}", row(r));
            }
            let _ = writeln!(s, "recommended: {}", best.map_or("none", |i| results[i].name.as_str()));
            s
        },
    )
}

fn row(r: &VariantResult) -> String {
    format!(
        "{:<36} | {:6.2} | {:5.1} % | {:>8} | {:>2}/{} | {:>2}/{} | {:>2}/{}{}",
        r.name,
        r.greedy_p,
        100.0 * r.greedy_fell,
        mm(r.median_ceiling),
        r.all_heights_to_40,
        r.experiments,
        r.scenario_passes,
        r.experiments,
        r.both,
        r.experiments,
        if r.keeps_promise() { "  ✓" } else { "" }
    )
}
