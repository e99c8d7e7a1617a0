//! `biped bench`: how fast the simulator runs, on one thread and for the Fig. 4 map.

use crate::args::ParamArgs;
use crate::error::CliError;
use crate::grid_args::MapGridArgs;
use crate::output::{emit, Global};
use crate::table::TextTable;
use biped_core::study::analysis::{stability_map_gain, MapGain};
use biped_core::{ControllerMode, SimEvent, Simulation};
use clap::Args;
use serde::Serialize;
use std::time::Instant;

/// Flags of `biped bench`.
#[derive(Debug, Clone, Args)]
#[command(after_help = "\
Single-thread speed: the nominal PD gait (at the configured integrator tolerance, default rtol
1e-9) is simulated for --seconds via Simulation::advance in --interval steps, --reps times on
the calling thread; the real-time factor is simulated seconds per wall-clock second (best and
median of the repetitions), compared with --target. Map: the wall time of the Fig. 4 stability
map at the default resolution (40 x 40 x 3 φ_d), on all worker threads (--threads), computed
twice: by continuation from converged neighbours (what `stability-map` does) and from the fixed
guesses alone (the method before continuation), with the stable points each finds and the points
gained per panel. Build with --release for meaningful numbers.")]
pub struct BenchArgs {
    /// Parameters.
    #[command(flatten)]
    pub params: ParamArgs,
    /// Simulated time per repetition, s.
    #[arg(long, value_name = "S", default_value_t = 200.0, allow_negative_numbers = true)]
    pub seconds: f64,
    /// Interval of each Simulation::advance call, s.
    #[arg(long, value_name = "S", default_value_t = 0.01, allow_negative_numbers = true)]
    pub interval: f64,
    /// Repetitions of the single-thread run.
    #[arg(long, value_name = "N", default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub reps: u32,
    /// Target real-time factor.
    #[arg(long, value_name = "X", default_value_t = 20_000.0)]
    pub target: f64,
    /// Skip the stability-map timing.
    #[arg(long)]
    pub skip_map: bool,
    /// The map's kp × kd grid (default 40 x 40) and set-points.
    #[command(flatten)]
    pub map: MapGridArgs,
}

/// Single-thread simulation speed.
#[derive(Debug, Clone, Serialize)]
pub struct SingleThread {
    /// Simulated seconds per repetition.
    pub simulated_s: f64,
    /// Simulation::advance interval, s.
    pub interval_s: f64,
    /// Wall time of each repetition, s.
    pub wall_s: Vec<f64>,
    /// Real-time factor of the fastest repetition.
    pub best_rtf: f64,
    /// Real-time factor of the median repetition.
    pub median_rtf: f64,
    /// Right-hand-side evaluations per simulated second.
    pub rhs_per_simulated_s: f64,
    /// Heel strikes per repetition.
    pub heel_strikes: u64,
    /// Wall time per walking step (best repetition), µs.
    pub us_per_step: f64,
    /// Wall time of Simulation::new (limit-cycle solve), s.
    pub setup_s: f64,
}

/// Stability-map timing.
#[derive(Debug, Clone, Serialize)]
pub struct MapTiming {
    /// Grid points.
    pub points: usize,
    /// Wall time, s.
    pub wall_s: f64,
    /// Worker threads.
    pub threads: usize,
    /// Points per second.
    pub points_per_s: f64,
    /// Points with a stable gait.
    pub stable: usize,
    /// Wall time of the same map from the fixed guesses alone, s.
    pub fixed_guesses_wall_s: f64,
    /// Points with a stable gait in the fixed-guess map.
    pub fixed_guesses_stable: usize,
    /// Per panel: stable points of both maps, gained and lost by continuation.
    pub gain: Vec<MapGain>,
}

/// The JSON result of `biped bench`.
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    /// Single-thread speed.
    pub single_thread: SingleThread,
    /// Target real-time factor.
    pub target_rtf: f64,
    /// Whether the best real-time factor reaches the target.
    pub meets_target: bool,
    /// The map timing (null with --skip-map).
    pub map: Option<MapTiming>,
    /// Whether this binary was built with optimisations.
    pub optimised_build: bool,
}

