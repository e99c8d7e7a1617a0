//! Gait analysis: the period-1 limit cycle by a Newton solve on the Poincaré map (section just
//! after the heel strike, flat floor), its Floquet multipliers and the gait's figures.
//!
//! [`finder::find_gait`] is the one gait finder of the crate (CLI `cycle`, `walk`, the stability
//! map and `Simulation`'s start); [`continuation`] follows a gait through a parameter.

pub mod continuation;
mod error;
pub mod finder;
pub mod newton;

pub use error::GaitError;
pub use newton::{jacobian_of, multipliers, newton, newton_limited};

use crate::physics::dynamics::Joint;
use crate::physics::params::{PdParams, SimOptions, WalkerParams};
use crate::physics::terrain::Terrain;
use crate::physics::walker::{Event, HeelStrike, NoPulse, SimError, Walker};
use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};

/// State on the Poincaré section just after a heel strike: (q1, q1', q2'), with q2 = −q1.
pub type SectionState = [f64; 3];

/// The calibrated default gait's section state (model notes §4), a good first guess.
pub const DEFAULT_GUESS: SectionState = [-0.2018, 1.2849, 1.0346];

/// Starting points tried in turn by [`find_cycle`]: the calibrated gait first, then faster and
/// slower gaits so that other masses and gains (e.g. the uniform-rod preset) are found too.
pub const GUESSES: [SectionState; 8] = [
    DEFAULT_GUESS,
    [-0.3, 2.5, 0.0],
    [-0.25, 1.8, 0.5],
    [-0.15, 1.0, 0.8],
    [-0.35, 2.0, 1.5],
    [-0.4, 1.5, 1.0],
    [-0.45, 2.0, 0.5],
    [-0.35, 1.0, 1.2],
];

/// The fixed-guess search of earlier versions: the first stable period-1 cycle reached from
/// [`GUESSES`] (walking `solver.settle_steps` from each before the Newton solve); else the first
/// cycle found, stable or not. Kept because the calibration search and the reference Fig. 4 map
/// (the study's fixed-guess map) are defined by it; new code should call
/// [`finder::find_gait`], which tries these guesses and more.
pub fn find_cycle(
    params: &WalkerParams,
    pd: &PdParams,
    options: &SimOptions,
    solver: &CycleSolver,
) -> Result<LimitCycle, GaitError> {
    let mut first: Option<Result<LimitCycle, GaitError>> = None;
    for guess in GUESSES {
        let r = limit_cycle(params, pd, options, guess, solver);
        if let Ok(c) = &r {
            if c.stable {
                return r;
            }
        }
        if first.as_ref().is_none_or(|f| f.is_err() && r.is_ok()) {
            first = Some(r);
        }
    }
    first.unwrap_or(Err(GaitError::NoConvergence(f64::NAN)))
}

/// A period-1 walking cycle and its figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LimitCycle {
    /// Fixed point just after the heel strike: (q1, q1', q2'), rad and rad/s.
    pub section: SectionState,
    /// Residual |P(x) − x| at the solution.
    pub residual: f64,
    /// Step period, s.
    pub period: f64,
    /// Step length, m.
    pub step_length: f64,
    /// Walking speed, m/s.
    pub speed: f64,
    /// Nominal stance rate just after the heel strike ω*_st, rad/s.
    pub omega_st: f64,
    /// Floquet multipliers (eigenvalues of the Poincaré map's Jacobian) as (re, im).
    pub floquet: Vec<(f64, f64)>,
    /// Moduli of the Floquet multipliers, largest first.
    pub floquet_moduli: Vec<f64>,
    /// Whether every multiplier lies inside the unit circle.
    pub stable: bool,
    /// Absolute mechanical work of the hip per metre walked, J/m.
    pub hip_work_per_metre: f64,
    /// Net mechanical work of the hip per metre walked, J/m (equals the impact losses).
    pub net_work_per_metre: f64,
    /// Specific cost of transport: absolute hip work / (weight × distance).
    pub cost_of_transport: f64,
    /// Deepest scuffing of the swing sole during the cycle, m.
    pub scuff_depth: f64,
    /// Largest |tangential/normal| contact-force ratio during the cycle.
    pub friction_needed: f64,
    /// Hip angle at the heel strike, rad.
    pub hip_angle_at_strike: f64,
}

