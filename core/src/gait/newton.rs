//! Newton's method for the fixed points of a map of the section state, with the Jacobian by
//! central differences and the Floquet multipliers it gives.

use super::{CycleSolver, GaitError, SectionState};
use nalgebra::{Matrix3, Vector3};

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
