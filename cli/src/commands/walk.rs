//! `biped walk`: simulate the PD-controlled walker for a while, optionally with one step-down.

use crate::args::{ParamArgs, Resolved};
use crate::csv::CsvTable;
use crate::error::CliError;
use crate::output::{emit, Global};
use crate::table::TextTable;
use biped_core::{ControllerMode, SimEvent, Simulation, SimulationError};
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;

/// Flags of `biped walk`.
#[derive(Debug, Clone, Args)]
#[command(after_help = "\
The walker starts on the nominal limit cycle just after a heel strike at t = 0 (the stable
period-1 gait of the gait finder, the same one `cycle` reports) and is driven by the PD
controller alone. With --step-down H the floor under the K-th landing foot (--at-step K)
is H lower, and stays lower. The run stops at --seconds or at the first failure (fall forward,
fall backward, or flight). --csv writes the state every --dt seconds.")]
pub struct WalkArgs {
    /// Parameters.
    #[command(flatten)]
    pub params: ParamArgs,
    /// Simulated time, s.
    #[arg(long, value_name = "S", default_value_t = 10.0, allow_negative_numbers = true)]
    pub seconds: f64,
    /// Height of a step-down of the floor, m (0: flat floor).
    #[arg(long, value_name = "M", default_value_t = 0.0, allow_negative_numbers = true)]
    pub step_down: f64,
    /// The heel strike (1, 2, ...) that lands on the lowered floor.
    #[arg(long, value_name = "K", default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub at_step: u32,
    /// Output interval of the trajectory (and of Simulation::advance), s.
    #[arg(long, value_name = "S", default_value_t = 0.01, allow_negative_numbers = true)]
    pub dt: f64,
    /// Write the trajectory as CSV to this file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
}

/// One heel strike of the walk.
#[derive(Debug, Clone, Serialize)]
pub struct StrikeRow {
    /// Heel strike number.
    pub step: u32,
    /// Time of the impact, s.
    pub time: f64,
    /// Stance rate just after the impact minus ω*_st, rad/s.
    pub omega_dv: f64,
    /// Distance from the previous footprint, m.
    pub step_length: f64,
    /// Duration of the step, s.
    pub step_duration: f64,
    /// How much lower the new stance floor is, m.
    pub drop: f64,
    /// Largest |T/N| during the step.
    pub friction_needed: f64,
    /// Deepest scuffing during the step, m.
    pub scuff_depth: f64,
}

/// A failure of the walk.
#[derive(Debug, Clone, Serialize)]
pub struct FailureRow {
    /// Time, s.
    pub time: f64,
    /// `fell_forward`, `fell_backward` or `flight`.
    pub kind: &'static str,
    /// What was detected.
    pub cause: &'static str,
    /// Heel strikes before the failure.
    pub after_steps: u32,
    /// Human description.
    pub description: String,
}

/// The step-down of the walk.
#[derive(Debug, Clone, Serialize)]
pub struct StepDownSpec {
    /// Height, m.
    pub height_m: f64,
    /// Heel strike landing on the lowered floor.
    pub at_step: u32,
}

/// The JSON result of `biped walk`.
#[derive(Debug, Clone, Serialize)]
pub struct WalkReport {
    /// Nominal ω*_st of the gait, rad/s.
    pub omega_st: f64,
    /// Simulated time, s.
    pub seconds: f64,
    /// The step-down, if any.
    pub step_down: Option<StepDownSpec>,
    /// The heel strikes.
    pub strikes: Vec<StrikeRow>,
    /// The failure, if the walker fell.
    pub failure: Option<FailureRow>,
    /// Distance walked by the hip, m.
    pub distance_m: f64,
    /// Right-hand-side evaluations of the integrator.
    pub rhs_evaluations: u64,
    /// The trajectory file, if written.
    pub csv: Option<String>,
    /// The parameters used.
    pub params: Resolved,
}

fn check(flag: &str, v: f64, ok: bool, rule: &str) -> Result<(), CliError> {
    if v.is_finite() && ok {
        Ok(())
    } else {
        Err(CliError::Usage(format!("invalid {flag} {v}: {rule}")))
    }
}

fn sim_error(e: SimulationError) -> CliError {
    match e {
        SimulationError::Param(p) => crate::args::param_error(&p),
        e => CliError::Runtime(e.to_string()),
    }
}

