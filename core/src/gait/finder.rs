//! The gait finder: period-1 walking gaits from no guess at all, for any parameter set.
//!
//! Newton's method on the Poincaré map converges only from close by, and a walker started far
//! from its gait falls. So the finder tries several kinds of start, in order of cost, and stops
//! at the first stable gait:
//!
//! 1. a guess given by the caller (e.g. `biped cycle --guess`);
//! 2. the calibrated default gait, its rates scaled by the walker's time scale √(g/L);
//! 3. for a passive walker on a slope, the small-slope approximation of the simplest walker
//!    (Garcia et al. 1998: stance angle ∝ γ^⅓), its post-impact rates from the impact map;
//! 4. a spread of initial states, each simulated until the gait has settled;
//! 5. parameter continuation from the defaults: the calibrated gait followed along the straight
//!    line from the default parameters to the requested ones.
//!
//! Every start ends in a damped Newton solve ([`super::newton`]). When none reaches a gait, the
//! error lists what each start did.

pub use super::error::{describe_starts, StartKind, StartOutcome, StartReport};
use super::{limit_cycle, newton, step_map, CycleSolver, GaitError, LimitCycle, SectionState};
use super::{DEFAULT_GUESS, GUESSES};
use crate::physics::dynamics::{Joint, Model};
use crate::physics::impact::impact_momentum_balance;
use crate::physics::params::{PdParams, SimOptions, WalkerParams};
use serde::{Deserialize, Serialize};

/// Settings of the gait finder.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitFinder {
    /// The Newton solver (its `settle_steps` apply to the given guess and the calibrated gait).
    pub solver: CycleSolver,
    /// A guess to try first.
    pub guess: Option<SectionState>,
    /// Most steps simulated from a state of the spread while waiting for the gait to settle.
    pub max_settle_steps: u32,
    /// Try the spread of settled walks.
    pub spread: bool,
    /// Try continuation from the default parameters.
    pub continuation: bool,
}

impl Default for GaitFinder {
    fn default() -> Self {
        Self {
            solver: CycleSolver { settle_steps: 20, ..CycleSolver::default() },
            guess: None,
            max_settle_steps: 80,
            spread: true,
            continuation: true,
        }
    }
}

/// A gait found by [`find_gait`], with the record of every start tried.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FoundGait {
    /// The gait (stable when any start reached a stable one).
    pub cycle: LimitCycle,
    /// The start that reached it.
    pub start: StartKind,
    /// Every start tried, in order.
    pub starts: Vec<StartReport>,
}

/// Rate scale of a walker relative to the calibrated default, √(g/L) / √(9.81/0.4).
pub fn rate_scale(params: &WalkerParams) -> f64 {
    let d = WalkerParams::default();
    (params.gravity / params.leg_length).sqrt() / (d.gravity / d.leg_length).sqrt()
}

/// `x` with its rates multiplied by `scale`.
fn scaled(x: SectionState, scale: f64) -> SectionState {
    [x[0], x[1] * scale, x[2] * scale]
}

/// Whether the walker has no hip torque (passive, or both gains zero).
pub fn is_passive(pd: &PdParams) -> bool {
    pd.passive || (pd.kp == 0.0 && pd.kd == 0.0)
}

/// The passive small-slope approximation of the post-impact state, or why it does not apply.
///
/// Garcia et al. (1998) show the simplest walker's stance angle grows as γ^⅓ with the slope γ,
/// with θ* = 0.2003 at γ = 0.009 and a stance rate θ'* ≈ θ* in units of √(g/L). The swing rate
/// after the impact follows from the impact map applied to a symmetric pre-impact state.
pub fn small_slope_guess(params: &WalkerParams, pd: &PdParams) -> Result<SectionState, &'static str> {
    if !is_passive(pd) {
        return Err("needs a passive walker");
    }
    if params.slope <= 0.0 {
        return Err("needs a downhill slope");
    }
    let theta = (0.20031090 * cube_root(params.slope / 0.009)).clamp(0.05, 0.6);
    let omega = theta * (params.gravity / params.leg_length).sqrt();
    let model = Model::new(*params).map_err(|_| "invalid walker parameters")?;
    // Just before the impact both legs turn forward at about the stance rate (simplest walker).
    let pre = Joint { q1: theta, q2: -theta, q1d: omega, q2d: omega };
    let hip = model.hip(&pre, 0.0, 0.0);
    let imp = impact_momentum_balance(&model, &pre, hip).ok_or("the impact map is singular")?;
    if imp.q2d.is_nan() || imp.q2d <= 0.0 {
        return Err("the impact map reverses the stance leg");
    }
    // Rescale so the new stance rate is ω: the impact's loss is second order in θ.
    let k = omega / imp.q2d;
    Ok([-theta, omega, imp.q1d * k])
}

