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

/// The heel strikes of a greedy walk over a 5 mm step-up: (ω_dv, whether the agent acted).
fn strikes_after_a_step_up(symmetric_trigger: bool) -> Vec<(f64, bool)> {
    use biped_core::sim::simulation::{ControllerMode, Simulation};
    let mut c = SimConfig { mode: ControllerMode::Learned, ..SimConfig::default() };
    c.learning.symmetric_trigger = symmetric_trigger;
    let mut sim = Simulation::new(c).unwrap();
    sim.schedule_floor_step(0.005).unwrap();
    let mut out = Vec::new();
    while sim.observe().heel_strikes < 6 && sim.walker().fallen().is_none() {
        sim.advance_to_next_step(1.0, &mut out).unwrap();
    }
    sim.controller().trial_steps().iter().map(|s| (s.omega_dv, s.action.is_some())).collect()
}

#[test]
fn the_symmetric_trigger_fires_after_a_step_up_and_the_paper_trigger_does_not() {
    let paper = strikes_after_a_step_up(false);
    let symmetric = strikes_after_a_step_up(true);
    // The step-up slows the walker: ω_dv < −0.1 at some strike, where only |ω_dv| triggers.
    assert!(paper.iter().any(|&(w, _)| w < -0.1), "{paper:?}");
    assert!(paper.iter().all(|&(w, acted)| !acted || w > 0.1), "{paper:?}");
    assert!(symmetric.iter().any(|&(w, acted)| acted && w < -0.1), "{symmetric:?}");
    assert!(symmetric.iter().all(|&(w, acted)| acted == (w.abs() > 0.1)), "{symmetric:?}");
}

#[test]
fn signed_drops_keep_the_drawn_heights_and_turn_about_half_into_step_ups() {
    use biped_core::control::trial::TrialSetup;
    use rand::SeedableRng;
    let heights = [0.001, 0.002, 0.003, 0.004];
    let paper = TrialSetup { drops_per_trial: 40, ..TrialSetup::default() };
    let mixed = TrialSetup { signed_drops: true, ..paper };
    let a = paper.plan(&heights, &mut rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3));
    let b = mixed.plan(&heights, &mut rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3));
    assert_eq!(a.gaps, b.gaps);
    assert!(a.heights.iter().zip(&b.heights).all(|(x, y)| x == &y.abs()));
    let ups = b.heights.iter().filter(|h| **h < 0.0).count();
    assert!((10..=30).contains(&ups), "{ups} step-ups of 40");
    assert!(a.heights.iter().all(|h| *h > 0.0));
}
