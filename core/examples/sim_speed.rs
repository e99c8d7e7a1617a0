//! Native speed reference of `tests/web/bench.mjs`: simulated seconds per second of the nominal PD
//! walk, advanced in display frames (`biped_core::sim::golden::nominal_walk`, the same loop the wasm
//! package runs). Measures wall time and the process's CPU time (`clock_gettime`, exact to the
//! nanosecond, as Node's `process.cpuUsage()` on the wasm side), and per run the lesser of the
//! two (`seconds`, `sim_per_s`): each bounds the walking thread's CPU time from above, wall
//! time on a quiet machine, CPU time where other processes take time slices (and, in Node, where
//! V8's helper threads do not run). `/proc/thread-self/schedstat` would not do: it advances only
//! at scheduler ticks (up to 4 ms here), a third of a 600 s sample. Prints one JSON line.
//!
//! `cargo run --release -p biped-core --example sim_speed -- [--seconds S] [--frame DT] [--repeat N]`

use biped_core::sim::golden::nominal_walk;
use biped_core::{SimConfig, Simulation};
use std::process::ExitCode;
use std::time::Instant;

fn arg(args: &[String], name: &str, default: f64) -> Result<f64, String> {
    match args.iter().position(|a| a == name) {
        None => Ok(default),
        Some(i) => args
            .get(i + 1)
            .and_then(|v| v.parse::<f64>().ok())
            .filter(|v| v.is_finite() && *v > 0.0)
            .ok_or_else(|| format!("{name} needs a positive number")),
    }
}

/// CPU time of this process (one thread: the walk), s, or None where the clock is missing.
#[cfg(unix)]
fn process_cpu() -> Option<f64> {
    cpu_time::ProcessTime::try_now().ok().map(|t| t.as_duration().as_secs_f64())
}

/// Elsewhere the benchmark reports wall time only.
#[cfg(not(unix))]
fn process_cpu() -> Option<f64> {
    None
}

fn run() -> Result<String, String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let seconds = arg(&args, "--seconds", 120.0)?;
    let frame = arg(&args, "--frame", 1.0 / 60.0)?;
    let repeat = arg(&args, "--repeat", 3.0)? as u32;
    let mut best = f64::INFINITY;
    let mut best_cpu = f64::INFINITY;
    let mut strikes = 0;
    for _ in 0..repeat.max(1) {
        let mut sim = Simulation::new(SimConfig::default()).map_err(|e| e.to_string())?;
        nominal_walk(&mut sim, 1.0, frame).map_err(|e| e.to_string())?; // warm-up
        let (t, c) = (Instant::now(), process_cpu());
        strikes = nominal_walk(&mut sim, seconds, frame).map_err(|e| e.to_string())?;
        best = best.min(t.elapsed().as_secs_f64());
        if let (Some(c0), Some(c1)) = (c, process_cpu()) {
            best_cpu = best_cpu.min(c1 - c0);
        }
    }
    // The best run by the lesser of its two times is the lesser of the two bests.
    let best_bound = best.min(best_cpu);
    let cpu = if best_cpu.is_finite() && best_cpu > 0.0 {
        format!("\"cpu_seconds\":{best_cpu},\"sim_per_cpu\":{},", seconds / best_cpu)
    } else {
        String::new()
    };
    Ok(format!(
        "{{\"target\":\"native\",\"sim_seconds\":{seconds},\"frame\":{frame},\"seconds\":{best_bound},\"sim_per_s\":{},\"wall_seconds\":{best},\"sim_per_wall\":{},{cpu}\"heel_strikes\":{strikes}}}",
        seconds / best_bound,
        seconds / best
    ))
}

fn main() -> ExitCode {
    match run() {
        Ok(line) => {
            println!("{line}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("sim_speed: {e}");
            ExitCode::FAILURE
        }
    }
}
