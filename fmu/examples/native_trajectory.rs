//! The native core's outputs at the communication points of a fixed-step co-simulation master,
//! as JSON, to compare bit for bit with the FMU driven by fmpy.
//!
//! ```text
//! cargo run --release -p biped-fmu --example native_trajectory -- \
//!     [--stop 20] [--h 0.001] [--mode 0..3] [--policy Q_TABLE.json] \
//!     [--step-down POSITION HEIGHT]... [--input-drop TIME HEIGHT] [--out FILE] \
//!     [--linear] [--seed N] [--trial-step-down HEIGHT] [--restart-after-fall] \
//!     [--steps-before-drop N] [--explore-trials N] [--max-steps N] \
//!     [--floor PROFILE.json] [--input-floor-step TIME RISE] [--contact-rule CODE] \
//!     [--input-push-off TIME IMPULSE]... [--paper]
//! ```
//!
//! The master is the one fmpy implements: communication points t_n = n·h, each step from t_n
//! over t_{n+1} − t_n. `--step-down` adds a terrain edge (the FMU's `step_down_k_*` parameters);
//! `--input-drop` schedules a step-down at the first communication point ≥ TIME (the FMU's
//! `step_down_height` input changing at that time). `--linear` makes the agent the linear
//! Sarsa(λ) one (the FMU's `agent_kind` 1), `--seed` and `--trial-step-down` are the FMU's `seed`
//! and `trial_step_down`, and the last four the FMU's parameters of those names. `--floor` is the
//! FMU's `floor_profile` (a `biped-rl/floor` file), `--input-floor-step` the `floor_step` input
//! changing at TIME (as `--input-drop`), `--contact-rule` the `contact_rule` code.
//! `--input-push-off` is the `push_off` input (N·s) changing at TIME (0: from the start; the FMU
//! passes it to the core at the next step, as here; repeatable). `--paper` starts from the paper's
//! walker (`SimConfig::default()`, the FMU's `resources/paper_start_values.json`) instead of the
//! FMU's start values. The output is
//! `{"time": [...], "q1": [...], ...}` with one value per communication point (t_0 included).
//! The mapping from the core's `Observation` to the output names is written out here on purpose
//! (not taken from the FMU's variable table), so the comparison also checks that table.

use biped_core::control::agent::AgentKind;
use biped_core::physics::params::ContactRule;
use biped_core::physics::terrain::{StepDown, Terrain};
use biped_core::sim::simulation::ControllerMode;
use biped_core::{Observation, SimConfig, Simulation};
use std::collections::BTreeMap;

