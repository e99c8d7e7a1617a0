//! The terrain study (`study::terrain`): first-passage times on seeded rough floors are
//! deterministic and censored correctly, the Simulation-based walker agrees with the PD walker
//! on single steps, and the slope continuation reports its gait.

use biped_core::physics::params::ContactRule;
use biped_core::sim::simulation::SimConfig;
use biped_core::study::analysis::PdWalker;
use biped_core::study::terrain::{FirstPassage, FloorStepRule, FloorWalker, RoughStudy};

fn tiny() -> RoughStudy {
    RoughStudy { floors: 3, seed: 7, ..RoughStudy::default() }
}

#[test]
fn a_tiny_first_passage_run_is_deterministic() {
    let w = FloorWalker::new(&SimConfig::default(), None).unwrap();
    let a = w.first_passage(&tiny(), &[0.004, 0.012], 40).unwrap();
    let b = w.first_passage(&tiny(), &[0.004, 0.012], 40).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.len(), 2);
    assert!(a.iter().all(|p| p.steps.len() == 3 && p.steps.iter().all(|&s| s <= 40)));
    // 12 mm steps every 0.2–0.6 m: PD alone (step-up tolerance ≈ 6.3 mm) falls on every floor.
    assert_eq!(a[1].censored, 0, "{:?}", a[1]);
    assert!(a[1].mfpt.is_some());
}

#[test]
fn the_censored_estimate_counts_capped_runs_as_walked_steps_only() {
    let p = FirstPassage::of(0.01, vec![10, 100, 30, 100], 100);
    assert_eq!(p.censored, 2);
    assert_eq!(p.mfpt, Some(240.0 / 2.0));
    assert_eq!(p.mean_capped, 60.0);
    assert_eq!(FirstPassage::of(0.0, vec![100, 100], 100).mfpt, None);
}

#[test]
fn the_simulation_walker_agrees_with_the_pd_walker_on_single_steps() {
    let c = SimConfig::default();
    let pd = PdWalker::new(c.walker, c.pd, c.options).unwrap();
    let w = FloorWalker::new(&c, None).unwrap();
    for rise in [-0.013, -0.005, 0.003, 0.006, 0.007, 0.02] {
        for contact in ContactRule::ALL {
            let rule = FloorStepRule { steps: 25, contact };
            assert_eq!(w.survives_step(rise, &rule), pd.floor_step(rise, &rule).survived, "rise {rise}, {contact:?}");
        }
    }
}

#[test]
fn a_level_rough_floor_of_zero_height_is_walked_to_the_cap() {
    let w = FloorWalker::new(&SimConfig::default(), None).unwrap();
    let fp = w.first_passage(&tiny(), &[0.0], 30).unwrap();
    assert_eq!(fp[0].censored, 3);
    assert!(w.rough_ceiling(&tiny(), 30, 0.9, 0.02, 0.002).unwrap().0 > 0.0);
}
