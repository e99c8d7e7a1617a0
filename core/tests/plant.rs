//! Tests of the plant: equations of motion, impact, integrator accuracy, reference gaits.

use biped_core::gait::{limit_cycle, step_map, CycleSolver, DEFAULT_GUESS};
use biped_core::physics::dynamics::{Joint, Model};
use biped_core::physics::impact::{angular_momenta, impact_momentum_balance, impact_projection};
use biped_core::physics::integrator::{Dop853, StepOutcome, Tolerances};
use biped_core::physics::terrain::Terrain;
use biped_core::physics::walker::{Event, NoPulse, SwingOde, Walker};
use biped_core::sim::presets;
use biped_core::{PdParams, SimOptions, WalkerParams};

fn states() -> Vec<Joint> {
    vec![
        Joint { q1: -0.2, q2: 0.2, q1d: 1.3, q2d: 1.0 },
        Joint { q1: 0.15, q2: -0.3, q1d: 0.8, q2d: -2.0 },
        Joint { q1: 0.05, q2: 0.4, q1d: -0.5, q2d: 3.0 },
    ]
}

/// Kinetic energy from the velocities of the bodies, by finite differences of positions:
/// independent of the mass-matrix formula.
fn kinetic_from_points(model: &Model, s: &Joint) -> f64 {
    let p = &model.params;
    let eps = 1e-6;
    let at = |dt: f64| {
        let j = Joint { q1: s.q1 + s.q1d * dt, q2: s.q2 + s.q2d * dt, ..*s };
        let hip = model.hip(&j, 0.0, 0.0);
        (hip, model.leg_com(hip, j.q1), model.leg_com(hip, j.q2))
    };
    let (a, b) = (at(eps), at(-eps));
    let v = |p1: [f64; 2], p0: [f64; 2]| ((p1[0] - p0[0]) / (2.0 * eps), (p1[1] - p0[1]) / (2.0 * eps));
    let sq = |v: (f64, f64)| v.0 * v.0 + v.1 * v.1;
    0.5 * p.hip_mass * sq(v(a.0, b.0))
        + 0.5 * p.leg_mass * (sq(v(a.1, b.1)) + sq(v(a.2, b.2)))
        + 0.5 * p.leg_inertia * (s.q1d * s.q1d + s.q2d * s.q2d)
}

#[test]
fn mass_matrix_matches_kinetic_energy_of_the_bodies() {
    let model = Model::new(WalkerParams::default()).unwrap();
    for s in states() {
        let t1 = model.kinetic_energy(&s);
        let t2 = kinetic_from_points(&model, &s);
        assert!((t1 - t2).abs() < 1e-8 * t1.max(1.0), "{t1} vs {t2}");
    }
}

/// Integrates the passive swing ODE for `t_end` seconds and returns the largest relative
/// energy drift seen at the integrator nodes.
fn energy_drift(params: WalkerParams, start: Joint, t_end: f64) -> f64 {
    let model = Model::new(params).unwrap();
    let pd = PdParams::passive();
    let o = SimOptions::default();
    let ode = SwingOde { model: &model, pd: &pd, offset: 0.0 };
    let tol = Tolerances { rtol: o.rtol, atol: o.atol, max_step: o.max_step, error_components: 4 };
    let mut st = Dop853::<6>::new(tol, 1e-3);
    let mut y = [start.q1, start.q2, start.q1d, start.q2d, 0.0, 0.0];
    st.reset(&ode, &y);
    let energy = |y: &[f64; 6]| {
        let j = Joint { q1: y[0], q2: y[1], q1d: y[2], q2d: y[3] };
        // The stance arc centre rolls: x0 = 0 means the contact is at R q1.
        model.kinetic_energy(&j) + model.potential_energy(&j, model.hip(&j, 0.0, 0.0))
    };
    let e0 = energy(&y);
    let scale = e0.abs().max(model.kinetic_energy(&start));
    let (mut t, mut worst) = (0.0, 0.0f64);
    while t < t_end {
        let h = st.h_next.min(t_end - t);
        if st.attempt(&ode, t, &y, h) == StepOutcome::Accepted {
            t += h;
            y = *st.y_new();
            worst = worst.max((energy(&y) - e0).abs() / scale);
        }
    }
    worst
}