fn columns(o: &Observation) -> [(&'static str, f64); 29] {
    [
        ("q1", o.q1),
        ("q2", o.q2),
        ("q1d", o.q1d),
        ("q2d", o.q2d),
        ("hip_angle", o.hip_angle),
        ("hip_torque", o.hip_torque),
        ("hip_x", o.hip[0]),
        ("hip_y", o.hip[1]),
        ("stance_foot_x", o.stance_foot[0]),
        ("stance_foot_y", o.stance_foot[1]),
        ("swing_foot_x", o.swing_foot[0]),
        ("swing_foot_y", o.swing_foot[1]),
        ("step_count", f64::from(o.steps)),
        ("trial_count", f64::from(o.trials)),
        ("fallen", if o.fallen { 1.0 } else { 0.0 }),
        ("omega_dv", o.omega_dv),
        ("phi_act", o.phi_act),
        ("last_reward", o.last_reward),
        ("trial_average_reward", o.last_trial_average_reward),
        ("energy", o.energy),
        ("stance_leg", f64::from(o.stance_leg)),
        ("trial_end", f64::from(o.last_trial_end)),
        ("last_heel_strike_time", o.last_heel_strike_time),
        ("heel_strike_count", o.heel_strikes as f64),
        ("trial_steps_done", f64::from(o.last_trial_steps)),
        ("failure_kind", f64::from(o.failure_kind)),
        ("failure_cause", f64::from(o.failure_cause)),
        ("floor_height", o.floor_height),
        ("floor_slope", o.floor_slope),
    ]
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let num = |i: usize| -> Result<f64, String> {
        args.get(i).ok_or("missing value")?.parse::<f64>().map_err(|e| format!("{}: {e}", args[i - 1]))
    };
    let (mut stop, mut h, mut mode, mut policy, mut out) = (20.0, 0.001, 0i64, None, None);
    let mut terrain = Vec::new();
    let mut input_drop: Option<(f64, f64)> = None;
    let mut input_rise: Option<(f64, f64)> = None;
    let mut input_push: Vec<(f64, f64)> = Vec::new();
    let (mut floor, mut contact) = (Vec::new(), None);
    let (mut linear, mut seed, mut trial_drop, mut restart) = (false, None, 0.0, false);
    let mut paper = false;
    let (mut before_drop, mut explore, mut max_steps) = (None, None, None);
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "--stop" => stop = num(i + 1)?,
            "--h" => h = num(i + 1)?,
            "--mode" => mode = num(i + 1)? as i64,
            "--policy" => policy = args.get(i + 1).cloned(),
            "--out" => out = args.get(i + 1).cloned(),
            "--step-down" => {
                terrain.push(StepDown { position: num(i + 1)?, height: num(i + 2)? });
                i += 1;
            }
            "--linear" => {
                linear = true;
                i += 1;
                continue;
            }
            "--paper" => {
                paper = true;
                i += 1;
                continue;
            }
            "--restart-after-fall" => {
                restart = true;
                i += 1;
                continue;
            }
            "--steps-before-drop" => before_drop = Some(num(i + 1)? as u32),
            "--explore-trials" => explore = Some(num(i + 1)? as u32),
            "--max-steps" => max_steps = Some(num(i + 1)? as u32),
            "--seed" => seed = Some(num(i + 1)? as u64),
            "--trial-step-down" => trial_drop = num(i + 1)?,
            "--input-drop" => {
                input_drop = Some((num(i + 1)?, num(i + 2)?));
                i += 1;
            }
            "--input-floor-step" => {
                input_rise = Some((num(i + 1)?, num(i + 2)?));
                i += 1;
            }
            "--input-push-off" => {
                input_push.push((num(i + 1)?, num(i + 2)?));
                i += 1;
            }
            "--floor" => {
                let p = args.get(i + 1).ok_or("--floor: missing file")?;
                let text = std::fs::read_to_string(p).map_err(|e| format!("{p}: {e}"))?;
                floor = Terrain::from_json(&text).map_err(|e| format!("{p}: {e}"))?.segments().to_vec();
            }
            "--contact-rule" => {
                contact = Some(ContactRule::from_code(num(i + 1)? as i64).ok_or("--contact-rule: an unknown code")?)
            }
            other => return Err(format!("unknown argument `{other}`")),
        }
        i += 2;
    }
    let mode = ControllerMode::from_code(mode).ok_or("mode must be 0..3")?;
    // The FMU starts as the recommended variant of the learning study (its start values).
    let base = if paper { SimConfig::default() } else { biped_core::sim::presets::recommended_config() };
    let mut config = SimConfig { mode, terrain, floor, ..base };
    config.options.contact_rule = contact.unwrap_or(config.options.contact_rule);
    if linear {
        config.learning.agent_kind = AgentKind::Linear;
    }
    if let Some(seed) = seed {
        config.seed = seed;
    }
    if trial_drop > 0.0 {
        config.trial_drops = vec![trial_drop];
    }
    config.restart_after_fall |= restart;
    config.trial.steps_before_drop = before_drop.unwrap_or(config.trial.steps_before_drop);
    config.trial.explore_trials = explore.unwrap_or(config.trial.explore_trials);
    config.trial.max_steps = max_steps.unwrap_or(config.trial.max_steps);
    let mut sim = Simulation::new(config).map_err(|e| e.to_string())?;
    if let Some(p) = policy {
        let text = std::fs::read_to_string(&p).map_err(|e| format!("{p}: {e}"))?;
        sim.load_policy_json(&text).map_err(|e| e.to_string())?;
    }
    sim.set_external_offset(0.0).map_err(|e| e.to_string())?;

    let mut cols: BTreeMap<&'static str, Vec<f64>> = BTreeMap::new();
    let mut record = |t: f64, sim: &Simulation| {
        cols.entry("time").or_default().push(t);
        for (name, v) in columns(&sim.observe()) {
            cols.entry(name).or_default().push(v);
        }
    };
    let n_steps = (stop / h).round() as u64;
    let mut t = 0.0;
    record(t, &sim);
    let (mut dropped, mut risen) = (false, false);
    input_push.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut pushes = input_push.into_iter().peekable();
    for n in 0..n_steps {
        if let Some((at, height)) = input_drop {
            if !dropped && t >= at * (1.0 - 1e-12) {
                sim.schedule_step_down(height).map_err(|e| e.to_string())?;
                dropped = true;
            }
        }
        if let Some((at, rise)) = input_rise {
            if !risen && t >= at * (1.0 - 1e-12) {
                sim.schedule_floor_step(rise).map_err(|e| e.to_string())?;
                risen = true;
            }
        }
        // Each push-off is passed at the first communication point at or after its time.
        while let Some(&(at, impulse)) = pushes.peek() {
            if t < at * (1.0 - 1e-12) {
                break;
            }
            sim.set_push_off(impulse).map_err(|e| e.to_string())?;
            pushes.next();
        }
        let next = (n + 1) as f64 * h;
        sim.advance(next - t).map_err(|e| e.to_string())?;
        t = next;
        record(t, &sim);
    }
    let json = serde_json::to_string(&cols).map_err(|e| e.to_string())?;
    match out {
        Some(path) => std::fs::write(&path, json).map_err(|e| format!("{path}: {e}"))?,
        None => println!("{json}"),
    }
    Ok(())
}
