//! The gait finder and continuation against published numbers and across the parameter space.

use biped_core::gait::continuation::{continue_gait, BifurcationKind, ContinuationOptions, ContinuationParam};
use biped_core::gait::finder::{find_gait, GaitFinder, StartKind};
use biped_core::gait::{step_map, GaitError, SectionState};
use biped_core::sim::presets::{simplest_walker, Preset};
use biped_core::sim::simulation::nominal_cycle;
use biped_core::{PdParams, SimConfig, SimOptions, WalkerParams};
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

fn simplest(slope: f64) -> (WalkerParams, PdParams, SimOptions) {
    let c = Preset::SimplestWalker.on(&SimConfig::default());
    (simplest_walker(slope), c.pd, c.options)
}

fn compass(slope: f64) -> (WalkerParams, PdParams, SimOptions) {
    let w = WalkerParams {
        leg_length: 1.0,
        foot_radius: 0.0,
        leg_mass: 5.0,
        leg_inertia: 0.0,
        leg_com: 0.5,
        hip_mass: 10.0,
        slope,
        gravity: 9.81,
    };
    (w, PdParams::passive(), SimOptions::default())
}

#[test]
fn garcias_simplest_walker_is_found_with_no_guess() {
    // Garcia, Chatterjee, Ruina & Coleman, "The simplest walking model: stability, complexity,
    // and scaling", J. Biomech. Eng. 120 (1998) 281–288: at γ = 0.009 the stable period-1 gait
    // has θ* = 0.20031090, θ'* = −0.19983247 (our −q1 and −q1'), stride time 3.8825, and its
    // largest eigenvalue modulus is about 0.59.
    let (w, pd, o) = simplest(0.009);
    let found = find_gait(&w, &pd, &o, &GaitFinder::default()).unwrap();
    let c = &found.cycle;
    assert!(c.stable);
    assert!((-c.section[0] - 0.20031090).abs() < 1e-6, "{:?}", c.section);
    assert!((-c.section[1] + 0.19983247).abs() < 1e-6, "{:?}", c.section);
    assert!((c.period - 3.8825).abs() < 5e-4, "period {}", c.period);
    assert!((c.floquet_moduli[0] - 0.59).abs() < 0.02, "{:?}", c.floquet_moduli);
    assert_eq!(found.start, StartKind::SmallSlope);
}

#[test]
fn the_simplest_walker_walks_stably_from_slope_0_004_to_0_015_with_no_guess() {
    for i in 0..=11 {
        let slope = 0.004 + 0.001 * f64::from(i);
        let (w, pd, o) = simplest(slope);
        let c = find_gait(&w, &pd, &o, &GaitFinder::default()).unwrap().cycle;
        assert!(c.stable, "slope {slope}: |λ| {:?}", c.floquet_moduli);
        // Garcia's scaling: the stance angle grows as γ^(1/3).
        let predicted = 0.2003 * libm::cbrt(slope / 0.009);
        assert!((-c.section[0] - predicted).abs() < 0.02, "slope {slope}: q1 {}", c.section[0]);
    }
}