#[test]
fn passive_energy_is_conserved_over_10_s_with_round_feet_hip_mass_and_slope() {
    // Large feet and a light hip put the centre of mass below the arc centre: the walker rocks
    // for 10 s instead of falling, exercising every term (rolling, coupling, slope).
    let params = WalkerParams { foot_radius: 0.35, hip_mass: 1.0, slope: 0.05, ..WalkerParams::default() };
    let drift = energy_drift(params, Joint { q1: 0.3, q2: -0.2, q1d: 0.5, q2d: 1.5 }, 10.0);
    assert!(drift <= 1e-9, "relative drift {drift:e}");
    // The calibrated walker tumbling freely (no floor in the ODE) for 10 s.
    let drift = energy_drift(
        WalkerParams { slope: 0.02, ..Default::default() },
        Joint { q1: -0.2, q2: 0.2, q1d: 1.3, q2d: 1.0 },
        10.0,
    );
    assert!(drift <= 1e-9, "relative drift {drift:e}");
}

#[test]
fn both_angular_momenta_are_conserved_across_the_impact() {
    for params in
        [WalkerParams::default(), WalkerParams { foot_radius: 0.0, ..Default::default() }, WalkerParams::uniform_rod()]
    {
        let model = Model::new(params).unwrap();
        let pre = Joint { q1: 0.2, q2: -0.2, q1d: 1.1, q2d: -0.4 };
        let hip = model.hip(&pre, 0.0, 0.0);
        let contact = model.sole(hip, pre.q2);
        let imp = impact_projection(&model, &pre).unwrap();
        let before = angular_momenta(&model, &pre, hip, model.hip_velocity(&pre), contact);
        let post = Joint { q1d: imp.q1d, q2d: imp.q2d, ..pre };
        let after = angular_momenta(&model, &post, hip, imp.hip_velocity, contact);
        assert!((before.0 - after.0).abs() <= 1e-12 * before.0.abs().max(1.0), "{before:?} {after:?}");
        assert!((before.1 - after.1).abs() <= 1e-12 * before.1.abs().max(1.0), "{before:?} {after:?}");
        // The two formulations agree.
        let bal = impact_momentum_balance(&model, &pre, hip).unwrap();
        for (x, y) in
            [(bal.q1d, imp.q1d), (bal.q2d, imp.q2d), (bal.impulse[0], imp.impulse[0]), (bal.impulse[1], imp.impulse[1])]
        {
            assert!((x - y).abs() < 1e-12, "{bal:?} vs {imp:?}");
        }
        assert!((bal.trailing_lift_speed - imp.trailing_lift_speed).abs() < 1e-12);
        assert!((bal.hip_velocity[0] - imp.hip_velocity[0]).abs() < 1e-12);
        // A valid impact pushes, lifts the trailing foot and keeps walking forward.
        assert!(imp.impulse[1] > 0.0 && imp.trailing_lift_speed > 0.0 && imp.q2d > 0.0);
    }
}