/// The real cube root of `r` > 0 by Newton's method on t³ = r (a guess needs no more accuracy,
/// and libm's `cbrt` would add 2 KB to the WebAssembly package, whose size has a budget).
fn cube_root(r: f64) -> f64 {
    let mut t = 1.0_f64.max(r / 3.0);
    for _ in 0..60 {
        let next = t - (t * t * t - r) / (3.0 * t * t);
        if (next - t).abs() <= 1e-15 * t {
            return next;
        }
        t = next;
    }
    t
}

/// Simulates from `x` until two successive section states differ by less than `tol` in every
/// component (after at least 3 steps) or `max_steps` steps; returns the last state and the
/// steps walked.
fn settle(
    params: &WalkerParams,
    pd: &PdParams,
    options: &SimOptions,
    x: SectionState,
    max_steps: u32,
    tol: f64,
) -> Result<(SectionState, u32), (GaitError, u32)> {
    let mut x = x;
    for k in 0..max_steps {
        let nx = step_map(params, pd, options, &x).map_err(|e| (e, k))?.0;
        let change = (nx[0] - x[0]).abs().max((nx[1] - x[1]).abs()).max((nx[2] - x[2]).abs());
        x = nx;
        if k >= 2 && change < tol {
            return Ok((x, k + 1));
        }
    }
    Ok((x, max_steps))
}

fn outcome_of(r: &Result<LimitCycle, GaitError>) -> StartOutcome {
    match r {
        Ok(c) if c.stable => StartOutcome::Stable(c.floquet_moduli[0]),
        Ok(c) => StartOutcome::Unstable(c.floquet_moduli[0]),
        Err(e) => StartOutcome::Failed(e.to_string()),
    }
}

/// The spread's states after [`GUESSES`] (whose first, the calibrated gait, is tried on its
/// own): slower, wider-stepping and faster-swinging gaits at the default time scale.
const EXTRA_SPREAD: [SectionState; 5] =
    [[-0.2, 0.9, 0.2], [-0.3, 1.4, 0.3], [-0.25, 1.2, 1.6], [-0.5, 2.5, 1.0], [-0.12, 0.6, 0.5]];

/// Finds a period-1 walking gait for the parameters with no guess needed (see the module
/// documentation for the order of the starts). Returns the first stable gait; when only unstable
/// gaits were reached, the first of those; when none, [`GaitError::NoGait`] with every start.
///
/// The last few gaits found are remembered: asked again for the same parameters and finder
/// settings (bit for bit), it returns a copy of the gait found before — the same result, since
/// the search is deterministic — instead of searching again (a study asks for the nominal gait
/// of the same walker for every trial set-up, check and walk).
pub fn find_gait(
    params: &WalkerParams,
    pd: &PdParams,
    options: &SimOptions,
    finder: &GaitFinder,
) -> Result<FoundGait, GaitError> {
    #[cfg(feature = "parallel")]
    {
        remembered::find(params, pd, options, finder)
    }
    #[cfg(not(feature = "parallel"))]
    {
        search_gait(params, pd, options, finder)
    }
}

/// The gaits [`find_gait`] remembers (native builds with the `parallel` feature, where the
/// studies run; the WebAssembly package, whose size has a budget, searches every time).
#[cfg(feature = "parallel")]
mod remembered {
    use super::{search_gait, FoundGait, GaitError, GaitFinder, PdParams, SimOptions, WalkerParams};
    use std::sync::{Mutex, OnceLock};

    /// How many gaits are remembered (the oldest is forgotten first).
    const GAITS: usize = 16;

    /// (key of the parameters and settings, the gait).
    fn memory() -> &'static Mutex<Vec<(String, FoundGait)>> {
        static MEMORY: OnceLock<Mutex<Vec<(String, FoundGait)>>> = OnceLock::new();
        MEMORY.get_or_init(|| Mutex::new(Vec::new()))
    }

    /// The remembered gait of the key, or a search whose gait is then remembered.
    pub(super) fn find(
        params: &WalkerParams,
        pd: &PdParams,
        options: &SimOptions,
        finder: &GaitFinder,
    ) -> Result<FoundGait, GaitError> {
        // Debug formatting tells every f64 bit pattern apart (but NaN payloads; a NaN
        // parameter fails validation and is never remembered).
        let key = format!("{params:?}{pd:?}{options:?}{finder:?}");
        let known = memory().lock().ok().and_then(|m| m.iter().find(|(k, _)| *k == key).map(|(_, f)| f.clone()));
        if let Some(found) = known {
            return Ok(found);
        }
        let found = search_gait(params, pd, options, finder)?;
        if let Ok(mut m) = memory().lock() {
            if m.len() >= GAITS {
                m.remove(0);
            }
            m.push((key, found.clone()));
        }
        Ok(found)
    }
}