#[test]
fn the_simplest_walkers_first_period_doubling_is_at_the_published_slope() {
    // Garcia et al. (1998), abstract: the long period-1 gait "is stable when 0 < γ < 0.015 rad.
    // With increasing γ, stable cycles of higher periods appear, and the walking-like motions
    // apparently become chaotic through a sequence of period doublings."
    let (w, pd, o) = simplest(0.009);
    let start = find_gait(&w, &pd, &o, &GaitFinder::default()).unwrap().cycle.section;
    let copts = ContinuationOptions::new(ContinuationParam::Slope, 0.009, 0.0195);
    let r = continue_gait(&w, &pd, &o, start, &copts).unwrap();
    let first = r.period_doubling[0];
    assert!((first - 0.015).abs() < 3e-4, "first doubling at γ = {first}");
    // The period-1 gait is stable before and unstable after it.
    let p1 = &r.branches[0];
    assert_eq!(p1.period, 1);
    assert!(p1.points.iter().filter(|p| p.param < first - 1e-4).all(|p| p.stable));
    assert!(p1.points.iter().filter(|p| p.param > first + 1e-4).all(|p| !p.stable));
    // The cascade: a stable period-2 gait is born there, and it doubles again at a larger slope.
    let p2 = r.branches.iter().find(|b| b.period == 2).expect("a period-2 branch");
    assert!(p2.points.iter().any(|p| p.stable), "no stable period-2 gait");
    let two: Vec<_> = r
        .bifurcations
        .iter()
        .filter(|b| b.kind == BifurcationKind::PeriodDoubling && b.period == 2)
        .map(|b| b.param)
        .collect();
    assert!(!two.is_empty() && two[0] > first && two[0] < 0.0195, "{:?}", r.period_doubling);
    let p4 = r.branches.iter().find(|b| b.period == 4).expect("a period-4 branch");
    assert!(!p4.points.is_empty());
    // A period-2 point really is of period 2: its two stance angles differ.
    let q = p2.points.last().unwrap();
    assert!((q.stance_angles[0] - q.stance_angles[1]).abs() > 1e-4, "{:?}", q.stance_angles);
}

#[test]
fn goswamis_compass_gait_is_found_with_no_guess() {
    // Goswami, Thuilot & Espiau, "A study of the passive gait of a compass-like biped robot:
    // symmetry and chaos", Int. J. Robotics Research 17 (1998) 1282–1301 (and INRIA report
    // RR-2996, 1996): a = b = 0.5 m, m_H = 10 kg, m = 5 kg on a φ = 3° slope has a stable
    // symmetric gait starting just after the impact at (θ_ns, θ_s, θ'_ns, θ'_s) =
    // (0.2187, −0.3234, −0.3772, −1.0918) rad, rad/s, angles from the vertical. In our
    // slope-normal frame θ_s = q1 − φ and the rates change sign (their forward is negative).
    let phi = core::f64::consts::PI / 60.0;
    let (w, pd, o) = compass(phi);
    let c = find_gait(&w, &pd, &o, &GaitFinder::default()).unwrap().cycle;
    assert!(c.stable);
    assert!((c.section[0] - phi + 0.3234).abs() < 1e-4, "{:?}", c.section);
    assert!((-c.section[0] - phi - 0.2187).abs() < 1e-4, "{:?}", c.section);
    assert!((c.section[1] - 1.0918).abs() < 1e-3, "{:?}", c.section);
    assert!((c.section[2] - 0.3772).abs() < 1e-3, "{:?}", c.section);
}

#[test]
fn the_compass_gait_of_the_issue_starts_a_simulation() {
    // The case of issue 10 (slope 0.0525): `walk` used to fail on it because the only start was
    // the calibrated gait of a 0.4 m walker, from which a 1 m compass falls.
    let (w, pd, o) = compass(0.0525);
    let config = SimConfig { walker: w, pd, options: o, ..SimConfig::default() };
    let c = nominal_cycle(&config).unwrap();
    assert!(c.stable && (c.section[0] + 0.2713).abs() < 1e-3, "{:?}", c.section);
}

#[test]
fn every_preset_and_the_issues_uniform_rod_have_a_stable_gait_with_no_guess() {
    for p in Preset::ALL {
        let c = Preset::on(p, &SimConfig::default());
        let cycle = nominal_cycle(&c).unwrap_or_else(|e| panic!("preset {}: {e}", p.name()));
        assert!(cycle.stable, "preset {}", p.name());
    }
    let mut c = Preset::UniformRod.on(&SimConfig::default());
    c.pd.kp = 2.0;
    c.pd.kd = 0.5;
    c.pd.phi_d = 0.8;
    let cycle = nominal_cycle(&c).unwrap();
    // The gait `biped walk` walks with these flags (issue 10): step 0.1827 m, period 0.4152 s.
    assert!((cycle.step_length - 0.1827).abs() < 1e-3 && (cycle.period - 0.4152).abs() < 1e-3, "{cycle:?}");
}

