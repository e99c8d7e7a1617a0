//! Pseudo-arclength continuation of walking gaits in one parameter, with Floquet multipliers
//! along the branch, fold and period-doubling detection, and branch switching onto the period-2
//! (and period-4, ...) gaits born at each doubling: the route to chaos of the simplest walker
//! and the compass gait (Garcia et al. 1998; Goswami et al. 1998).
//!
//! Unknowns are y = (x, p/σ): the section state x (q1 rad, q1' rad/s, q2' rad/s) and the
//! parameter p scaled by σ so that a step of the arclength moves state and parameter alike.
//! A branch of period-k gaits solves G(y) = P^k(x; p) − x = 0; each step predicts along the
//! tangent (the null vector of G's 3×4 Jacobian) and corrects with Newton's method on G plus the
//! arclength condition, so folds (where p turns back) are passed.

use super::{iterate_map, multipliers, step_map, CycleSolver, GaitError, SectionState};
use crate::physics::params::{PdParams, SimOptions, WalkerParams};
use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};
use serde::{Deserialize, Serialize};

crate::coded_enum! {
    /// A parameter a gait can be followed in (its name: the CLI flag without dashes, snake case).
    pub enum ContinuationParam {
        /// Floor slope γ, rad.
        Slope = 0 => "slope": "floor slope γ, rad",
        /// Proportional gain kp, N·m/rad.
        Kp = 1 => "kp": "proportional gain kp, N·m/rad",
        /// Derivative gain kd, N·m·s/rad.
        Kd = 2 => "kd": "derivative gain kd, N·m·s/rad",
        /// Set-point φ_d, rad.
        PhiD = 3 => "phi_d": "set-point φ_d, rad",
        /// Hip mass M_h, kg.
        HipMass = 4 => "hip_mass": "hip mass M_h, kg",
        /// Leg centre of mass c from the hip, m.
        LegCom = 5 => "leg_com": "leg centre of mass c from the hip, m",
        /// Foot radius R, m.
        FootRadius = 6 => "foot_radius": "foot radius R, m",
    }
}

impl ContinuationParam {
    /// The SI unit, the parameter table's ([`crate::util::spec`]).
    pub fn unit(self) -> &'static str {
        crate::util::spec::find(self.name()).map_or("", |p| p.unit)
    }

    /// Its value in a parameter set.
    pub fn get(self, w: &WalkerParams, pd: &PdParams) -> f64 {
        match self {
            Self::Slope => w.slope,
            Self::Kp => pd.kp,
            Self::Kd => pd.kd,
            Self::PhiD => pd.phi_d,
            Self::HipMass => w.hip_mass,
            Self::LegCom => w.leg_com,
            Self::FootRadius => w.foot_radius,
        }
    }

    /// The parameter set with this parameter at `v`.
    pub fn with(self, w: &WalkerParams, pd: &PdParams, v: f64) -> (WalkerParams, PdParams) {
        let (mut w, mut pd) = (*w, *pd);
        match self {
            Self::Slope => w.slope = v,
            Self::Kp => pd.kp = v,
            Self::Kd => pd.kd = v,
            Self::PhiD => pd.phi_d = v,
            Self::HipMass => w.hip_mass = v,
            Self::LegCom => w.leg_com = v,
            Self::FootRadius => w.foot_radius = v,
        }
        (w, pd)
    }
}

/// Settings of a continuation run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuationOptions {
    /// The parameter.
    pub param: ContinuationParam,
    /// Where the branch ends (in the parameter's unit); it starts at the configuration's value.
    pub to: f64,
    /// First step along the branch, in the parameter's unit.
    pub step: f64,
    /// Largest step, in the parameter's unit.
    pub max_step: f64,
    /// Most points per branch.
    pub max_points: usize,
    /// How many doublings to follow: 0 only the period-1 branch, 1 also period 2, 2 also period 4.
    pub doublings: u32,
    /// Newton settings (tolerance, integrator tolerances, finite-difference perturbation).
    pub solver: CycleSolver,
}