/// Settings of the cycle solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleSolver {
    /// Steps simulated from the guess before Newton starts.
    pub settle_steps: u32,
    /// Finite-difference perturbation of the section state.
    pub perturbation: f64,
    /// Convergence threshold on |P(x) − x|.
    pub tolerance: f64,
    /// Tighter integrator tolerances for the map (relative, absolute).
    pub rtol: f64,
    /// Absolute tolerance of the map's integration.
    pub atol: f64,
}

impl Default for CycleSolver {
    fn default() -> Self {
        Self { settle_steps: 0, perturbation: 1e-6, tolerance: 1e-11, rtol: 1e-12, atol: 1e-14 }
    }
}

/// The walker set up for one step of the Poincaré map.
fn start(params: &WalkerParams, pd: &PdParams, options: &SimOptions, x: &SectionState) -> Result<Walker, SimError> {
    let joint = Joint { q1: x[0], q2: -x[0], q1d: x[1], q2d: x[2] };
    Walker::new(*params, *pd, *options, Terrain::flat(), joint)
}

/// One application of the Poincaré map: the next section state and the heel strike.
pub fn step_map(
    params: &WalkerParams,
    pd: &PdParams,
    options: &SimOptions,
    x: &SectionState,
) -> Result<(SectionState, HeelStrike), GaitError> {
    let mut w = start(params, pd, options, x)?;
    let mut events = Vec::new();
    w.run_steps(1, options.step_time_limit * 1.01, &mut NoPulse, &mut events)?;
    match events.first() {
        Some(Event::HeelStrike(hs)) => Ok(([hs.post.q1, hs.post.q1d, hs.post.q2d], *hs)),
        Some(Event::Failure(f)) => {
            Err(GaitError::Falls(format!("{:?} ({:?}) at t = {:.4} s", f.kind, f.cause, f.time)))
        }
        None => Err(GaitError::Falls("no heel strike".into())),
    }
}

/// Finds the period-1 limit cycle near `guess` and analyses it.
pub fn limit_cycle(
    params: &WalkerParams,
    pd: &PdParams,
    options: &SimOptions,
    guess: SectionState,
    solver: &CycleSolver,
) -> Result<LimitCycle, GaitError> {
    let opts = SimOptions { rtol: solver.rtol.min(options.rtol), atol: solver.atol.min(options.atol), ..*options };
    let mut x = guess;
    for _ in 0..solver.settle_steps {
        x = step_map(params, pd, &opts, &x)?.0;
    }
    let map = |y: &SectionState| step_map(params, pd, &opts, y).map(|r| r.0);
    let (x, residual) = newton(&map, x, solver)?;
    analyse(params, pd, &opts, x, residual, solver)
}

/// The figures and Floquet multipliers of the gait through the fixed point `x` (residual
/// `residual`), with the map integrated at `opts`.
pub fn analyse(
    params: &WalkerParams,
    pd: &PdParams,
    opts: &SimOptions,
    x: SectionState,
    residual: f64,
    solver: &CycleSolver,
) -> Result<LimitCycle, GaitError> {
    let opts = *opts;
    let (_, hs) = step_map(params, pd, &opts, &x)?;
    let jac = jacobian(params, pd, &opts, &x, solver.perturbation)?;
    let (floquet, floquet_moduli) = multipliers(&jac);
    let weight = (params.hip_mass + 2.0 * params.leg_mass) * params.gravity;
    Ok(LimitCycle {
        section: x,
        residual,
        period: hs.step_duration,
        step_length: hs.step_length,
        speed: hs.step_length / hs.step_duration,
        omega_st: x[1],
        stable: floquet_moduli[0] < 1.0,
        floquet,
        floquet_moduli,
        hip_work_per_metre: hs.hip_work.1 / hs.step_length,
        net_work_per_metre: hs.hip_work.0 / hs.step_length,
        cost_of_transport: hs.hip_work.1 / (weight * hs.step_length),
        scuff_depth: hs.scuff_depth,
        friction_needed: hs.friction_needed,
        hip_angle_at_strike: hs.pre.hip_angle(),
    })
}

