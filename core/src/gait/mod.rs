//! Gait analysis: the period-1 limit cycle by a Newton solve on the Poincaré map (section just
//! after the heel strike, flat floor), its Floquet multipliers and the gait's figures.
//!
//! [`finder::find_gait`] is the one gait finder of the crate (CLI `cycle`, `walk`, the stability
//! map and `Simulation`'s start); [`continuation`] follows a gait through a parameter.

pub mod continuation;
pub mod finder;

use crate::dynamics::Joint;
use crate::params::{PdParams, SimOptions, WalkerParams};
use crate::terrain::Terrain;
use crate::walker::{Event, HeelStrike, NoPulse, SimError, Walker};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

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
/// ([`crate::analysis::MapMethod::FixedGuesses`]) are defined by it; new code should call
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

/// Why no limit cycle was found.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GaitError {
    /// The simulation was refused (bad parameters).
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The walker fell while settling or during the Newton iteration.
    #[error("the walker falls from the initial guess: {0}")]
    Falls(String),
    /// Newton's method did not converge.
    #[error("Newton iteration did not converge (residual {0:e})")]
    NoConvergence(f64),
    /// A gait followed through a parameter was lost on the way (a fold, a fall, an edge of the
    /// walking region).
    #[error("{0}")]
    Lost(String),
    /// No start of the gait finder reached a period-1 gait; what each start did.
    #[error("no period-1 walking gait found: {}", finder::describe_starts(.0))]
    NoGait(Vec<finder::StartReport>),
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

/// Damped (trust-region) Newton solve of `map(x) = x`; returns the fixed point and |map(x) − x|.
///
/// A step longer than the trust radius is shortened to it, and a step that makes the residual
/// grow or the walker fall is retried with a radius a quarter of its length: far from the gait a
/// full Newton step leaves the walking region, near it the full step is taken (quadratic
/// convergence). The radius starts at 0.1 (rad, rad/s) and doubles after a shortened step that
/// was accepted, up to 1.
pub fn newton(
    map: &dyn Fn(&SectionState) -> Result<SectionState, GaitError>,
    guess: SectionState,
    solver: &CycleSolver,
) -> Result<(SectionState, f64), GaitError> {
    newton_limited(map, guess, solver, 40)
}

/// [`newton`] with at most `iterations` Newton steps (a cheap try from a neighbour's gait).
pub fn newton_limited(
    map: &dyn Fn(&SectionState) -> Result<SectionState, GaitError>,
    guess: SectionState,
    solver: &CycleSolver,
    iterations: u32,
) -> Result<(SectionState, f64), GaitError> {
    let mut x = guess;
    let px = map(&x)?;
    let mut f = Vector3::new(px[0] - x[0], px[1] - x[1], px[2] - x[2]);
    let mut residual = f.norm();
    let mut radius: f64 = 0.1;
    // Below this the residual is at the integrator's round-off: accept rather than fight noise.
    let floor = solver.tolerance * 100.0;
    for _ in 0..iterations {
        if residual < solver.tolerance || !residual.is_finite() {
            break;
        }
        let jac = jacobian_of(map, &x, solver.perturbation)? - Matrix3::identity();
        let Some(dx) = jac.lu().solve(&(-f)) else {
            return Err(GaitError::NoConvergence(residual));
        };
        let norm = dx.norm();
        if !norm.is_finite() {
            return Err(GaitError::NoConvergence(residual));
        }
        let mut accepted = false;
        let mut last_err = None;
        for _ in 0..10 {
            let scale = (radius / norm).min(1.0);
            let xt = [x[0] + scale * dx[0], x[1] + scale * dx[1], x[2] + scale * dx[2]];
            match map(&xt) {
                Ok(pxt) => {
                    let ft = Vector3::new(pxt[0] - xt[0], pxt[1] - xt[1], pxt[2] - xt[2]);
                    let rt = ft.norm();
                    if rt < residual || rt < floor {
                        x = xt;
                        f = ft;
                        residual = rt;
                        if scale < 1.0 {
                            radius = (2.0 * radius).min(1.0);
                        }
                        accepted = true;
                        break;
                    }
                }
                Err(e @ GaitError::Falls(_)) => last_err = Some(e),
                Err(_) => {}
            }
            radius = 0.25 * scale * norm;
        }
        if !accepted {
            // A fall says more than a residual that would not shrink.
            return Err(last_err.unwrap_or(GaitError::NoConvergence(residual)));
        }
    }
    if residual.is_nan() || residual >= floor {
        return Err(GaitError::NoConvergence(residual));
    }
    Ok((x, residual))
}

/// Jacobian of `map` at `x` by central differences of half-width `delta`.
pub fn jacobian_of(
    map: &dyn Fn(&SectionState) -> Result<SectionState, GaitError>,
    x: &SectionState,
    delta: f64,
) -> Result<Matrix3<f64>, GaitError> {
    let mut jac = Matrix3::zeros();
    for j in 0..3 {
        let mut xp = *x;
        let mut xm = *x;
        xp[j] += delta;
        xm[j] -= delta;
        let fp = map(&xp)?;
        let fm = map(&xm)?;
        for i in 0..3 {
            jac[(i, j)] = (fp[i] - fm[i]) / (2.0 * delta);
        }
    }
    Ok(jac)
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

/// Floquet multipliers of a Jacobian as (re, im), largest modulus first, and their moduli.
pub fn multipliers(jac: &Matrix3<f64>) -> (Vec<(f64, f64)>, Vec<f64>) {
    let eig = jac.complex_eigenvalues();
    let mut floquet: Vec<(f64, f64)> = eig.iter().map(|c| (c.re, c.im)).collect();
    floquet.sort_by(|a, b| modulus(*b).total_cmp(&modulus(*a)));
    let moduli = floquet.iter().map(|c| modulus(*c)).collect();
    (floquet, moduli)
}

fn modulus(c: (f64, f64)) -> f64 {
    libm::hypot(c.0, c.1)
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
