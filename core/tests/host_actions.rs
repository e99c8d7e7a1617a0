//! A host-side controller (the FMU's `step_action`, the Gymnasium environment) stepping the
//! running simulation one walking step at a time is scored by the core exactly as the core's own
//! greedy controller in an offline trial.

use biped_core::control::sarsa::QTable;
use biped_core::control::trial::TrialEnd;
use biped_core::sim::simulation::{ControllerMode, SimConfig, SimEvent, Simulation};
use biped_core::study::experiments::{feedback_rule_policy, policy_trial};

/// Step records of one trial run by a host through `advance_to_next_step`/`set_step_action`:
/// (reward, ω_dv, time) per step and the end, with the host choosing `policy(ω_dv)` rad.
fn host_trial(drop: f64, policy: impl Fn(f64) -> f64) -> (Vec<(f64, f64, f64)>, TrialEnd) {
    let config = SimConfig {
        mode: ControllerMode::External,
        end_trials: true,
        restart_after_fall: true,
        trial_drops: vec![drop],
        ..SimConfig::default()
    };
    let mut sim = Simulation::new(config).unwrap();
    let mut out = Vec::new();
    let mut events = Vec::new();
    let mut omega = 0.0;
    for _ in 0..300 {
        assert!(sim.at_heel_strike());
        // The core's own controller never acts at the start of a trial (no heel strike yet).
        let phi = if out.is_empty() { 0.0 } else { policy(omega) };
        sim.set_step_action(phi).unwrap();
        events.clear();
        assert!(sim.advance_to_next_step(10.0, &mut events).unwrap(), "every call ends at a step");
        let o = sim.observe();
        let time = events
            .iter()
            .find_map(|e| match e {
                SimEvent::HeelStrike { strike, .. } => Some(strike.time),
                SimEvent::Fall(f) => Some(f.time),
                SimEvent::TrialEnded(_) => None,
            })
            .unwrap();
        omega = o.omega_dv;
        out.push((o.last_reward, o.omega_dv, time));
        if let Some(SimEvent::TrialEnded(s)) = events.iter().find(|e| matches!(e, SimEvent::TrialEnded(_))) {
            assert_eq!(o.trials, 2, "the core started the next trial");
            return (out, s.end());
        }
    }
    panic!("the trial did not end");
}

fn greedy<'a>(q: &'a QTable, config: &SimConfig) -> impl Fn(f64) -> f64 + 'a {
    let p = config.learning;
    move |omega| {
        if omega <= p.trigger {
            return 0.0;
        }
        let s = p.state_of(omega);
        p.action_value(q.greedy(s).unwrap()[0])
    }
}

#[test]
fn host_actions_reproduce_the_cores_trials_bit_for_bit() {
    let config = SimConfig::default();
    let q = feedback_rule_policy(&config, 1.25);
    for (drop, policy) in [(0.036, None), (0.012, None), (0.036, Some(&q)), (0.040, Some(&q))] {
        let (summary, records) = policy_trial(&config, policy, drop).unwrap();
        let (host, end) = match policy {
            Some(q) => host_trial(drop, greedy(q, &config)),
            None => host_trial(drop, |_| 0.0),
        };
        assert_eq!(end, summary.end(), "{drop} m, policy {}", policy.is_some());
        assert_eq!(host.len(), records.len());
        for (k, ((r, w, t), rec)) in host.iter().zip(&records).enumerate() {
            assert_eq!(r.to_bits(), rec.reward.to_bits(), "reward of step {k} at {drop} m");
            assert_eq!(t.to_bits(), rec.time.to_bits(), "time of step {k} at {drop} m");
            if !rec.omega_dv.is_nan() {
                assert_eq!(w.to_bits(), rec.omega_dv.to_bits(), "omega_dv of step {k}");
            }
        }
    }
    // PD alone falls at 36 mm, the feedback rule walks it back to the cycle.
    assert_eq!(policy_trial(&config, None, 0.036).unwrap().0.end(), TrialEnd::Fell);
    assert_eq!(policy_trial(&config, Some(&q), 0.036).unwrap().0.end(), TrialEnd::Converged);
}

#[test]
fn step_actions_are_checked() {
    let mut sim = Simulation::new(SimConfig { mode: ControllerMode::External, ..SimConfig::default() }).unwrap();
    assert_eq!(sim.set_step_action(f64::NAN).unwrap_err().name, "step_action");
    assert_eq!(sim.set_step_action(3.5).unwrap_err().name, "step_action");
    sim.advance(0.05).unwrap();
    assert!(!sim.at_heel_strike());
    let e = sim.set_step_action(1.0).unwrap_err();
    assert!(e.rule.contains("heel strike"), "{}", e.rule);
    let mut pd = Simulation::new(SimConfig::default()).unwrap();
    assert!(pd.set_step_action(1.0).unwrap_err().rule.contains("external"));
}