/// The map applied `k` times (the return map of a period-`k` gait).
pub fn iterate_map(
    params: &WalkerParams,
    pd: &PdParams,
    options: &SimOptions,
    x: &SectionState,
    k: u32,
) -> Result<SectionState, GaitError> {
    let mut y = *x;
    for _ in 0..k {
        y = step_map(params, pd, options, &y)?.0;
    }
    Ok(y)
}

/// Jacobian of the Poincaré map by central differences.
pub fn jacobian(
    params: &WalkerParams,
    pd: &PdParams,
    options: &SimOptions,
    x: &SectionState,
    delta: f64,
) -> Result<Matrix3<f64>, GaitError> {
    jacobian_of(&|y: &SectionState| step_map(params, pd, options, y).map(|r| r.0), x, delta)
}

/// One sample of a cycle for the phase plots of Fig. 5.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CycleSample {
    /// Time since the heel strike, s.
    pub t: f64,
    /// Angle of leg 1 (stance in the first step, swing in the second), rad.
    pub leg1_angle: f64,
    /// Rate of leg 1, rad/s.
    pub leg1_rate: f64,
    /// Hip angle φ_r of the current step, rad.
    pub hip_angle: f64,
    /// Hip angle rate, rad/s.
    pub hip_rate: f64,
    /// Set-point φ_d (+ offset), rad.
    pub set_point: f64,
    /// Hip torque, N·m.
    pub torque: f64,
    /// Whether a heel strike happened just before this sample.
    pub contact: bool,
}

/// Samples `steps` steps of the walk from section state `x` every `dt` seconds (Fig. 5 uses two
/// steps: one stride, so that leg 1 is seen in stance and in swing).
pub fn sample_cycle(
    params: &WalkerParams,
    pd: &PdParams,
    options: &SimOptions,
    x: &SectionState,
    steps: u32,
    dt: f64,
) -> Result<Vec<CycleSample>, GaitError> {
    let mut w = start(params, pd, options, x)?;
    let mut out = Vec::new();
    let mut events = Vec::new();
    let mut leg1_is_stance = true;
    let push = |w: &Walker, leg1_is_stance: bool, contact: bool, out: &mut Vec<CycleSample>| {
        let j = w.state().joint;
        let (a, r) = if leg1_is_stance { (j.q1, j.q1d) } else { (j.q2, j.q2d) };
        out.push(CycleSample {
            t: w.time(),
            leg1_angle: a,
            leg1_rate: r,
            hip_angle: j.hip_angle(),
            hip_rate: j.hip_rate(),
            set_point: pd.phi_d + w.offset_at(w.time()),
            torque: w.hip_torque(),
            contact,
        });
    };
    push(&w, leg1_is_stance, true, &mut out);
    while w.state().steps < steps {
        events.clear();
        w.advance(dt, &mut NoPulse, &mut events)?;
        let mut contact = false;
        for e in &events {
            match e {
                Event::HeelStrike(_) => {
                    leg1_is_stance = !leg1_is_stance;
                    contact = true;
                }
                Event::Failure(f) => return Err(GaitError::Falls(format!("{:?}", f.kind))),
            }
        }
        push(&w, leg1_is_stance, contact, &mut out);
        if w.time() > options.step_time_limit * f64::from(steps) {
            break;
        }
    }
    Ok(out)
}