impl ContinuationOptions {
    /// Options for following `param` to `to`, 200 points at most, steps of 1/50 of the range.
    pub fn new(param: ContinuationParam, from: f64, to: f64) -> Self {
        let range = (to - from).abs().max(1e-9);
        Self {
            param,
            to,
            step: range / 50.0,
            max_step: range / 40.0,
            max_points: 200,
            doublings: 2,
            solver: CycleSolver { tolerance: 1e-10, rtol: 1e-11, atol: 1e-13, ..CycleSolver::default() },
        }
    }
}

/// One point of a branch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BranchPoint {
    /// Period of the gait in steps (1, 2, 4, ...).
    pub period: u32,
    /// Parameter value, in the parameter's unit.
    pub param: f64,
    /// Section state of the first step of the orbit (q1 rad, q1' rad/s, q2' rad/s).
    pub section: SectionState,
    /// Stance angle q1 just after each heel strike of the orbit, rad (`period` values).
    pub stance_angles: Vec<f64>,
    /// Floquet multipliers of the period-k map, (re, im), largest modulus first.
    pub multipliers: Vec<(f64, f64)>,
    /// Largest Floquet modulus.
    pub max_modulus: f64,
    /// Whether every multiplier lies inside the unit circle.
    pub stable: bool,
}

/// What was found between two branch points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BifurcationKind {
    /// The branch turns back in the parameter (a multiplier passes +1).
    Fold,
    /// A real multiplier passes −1: a gait of twice the period is born.
    PeriodDoubling,
}

/// A bifurcation on a branch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bifurcation {
    /// Kind.
    pub kind: BifurcationKind,
    /// Period of the branch it lies on.
    pub period: u32,
    /// Parameter value, in the parameter's unit.
    pub param: f64,
    /// Section state there.
    pub section: SectionState,
}

/// A branch of gaits of one period.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Branch {
    /// Period in steps.
    pub period: u32,
    /// The points in order of arclength.
    pub points: Vec<BranchPoint>,
    /// Why the branch ends.
    pub end: String,
}

/// The result of [`continue_gait`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContinuationResult {
    /// The parameter followed.
    pub param: ContinuationParam,
    /// The period-1 branch first, then the branches born at doublings.
    pub branches: Vec<Branch>,
    /// Every fold and doubling found, in order of discovery.
    pub bifurcations: Vec<Bifurcation>,
    /// Parameter values of the period doublings (of every branch), in order of discovery.
    pub period_doubling: Vec<f64>,
}

struct Problem<'a> {
    w: &'a WalkerParams,
    pd: &'a PdParams,
    opts: SimOptions,
    param: ContinuationParam,
    sigma: f64,
    period: u32,
    delta: f64,
}

type Y = Vector4<f64>;

