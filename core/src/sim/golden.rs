//! Cross-target determinism reference: a fixed PD walk over a 36 mm step-down, a short fixed
//! learning experiment and a greedy walk with the learned table, all run through the public
//! [`Simulation`] API and reduced to a digest (64-bit FNV-1a over the IEEE-754 bits of every
//! sample, event and Q value).
//!
//! The committed [`GOLDEN_DIGEST`] is checked natively (`core/tests/golden.rs`) and in wasm32
//! under Node and headless Chromium (`wasm/tests/`, `tests/web/bench.mjs`): equal digests show
//! the physics, the learning and their random draws are bit-for-bit the same on every target.
//! If a change to the core is meant to change results, record the new value printed by
//! `cargo test -p biped-core --test golden -- --nocapture`.

use crate::physics::terrain::StepDown;
use crate::physics::walker::FailureKind;
use crate::sim::simulation::{ControllerMode, SimConfig, SimEvent, Simulation, SimulationError};
use crate::util::hash::Fnv1a;

/// The committed digest of [`reference_run`] (trajectory part, then learning part; hex).
pub const GOLDEN_DIGEST: &str = "ee8986ce20f19644-8832847660768bfd";

/// Seed of the reference learning experiment.
pub const GOLDEN_SEED: u64 = 2024;
/// Step-down of the reference runs, m.
pub const GOLDEN_DROP: f64 = 0.036;
/// Position of the step-down edge in the PD walk, m along the floor.
pub const GOLDEN_EDGE: f64 = 0.7;
/// Duration of each sampled walk, s.
pub const GOLDEN_WALK_SECONDS: f64 = 5.0;
/// Sampling interval of the walks, s (also the `advance` interval).
pub const GOLDEN_SAMPLE_INTERVAL: f64 = 0.01;
/// Learning trials with exploration (ε = 0.3), then greedy trials (ε = 0).
pub const GOLDEN_TRIALS: (u32, u32) = (15, 5);

/// What [`reference_run`] computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoldenReport {
    /// Digest of the PD walk over the step-down (samples and events).
    pub trajectory: u64,
    /// Digest of the learning experiment (trial summaries, Q-table, greedy policy, greedy walk).
    pub learning: u64,
    /// Samples hashed in both walks.
    pub samples: u32,
    /// Heel strikes in both walks.
    pub heel_strikes: u32,
    /// Whether the PD walk fell (it should: 36 mm is beyond PD alone).
    pub pd_fell: bool,
    /// Whether the greedy walk with the learned table fell.
    pub learned_fell: bool,
    /// Average reward per step P of the first learning trial.
    pub p_first: f64,
    /// Average reward per step of the last learning trial.
    pub p_last: f64,
}

impl GoldenReport {
    /// The digest as text, comparable with [`GOLDEN_DIGEST`].
    pub fn digest(&self) -> String {
        format!("{:016x}-{:016x}", self.trajectory, self.learning)
    }
}

fn failure_code(kind: Option<FailureKind>) -> u64 {
    u64::from(FailureKind::code_of(kind).unsigned_abs())
}

/// Walks `seconds` in steps of [`GOLDEN_SAMPLE_INTERVAL`], hashing the observation after each
/// step and every event; returns (samples, heel strikes, fell).
fn sampled_walk(sim: &mut Simulation, seconds: f64, h: &mut Fnv1a) -> Result<(u32, u32, bool), SimulationError> {
    let n = libm::round(seconds / GOLDEN_SAMPLE_INTERVAL) as u32;
    let mut events = Vec::new();
    let (mut strikes, mut fell) = (0, false);
    for _ in 0..n {
        events.clear();
        sim.advance_into(GOLDEN_SAMPLE_INTERVAL, &mut events)?;
        for e in &events {
            match e {
                SimEvent::HeelStrike { strike, omega_dv, phi_act } => {
                    strikes += 1;
                    h.u64(1);
                    for v in [strike.time, strike.post.q1, strike.post.q2, strike.post.q1d, strike.post.q2d] {
                        h.f64(v);
                    }
                    for v in [strike.contact[0], strike.contact[1], strike.drop, *omega_dv, *phi_act] {
                        h.f64(v);
                    }
                }
                SimEvent::Fall(f) => {
                    fell = true;
                    h.u64(2);
                    h.f64(f.time);
                    h.u64(failure_code(Some(f.kind)));
                }
                SimEvent::TrialEnded(t) => {
                    h.u64(3);
                    h.f64(t.average_reward);
                }
            }
        }
        let o = sim.observe();
        for v in [o.time, o.q1, o.q2, o.q1d, o.q2d, o.hip_torque, o.hip[0], o.hip[1], o.energy] {
            h.f64(v);
        }
        for v in [o.stance_foot[0], o.stance_foot[1], o.swing_foot[0], o.swing_foot[1], o.phi_act] {
            h.f64(v);
        }
    }
    Ok((n, strikes, fell))
}

