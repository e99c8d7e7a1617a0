//! Tests of the learning experiments and the running simulation's snapshot.

use biped_core::sim::simulation::{ControllerMode, SimConfig, SimEvent, Simulation};
use biped_core::study::experiments::{check_policy, feedback_rule_policy, LearningExperiment};

fn small_fixed(seed: u64) -> LearningExperiment {
    LearningExperiment {
        experiments: 3,
        trials: 6,
        explore_trials: 4,
        ..LearningExperiment::fixed_step(SimConfig::default(), seed)
    }
}

fn bits(curve: &biped_core::study::experiments::LearningCurve) -> Vec<u64> {
    let mut out: Vec<u64> = curve.mean.iter().map(|x| x.to_bits()).collect();
    for r in &curve.runs {
        out.extend(r.q.values().iter().map(|x| x.to_bits()));
    }
    out
}

#[test]
fn same_seed_gives_an_identical_experiment_and_another_seed_does_not() {
    let a = small_fixed(7).run().unwrap();
    let b = small_fixed(7).run().unwrap();
    assert_eq!(bits(&a), bits(&b));
    let c = small_fixed(8).run().unwrap();
    assert_ne!(bits(&a), bits(&c));
}

#[test]
fn one_thread_and_two_threads_give_identical_results() {
    let run = |threads| {
        rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(|| small_fixed(3).run().unwrap())
    };
    assert_eq!(bits(&run(1)), bits(&run(2)));
}

#[test]
fn pd_alone_scores_the_same_every_trial_and_falls_at_36_mm() {
    let curve = small_fixed(1).baseline().run().unwrap();
    assert!(curve.fell_fraction.iter().all(|f| *f == 1.0));
    assert!(curve.mean.windows(2).all(|w| w[0] == w[1]));
    assert!(curve.mean[0] < -15.0, "{}", curve.mean[0]);
}

#[test]
fn the_hand_feedback_rule_rescues_every_paper_height() {
    let config = SimConfig::default();
    let q = feedback_rule_policy(&config, 1.25);
    let check = check_policy(&config, Some(&q), &biped_core::study::analysis::PAPER_HEIGHTS).unwrap();
    assert!(check.survived.iter().all(|s| *s), "{check:?}");
    let pd = check_policy(&config, None, &biped_core::study::analysis::PAPER_HEIGHTS).unwrap();
    assert!(pd.survived[0] && pd.survived[1..].iter().all(|s| !s), "{pd:?}");
}

fn digest(sim: &mut Simulation, seconds: f64, dt: f64) -> Vec<u64> {
    let mut out = Vec::new();
    let mut n = 0;
    while f64::from(n) * dt < seconds {
        sim.advance(dt).unwrap();
        let o = sim.observe();
        out.extend([o.time, o.q1, o.q2, o.q1d, o.q2d, o.hip[0]].map(f64::to_bits));
        n += 1;
    }
    out
}

fn learning_config() -> SimConfig {
    SimConfig {
        mode: ControllerMode::Learning,
        restart_after_fall: true,
        trial_drops: vec![0.036, 0.02],
        seed: 11,
        ..SimConfig::default()
    }
}

#[test]
fn snapshot_restore_continues_bit_identically() {
    let mut a = Simulation::new(learning_config()).unwrap();
    digest(&mut a, 7.3, 0.01);
    let bytes = a.snapshot();
    let mut b = Simulation::restore(&bytes).unwrap();
    assert_eq!(digest(&mut a, 12.0, 0.01), digest(&mut b, 12.0, 0.01));
    assert_eq!(a.policy_json(), b.policy_json());
    assert_eq!(a.trials(), b.trials());
    assert!(!a.trials().is_empty());
}

#[test]
fn garbage_and_truncated_snapshots_are_rejected() {
    let a = Simulation::new(learning_config()).unwrap();
    let bytes = a.snapshot();
    assert!(Simulation::restore(b"not json").is_err());
    assert!(Simulation::restore(&bytes[..bytes.len() / 2]).is_err());
    let other = String::from_utf8(bytes.clone()).unwrap().replace("biped-rl/simulation", "something/else");
    assert!(Simulation::restore(other.as_bytes()).is_err());
    let newer = String::from_utf8(bytes).unwrap().replacen(
        &format!("\"version\":{}", biped_core::sim::simulation::SNAPSHOT_VERSION),
        "\"version\":99",
        1,
    );
    assert!(Simulation::restore(newer.as_bytes()).is_err());
}