impl Problem<'_> {
    fn p_of(&self, y: &Y) -> f64 {
        y[3] * self.sigma
    }
    fn x_of(y: &Y) -> SectionState {
        [y[0], y[1], y[2]]
    }
    fn map_at(&self, x: &SectionState, p: f64) -> Result<SectionState, GaitError> {
        let (w, pd) = self.param.with(self.w, self.pd, p);
        w.validate().map_err(|e| GaitError::Sim(e.into()))?;
        iterate_map(&w, &pd, &self.opts, x, self.period)
    }
    fn residual(&self, y: &Y) -> Result<Vector3<f64>, GaitError> {
        let x = Self::x_of(y);
        let px = self.map_at(&x, self.p_of(y))?;
        Ok(Vector3::new(px[0] - x[0], px[1] - x[1], px[2] - x[2]))
    }
    /// G and its 3×4 Jacobian (central differences), as the top rows of a 4×4 matrix.
    fn jacobian(&self, y: &Y) -> Result<(Vector3<f64>, Matrix4<f64>), GaitError> {
        let g = self.residual(y)?;
        let mut jac = Matrix4::zeros();
        for j in 0..4 {
            let mut yp = *y;
            let mut ym = *y;
            yp[j] += self.delta;
            ym[j] -= self.delta;
            let gp = self.residual(&yp)?;
            let gm = self.residual(&ym)?;
            for i in 0..3 {
                jac[(i, j)] = (gp[i] - gm[i]) / (2.0 * self.delta);
            }
        }
        Ok((g, jac))
    }
    /// The unit tangent from a Jacobian, oriented along `prev`.
    fn tangent(jac: &Matrix4<f64>, prev: &Y) -> Option<Y> {
        let mut a = *jac;
        for j in 0..4 {
            a[(3, j)] = prev[j];
        }
        let t = a.lu().solve(&Vector4::new(0.0, 0.0, 0.0, 1.0))?;
        let n = t.norm();
        (n.is_finite() && n > 0.0).then(|| t / n)
    }
    /// Newton on G(y) = 0 with t·(y − y_pred) = 0.
    fn correct(&self, y_pred: &Y, t: &Y, tol: f64) -> Result<(Y, Matrix4<f64>), GaitError> {
        let mut y = *y_pred;
        let mut residual = f64::NAN;
        for _ in 0..12 {
            let (g, mut jac) = self.jacobian(&y)?;
            residual = g.norm();
            if residual < tol {
                return Ok((y, jac));
            }
            for j in 0..4 {
                jac[(3, j)] = t[j];
            }
            let rhs = Vector4::new(-g[0], -g[1], -g[2], -t.dot(&(y - y_pred)));
            let dy = jac.lu().solve(&rhs).ok_or(GaitError::NoConvergence(g.norm()))?;
            // A corrector that runs away has lost the branch: shorten the step instead.
            if dy.norm() > 0.2 {
                return Err(GaitError::NoConvergence(g.norm()));
            }
            y += dy;
        }
        // The integrator's round-off puts a floor under the residual: close to it is converged.
        let (g, jac) = self.jacobian(&y)?;
        if g.norm() < 100.0 * tol {
            return Ok((y, jac));
        }
        Err(GaitError::NoConvergence(residual.min(g.norm())))
    }
    fn point(&self, y: &Y, jac: &Matrix4<f64>) -> Result<BranchPoint, GaitError> {
        let x = Self::x_of(y);
        let p = self.p_of(y);
        let mut dp = Matrix3::identity();
        for i in 0..3 {
            for j in 0..3 {
                dp[(i, j)] += jac[(i, j)];
            }
        }
        let (mults, moduli) = multipliers(&dp);
        let (w, pd) = self.param.with(self.w, self.pd, p);
        let mut angles = vec![x[0]];
        let mut z = x;
        for _ in 1..self.period {
            z = step_map(&w, &pd, &self.opts, &z)?.0;
            angles.push(z[0]);
        }
        Ok(BranchPoint {
            period: self.period,
            param: p,
            section: x,
            stance_angles: angles,
            max_modulus: moduli[0],
            stable: moduli[0] < 1.0,
            multipliers: mults,
        })
    }
}

/// det(DP + I) = Π(λ + 1): changes sign where a real multiplier passes −1 (a complex pair
/// contributes |λ + 1|² > 0).
fn doubling_test(p: &BranchPoint) -> f64 {
    let mut re = 1.0;
    let mut im = 0.0;
    for (a, b) in &p.multipliers {
        let (x, y) = (a + 1.0, *b);
        let nre = re * x - im * y;
        im = re * y + im * x;
        re = nre;
    }
    re
}

/// The eigenvector of the period-k map's Jacobian for its multiplier nearest −1.
fn doubling_direction(dp: &Matrix3<f64>) -> Option<Vector3<f64>> {
    // (DP + I) v = 0 with DP + I of rank 2: v is orthogonal to its rows, so the cross product of
    // the two rows spanning the most area gives it.
    let a = dp + Matrix3::identity();
    let rows = [a.row(0).transpose(), a.row(1).transpose(), a.row(2).transpose()];
    let mut best: Option<Vector3<f64>> = None;
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        let v = rows[i].cross(&rows[j]);
        if best.is_none_or(|b| v.norm() > b.norm()) {
            best = Some(v);
        }
    }
    let v = best?;
    let n = v.norm();
    (n > 0.0 && n.is_finite()).then(|| v / n)
}

