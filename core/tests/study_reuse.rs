//! What `biped reproduce` shares instead of computing twice gives the same bits as computing it:
//! runs of a learning experiment taken from one with another count, checks walked only as far as
//! their reader needs, the two Fig. 4 maps from one set of fixed-guess solves, judged promises, and
//! remembered gaits.

use biped_core::sim::simulation::{nominal_cycle, SimConfig};
use biped_core::study::analysis::{grid, stability_map, stability_maps, MapGrid, MapMethod};
use biped_core::study::experiments::{
    check_policy, check_policy_until, feedback_rule_policy, LearningExperiment, Policy,
};
use biped_core::study::{experiment, judge, keeps_promises, promises_of, shipped_variant};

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

#[test]
fn a_check_walked_until_the_first_fall_reads_as_the_full_check() {
    let config = SimConfig::default();
    let heights = biped_core::study::experiments::millimetre_heights(50);
    let paper: Vec<usize> = (0..heights.len()).filter(|i| (i + 1) % 4 == 0 && (12..=40).contains(&(i + 1))).collect();
    for q in [feedback_rule_policy(&config, 1.25), small(1, 3).run().unwrap().runs[0].q.clone()] {
        let full = check_policy(&config, Some(&q), &heights).unwrap();
        let part = check_policy_until(&config, Policy::Table(&q), &heights, &paper, |_, w| !w).unwrap();
        assert_eq!((part.ceiling, part.ceiling_no_fall), (full.ceiling, full.ceiling_no_fall));
        let first_stop = full.walked_on.iter().position(|w| !w).unwrap_or(heights.len());
        for i in (0..=first_stop.min(heights.len() - 1)).chain(paper.iter().copied()) {
            assert_eq!(
                (part.survived[i], part.walked_on[i], part.failures[i], part.steps[i]),
                (full.survived[i], full.walked_on[i], full.failures[i], full.steps[i]),
                "{} m",
                heights[i]
            );
        }
        assert_eq!(part.survived[..40].iter().all(|s| *s), full.survived[..40].iter().all(|s| *s));
        let until_not_overcome = check_policy_until(&config, Policy::Table(&q), &heights, &[], |s, _| !s).unwrap();
        assert_eq!(until_not_overcome.ceiling, full.ceiling);
    }
    // The hand rule overcomes more than the first chunk, the barely trained table less: both
    // branches of the walk are exercised.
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
