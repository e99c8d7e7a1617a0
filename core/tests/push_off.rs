//! The push-off along the trailing leg (issue 24's energy-adding actuator): the impact map with
//! a push-off against an independent formulation, its momentum and energy, and the walker and
//! learning controller that use it.

use biped_core::control::learning::Actuator;
use biped_core::control::sarsa::QTable;
use biped_core::physics::dynamics::{Joint, Model, Vec2};
use biped_core::physics::impact::{
    angular_momenta, impact_after_push_off, impact_momentum_balance, impact_projection_after_push_off, PushOff,
};
use biped_core::sim::simulation::{ControllerMode, SimEvent};
use biped_core::{SimConfig, Simulation, WalkerParams};

const LEVEL: Vec2 = [0.0, 1.0];

fn pre_states() -> Vec<Joint> {
    vec![Joint { q1: 0.2, q2: -0.2, q1d: 1.1, q2d: -0.4 }, Joint { q1: 0.18, q2: -0.21, q1d: 1.3, q2d: -0.9 }]
}

fn models() -> Vec<Model> {
    [WalkerParams::default(), WalkerParams { foot_radius: 0.0, ..Default::default() }, WalkerParams::uniform_rod()]
        .into_iter()
        .map(|p| Model::new(p).unwrap())
        .collect()
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0)
}

#[test]
fn a_zero_push_off_is_the_impact_map_bit_for_bit() {
    for model in models() {
        for pre in pre_states() {
            let hip = model.hip(&pre, 0.0, 0.0);
            let plain = impact_momentum_balance(&model, &pre, hip);
            let pushed = impact_after_push_off(&model, &pre, hip, PushOff { impulse: 0.0, floor_normal: LEVEL });
            assert_eq!(plain, pushed);
        }
    }
}

/// The momentum balance with a push-off against the floating-hip projection, in which the
/// push-off is a generalised impulse on the free walker followed by the heel-strike projection.
#[test]
fn the_push_off_impact_equals_the_floating_hip_projection() {
    for model in models() {
        for pre in pre_states() {
            let hip = model.hip(&pre, 0.0, 0.0);
            for p in [0.05, 0.2, 0.5] {
                let bal =
                    impact_after_push_off(&model, &pre, hip, PushOff { impulse: p, floor_normal: LEVEL }).unwrap();
                let proj = impact_projection_after_push_off(&model, &pre, p).unwrap();
                for (x, y) in [
                    (bal.q1d, proj.q1d),
                    (bal.q2d, proj.q2d),
                    (bal.hip_velocity[0], proj.hip_velocity[0]),
                    (bal.hip_velocity[1], proj.hip_velocity[1]),
                    (bal.impulse[0], proj.impulse[0]),
                    (bal.impulse[1], proj.impulse[1]),
                    (bal.trailing_lift_speed, proj.trailing_lift_speed),
                ] {
                    assert!(close(x, y, 1e-10), "P = {p}: {bal:?} vs {proj:?}");
                }
            }
        }
    }
}

/// What the impact conserves changes by the push-off's moment: the walker's angular momentum
/// about the new contact point by (point − contact) × j, the trailing leg's about the hip not at
/// all (the push acts along the line through the hip).
#[test]
fn the_push_off_changes_the_momenta_by_its_moment_only() {
    for model in models() {
        for pre in pre_states() {
            let hip = model.hip(&pre, 0.0, 0.0);
            let contact = model.sole(hip, pre.q2);
            let push = PushOff { impulse: 0.3, floor_normal: LEVEL };
            let imp = impact_after_push_off(&model, &pre, hip, push).unwrap();
            let (j, point) = push.impulse_at(&model, hip, pre.q1);
            assert!(close(libm::hypot(j[0], j[1]), 0.3, 1e-15));
            // The push is along the line from its point to the hip.
            let to_hip = [hip[0] - point[0], hip[1] - point[1]];
            assert!((to_hip[0] * j[1] - to_hip[1] * j[0]).abs() < 1e-15);
            let before = angular_momenta(&model, &pre, hip, model.hip_velocity(&pre), contact);
            let post = Joint { q1d: imp.q1d, q2d: imp.q2d, ..pre };
            let after = angular_momenta(&model, &post, hip, imp.hip_velocity, contact);
            let moment = (point[0] - contact[0]) * j[1] - (point[1] - contact[1]) * j[0];
            assert!(close(after.0 - before.0, moment, 1e-9), "{} vs {moment}", after.0 - before.0);
            assert!(close(after.1, before.1, 1e-12), "{after:?} {before:?}");
            // More lift of the trailing foot than without a push.
            let plain = impact_momentum_balance(&model, &pre, hip).unwrap();
            assert!(imp.trailing_lift_speed > plain.trailing_lift_speed);
        }
    }
}

/// Kinetic energy of the walker (hip point mass and two legs), J.
fn kinetic(model: &Model, s: &Joint, hip_vel: Vec2) -> f64 {
    let p = &model.params;
    let (m, c, i) = (p.leg_mass, p.leg_com, p.leg_inertia);
    let mut e = 0.5 * p.hip_mass * (hip_vel[0] * hip_vel[0] + hip_vel[1] * hip_vel[1]);
    for (q, qd) in [(s.q1, s.q1d), (s.q2, s.q2d)] {
        let v = [hip_vel[0] - c * qd * libm::cos(q), hip_vel[1] + c * qd * libm::sin(q)];
        e += 0.5 * m * (v[0] * v[0] + v[1] * v[1]) + 0.5 * i * qd * qd;
    }
    e
}

