//! Contact on the general floor against independent references: a ramp of many segments walks
//! the global-slope gait; Garcia's simplest walker on a ramp segment has the global-slope fixed
//! points; the impact conserves its two angular momenta across a step-down and a step-up; the
//! PD walker's step tolerances under both contact rules.

use biped_core::gait::finder::{find_gait, GaitFinder};
use biped_core::gait::{limit_cycle, newton, CycleSolver, GaitError, SectionState, DEFAULT_GUESS};
use biped_core::physics::dynamics::{Joint, Model};
use biped_core::physics::impact::angular_momenta;
use biped_core::physics::params::ContactRule;
use biped_core::physics::terrain::{Segment, Terrain};
use biped_core::physics::walker::{Event, FailureKind, HeelStrike, NoPulse, Walker};
use biped_core::sim::presets::{simplest_walker, Preset};
use biped_core::study::analysis::PdWalker;
use biped_core::study::terrain::FloorStepRule;
use biped_core::SimConfig;
use biped_core::{PdParams, SimOptions, WalkerParams};

fn ramp(slope: f64, from: f64, to: f64, every: f64) -> Terrain {
    let n = ((to - from) / every) as usize;
    Terrain::from_segments((0..n).map(|i| Segment { start: from + every * i as f64, rise: 0.0, slope }).collect())
        .unwrap()
}

fn strikes(mut w: Walker, n: u32) -> (Vec<HeelStrike>, Option<FailureKind>) {
    let mut events = Vec::new();
    w.run_steps(n, 60.0, &mut NoPulse, &mut events).unwrap();
    let hs = events.iter().filter_map(|e| if let Event::HeelStrike(h) = e { Some(*h) } else { None }).collect();
    (hs, w.fallen().map(|f| f.kind))
}

fn joint(x: &SectionState) -> Joint {
    Joint { q1: x[0], q2: -x[0], q1d: x[1], q2d: x[2] }
}

#[test]
fn a_ramp_of_many_segments_walks_the_global_slope_gait_to_1e_9() {
    let gamma = 0.02;
    let (pd, opts) = (PdParams::default(), SimOptions::default());
    let global = WalkerParams { slope: gamma, ..WalkerParams::default() };
    let cycle = limit_cycle(&global, &pd, &opts, DEFAULT_GUESS, &CycleSolver::default()).unwrap();
    // Start a little off the cycle so that the transient is compared too.
    let start = Joint { q1d: cycle.section[1] * 1.02, ..joint(&cycle.section) };
    let floor = ramp(gamma, -3.0, 12.0, 0.05);
    let on_ramp = Walker::new(WalkerParams::default(), pd, opts, floor, start).unwrap();
    let on_slope = Walker::new(global, pd, opts, Terrain::flat(), start).unwrap();
    let (a, fa) = strikes(on_ramp, 20);
    let (b, fb) = strikes(on_slope, 20);
    assert_eq!((a.len(), fa, fb), (20, None, None));
    for (x, y) in a.iter().zip(&b) {
        for (u, v) in [
            (x.time, y.time),
            (x.post.q1, y.post.q1),
            (x.post.q1d, y.post.q1d),
            (x.post.q2d, y.post.q2d),
            (x.impulse[1], y.impulse[1]),
        ] {
            assert!((u - v).abs() < 1e-9, "step {}: {u} vs {v}", x.step);
        }
    }
}

#[test]
fn the_simplest_walker_on_a_ramp_segment_has_garcias_fixed_points() {
    // Garcia, Chatterjee, Ruina & Coleman 1998, γ = 0.009: the stable gait θ* = 0.20031090,
    // θ'* = −0.19983247 (our −q1 and −q1').
    let gamma = 0.009;
    let config = Preset::SimplestWalker.on(&SimConfig::default());
    let (on_slope, pd) = (simplest_walker(gamma), config.pd);
    let level = WalkerParams { slope: 0.0, ..on_slope };
    let opts = config.options;
    let global = find_gait(&on_slope, &pd, &opts, &GaitFinder::default()).unwrap().cycle;
    let floor = Terrain::from_segments(vec![Segment { start: -1e3, rise: 0.0, slope: gamma }]).unwrap();
    let solver = CycleSolver::default();
    let map_opts = SimOptions { rtol: solver.rtol, atol: solver.atol, ..opts };
    let map = |x: &SectionState| {
        let w =
            Walker::new(level, pd, map_opts, floor.clone(), joint(x)).map_err(|e| GaitError::Falls(e.to_string()))?;
        let (hs, _) = strikes(w, 1);
        hs.first().map(|h| [h.post.q1, h.post.q1d, h.post.q2d]).ok_or_else(|| GaitError::Falls("no heel strike".into()))
    };
    let guess = [global.section[0] * 1.01, global.section[1] * 0.99, global.section[2]];
    let (x, residual) = newton(&map, guess, &solver).unwrap();
    assert!(residual < 1e-10, "{residual}");
    assert!((-x[0] - 0.20031090).abs() < 1e-6 && (x[1] - 0.19983247).abs() < 1e-6, "{x:?}");
    for k in 0..3 {
        assert!((x[k] - global.section[k]).abs() < 1e-9, "{x:?} vs the global slope's {:?}", global.section);
    }
}