#[test]
fn the_default_gait_is_the_calibrated_one() {
    let c = nominal_cycle(&SimConfig::default()).unwrap();
    assert!((c.section[0] + 0.2018).abs() < 5e-4 && (c.omega_st - 1.2849).abs() < 5e-4, "{c:?}");
    assert!((c.floquet_moduli[0] - 0.770).abs() < 2e-3);
}

#[test]
fn when_there_is_no_gait_the_error_says_what_each_start_did() {
    // No hip torque on a flat floor: nothing replaces the impact losses.
    let pd = PdParams { kp: 0.0, kd: 0.0, ..PdParams::default() };
    let err = find_gait(&WalkerParams::default(), &pd, &SimOptions::default(), &GaitFinder::default()).unwrap_err();
    let GaitError::NoGait(starts) = &err else { panic!("{err}") };
    assert!(starts.iter().any(|s| s.kind == StartKind::Calibrated));
    assert!(starts.iter().any(|s| s.kind == StartKind::Settled));
    assert!(starts.iter().any(|s| s.kind == StartKind::Continuation));
    let text = err.to_string();
    for part in ["the calibrated gait", "small-slope approximation", "settled walk", "continuation from the defaults"] {
        assert!(text.contains(part), "{part} missing from: {text}");
    }
}

/// Walks `steps` steps from `x`; the section state when the last 5 steps changed it by less than
/// 1e-7 (a steady period-1 gait), else None.
fn steady(w: &WalkerParams, pd: &PdParams, o: &SimOptions, x: SectionState, steps: u32) -> Option<SectionState> {
    let mut x = x;
    let mut quiet = 0;
    for _ in 0..steps {
        let nx = step_map(w, pd, o, &x).ok()?.0;
        let change = (0..3).map(|i| (nx[i] - x[i]).abs()).fold(0.0, f64::max);
        quiet = if change < 1e-7 { quiet + 1 } else { 0 };
        x = nx;
        if quiet >= 5 {
            return Some(x);
        }
    }
    None
}

#[test]
fn the_finder_succeeds_wherever_simulation_shows_a_steady_gait() {
    // Random parameter sets in the documented ranges (model notes §4 calibration search: c
    // 0.05–0.3 m, M_h 0–3 kg, kp 0.5–20, kd 0.05–2; Fig. 4's φ_d 0.3–1.0 rad), with the plant
    // varied too (leg length 0.3–1 m, foot radius 0–0.15 m, leg mass 0.5–5 kg, inertia 0–0.05
    // kg·m², slope 0–0.05 rad, one set in five passive), each walked from a random post-impact
    // state; where the walk settles on a steady gait, the finder must find a stable gait with
    // no guess.
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(10);
    let o = SimOptions::default();
    let (mut steady_sets, mut found) = (0, 0);
    let mut misses = Vec::new();
    for _ in 0..1000 {
        let leg_length: f64 = rng.random_range(0.3..1.0);
        let w = WalkerParams {
            leg_length,
            foot_radius: rng.random_range(0.0..0.15),
            leg_mass: rng.random_range(0.5..5.0),
            leg_inertia: rng.random_range(0.0..0.05),
            leg_com: rng.random_range(0.05..0.3),
            hip_mass: rng.random_range(0.0..3.0),
            slope: rng.random_range(0.0..0.05),
            ..WalkerParams::default()
        };
        let pd = PdParams {
            kp: rng.random_range(0.5..20.0),
            kd: rng.random_range(0.05..2.0),
            phi_d: rng.random_range(0.3..1.0),
            passive: rng.random_range(0.0..1.0) < 0.2,
        };
        // Rates in proportion to the walker's time scale √(g/L).
        let rate = libm::sqrt(w.gravity / leg_length) / libm::sqrt(9.81 / 0.4);
        let x0 = [rng.random_range(-0.35..-0.1), rate * rng.random_range(0.5..3.0), rate * rng.random_range(0.0..2.0)];
        let Some(_) = steady(&w, &pd, &o, x0, 150) else { continue };
        steady_sets += 1;
        match find_gait(&w, &pd, &o, &GaitFinder::default()) {
            Ok(f) if f.cycle.stable => found += 1,
            r => misses.push((w, pd, x0, r.map(|f| f.cycle.floquet_moduli[0]))),
        }
    }
    assert!(steady_sets >= 50, "only {steady_sets} steady sets: the test says little");
    assert!(found as f64 >= 0.99 * steady_sets as f64, "found {found} of {steady_sets}; misses {misses:?}");
}