/// Runs `biped walk`.
pub fn run(args: &WalkArgs, global: &Global) -> Result<(), CliError> {
    let resolved = args.params.resolve()?;
    check("--seconds", args.seconds, args.seconds > 0.0 && args.seconds <= 1e6, "must be in (0, 1e6] s")?;
    check("--dt", args.dt, args.dt > 0.0 && args.dt <= 10.0, "must be in (0, 10] s")?;
    crate::args::check_flag("--step-down", biped_core::sim::spec::SCHEDULED_STEP_DOWN, args.step_down)?;
    let mut config = resolved.config.clone();
    config.mode = ControllerMode::Pd;
    config.restart_after_fall = false;
    let drop = args.step_down > 0.0;
    if drop {
        // The core schedules a trial's drop after `steps_before_drop` heel strikes.
        config.trial_drops = vec![args.step_down];
        config.trial.steps_before_drop = args.at_step - 1;
    }
    let mut sim = Simulation::new(config).map_err(sim_error)?;
    if drop && args.at_step == 1 {
        sim.schedule_step_down(args.step_down).map_err(|e| crate::args::param_error(&e))?;
    }
    let omega_st = sim.nominal().omega_st;
    let hip0 = sim.observe().hip[0];
    let mut table = args.csv.as_ref().map(|_| {
        CsvTable::new([
            "t",
            "q1",
            "q2",
            "q1d",
            "q2d",
            "hip_angle",
            "hip_rate",
            "hip_torque",
            "hip_x",
            "hip_y",
            "stance_foot_x",
            "stance_foot_y",
            "swing_foot_x",
            "swing_foot_y",
            "stance_leg",
            "steps",
            "energy",
        ])
    });
    let mut record = |sim: &Simulation| {
        if let Some(t) = table.as_mut() {
            let o = sim.observe();
            t.row([
                o.time.into(),
                o.q1.into(),
                o.q2.into(),
                o.q1d.into(),
                o.q2d.into(),
                o.hip_angle.into(),
                (o.q1d - o.q2d).into(),
                o.hip_torque.into(),
                o.hip[0].into(),
                o.hip[1].into(),
                o.stance_foot[0].into(),
                o.stance_foot[1].into(),
                o.swing_foot[0].into(),
                o.swing_foot[1].into(),
                u32::from(o.stance_leg).into(),
                o.steps.into(),
                o.energy.into(),
            ]);
        }
    };
    record(&sim);
    let mut strikes = Vec::new();
    let mut failure = None;
    let mut events = Vec::new();
    while sim.time() < args.seconds - 1e-12 && failure.is_none() {
        let dt = args.dt.min(args.seconds - sim.time());
        events.clear();
        sim.advance_into(dt, &mut events).map_err(|e| CliError::Runtime(format!("simulation failed: {e}")))?;
        for e in &events {
            match e {
                SimEvent::HeelStrike { strike, omega_dv, .. } => strikes.push(StrikeRow {
                    step: strike.step,
                    time: strike.time,
                    omega_dv: *omega_dv,
                    step_length: strike.step_length,
                    step_duration: strike.step_duration,
                    drop: strike.drop,
                    friction_needed: strike.friction_needed,
                    scuff_depth: strike.scuff_depth,
                }),
                SimEvent::Fall(f) => {
                    failure = Some(FailureRow {
                        time: f.time,
                        kind: f.kind.name(),
                        cause: f.cause.name(),
                        after_steps: strikes.len() as u32,
                        description: format!("{}: {}", f.kind.description(), f.cause.description()),
                    });
                }
                SimEvent::TrialEnded(_) => {}
            }
        }
        record(&sim);
    }
    let csv = match (&args.csv, &table) {
        (Some(path), Some(t)) => {
            t.write(path).map_err(|e| CliError::io("write", path, &e))?;
            Some(path.display().to_string())
        }
        _ => None,
    };
    let report = WalkReport {
        omega_st,
        seconds: sim.time(),
        step_down: drop.then_some(StepDownSpec { height_m: args.step_down, at_step: args.at_step }),
        strikes,
        failure,
        distance_m: sim.observe().hip[0] - hip0,
        rhs_evaluations: sim.walker().evaluations(),
        csv,
        params: resolved,
    };
    emit(global, &report, || human(&report))
}

fn human(r: &WalkReport) -> String {
    let mut out = format!("Walk of {:.3} s with the PD controller (ω*_st = {:.4} rad/s)", r.seconds, r.omega_st);
    if let Some(s) = &r.step_down {
        out.push_str(&format!(", step-down {:.1} mm at heel strike {}", 1e3 * s.height_m, s.at_step));
    }
    out.push('\n');
    let mut t = TextTable::with_header(["step", "t [s]", "ω_dv [rad/s]", "length [m]", "duration [s]", "drop [mm]"])
        .align_right(0)
        .align_right(1)
        .align_right(2)
        .align_right(3)
        .align_right(4)
        .align_right(5);
    for s in &r.strikes {
        t.row([
            s.step.to_string(),
            format!("{:.4}", s.time),
            format!("{:+.4}", s.omega_dv),
            format!("{:.4}", s.step_length),
            format!("{:.4}", s.step_duration),
            if s.drop.abs() > 1e-12 { format!("{:.1}", 1e3 * s.drop) } else { String::new() },
        ]);
    }
    out.push_str(&t.render(2));
    match &r.failure {
        Some(f) => out.push_str(&format!(
            "FAILED at t = {:.4} s after {} heel strikes: {}\n",
            f.time, f.after_steps, f.description
        )),
        None => out.push_str(&format!(
            "no failure: {} heel strikes, {:.3} m walked ({:.3} m/s)\n",
            r.strikes.len(),
            r.distance_m,
            r.distance_m / r.seconds.max(1e-12)
        )),
    }
    if let Some(f) = &r.csv {
        out.push_str(&format!("wrote {f}\n"));
    }
    out
}