/// [`find_gait`]'s search.
fn search_gait(
    params: &WalkerParams,
    pd: &PdParams,
    options: &SimOptions,
    finder: &GaitFinder,
) -> Result<FoundGait, GaitError> {
    params.validate().map_err(|e| GaitError::Sim(e.into()))?;
    pd.validate().map_err(|e| GaitError::Sim(e.into()))?;
    options.validate().map_err(|e| GaitError::Sim(e.into()))?;
    let solver = &finder.solver;
    let scale = rate_scale(params);
    let fast = CycleSolver { settle_steps: 0, ..*solver };
    let small = small_slope_guess(params, pd);
    let n_spread = if finder.spread { GUESSES.len() - 1 + EXTRA_SPREAD.len() } else { 0 };
    let total = 3 + n_spread + 1;
    let mut starts = Vec::with_capacity(total);
    let mut unstable: Option<(LimitCycle, StartKind)> = None;
    // The starts in order, by index (one copy of the bookkeeping below serves them all).
    for i in 0..total {
        let (kind, g) = match i {
            0 => match finder.guess {
                Some(g) => (StartKind::Given, g),
                None => continue,
            },
            1 => (StartKind::Calibrated, scaled(DEFAULT_GUESS, scale)),
            2 => (StartKind::SmallSlope, *small.as_ref().unwrap_or(&[f64::NAN; 3])),
            i if i < 3 + n_spread => {
                let j = i - 3;
                let g = if j + 1 < GUESSES.len() { GUESSES[j + 1] } else { EXTRA_SPREAD[j + 1 - GUESSES.len()] };
                (StartKind::Settled, scaled(g, scale))
            }
            _ if finder.continuation => (StartKind::Continuation, DEFAULT_GUESS),
            _ => continue,
        };
        let r = match kind {
            StartKind::Given | StartKind::Calibrated => limit_cycle(params, pd, options, g, solver),
            StartKind::SmallSlope => match &small {
                // The approximation is asymptotic in the slope: Newton from it directly, else
                // from a quarter of the slope (where it is closer) followed up the slope.
                Ok(_) => limit_cycle(params, pd, options, g, &fast).or_else(|_| {
                    let low = WalkerParams { slope: 0.25 * params.slope, ..*params };
                    let g_low = small_slope_guess(&low, pd).map_err(|e| GaitError::Lost(e.into()))?;
                    let c_low = limit_cycle(&low, pd, options, g_low, &fast)?;
                    continue_to((&low, pd), c_low.section, params, pd, options, solver)
                }),
                Err(why) => {
                    starts.push(StartReport { kind, guess: g, outcome: StartOutcome::Skipped((*why).into()) });
                    continue;
                }
            },
            StartKind::Settled => settle(params, pd, options, g, finder.max_settle_steps, 1e-3 * scale)
                .map_err(|(e, k)| settle_error(e, k))
                .and_then(|(x, _)| limit_cycle(params, pd, options, x, &fast)),
            StartKind::Continuation => {
                let d = (&WalkerParams::default(), &PdParams::default());
                continue_to(d, g, params, pd, options, solver)
            }
        };
        starts.push(StartReport { kind, guess: g, outcome: outcome_of(&r) });
        if let Ok(c) = r {
            if c.stable {
                return Ok(FoundGait { cycle: c, start: kind, starts });
            }
            if unstable.is_none() {
                unstable = Some((c, kind));
            }
        }
    }
    match unstable {
        Some((cycle, start)) => Ok(FoundGait { cycle, start, starts }),
        None => Err(GaitError::NoGait(starts)),
    }
}

fn settle_error(e: GaitError, steps: u32) -> GaitError {
    match e {
        GaitError::Falls(m) => GaitError::Lost(format!("the walker falls after {steps} steps: {m}")),
        e => e,
    }
}