#[test]
fn the_continuation_map_keeps_every_stable_point_of_the_fixed_guess_map_and_gains_some() {
    use biped_core::study::analysis::{grid, stability_map, stability_map_gain, MapMethod};
    let (w, o) = (WalkerParams::default(), SimOptions::default());
    let (phi_ds, kps, kds) = ([0.3, 0.5, 1.0], grid(0.5, 20.0, 14), grid(0.05, 2.0, 14));
    let fixed = stability_map(&w, &o, &phi_ds, &kps, &kds, MapMethod::FixedGuesses, &|| {});
    let continued = stability_map(&w, &o, &phi_ds, &kps, &kds, MapMethod::Continuation, &|| {});
    assert_eq!(fixed.len(), continued.len());
    let gain = stability_map_gain(&fixed, &continued);
    assert_eq!(gain.len(), 3);
    for g in &gain {
        assert_eq!(g.lost, 0, "{g:?}");
        assert_eq!(g.points, 14 * 14);
        assert_eq!(g.stable_continuation, g.stable_fixed_guesses + g.gained, "{g:?}");
    }
    assert!(gain.iter().map(|g| g.gained).sum::<usize>() > 0, "{gain:?}");
    // Every point called stable has a gait with all multipliers inside the unit circle.
    assert!(continued.iter().filter(|p| p.stable).all(|p| p.max_floquet < 1.0));
}

#[test]
fn a_fold_is_passed_and_has_a_multiplier_at_plus_one() {
    // The default gait followed towards smaller feet turns back in the radius near R = 34 mm
    // (and again just after): pseudo-arclength passes the turn, natural continuation would stop.
    let (w, pd, o) = (WalkerParams::default(), PdParams::default(), SimOptions::default());
    let start = nominal_cycle(&SimConfig::default()).unwrap().section;
    let mut copts = ContinuationOptions::new(ContinuationParam::FootRadius, 0.1, 0.0);
    copts.doublings = 0;
    let r = continue_gait(&w, &pd, &o, start, &copts).unwrap();
    let folds: Vec<f64> = r.bifurcations.iter().filter(|b| b.kind == BifurcationKind::Fold).map(|b| b.param).collect();
    assert!(!folds.is_empty(), "{:?}", r.branches[0].end);
    let points = &r.branches[0].points;
    for f in folds {
        let near = points.iter().min_by(|a, b| (a.param - f).abs().total_cmp(&(b.param - f).abs())).unwrap();
        let closest_to_one =
            near.multipliers.iter().map(|(re, im)| libm::hypot(re - 1.0, *im)).fold(f64::INFINITY, f64::min);
        assert!(closest_to_one < 0.1, "fold at {f}: multipliers {:?}", near.multipliers);
    }
    // Past the fold the branch goes on to smaller radii than the fold's.
    let first_fold = r.bifurcations.iter().find(|b| b.kind == BifurcationKind::Fold).unwrap().param;
    assert!(points.iter().any(|p| p.param < first_fold - 0.005));
}
