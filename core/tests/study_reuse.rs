//! What `biped reproduce` shares instead of computing twice gives the same bits as computing it:
//! runs of a learning experiment taken from one with another count, checks walked once per
//! greedy policy, the two Fig. 4 maps from one set of fixed-guess solves, judged promises, and
//! remembered gaits.

use biped_core::control::sarsa::QTable;
use biped_core::sim::simulation::{nominal_cycle, SimConfig};
use biped_core::study::analysis::{grid, stability_map, stability_maps, MapGrid, MapMethod};
use biped_core::study::experiments::{
    check_policy, feedback_rule_policy, per_greedy_policy, run_scenario, GreedyKey, LearningExperiment, Scenario,
};
use biped_core::study::{experiment, judge, keeps_promises, promises_of, shipped_variant};
use std::sync::atomic::{AtomicUsize, Ordering};

fn small(experiments: u32, seed: u64) -> LearningExperiment {
    LearningExperiment {
        experiments,
        trials: 6,
        explore_trials: 4,
        ..LearningExperiment::random_steps(SimConfig::default(), seed)
    }
}

#[test]
fn runs_taken_from_an_experiment_with_another_count_are_the_same_bits() {
    let (two, three) = (small(2, 7), small(3, 7));
    let known = two.run().unwrap();
    let direct = three.run().unwrap();
    assert_eq!(three.run_reusing(Some((&two, &known))).unwrap(), direct);
    // Fewer experiments than known: the first ones only.
    assert_eq!(two.run_reusing(Some((&three, &direct))).unwrap(), known);
    // Another seed is another experiment: nothing is taken from it.
    let other = small(2, 8);
    let other_curve = other.run().unwrap();
    assert_ne!(other_curve.runs[0], known.runs[0]);
    assert_eq!(three.run_reusing(Some((&other, &other_curve))).unwrap(), direct);
}

/// `q` with every value doubled: the same ties, the same zero rows, other values.
fn doubled(q: &QTable) -> QTable {
    QTable::from_values(q.n_states(), q.n_actions(), q.values().iter().map(|v| 2.0 * v).collect()).unwrap()
}

#[test]
fn tables_with_the_same_greedy_key_walk_the_same_and_are_walked_once() {
    let config = SimConfig::default();
    let trained = small(1, 3).run().unwrap().runs[0].q.clone();
    let twice = doubled(&trained);
    assert_ne!(trained, twice);
    assert_eq!(GreedyKey::of(&trained), GreedyKey::of(&twice));
    let rule = feedback_rule_policy(&config, 1.25);
    assert_ne!(GreedyKey::of(&rule), GreedyKey::of(&trained));
    let heights = [0.004, 0.016, 0.036];
    for (a, b) in [(&trained, &twice), (&rule, &doubled(&rule))] {
        assert_eq!(
            check_policy(&config, Some(a), &heights).unwrap(),
            check_policy(&config, Some(b), &heights).unwrap()
        );
        let sc = Scenario::default();
        assert_eq!(run_scenario(&config, Some(a), &sc).unwrap(), run_scenario(&config, Some(b), &sc).unwrap());
    }
    // Walked once per key, results in the order of the items; no table: walked each.
    let calls = AtomicUsize::new(0);
    let items = [Some(trained.clone()), Some(rule.clone()), Some(twice.clone()), None, None];
    let out = per_greedy_policy(
        &items,
        |i| i.as_ref(),
        |i| {
            calls.fetch_add(1, Ordering::Relaxed);
            i.as_ref().map(|q| q.values()[0])
        },
    );
    assert_eq!(calls.load(Ordering::Relaxed), 4);
    assert_eq!(out, vec![Some(trained.values()[0]), Some(rule.values()[0]), Some(trained.values()[0]), None, None]);
}

#[test]
fn judged_promises_are_the_promises_each_policy_keeps() {
    let v = shipped_variant();
    let exp = LearningExperiment { trials: 8, explore_trials: 6, ..experiment(&v, 3, 150, 1) };
    let curve = exp.run().unwrap();
    let (result, promises) = judge(&v.name, &v.description, &exp, &curve).unwrap();
    let direct: Vec<(bool, bool)> = curve.runs.iter().map(|r| keeps_promises(&v.config, &r.q).unwrap()).collect();
    assert_eq!(promises, direct);
    assert_eq!(result.all_heights_to_40, direct.iter().filter(|p| p.0).count() as u32);
    assert_eq!(result.scenario_passes, direct.iter().filter(|p| p.1).count() as u32);
    // Known promises are taken only for the same configuration and the same tables.
    assert_eq!(promises_of(&v.config, &curve.runs, None).unwrap(), direct);
    let fake: Vec<(bool, bool)> = direct.iter().map(|(a, b)| (!a, !b)).collect();
    let taken = promises_of(&v.config, &curve.runs, Some((&v.config, &curve.runs, &fake))).unwrap();
    assert_eq!(taken, fake, "known promises are not walked again");
    let other = SimConfig::default();
    let ignored = promises_of(&v.config, &curve.runs, Some((&other, &curve.runs, &fake))).unwrap();
    assert_eq!(ignored, direct, "promises known on another configuration are not taken");
}

#[test]
fn both_maps_at_once_equal_each_map_alone() {
    let config = SimConfig::default();
    let (phi_ds, kps, kds) = (vec![0.3, 1.0], grid(0.5, 20.0, 4), grid(0.05, 2.0, 4));
    let (w, o) = (&config.walker, &config.options);
    let grid = MapGrid { walker: w, options: o, phi_ds: &phi_ds, kps: &kps, kds: &kds };
    let (continued, fixed) = stability_maps(grid);
    let bits = |m: &[biped_core::study::analysis::StabilityPoint]| {
        m.iter().map(|p| (p.stable, p.max_floquet.to_bits(), p.speed.to_bits())).collect::<Vec<_>>()
    };
    let alone = stability_map(w, o, &phi_ds, &kps, &kds, MapMethod::Continuation, &|| {});
    assert_eq!(bits(&continued), bits(&alone));
    let alone = stability_map(w, o, &phi_ds, &kps, &kds, MapMethod::FixedGuesses, &|| {});
    assert_eq!(bits(&fixed), bits(&alone));
    assert!(fixed.iter().any(|p| p.stable) && fixed.iter().any(|p| !p.stable), "a map with both kinds of points");
}

#[test]
fn a_remembered_gait_is_the_gait_found() {
    let a = nominal_cycle(&SimConfig::default()).unwrap();
    let b = nominal_cycle(&SimConfig::default()).unwrap();
    assert_eq!(a, b);
    let mut other = SimConfig::default();
    other.pd.kp += 0.1;
    assert_ne!(nominal_cycle(&other).unwrap(), a, "other gains, another gait");
}
