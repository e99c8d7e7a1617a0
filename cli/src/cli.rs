//! The top-level command line: global options and the subcommands.

use crate::commands::{bench, calibrate, continue_, cycle, reproduce, stability_map, terrain, tolerance, trial, walk};
use crate::output::Global;
use clap::{Parser, Subcommand};

const AFTER_HELP: &str = "\
Parameters: every plant, controller and integrator parameter is a flag of each subcommand.
Their values come from, in increasing precedence: the built-in defaults (the calibrated
\"paper\" preset), --preset, --params FILE (TOML or JSON shaped like biped_core::SimConfig:
sections [walker], [pd], [options], [learning], [trial], ...), then the individual flags.
Values are checked by biped-core; a bad value names the parameter.

Exit codes: 0 success, 1 the computation failed (e.g. no walking gait, cannot write a file),
2 usage error (unknown flag, bad flag value, bad parameter file).";

/// Simulate, analyse and calibrate the PD-controlled two-link walker of "Reinforcement Learning
/// Control for Biped Robot Walking on Uneven Surfaces", and reproduce its Figs. 4 and 5.
#[derive(Debug, Parser)]
#[command(name = "biped", version, after_help = AFTER_HELP, propagate_version = true)]
pub struct Cli {
    /// Print machine-readable JSON on stdout (and nothing else on stdout).
    #[arg(long, global = true)]
    pub json: bool,
    /// Never show progress bars (they are already hidden when stderr is not a terminal).
    #[arg(long, short, global = true)]
    pub quiet: bool,
    /// Worker threads for parallel sweeps (default: rayon's choice, RAYON_NUM_THREADS or one per core).
    #[arg(long, global = true, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub threads: Option<u32>,
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

impl Cli {
    /// Parses the process's arguments with the parameter flags' help generated from the core's
    /// parameter table and defaults ([`crate::args::parameter_help`]).
    pub fn parse_with_generated_help() -> Self {
        use clap::{CommandFactory, FromArgMatches};
        let command = crate::args::with_parameter_help(Self::command(), &biped_core::SimConfig::default());
        Self::from_arg_matches(&command.get_matches()).unwrap_or_else(|e| e.exit())
    }

    /// The options every command sees.
    pub fn global(&self) -> Global {
        Global { json: self.json, quiet: self.quiet }
    }
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// The period-1 limit cycle of the PD gait: figures of the gait, Floquet multipliers, and
    /// the paper's Fig. 5 (phase plots, set-point, torque) as SVG + CSV.
    Cycle(cycle::CycleArgs),
    /// Walk for a while on a flat floor (optionally with one step-down) and list the heel strikes.
    Walk(walk::WalkArgs),
    /// One step-down trial (PD alone or a Q-table's greedy policy, no learning), step by step:
    /// ω_dv, φ_act and reward of every step, and how it ended.
    Trial(trial::TrialArgs),
    /// The paper's Fig. 4: stable (kp, kd) region for several set-points φ_d, as SVG + CSV.
    StabilityMap(stability_map::StabilityMapArgs),
    /// PD-only step-down tolerance (bisection) and the outcome on the paper's heights 12–40 mm.
    Tolerance(tolerance::ToleranceArgs),
    /// PD-only tolerance of a single step-down and step-up on the general floor, under both
    /// contact rules (footholds, faces), by bisection.
    Terrain(terrain::TerrainArgs),
    /// The reproducible search for the open parameters (kp, kd, optionally c and M_h) that meet
    /// the paper's fact: PD alone survives a 12 mm step-down but none of 16–40 mm.
    Calibrate(calibrate::CalibrateArgs),
    /// Follow the period-1 gait through one parameter (pseudo-arclength continuation): Floquet
    /// multipliers, folds, period doublings and the period-2/4 gaits born there, as SVG + CSV.
    Continue(continue_::ContinueArgs),
    /// Simulator speed (real-time factor on one thread) and the wall time of the Fig. 4 map.
    Bench(bench::BenchArgs),
    /// Everything of the paper in one run: Figs. 4, 5, 8–12, PD tolerance, the 40 mm question,
    /// `REPORT.md` with the claim-by-claim table and `summary.json`.
    Reproduce(reproduce::ReproduceArgs),
    /// The learning study: presets A/B/C × learning semantics × training protocols over seeds,
    /// judged by the paper's promises; names the recommended variant.
    LearningStudy(crate::commands::learning_study::LearningStudyArgs),
    /// Beyond the paper: the table against the linear tile-coding agent on the same seeds
    /// (learning curves, trials to the promises, hidden heights, seed groups, cost).
    Beyond(crate::commands::beyond::BeyondArgs),
}
