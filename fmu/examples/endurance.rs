//! Endurance figures (issue 15): 10⁴ FMU lifecycles with the resident memory measured, 10⁶
//! simulated seconds of walking on a flat floor (falls, heel strikes against the limit cycle's
//! period, energy at every heel strike) and a 10⁵-trial learning run (Q-table finite, memory).
//! The tests run each shortened (fmu/tests/endurance.rs, biped_core::study::endurance).
//!
//! ```text
//! cargo run --release -p biped-fmu --example endurance [-- --cycles 10000 --seconds 1e6 --trials 100000 --check]
//! ```
//!
//! With `--check` it exits with status 1 when something was lost: resident memory grown by
//! 1 MiB or more after the warm-up (lifecycles) or from the first chunk of trials to the last,
//! a fall or a miscounted heel strike, energy drift beyond 10 rtol, a non-finite Q-table.

use biped_core::study::endurance::{learn, walk_flat};
use biped_core::SimConfig;
use biped_fmu_host::{fmi2_functions, instantiate_step_free, resident_kib, Fmi2Functions};
use std::time::Instant;

/// The FMU under test: biped-fmu's exported FMI 2.0 functions, linked in.
const BIPED: Fmi2Functions = fmi2_functions!(biped_fmu::fmi2::ffi, biped_fmu::guid);

fn arg(args: &[String], name: &str, default: f64) -> f64 {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let cycles = arg(&args, "--cycles", 1e4) as u64;
    let seconds = arg(&args, "--seconds", 1e6);
    let trials = arg(&args, "--trials", 1e5) as u32;
    let check = args.iter().any(|a| a == "--check");
    let mut lost: Vec<String> = Vec::new();
    let grew = |from: Option<u64>, to: Option<u64>, what: &str| match (from, to) {
        (Some(a), Some(b)) if b >= a + 1024 => Some(format!("{what}: VmRSS grew from {a} KiB to {b} KiB")),
        _ => None,
    };

    let t = Instant::now();
    let warm = (cycles / 10).max(1);
    for _ in 0..warm {
        instantiate_step_free(BIPED);
    }
    let before = resident_kib();
    for _ in warm..cycles {
        instantiate_step_free(BIPED);
    }
    let after = resident_kib();
    lost.extend(grew(before, after, "lifecycles"));
    let growth = after.zip(before).map_or_else(|| "n/a".into(), |(a, b)| format!("{} KiB", a as i64 - b as i64));
    println!(
        "lifecycles: {cycles} instantiate/initialise/5 steps/get state/free; VmRSS after {warm} warm-up {}, after all {}, growth {growth} ({:.1} s)",
        before.map_or_else(|| "n/a".into(), |k| format!("{k} KiB")),
        after.map_or_else(|| "n/a".into(), |k| format!("{k} KiB")),
        t.elapsed().as_secs_f64()
    );

    let t = Instant::now();
    let config = SimConfig::default();
    let w = walk_flat(&config, seconds).expect("walk");
    lost.extend(w.problems(config.options.rtol).into_iter().map(|p| format!("walk: {p}")));
    println!(
        "walk: {} s simulated on a flat floor (PD): {} falls; {} heel strikes, limit cycle predicts ⌊{} / {:.9} s⌋ = {}; \
         phase drift {:.3e} s; energy {:.6} J at a heel strike, change per step ≤ {:.3e} J, span {:.3e} J ({:.1} s)",
        w.seconds,
        w.falls,
        w.heel_strikes,
        w.seconds,
        w.period,
        w.expected_heel_strikes,
        w.phase_drift,
        w.energy,
        w.max_energy_change_per_step,
        w.energy_span,
        t.elapsed().as_secs_f64()
    );

    let t = Instant::now();
    let chunk = (trials / 10).max(1);
    let mut rss = Vec::new();
    let f = learn(&config, trials, 15, chunk, |_| rss.push(resident_kib())).expect("learning");
    lost.extend(grew(rss.first().copied().flatten(), rss.last().copied().flatten(), "learning"));
    if !f.q_finite {
        lost.push("learning: a Q-value is not finite".into());
    }
    let rss: Vec<String> = rss.iter().map(|k| k.map_or_else(|| "n/a".into(), |k| format!("{k} KiB"))).collect();
    println!(
        "learning: {} trials ({} steps, {} falls) over the paper's random step-downs; Q-table finite: {}, max |Q| {:.3}; \
         VmRSS every {chunk} trials: {} ({:.1} s)",
        f.trials,
        f.steps,
        f.falls,
        f.q_finite,
        f.q_max_abs,
        rss.join(", "),
        t.elapsed().as_secs_f64()
    );
    if check {
        if lost.is_empty() {
            println!("check: nothing was lost");
        } else {
            for l in &lost {
                eprintln!("check failed: {l}");
            }
            std::process::exit(1);
        }
    }
}