/// The two momenta the impact map conserves (model notes §1): the whole walker's about the
/// new contact point and the trailing leg's about the hip, before and after a heel strike.
fn momenta_across(model: &Model, h: &HeelStrike) -> [(f64, f64); 2] {
    let pre = h.pre;
    let before = angular_momenta(model, &pre, h.hip, model.hip_velocity(&pre), h.contact);
    // After the impact, under the old labels: leg 2 stands (its rate post.q1d), leg 1 trails.
    let after_joint = Joint { q1: pre.q1, q2: pre.q2, q1d: h.post.q2d, q2d: h.post.q1d };
    let rolling = Joint { q1: pre.q2, q2: pre.q1, q1d: h.post.q1d, q2d: h.post.q2d };
    let after = angular_momenta(model, &after_joint, h.hip, model.hip_velocity(&rolling), h.contact);
    [before, after]
}

#[test]
fn a_step_down_then_an_equal_step_up_conserve_the_impact_maps_momenta() {
    let (params, pd, opts) = (WalkerParams::default(), PdParams::default(), SimOptions::default());
    let model = Model::new(params).unwrap();
    let cycle = limit_cycle(&params, &pd, &opts, DEFAULT_GUESS, &CycleSolver::default()).unwrap();
    let h = 0.004;
    let floor = Terrain::from_segments(vec![
        Segment { start: 0.08, rise: -h, slope: 0.0 },
        Segment { start: 0.40, rise: h, slope: 0.0 },
    ])
    .unwrap();
    let w = Walker::new(params, pd, opts, floor, joint(&cycle.section)).unwrap();
    let (hs, fell) = strikes(w, 8);
    assert_eq!((hs.len(), fell), (8, None));
    assert!((hs[0].drop - h).abs() < 1e-12, "the first landing is {h} m lower: {}", hs[0].drop);
    let up = hs.iter().find(|s| s.drop < 0.0).expect("a landing on the step-up");
    assert!((up.drop + h).abs() < 1e-12 && up.contact[1].abs() < 1e-12, "back on the first level: {up:?}");
    for s in &hs {
        let [before, after] = momenta_across(&model, s);
        let scale = before.0.abs().max(1e-3);
        assert!((before.0 - after.0).abs() < 1e-12 * scale.max(1.0), "step {}: {before:?} {after:?}", s.step);
        assert!((before.1 - after.1).abs() < 1e-12 * scale.max(1.0), "step {}: {before:?} {after:?}", s.step);
    }
}

fn paper_walker() -> PdWalker {
    PdWalker::new(WalkerParams::default(), PdParams::default(), SimOptions::default()).unwrap()
}

/// Whether the paper's PD walker survives 25 steps over a floor `rise` m higher (or lower)
/// half a nominal step ahead, and how it fell.
fn survives(w: &PdWalker, rise: f64, contact: ContactRule) -> (bool, Option<FailureKind>) {
    let o = w.floor_step(rise, &FloorStepRule { contact, ..FloorStepRule::default() });
    (o.survived, o.failure)
}

fn tolerance(w: &PdWalker, sign: f64, contact: ContactRule) -> (f64, f64) {
    w.floor_tolerance(sign, &FloorStepRule { contact, ..FloorStepRule::default() }, 0.03, 0.0005)
}

#[test]
fn pd_step_up_tolerance_under_footholds_is_in_the_prototypes_band() {
    // Model notes §8, set A: an independent C prototype survives 6.25 mm and fails 6.56 mm.
    let w = paper_walker();
    let (ok, _) = survives(&w, 0.00625, ContactRule::Footholds);
    let (bad, why) = survives(&w, 0.00656, ContactRule::Footholds);
    let up = tolerance(&w, 1.0, ContactRule::Footholds);
    let down = tolerance(&w, -1.0, ContactRule::Footholds);
    println!(
        "PD step-up tolerance (footholds): {:.2}–{:.2} mm; step-down {:.2}–{:.2} mm; 6.56 mm: {why:?}",
        up.0 * 1e3,
        up.1 * 1e3,
        down.0 * 1e3,
        down.1 * 1e3
    );
    assert!(ok, "survives 6.25 mm");
    assert!(!bad, "fails 6.56 mm");
    assert_eq!(why, Some(FailureKind::FellBackward), "a too-high step-up stalls");
    // Model notes §8, set A: PD survives a 13.4 mm step-down and fails 13.75 mm (in flight: the
    // contact force turns negative, as §4 says).
    assert!(survives(&w, -0.0134, ContactRule::Footholds).0);
    assert_eq!(survives(&w, -0.01375, ContactRule::Footholds), (false, Some(FailureKind::Flight)));
}

#[test]
fn under_faces_a_step_up_trips_the_trailing_foot_and_a_step_down_does_not() {
    // The face lies half a step ahead of the first stance foot. The landing swing passes it
    // about 11 mm up, and the foot lands beyond it. But the next swing starts on the lower floor
    // behind the face and passes it just after lift-off, well under 1 mm up: a knee-less walker
    // under the strict rule trips on almost any step-up (model notes §8).
    let w = paper_walker();
    let (ok, why) = survives(&w, 0.006, ContactRule::Faces);
    assert!(!ok && why == Some(FailureKind::Tripped), "{why:?}");
    assert!(survives(&w, 0.006, ContactRule::Footholds).0, "footholds ignore the face");
    let up = tolerance(&w, 1.0, ContactRule::Faces);
    println!("PD step-up tolerance (faces): {:.2}–{:.2} mm", up.0 * 1e3, up.1 * 1e3);
    assert!(up.1 <= 0.001, "{up:?}");
    assert!(survives(&w, 0.0, ContactRule::Faces).0, "a level floor has no face");
    assert!(survives(&w, -0.010, ContactRule::Faces).0, "a step-down has no face in the way");
}