/// Runs `biped bench`.
pub fn run(args: &BenchArgs, global: &Global) -> Result<(), CliError> {
    let resolved = args.params.resolve()?;
    let ok = |v: f64, lo: f64, hi: f64| v.is_finite() && v > lo && v <= hi;
    if !ok(args.seconds, 0.0, 1e6) || !ok(args.interval, 0.0, args.seconds) || !ok(args.target, 0.0, 1e12) {
        return Err(CliError::Usage(
            "invalid --seconds/--interval/--target: need 0 < interval <= seconds <= 1e6 and target > 0".into(),
        ));
    }
    let grid = args.map.grid.grid(super::stability_map::DEFAULT_STEPS)?;
    args.map.check_phi_d()?;
    let mut config = resolved.config.clone();
    config.mode = ControllerMode::Pd;
    let t0 = Instant::now();
    let base = Simulation::new(config).map_err(|e| CliError::Runtime(e.to_string()))?;
    let setup_s = t0.elapsed().as_secs_f64();

    let n = (args.seconds / args.interval).round().max(1.0) as usize;
    let simulated_s = n as f64 * args.interval;
    let mut walls = Vec::new();
    let (mut evals, mut strikes) = (0, 0);
    for _ in 0..args.reps {
        let mut sim = base.clone();
        let e0 = sim.walker().evaluations();
        let mut events = Vec::with_capacity(16);
        let mut count = 0_u64;
        let start = Instant::now();
        for _ in 0..n {
            events.clear();
            sim.advance_into(args.interval, &mut events).map_err(|e| CliError::Runtime(e.to_string()))?;
            for e in &events {
                match e {
                    SimEvent::HeelStrike { .. } => count += 1,
                    SimEvent::Fall(f) => {
                        return Err(CliError::Runtime(format!("the nominal gait fell at t = {:.3} s", f.time)));
                    }
                    SimEvent::TrialEnded(_) => {}
                }
            }
        }
        walls.push(start.elapsed().as_secs_f64());
        evals = sim.walker().evaluations() - e0;
        strikes = count;
    }
    let mut sorted = walls.clone();
    sorted.sort_by(f64::total_cmp);
    let best = sorted[0];
    let median = sorted[sorted.len() / 2];
    let single = SingleThread {
        simulated_s,
        interval_s: args.interval,
        wall_s: walls,
        best_rtf: simulated_s / best,
        median_rtf: simulated_s / median,
        rhs_per_simulated_s: evals as f64 / simulated_s,
        heel_strikes: strikes,
        us_per_step: 1e6 * best / strikes.max(1) as f64,
        setup_s,
    };

    let map = (!args.skip_map).then(|| {
        let c = &resolved.config;
        let time = |fixed: bool| {
            let start = Instant::now();
            let points = super::stability_map::compute(
                &c.walker,
                &c.options,
                &args.map.phi_d_list,
                &grid,
                global.hide_progress(),
                fixed,
            );
            (points, start.elapsed().as_secs_f64())
        };
        let (points, wall_s) = time(false);
        let (fixed, fixed_wall_s) = time(true);
        MapTiming {
            points: points.len(),
            wall_s,
            threads: rayon::current_num_threads(),
            points_per_s: points.len() as f64 / wall_s,
            stable: points.iter().filter(|p| p.stable).count(),
            fixed_guesses_wall_s: fixed_wall_s,
            fixed_guesses_stable: fixed.iter().filter(|p| p.stable).count(),
            gain: stability_map_gain(&fixed, &points),
        }
    });
    let report = BenchReport {
        meets_target: single.best_rtf >= args.target,
        target_rtf: args.target,
        single_thread: single,
        map,
        optimised_build: !cfg!(debug_assertions),
    };
    emit(global, &report, || human(&report))
}

fn human(r: &BenchReport) -> String {
    let s = &r.single_thread;
    let mut out = format!(
        "Single thread: nominal PD gait, {} s simulated in {} s intervals, {} repetitions{}\n",
        s.simulated_s,
        s.interval_s,
        s.wall_s.len(),
        if r.optimised_build { "" } else { " (DEBUG build: use --release)" }
    );
    let mut t = TextTable::plain().align_right(1);
    t.row([
        "real-time factor (best)".to_string(),
        format!("{:.0}x", s.best_rtf),
        format!("target {:.0}x: {}", r.target_rtf, if r.meets_target { "met" } else { "NOT met" }),
    ]);
    t.row(["real-time factor (median)".to_string(), format!("{:.0}x", s.median_rtf), String::new()]);
    t.row(["RHS evaluations per simulated s".to_string(), format!("{:.0}", s.rhs_per_simulated_s), String::new()]);
    t.row([
        "wall time per walking step".to_string(),
        format!("{:.1} µs", s.us_per_step),
        format!("{} steps", s.heel_strikes),
    ]);
    t.row(["limit-cycle setup".to_string(), format!("{:.1} ms", 1e3 * s.setup_s), String::new()]);
    if let Some(m) = &r.map {
        t.row([
            "Fig. 4 map wall time (continuation)".to_string(),
            format!("{:.2} s", m.wall_s),
            format!(
                "{} points on {} threads ({:.0} points/s), {} stable",
                m.points, m.threads, m.points_per_s, m.stable
            ),
        ]);
        t.row([
            "Fig. 4 map wall time (fixed guesses)".to_string(),
            format!("{:.2} s", m.fixed_guesses_wall_s),
            format!("{} stable", m.fixed_guesses_stable),
        ]);
        for g in &m.gain {
            t.row([
                format!("  φ_d = {} rad", g.phi_d),
                format!("+{}", g.gained),
                format!(
                    "stable {} → {} of {} (lost {})",
                    g.stable_fixed_guesses, g.stable_continuation, g.points, g.lost
                ),
            ]);
        }
    }
    out.push_str(&t.render(2));
    out
}