#[test]
fn the_trajectory_does_not_depend_on_the_communication_step() {
    let mut a = Simulation::new(SimConfig::default()).unwrap();
    let mut b = Simulation::new(SimConfig::default()).unwrap();
    a.advance(5.0).unwrap();
    for _ in 0..500 {
        b.advance(0.01).unwrap();
    }
    let (x, y) = (a.observe(), b.observe());
    assert!((x.q1 - y.q1).abs() < 1e-12 && (x.q2d - y.q2d).abs() < 1e-12, "{x:?} {y:?}");
}

#[test]
fn learning_online_restarts_trials_and_records_them() {
    let mut config = learning_config();
    config.trial.max_steps = 25;
    let mut sim = Simulation::new(config).unwrap();
    let mut trial_ends = 0;
    for _ in 0..60 {
        for e in sim.advance(1.0).unwrap() {
            if let SimEvent::TrialEnded(_) = e {
                trial_ends += 1;
            }
        }
    }
    assert!(trial_ends >= 5, "{trial_ends}");
    assert_eq!(sim.trials().len(), trial_ends);
    assert_eq!(sim.observe().trials as usize, trial_ends + 1);
}

#[test]
fn a_fall_is_an_event_and_the_walker_stays_down() {
    let mut sim = Simulation::new(SimConfig::default()).unwrap();
    sim.advance(1.0).unwrap();
    sim.schedule_step_down(0.036).unwrap();
    let events = sim.advance(3.0).unwrap();
    assert!(events.iter().any(|e| matches!(e, SimEvent::Fall(_))));
    let o = sim.observe();
    assert!(o.fallen && (o.time - 4.0).abs() < 1e-9);
    assert!(sim.schedule_step_down(f64::NAN).is_err());
    assert!(sim.advance(f64::INFINITY).is_err());
}

#[test]
fn a_fallen_walker_and_a_chained_trial_snapshot_and_restore() {
    // A fall leaves a failure record (ω_dv NaN) in the trial: it must survive JSON.
    let mut sim = Simulation::new(SimConfig::default()).unwrap();
    sim.schedule_step_down(0.036).unwrap();
    sim.advance(4.0).unwrap();
    assert!(sim.observe().fallen);
    let restored = Simulation::restore(&sim.snapshot()).expect("a fallen walker restores");
    assert_eq!(restored.observe(), sim.observe());
    // Mid-way through chained drops, learning online, continuing where trials leave off.
    let mut config = learning_config();
    config.trial.drops_per_trial = 3;
    config.trial.start = biped_core::control::trial::TrialStart::WhereLeft;
    let mut a = Simulation::new(config).unwrap();
    digest(&mut a, 9.7, 0.01);
    let mut b = Simulation::restore(&a.snapshot()).unwrap();
    assert_eq!(digest(&mut a, 15.0, 0.01), digest(&mut b, 15.0, 0.01));
    assert_eq!(a.trials(), b.trials());
}

#[test]
fn chained_drops_land_a_gap_apart_and_trials_go_on_where_they_left_off() {
    let mut config =
        SimConfig { mode: ControllerMode::Learning, trial_drops: vec![0.004], seed: 3, ..SimConfig::default() };
    // No exploration and lowest-index ties: the agent picks φ_act = 0 and PD alone absorbs 4 mm.
    config.learning.sarsa.epsilon = 0.0;
    config.learning.sarsa.tie_break = biped_core::control::sarsa::TieBreak::LowestIndex;
    config.trial.drops_per_trial = 3;
    config.trial.drop_gap_min = 1.0;
    config.trial.drop_gap_max = 1.0;
    config.trial.start = biped_core::control::trial::TrialStart::WhereLeft;
    let mut sim = Simulation::new(config).unwrap();
    let mut landings = Vec::new();
    let mut ended = None;
    while ended.is_none() && sim.time() < 30.0 {
        for e in sim.advance(0.05).unwrap() {
            match e {
                SimEvent::HeelStrike { strike, .. } if strike.drop > 0.0 => landings.push(strike.time),
                SimEvent::TrialEnded(t) => ended = Some((t, sim.time())),
                _ => {}
            }
        }
    }
    let (trial, _) = ended.expect("a 4 mm drop is absorbed: the trial converges");
    assert!(trial.converged && !trial.fell(), "{trial:?}");
    assert_eq!(landings.len(), 3, "{landings:?}");
    // The second and third drops are scheduled at the first heel strike ≥ 1 s after the
    // previous landing, and land one step (≈ 0.42 s) later.
    for w in landings.windows(2) {
        let gap = w[1] - w[0];
        assert!((1.0..1.0 + 2.0 * 0.45).contains(&gap), "gap {gap} s in {landings:?}");
    }
    // The next trial starts where the walker is: no jump back to t = 0's state, time goes on.
    let o = sim.observe();
    assert_eq!(o.trials, 2);
    assert!(o.hip[0] > 3.0, "the walker kept its place: hip x = {}", o.hip[0]);
}