/// The parameters a fraction `s` of the way from (`from`, `from_pd`) to (`params`, `pd`); a
/// passive end is reached by taking both gains to zero.
pub fn blend(
    from: (&WalkerParams, &PdParams),
    params: &WalkerParams,
    pd: &PdParams,
    s: f64,
) -> (WalkerParams, PdParams) {
    let a = from.0;
    let b = params;
    let mix = |x: f64, y: f64| x + s * (y - x);
    let w = WalkerParams {
        leg_length: mix(a.leg_length, b.leg_length),
        foot_radius: mix(a.foot_radius, b.foot_radius),
        leg_mass: mix(a.leg_mass, b.leg_mass),
        leg_inertia: mix(a.leg_inertia, b.leg_inertia),
        leg_com: mix(a.leg_com, b.leg_com),
        hip_mass: mix(a.hip_mass, b.hip_mass),
        slope: mix(a.slope, b.slope),
        gravity: mix(a.gravity, b.gravity),
    };
    let gains = |p: &PdParams| if is_passive(p) { (0.0, 0.0) } else { (p.kp, p.kd) };
    let (kpa, kda) = gains(from.1);
    let (kp, kd) = gains(pd);
    let p = PdParams { kp: mix(kpa, kp), kd: mix(kda, kd), phi_d: mix(from.1.phi_d, pd.phi_d), passive: false };
    (w, p)
}

/// Follows the gait `start` of (`from`, `from_pd`) to the requested parameters (natural
/// continuation in the blend fraction with a secant predictor and step halving), then solves
/// there with the full solver.
pub fn continue_to(
    from: (&WalkerParams, &PdParams),
    start: SectionState,
    params: &WalkerParams,
    pd: &PdParams,
    options: &SimOptions,
    solver: &CycleSolver,
) -> Result<LimitCycle, GaitError> {
    // Intermediate gaits need not be accurate, only close enough to seed the next solve.
    let loose = CycleSolver { settle_steps: 0, tolerance: 1e-8, rtol: 1e-10, atol: 1e-12, ..*solver };
    let opts = SimOptions { rtol: loose.rtol.min(options.rtol), atol: loose.atol.min(options.atol), ..*options };
    let solve = |s: f64, guess: SectionState| -> Result<SectionState, GaitError> {
        let (w, p) = blend(from, params, pd, s);
        let map = |y: &SectionState| step_map(&w, &p, &opts, y).map(|r| r.0);
        newton(&map, guess, &loose).map(|r| r.0)
    };
    let mut s = 0.0;
    let mut x = solve(0.0, start)?;
    let mut prev: Option<(f64, SectionState)> = None;
    let mut ds: f64 = 0.05;
    while s < 1.0 {
        let s_next = (s + ds).min(1.0);
        // Secant predictor from the last two gaits.
        let guess = match prev {
            Some((sp, xp)) => {
                let k = (s_next - s) / (s - sp);
                [x[0] + k * (x[0] - xp[0]), x[1] + k * (x[1] - xp[1]), x[2] + k * (x[2] - xp[2])]
            }
            None => x,
        };
        match solve(s_next, guess) {
            Ok(nx) => {
                prev = Some((s, x));
                x = nx;
                s = s_next;
                ds = (ds * 1.5).min(0.25);
            }
            Err(e) => {
                ds *= 0.5;
                if ds < 1e-3 {
                    return Err(GaitError::Lost(format!("the gait is lost {:.0} % of the way ({e})", 100.0 * s)));
                }
            }
        }
    }
    let fine = CycleSolver { settle_steps: 0, ..*solver };
    limit_cycle(params, pd, options, x, &fine)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blend_goes_from_the_defaults_to_the_target() {
        let target = WalkerParams { leg_length: 1.0, hip_mass: 10.0, ..WalkerParams::default() };
        let d = (&WalkerParams::default(), &PdParams::default());
        let (w0, p0) = blend(d, &target, &PdParams::passive(), 0.0);
        assert_eq!(w0, WalkerParams::default());
        assert_eq!(p0, PdParams::default());
        let (w1, p1) = blend(d, &target, &PdParams::passive(), 1.0);
        assert_eq!(w1, target);
        assert_eq!((p1.kp, p1.kd), (0.0, 0.0));
    }

    #[test]
    fn cube_root_is_accurate() {
        for r in [1e-3, 0.4, 1.0, 2.0, 27.0, 60.0] {
            let t = cube_root(r);
            assert!((t * t * t - r).abs() < 1e-12 * r.max(1.0), "{r}: {t}");
        }
    }

    #[test]
    fn small_slope_guess_needs_a_passive_walker_on_a_slope() {
        assert!(small_slope_guess(&WalkerParams::default(), &PdParams::default()).is_err());
        assert!(small_slope_guess(&WalkerParams::default(), &PdParams::passive()).is_err());
        let p = WalkerParams { slope: 0.009, ..WalkerParams::default() };
        let g = small_slope_guess(&p, &PdParams::passive()).unwrap();
        assert!(g[0] < 0.0 && g[1] > 0.0, "{g:?}");
    }
}