/// Follows the period-1 gait at `start` (a fixed point for the parameters as given) in
/// `copts.param` towards `copts.to`, and the gaits born at its period doublings.
pub fn continue_gait(
    params: &WalkerParams,
    pd: &PdParams,
    options: &SimOptions,
    start: SectionState,
    copts: &ContinuationOptions,
) -> Result<ContinuationResult, GaitError> {
    let from = copts.param.get(params, pd);
    if matches!(copts.param, ContinuationParam::Kp | ContinuationParam::Kd | ContinuationParam::PhiD) && pd.passive {
        return Err(GaitError::Lost(format!("{} has no effect on a passive walker", copts.param.name())));
    }
    let sigma = (from.abs().max(copts.to.abs())).max(1e-6);
    let opts =
        SimOptions { rtol: copts.solver.rtol.min(options.rtol), atol: copts.solver.atol.min(options.atol), ..*options };
    let mut result = ContinuationResult {
        param: copts.param,
        branches: Vec::new(),
        bifurcations: Vec::new(),
        period_doubling: Vec::new(),
    };
    let dir = if copts.to >= from { 1.0 } else { -1.0 };
    let first = Problem { w: params, pd, opts, param: copts.param, sigma, period: 1, delta: copts.solver.perturbation };
    let y0 = Vector4::new(start[0], start[1], start[2], from / sigma);
    let (y0, _) = first.correct(&y0, &Vector4::new(0.0, 0.0, 0.0, 1.0), copts.solver.tolerance)?;
    // Work list: (period, start y, start tangent).
    let mut queue = vec![(1u32, y0, Vector4::new(0.0, 0.0, 0.0, dir))];
    while let Some((period, y_start, t_start)) = queue.pop() {
        let prob = Problem { period, ..first };
        let known = result.bifurcations.len();
        let branch = follow(&prob, y_start, t_start, copts, from, &mut result);
        let level = period.trailing_zeros();
        if level < copts.doublings {
            for b in result.bifurcations[known..].iter().filter(|b| b.kind == BifurcationKind::PeriodDoubling) {
                if let Some(start) = switch_branch(&prob, b, copts) {
                    queue.push((period * 2, start.0, start.1));
                }
            }
        }
        result.branches.push(branch);
    }
    result.branches.sort_by_key(|b| b.period);
    Ok(result)
}

/// A first point on the period-2k branch born at doubling `b`, and its tangent.
fn switch_branch(prob: &Problem, b: &Bifurcation, copts: &ContinuationOptions) -> Option<(Y, Y)> {
    let double = Problem { period: prob.period * 2, ..*prob };
    let y_pd = Vector4::new(b.section[0], b.section[1], b.section[2], b.param / prob.sigma);
    let (_, jac) = prob.jacobian(&y_pd).ok()?;
    let mut dp = Matrix3::zeros();
    for i in 0..3 {
        for j in 0..3 {
            dp[(i, j)] = jac[(i, j)];
        }
    }
    let dp = dp + Matrix3::identity();
    let v = doubling_direction(&dp)?;
    // The new branch leaves the old one along v with dp/ds = 0; the arclength condition keeps
    // the corrector off the old branch (which crosses the hyperplane elsewhere).
    for eps in [1e-3, 3e-3, 1e-2, 3e-2] {
        for sign in [1.0, -1.0] {
            let t = Vector4::new(sign * v[0], sign * v[1], sign * v[2], 0.0);
            let y_pred = y_pd + t * eps;
            if let Ok((y, _)) = double.correct(&y_pred, &t, copts.solver.tolerance) {
                // Genuinely of the doubled period: one step does not return to the start.
                let one = prob.residual(&y).ok()?;
                if one.norm() > 1e-6 {
                    return Some((y, t));
                }
            }
        }
    }
    None
}