/// The reference run: (1) a PD walk of [`GOLDEN_WALK_SECONDS`] over a [`GOLDEN_DROP`] step-down
/// at [`GOLDEN_EDGE`]; (2) [`GOLDEN_TRIALS`] learning trials at that drop (seed
/// [`GOLDEN_SEED`]); (3) a greedy walk with the learned table over the same drop.
pub fn reference_run() -> Result<GoldenReport, SimulationError> {
    let pd_config =
        SimConfig { terrain: vec![StepDown { position: GOLDEN_EDGE, height: GOLDEN_DROP }], ..SimConfig::default() };
    let mut sim = Simulation::new(pd_config)?;
    let mut traj = Fnv1a::new();
    traj.f64(sim.nominal().omega_st);
    let (samples_pd, strikes_pd, pd_fell) = sampled_walk(&mut sim, GOLDEN_WALK_SECONDS, &mut traj)?;

    let learn_config = SimConfig {
        mode: ControllerMode::Learning,
        seed: GOLDEN_SEED,
        trial_drops: vec![GOLDEN_DROP],
        ..SimConfig::default()
    };
    let mut sim = Simulation::new(learn_config)?;
    let mut learn = Fnv1a::new();
    let mut trials = sim.train_trials(GOLDEN_TRIALS.0)?;
    sim.set_epsilon(0.0)?;
    trials.extend(sim.train_trials(GOLDEN_TRIALS.1)?);
    for t in &trials {
        learn.u64(u64::from(t.index));
        learn.f64(t.drop);
        learn.u64(u64::from(t.steps));
        learn.f64(t.average_reward);
        learn.u64(failure_code(t.failure));
        learn.u64(u64::from(t.converged));
    }
    for v in sim.controller().agent().q().values() {
        learn.f64(*v);
    }
    for v in sim.controller().greedy_policy() {
        learn.f64(v);
    }
    sim.set_mode(ControllerMode::Learned);
    sim.schedule_step_down(GOLDEN_DROP)?;
    let (samples_l, strikes_l, learned_fell) = sampled_walk(&mut sim, GOLDEN_WALK_SECONDS, &mut learn)?;

    Ok(GoldenReport {
        trajectory: traj.finish(),
        learning: learn.finish(),
        samples: samples_pd + samples_l,
        heel_strikes: strikes_pd + strikes_l,
        pd_fell,
        learned_fell,
        p_first: trials.first().map_or(0.0, |t| t.average_reward),
        p_last: trials.last().map_or(0.0, |t| t.average_reward),
    })
}

/// Walks the nominal PD gait (no step-down) for `seconds` in `advance` calls of `frame` s, the
/// workload of the speed benchmark (`core/examples/sim_speed.rs`, `tests/web/bench.mjs`);
/// returns the heel strikes taken.
pub fn nominal_walk(sim: &mut Simulation, seconds: f64, frame: f64) -> Result<u32, SimulationError> {
    let n = libm::round(seconds / frame) as u64;
    let mut events = Vec::new();
    let mut strikes = 0;
    for _ in 0..n {
        events.clear();
        sim.advance_into(frame, &mut events)?;
        strikes += events.iter().filter(|e| matches!(e, SimEvent::HeelStrike { .. })).count() as u32;
    }
    Ok(strikes)
}
