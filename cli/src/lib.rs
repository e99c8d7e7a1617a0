//! The `biped` command line: reproduces the PD-controller figures of the paper (Fig. 4 stability
//! map, Fig. 5 limit cycle), walks the simulated robot, measures step-down tolerance, runs the
//! calibration search for the open parameters and benchmarks the simulator.
//!
//! The physics lives in `biped-core`; this crate only parses flags and parameter files, drives
//! the core's analyses (in parallel where they are independent) and presents the results as
//! tables, JSON, CSV and SVG. Its figure and CSV helpers ([`plot`], [`csv`]) are reusable by
//! other figure commands.
//!
//! Exit codes: 0 success, 1 the computation failed (no gait, I/O error), 2 bad usage (unknown
//! flag, bad flag value, bad parameter file).
#![forbid(unsafe_code)]

pub mod args;
pub mod cli;
pub mod commands;
pub mod csv;
pub mod describe;
pub mod error;
pub mod figures;
pub mod grid_args;
pub mod output;
pub mod paper;
pub mod params_file;
pub mod plot;
pub mod progress;
pub mod table;

pub use cli::{Cli, Command};
pub use error::CliError;

/// Runs a parsed command line (after clap has accepted it).
pub fn run(cli: &Cli) -> Result<(), CliError> {
    if let Some(n) = cli.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n as usize)
            .build_global()
            .map_err(|e| CliError::Runtime(format!("cannot set up {n} worker threads: {e}")))?;
    }
    let global = cli.global();
    match &cli.command {
        Command::Cycle(a) => commands::cycle::run(a, &global),
        Command::Walk(a) => commands::walk::run(a, &global),
        Command::Trial(a) => commands::trial::run(a, &global),
        Command::StabilityMap(a) => commands::stability_map::run(a, &global),
        Command::Tolerance(a) => commands::tolerance::run(a, &global),
        Command::Terrain(a) => commands::terrain::run(a, &global),
        Command::Calibrate(a) => commands::calibrate::run(a, &global),
        Command::Continue(a) => commands::continue_::run(a, &global),
        Command::Bench(a) => commands::bench::run(a, &global),
        Command::Reproduce(a) => commands::reproduce::run(a, &global),
        Command::LearningStudy(a) => commands::learning_study::run(a, &global),
        Command::Beyond(a) => commands::beyond::run(a, &global),
    }
}