/// Follows one branch from `y` along `t`, recording points and bifurcations.
fn follow(
    prob: &Problem,
    y_start: Y,
    t_start: Y,
    copts: &ContinuationOptions,
    from: f64,
    result: &mut ContinuationResult,
) -> Branch {
    let tol = copts.solver.tolerance * f64::from(prob.period);
    let mut points = Vec::new();
    let lo = from.min(copts.to);
    let hi = from.max(copts.to);
    let mut h = copts.step / prob.sigma;
    let h_max = copts.max_step / prob.sigma;
    let h_min = h_max * 1e-4;
    let end;
    let (mut y, mut t, mut last) = match prob.jacobian(&y_start).and_then(|(_, jac)| {
        let t = Problem::tangent(&jac, &t_start).ok_or(GaitError::NoConvergence(f64::NAN))?;
        Ok((jac, t))
    }) {
        Ok((jac, t)) => match prob.point(&y_start, &jac) {
            Ok(p) => (y_start, t, p),
            Err(e) => return Branch { period: prob.period, points, end: e.to_string() },
        },
        Err(e) => return Branch { period: prob.period, points, end: e.to_string() },
    };
    points.push(last.clone());
    loop {
        if points.len() >= copts.max_points {
            end = format!("{} points", copts.max_points);
            break;
        }
        let y_pred = y + t * h;
        let corrected = prob.correct(&y_pred, &t, tol).and_then(|(yn, jac)| {
            let tn = Problem::tangent(&jac, &t).ok_or(GaitError::NoConvergence(f64::NAN))?;
            let pt = prob.point(&yn, &jac)?;
            Ok((yn, tn, pt))
        });
        match corrected {
            Ok((yn, tn, pt)) => {
                let p = pt.param;
                if tn[3] * t[3] < 0.0 {
                    let (xa, xb) = (Problem::x_of(&y), Problem::x_of(&yn));
                    let section = [0.5 * (xa[0] + xb[0]), 0.5 * (xa[1] + xb[1]), 0.5 * (xa[2] + xb[2])];
                    result.bifurcations.push(Bifurcation {
                        kind: BifurcationKind::Fold,
                        period: prob.period,
                        param: 0.5 * (last.param + p),
                        section,
                    });
                }
                let (ta, tb) = (doubling_test(&last), doubling_test(&pt));
                if ta * tb < 0.0 && ta.is_finite() && tb.is_finite() {
                    let b = locate_doubling(prob, &last, &pt, tol);
                    result.period_doubling.push(b.param);
                    result.bifurcations.push(b);
                }
                let out = p < lo - 1e-12 * prob.sigma || p > hi + 1e-12 * prob.sigma;
                y = yn;
                t = tn;
                last = pt;
                points.push(last.clone());
                if out {
                    end = format!("reached the end of the range at {p:.6}");
                    break;
                }
                h = (h * 1.3).min(h_max);
            }
            Err(GaitError::Sim(crate::physics::walker::SimError::Param(e))) => {
                // The branch runs into the edge of the valid parameters (e.g. a hip mass < 0):
                // shorten the step to end close to it.
                h *= 0.5;
                if h < h_min {
                    end = format!("stopped at {:.6}, the limit of the parameter ({})", last.param, e.rule);
                    break;
                }
            }
            Err(e) => {
                h *= 0.5;
                if h < h_min {
                    end = format!("lost at {:.6}: {e}", last.param);
                    break;
                }
            }
        }
    }
    Branch { period: prob.period, points, end }
}

/// Refines a doubling between two points by the secant method on det(DP + I) along the
/// parameter (a doubling is not a fold, so the branch is a graph over the parameter there).
fn locate_doubling(prob: &Problem, a: &BranchPoint, b: &BranchPoint, tol: f64) -> Bifurcation {
    let mut pa = (a.param, doubling_test(a), a.section);
    let mut pb = (b.param, doubling_test(b), b.section);
    let mut best = if pa.1.abs() < pb.1.abs() { pa } else { pb };
    for _ in 0..8 {
        if (pb.0 - pa.0).abs() < 1e-12 * prob.sigma {
            break;
        }
        let f = pa.1 / (pa.1 - pb.1);
        let p = pa.0 + f * (pb.0 - pa.0);
        let x: SectionState = std::array::from_fn(|i| pa.2[i] + f * (pb.2[i] - pa.2[i]));
        let y_pred = Vector4::new(x[0], x[1], x[2], p / prob.sigma);
        // Fixing the parameter: the tangent (0, 0, 0, 1) makes the arclength condition p = p*.
        let Ok((y, jac)) = prob.correct(&y_pred, &Vector4::new(0.0, 0.0, 0.0, 1.0), tol) else { break };
        let Ok(pt) = prob.point(&y, &jac) else { break };
        let now = (pt.param, doubling_test(&pt), pt.section);
        if now.1.abs() < best.1.abs() {
            best = now;
        }
        // Keep the bracket (regula falsi: the test function is smooth across a doubling).
        if now.1 * pa.1 < 0.0 {
            pb = now;
        } else {
            pa = now;
        }
    }
    Bifurcation { kind: BifurcationKind::PeriodDoubling, period: prob.period, param: best.0, section: best.2 }
}