#[test]
fn zero_foot_radius_gives_the_compass_gait_equations() {
    // Textbook compass gait (Goswami et al. 1998): a = L − c from the foot, b = c from the hip.
    let params = WalkerParams { foot_radius: 0.0, ..Default::default() };
    let model = Model::new(params).unwrap();
    let (l, m, mh, i, b, g) =
        (params.leg_length, params.leg_mass, params.hip_mass, params.leg_inertia, params.leg_com, params.gravity);
    let a = l - b;
    for s in states() {
        let tau = 0.7;
        let m11 = (mh + m) * l * l + m * a * a + i;
        let m12 = -m * l * b * (s.q1 - s.q2).cos();
        let m22 = m * b * b + i;
        let h1 = -m * l * b * (s.q1 - s.q2).sin() * s.q2d * s.q2d - g * (mh * l + m * a + m * l) * s.q1.sin();
        let h2 = m * l * b * (s.q1 - s.q2).sin() * s.q1d * s.q1d + g * m * b * s.q2.sin();
        let det = m11 * m22 - m12 * m12;
        let (r1, r2) = (tau - h1, -tau - h2);
        let want = ((m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det);
        let got = model.accelerations(&s, tau);
        assert!((got.0 - want.0).abs() < 1e-12 && (got.1 - want.1).abs() < 1e-12, "{got:?} {want:?}");
    }
    // And a small radius approaches it continuously.
    let near = Model::new(WalkerParams { foot_radius: 1e-7, ..params }).unwrap();
    let s = states()[1];
    let (x, y) = (near.accelerations(&s, 0.0), model.accelerations(&s, 0.0));
    assert!((x.0 - y.0).abs() < 1e-5 && (x.1 - y.1).abs() < 1e-5);
}

fn simplest_walker() -> (WalkerParams, PdParams, SimOptions) {
    // Garcia et al. 1998 (the `simplest-walker` preset's walker): point feet, hip mass 1, foot
    // masses → 0, L = g = 1, slope 0.009.
    let params = presets::simplest_walker(0.009);
    (params, PdParams::passive(), SimOptions { step_time_limit: 10.0, ..Default::default() })
}

#[test]
fn simplest_walking_model_reproduces_garcias_fixed_points() {
    let (p, pd, o) = simplest_walker();
    let solver = CycleSolver::default();
    // Garcia's θ is our −q1 and his θ' our −q1'.
    let long = limit_cycle(&p, &pd, &o, [-0.2, 0.2, 0.184], &solver).unwrap();
    assert!((-long.section[0] - 0.20031090).abs() < 1e-6, "{:?}", long.section);
    assert!((-long.section[1] + 0.19983247).abs() < 1e-6, "{:?}", long.section);
    assert!((long.period - 3.8825).abs() < 5e-4, "period {}", long.period);
    assert!(long.stable);
    assert!((long.floquet_moduli[0] - 0.59).abs() < 0.02, "{:?}", long.floquet_moduli);
    let short = limit_cycle(&p, &pd, &o, [-0.1939, 0.2039, 0.19], &solver).unwrap();
    assert!((-short.section[0] - 0.19393737).abs() < 1e-6, "{:?}", short.section);
    assert!((-short.section[1] + 0.20386693).abs() < 1e-6, "{:?}", short.section);
    assert!(!short.stable);
}

#[test]
fn default_walker_has_the_calibrated_stable_limit_cycle() {
    let c = limit_cycle(
        &WalkerParams::default(),
        &PdParams::default(),
        &SimOptions::default(),
        DEFAULT_GUESS,
        &CycleSolver::default(),
    )
    .unwrap();
    assert!(
        (c.section[0] + 0.2018).abs() < 5e-4
            && (c.omega_st - 1.2849).abs() < 5e-4
            && (c.section[2] - 1.0346).abs() < 5e-4,
        "{c:?}"
    );
    assert!(
        (c.period - 0.417).abs() < 1e-3 && (c.step_length - 0.161).abs() < 1e-3 && (c.speed - 0.386).abs() < 1e-3,
        "{c:?}"
    );
    assert!(
        (c.floquet_moduli[0] - 0.770).abs() < 2e-3
            && (c.floquet_moduli[1] - 0.241).abs() < 2e-3
            && c.floquet_moduli[2] < 0.01
    );
    assert!(c.stable);
}

#[test]
fn heel_strike_time_is_located_to_1e_10_s() {
    let (p, pd) = (WalkerParams::default(), PdParams::default());
    let (_, coarse) = step_map(&p, &pd, &SimOptions::default(), &DEFAULT_GUESS).unwrap();
    let fine_opts = SimOptions { rtol: 1e-14, atol: 1e-16, max_step: 0.005, ..Default::default() };
    let (_, fine) = step_map(&p, &pd, &fine_opts, &DEFAULT_GUESS).unwrap();
    assert!((coarse.time - fine.time).abs() <= 1e-10, "{} vs {}", coarse.time, fine.time);
    // At the located time the sole is on the floor.
    let model = Model::new(p).unwrap();
    assert!(model.swing_sole_height(coarse.pre.q1, coarse.pre.q2).abs() < 1e-12);
}

/// The default walker, controller and options on flat ground, starting from `start`.
fn default_walker(start: Joint) -> Walker {
    Walker::new(WalkerParams::default(), PdParams::default(), SimOptions::default(), Terrain::flat(), start).unwrap()
}

fn nominal_start() -> Joint {
    Joint { q1: DEFAULT_GUESS[0], q2: -DEFAULT_GUESS[0], q1d: DEFAULT_GUESS[1], q2d: DEFAULT_GUESS[2] }
}

/// The nominal PD walk sampled every 10 ms for `seconds`; with `resume_at = Some(k)` the walker is
/// rebuilt from its state written to JSON and read back before sample `k`.
fn walk_digest(seconds: f64, resume_at: Option<usize>) -> Vec<u64> {
    let mut w = default_walker(nominal_start());
    let mut out = Vec::new();
    let mut events = Vec::new();
    for k in 0..(seconds / 0.01) as usize {
        if resume_at == Some(k) {
            let json = serde_json::to_string(w.state()).unwrap();
            let state = serde_json::from_str(&json).unwrap();
            w = Walker::from_parts(WalkerParams::default(), PdParams::default(), SimOptions::default(), state).unwrap();
        }
        w.advance(0.01, &mut NoPulse, &mut events).unwrap();
        let j = w.state().joint;
        out.extend([j.q1, j.q2, j.q1d, j.q2d, w.time()].map(f64::to_bits));
    }
    assert!(events.iter().all(|e| matches!(e, Event::HeelStrike(_))));
    out
}

/// The walk split in two, with the state written to JSON and read back in between, equals the
/// walk in one go, bit for bit: the state is the whole state and its floats survive JSON.
#[test]
fn a_walk_resumed_from_its_serialized_state_is_bit_identical() {
    assert_eq!(walk_digest(3.0, Some(137)), walk_digest(3.0, None));
}

#[test]
fn communication_step_does_not_change_the_heel_strikes() {
    let strikes = |dt: f64| {
        let mut w = default_walker(nominal_start());
        let mut ev = Vec::new();
        while w.time() < 2.0 - 1e-9 {
            w.advance(dt, &mut NoPulse, &mut ev).unwrap();
        }
        ev.iter().map(|e| if let Event::HeelStrike(h) = e { h.time } else { f64::NAN }).collect::<Vec<_>>()
    };
    // The integrator steps on its own and reads communication points off the dense output, so
    // the events are the same to the bit whatever the slicing.
    let (a, b) = (strikes(0.001), strikes(0.1));
    assert!(!a.is_empty());
    assert_eq!(a.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), b.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
}

#[test]
fn bad_parameters_give_named_errors() {
    let cases: Vec<(WalkerParams, &str)> = vec![
        (WalkerParams { leg_mass: -1.0, ..Default::default() }, "leg_mass"),
        (WalkerParams { leg_length: f64::NAN, ..Default::default() }, "leg_length"),
        (WalkerParams { foot_radius: 0.4, ..Default::default() }, "foot_radius"),
        (WalkerParams { hip_mass: f64::INFINITY, ..Default::default() }, "hip_mass"),
        (WalkerParams { leg_com: 0.5, ..Default::default() }, "leg_com"),
        (WalkerParams { gravity: 0.0, ..Default::default() }, "gravity"),
    ];
    for (p, name) in cases {
        assert_eq!(Model::new(p).unwrap_err().name, name);
    }
    assert_eq!(PdParams { kp: f64::NAN, ..Default::default() }.validate().unwrap_err().name, "kp");
    assert_eq!(SimOptions { rtol: 0.0, ..Default::default() }.validate().unwrap_err().name, "rtol");
    let mut w = default_walker(Joint::default());
    assert!(w.advance_pd(f64::NAN).is_err());
    assert!(w.advance_pd(-1.0).is_err());
    assert!(w.schedule_step_down(-0.01).is_err());
    assert!(w.set_external_offset(f64::NAN).is_err());
}