/// A push-off adds energy, more for a larger push, and the walker keeps rolling forward on the
/// new stance foot.
#[test]
fn a_push_off_adds_energy_that_grows_with_it() {
    let model = Model::new(WalkerParams::default()).unwrap();
    for pre in pre_states() {
        let hip = model.hip(&pre, 0.0, 0.0);
        let mut last = f64::NEG_INFINITY;
        for p in [0.0, 0.05, 0.1, 0.2, 0.4] {
            let imp = impact_after_push_off(&model, &pre, hip, PushOff { impulse: p, floor_normal: LEVEL }).unwrap();
            let e = kinetic(&model, &Joint { q1d: imp.q1d, q2d: imp.q2d, ..pre }, imp.hip_velocity);
            assert!(e > last, "P = {p}: {e} J after the impact, not above {last} J");
            assert!(imp.q2d > 0.0 && imp.impulse[1] > 0.0, "P = {p}: {imp:?}");
            last = e;
        }
    }
}

fn paper() -> SimConfig {
    SimConfig::default()
}

/// The walker applies its push-off input at each heel strike and reports it; a faster stance
/// rate follows than without it.
#[test]
fn the_walker_applies_its_push_off_input() {
    let run = |push: f64| {
        let mut sim = Simulation::new(paper()).unwrap();
        sim.set_push_off(push).unwrap();
        let mut events = Vec::new();
        sim.advance_to_next_step(2.0, &mut events).unwrap();
        events
            .iter()
            .find_map(|e| match e {
                SimEvent::HeelStrike { strike, .. } => Some(*strike),
                _ => None,
            })
            .unwrap()
    };
    let (plain, pushed) = (run(0.0), run(0.1));
    assert_eq!(plain.push_off, 0.0);
    assert_eq!(pushed.push_off, 0.1);
    assert_eq!(plain.pre, pushed.pre, "the push-off acts at the impact only");
    assert!(pushed.post.q1d > plain.post.q1d, "{} vs {}", pushed.post.q1d, plain.post.q1d);
}

#[test]
fn a_bad_push_off_is_refused_and_changes_nothing() {
    let mut sim = Simulation::new(paper()).unwrap();
    sim.set_push_off(0.2).unwrap();
    for bad in [f64::NAN, -0.1, 1.5, f64::INFINITY] {
        let e = sim.set_push_off(bad).unwrap_err();
        assert_eq!(e.name, "push_off");
        assert_eq!(sim.walker().state().push_off, 0.2);
    }
    let mut c = paper();
    c.learning.actuator = Actuator::PushOff;
    c.learning.push_off_step = 0.2; // 20 actions of 0.2 N·s reach 4 N·s, beyond the walker's 1 N·s
    let e = Simulation::new(c).err().unwrap().to_string();
    assert!(e.contains("push_off_step"), "{e}");
}

/// The heel strikes of the first `n` steps of `config` with the greedy table `q`: (push-off at
/// the strike, N·s; pulse chosen at it, rad).
fn greedy_strikes(config: &SimConfig, q: &QTable, n: usize) -> Vec<(f64, f64)> {
    let mut sim = Simulation::new(config.clone()).unwrap();
    sim.load_policy(q.clone()).unwrap();
    let mut out = Vec::new();
    let mut events = Vec::new();
    while out.len() < n {
        events.clear();
        sim.advance_to_next_step(2.0, &mut events).unwrap();
        assert!(sim.walker().fallen().is_none());
        for e in &events {
            if let SimEvent::HeelStrike { strike, phi_act, .. } = e {
                out.push((strike.push_off, *phi_act));
            }
        }
    }
    out
}

/// With `learning.actuator` push_off the action chosen at a heel strike is the push-off of the
/// next one, and no pulse is applied; the same table drives pulses with the hip actuator.
#[test]
fn a_greedy_push_off_policy_pushes_its_action_at_the_next_heel_strike() {
    let mut c = SimConfig { mode: ControllerMode::Learned, ..SimConfig::default() };
    c.learning.trigger = -10.0; // acts at every heel strike
    let mut q = QTable::new(c.learning.n_states(), c.learning.n_actions).unwrap();
    for s in 0..c.learning.n_states() {
        q.set(s, 7, 1.0).unwrap();
    }
    let pulses = greedy_strikes(&c, &q, 4);
    assert!(pulses.iter().all(|&(push, phi)| push == 0.0 && phi == 7.0 * c.learning.action_step), "{pulses:?}");
    c.learning.actuator = Actuator::PushOff;
    let pushes = greedy_strikes(&c, &q, 4);
    assert_eq!(pushes[0], (0.0, 0.0), "nothing was chosen before the first heel strike");
    for &(push, phi) in &pushes[1..] {
        assert_eq!((push, phi), (7.0 * c.learning.push_off_step, 0.0), "{pushes:?}");
    }
}
