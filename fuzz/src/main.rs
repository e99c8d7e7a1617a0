//! `biped-fuzz`: replays the committed findings (`fuzz/regressions/<target>/`) and the seeds,
//! then runs the fuzz targets for a time budget each and prints their figures (executions,
//! refusals, acceptances, findings). Findings go to `fuzz/findings/<target>/`; the exit status
//! is 1 when a replayed input or a new one violates its property.

use biped_fuzz::{all_targets, fuzz, replay, Stats};
use clap::Parser;
use std::path::PathBuf;
use std::time::Duration;

#[derive(Parser)]
#[command(about = "Property fuzzing of biped-rl's entry points (see fuzz/src/lib.rs)")]
struct Args {
    /// Time budget per target, s.
    #[arg(long, default_value_t = 10.0)]
    seconds: f64,
    /// Stop a target after this many executions.
    #[arg(long, default_value_t = u64::MAX)]
    max_executions: u64,
    /// Only these targets (names as printed).
    #[arg(long)]
    target: Vec<String>,
    /// Seed of the mutations (the same seed and budget in executions give the same run).
    #[arg(long, default_value_t = 15)]
    seed: u64,
    /// Print the first refusal kinds of each target (what the corpus grows on).
    #[arg(long)]
    show_kinds: bool,
    /// Where findings are written.
    #[arg(long, default_value = "fuzz/findings")]
    findings: PathBuf,
    /// The committed findings, replayed before fuzzing.
    #[arg(long, default_value = "fuzz/regressions")]
    regressions: PathBuf,
}

fn fnv(bytes: &[u8]) -> u64 {
    biped_core::util::hash::fnv1a64(0xcbf2_9ce4_8422_2325, bytes)
}

fn main() {
    let args = Args::parse();
    if !(args.seconds.is_finite() && args.seconds > 0.0) {
        eprintln!("--seconds must be a positive number of seconds, got {}", args.seconds);
        std::process::exit(2);
    }
    let mut targets = all_targets();
    if !args.target.is_empty() {
        let known: Vec<&str> = targets.iter().map(|t| t.name()).collect();
        if let Some(bad) = args.target.iter().find(|t| !known.contains(&t.as_str())) {
            eprintln!("unknown --target {bad}; the targets are {}", known.join(", "));
            std::process::exit(2);
        }
        targets.retain(|t| args.target.iter().any(|n| n == t.name()));
    }
    let mut replayed = 0;
    for t in &mut targets {
        let dir = args.regressions.join(t.name());
        match replay(t.as_mut(), &dir) {
            Ok(n) => replayed += n,
            Err(m) => {
                eprintln!("regression: {m}");
                std::process::exit(1);
            }
        }
    }
    println!("replayed {replayed} seeds and committed findings: every property holds");
    println!(
        "{:<12} {:>12} {:>10} {:>10} {:>10} {:>8} {:>7} {:>9}",
        "target", "executions", "exec/s", "refused", "accepted", "kinds", "corpus", "findings"
    );
    let mut total_findings = 0;
    for t in &mut targets {
        let s: Stats = fuzz(t.as_mut(), Duration::from_secs_f64(args.seconds), args.max_executions, args.seed);
        println!(
            "{:<12} {:>12} {:>10.0} {:>10} {:>10} {:>8} {:>7} {:>9}",
            t.name(),
            s.executions,
            s.executions as f64 / s.seconds.max(1e-9),
            s.refused,
            s.accepted,
            s.refusal_kinds,
            s.corpus,
            s.findings.len()
        );
        if args.show_kinds {
            for k in &s.kinds_sample {
                println!("  kind: {k}");
            }
        }
        for f in &s.findings {
            let dir = args.findings.join(t.name());
            let path = dir.join(format!("{:016x}.bin", fnv(&f.input)));
            let saved = std::fs::create_dir_all(&dir).and_then(|()| std::fs::write(&path, &f.input));
            let place = match saved {
                Ok(()) => path.display().to_string(),
                Err(e) => format!("not saved: {e}"),
            };
            println!("  finding ({place}): {}", f.message);
        }
        total_findings += s.findings.len();
    }
    if total_findings > 0 {
        std::process::exit(1);
    }
}
