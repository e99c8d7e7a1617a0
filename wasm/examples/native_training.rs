//! The native side of the web tests' cross-target determinism checks: trains a simulation as
//! the package's worker (`wasm/package/worker.js`) does, natively, and prints what the tests
//! compare with the wasm run, bit for bit.
//!
//! `cargo run -q -p biped-wasm --example native_training < request.json`, where the request is
//! the worker's `{ config?, trials, exploreTrials?, epsilon?, online? }` (ε for the first
//! `exploreTrials` trials, default 75 % of them, then 0; `online`: the simulation's own trials,
//! walking `config.floor` in learning mode). Prints one JSON object: `policy` (the policy JSON, a
//! Q-table or linear weights), `digest` (64-bit FNV-1a over the little-endian bits of the
//! policy's values, hex), `values` (their number) and `p_curve` (P of every trial).

#[cfg(not(target_arch = "wasm32"))]
fn main() -> Result<(), String> {
    use biped_core::control::agent::Agent;
    use biped_core::util::hash::Fnv1a;
    use std::io::Read;

    #[derive(serde::Deserialize)]
    #[serde(rename_all = "camelCase", deny_unknown_fields)]
    struct Request {
        #[serde(default)]
        config: Option<biped_core::SimConfig>,
        trials: u32,
        explore_trials: Option<u32>,
        epsilon: Option<f64>,
        #[serde(default)]
        #[allow(dead_code)]
        policy_interval: Option<f64>,
        #[serde(default)]
        online: bool,
    }

    let mut text = String::new();
    std::io::stdin().read_to_string(&mut text).map_err(|e| format!("cannot read the request: {e}"))?;
    let request: Request = serde_json::from_str(&text).map_err(|e| format!("bad request: {e}"))?;
    let mut config = request.config.unwrap_or_default();
    if request.online {
        config.mode = biped_core::ControllerMode::Learning;
        config.restart_after_fall = true;
    }
    let mut sim = biped_core::Simulation::new(config).map_err(|e| e.to_string())?;
    // The worker's schedule: ε while exploring, then 0, one trial at a time; online, the trials
    // the walk ends, in steps of 0.25 s (trials that end in one step are taken in turn).
    let explore = request.explore_trials.unwrap_or_else(|| (0.75 * f64::from(request.trials)).round() as u32);
    let epsilon = request.epsilon.unwrap_or(0.3);
    let mut ended = 0;
    for done in 0..request.trials {
        sim.set_epsilon(if done < explore { epsilon } else { 0.0 }).map_err(|e| e.to_string())?;
        if request.online {
            let mut t = 0.0;
            while ended == 0 {
                if t >= 600.0 {
                    return Err("no trial ended within 600 s of walking".into());
                }
                let before = sim.trials().len();
                sim.advance(0.25).map_err(|e| e.to_string())?;
                ended += sim.trials().len() - before;
                t += 0.25;
            }
            ended -= 1;
        } else {
            sim.train_trials(1).map_err(|e| e.to_string())?;
        }
    }
    let values = match sim.controller().agent() {
        Agent::Table(a) => a.q().values(),
        Agent::Linear(a) => a.weights().values(),
    };
    let mut hash = Fnv1a::new();
    for v in values {
        hash.f64(*v);
    }
    let p_curve: Vec<f64> = sim.trials().iter().map(|t| t.average_reward).collect();
    let out = serde_json::json!({
        "policy": sim.policy_json(),
        "digest": format!("{:016x}", hash.finish()),
        "values": values.len(),
        "p_curve": p_curve,
    });
    println!("{out}");
    Ok(())
}

/// Native only: the wasm side of the comparison is the package itself.
#[cfg(target_arch = "wasm32")]
fn main() {}
