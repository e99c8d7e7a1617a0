//! Heel-strike impact map: plastic, no slip, the trailing foot leaves the floor.
//!
//! Two formulations, used against each other in tests: the floating-hip projection (impulse at
//! the new contact point) and the momentum balance (angular momentum of the walker about the new
//! contact point and of the trailing leg about the hip are conserved).

use crate::physics::dynamics::{Joint, Model, Vec2};
use libm::{cos, sin};
use nalgebra::{Matrix2, Matrix4, Matrix4x2, Vector2, Vector4};

/// Rates just after an impact, before relabelling, with the checks of a valid impact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactResult {
    /// Old stance (now trailing) leg rate, rad/s.
    pub q1d: f64,
    /// Old swing (now stance) leg rate, rad/s.
    pub q2d: f64,
    /// Hip velocity after the impact, m/s.
    pub hip_velocity: Vec2,
    /// Contact impulse at the new contact point (tangential, normal), N·s.
    pub impulse: Vec2,
    /// Vertical velocity of the trailing foot's contact point after impact, m/s (> 0: lifts off).
    pub trailing_lift_speed: f64,
}

fn cross(a: Vec2, b: Vec2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// Floating-hip mass matrix for z = (x_H, y_H, q1, q2).
fn floating_mass(model: &Model, q1: f64, q2: f64) -> Matrix4<f64> {
    let p = &model.params;
    let (m, c, i) = (p.leg_mass, p.leg_com, p.leg_inertia);
    let mt = model.total_mass();
    let j = i + m * c * c;
    let (a1, b1) = (-m * c * cos(q1), m * c * sin(q1));
    let (a2, b2) = (-m * c * cos(q2), m * c * sin(q2));
    Matrix4::new(mt, 0.0, a1, a2, 0.0, mt, b1, b2, a1, b1, j, 0.0, a2, b2, 0.0, j)
}

/// Jacobian of the velocity of the material point of leg `q`'s foot touching a flat floor.
fn contact_jacobian(model: &Model, q: f64, leg: usize) -> nalgebra::Matrix2x4<f64> {
    let r = model.params.foot_radius;
    let d = model.d;
    let mut jac = nalgebra::Matrix2x4::zeros();
    jac[(0, 0)] = 1.0;
    jac[(1, 1)] = 1.0;
    jac[(0, 2 + leg)] = -(d * cos(q) + r);
    jac[(1, 2 + leg)] = d * sin(q);
    jac
}

/// Impact by the floating-hip projection z'+ = z'− + M⁻¹ Jᵀ Λ with J z'+ = 0.
pub fn impact_projection(model: &Model, pre: &Joint) -> Option<ImpactResult> {
    impact_projection_after_push_off(model, pre, 0.0)
}

/// [`impact_projection`] after a push-off of `push_off` N·s on a level floor: the push-off is a
/// first impulse on the free walker at the trailing foot's contact point (its generalised
/// impulse J_tᵀ j), then the heel strike projects as before. A reference for
/// [`impact_after_push_off`], which reaches the same rates by momentum balance.
pub fn impact_projection_after_push_off(model: &Model, pre: &Joint, push_off: f64) -> Option<ImpactResult> {
    let me = floating_mass(model, pre.q1, pre.q2);
    let hv = model.hip_velocity(pre);
    let mut zd = Vector4::new(hv[0], hv[1], pre.q1d, pre.q2d);
    let jac = contact_jacobian(model, pre.q2, 1);
    let me_inv = me.try_inverse()?;
    if push_off != 0.0 {
        // The hip's position does not enter the direction: take it at the origin.
        let push = PushOff { impulse: push_off, floor_normal: [0.0, 1.0] };
        let (j, _) = push.impulse_at(model, [0.0, 0.0], pre.q1);
        zd += me_inv * contact_jacobian(model, pre.q1, 0).transpose() * Vector2::new(j[0], j[1]);
    }
    let jt: Matrix4x2<f64> = jac.transpose();
    let a: Matrix2<f64> = jac * me_inv * jt;
    let lambda: Vector2<f64> = -(a.try_inverse()? * (jac * zd));
    let zp = zd + me_inv * jt * lambda;
    let trailing = contact_jacobian(model, pre.q1, 0) * zp;
    Some(ImpactResult {
        q1d: zp[2],
        q2d: zp[3],
        hip_velocity: [zp[0], zp[1]],
        impulse: [lambda[0], lambda[1]],
        trailing_lift_speed: trailing[1],
    })
}

/// Angular momenta (whole walker about `point`, leg 1 about the hip) for a hip at `hip` moving at
/// `hip_vel` with leg rates `q1d`, `q2d`.
pub fn angular_momenta(model: &Model, s: &Joint, hip: Vec2, hip_vel: Vec2, point: Vec2) -> (f64, f64) {
    let p = &model.params;
    let (m, c, i) = (p.leg_mass, p.leg_com, p.leg_inertia);
    let rel = |a: Vec2| [a[0] - point[0], a[1] - point[1]];
    // CCW angular velocity of a leg is −q'.
    let mut total = p.hip_mass * cross(rel(hip), hip_vel);
    let mut trailing = 0.0;
    for (q, qd, is_trailing) in [(s.q1, s.q1d, true), (s.q2, s.q2d, false)] {
        let g = model.leg_com(hip, q);
        let gv = [hip_vel[0] - c * qd * cos(q), hip_vel[1] + c * qd * sin(q)];
        total += m * cross(rel(g), gv) - i * qd;
        if is_trailing {
            // About the (moving) hip with absolute velocities: the hip's impulsive acceleration
            // then drops out, so this momentum is conserved through the impact.
            let gh = [g[0] - hip[0], g[1] - hip[1]];
            trailing = m * cross(gh, gv) - i * qd;
        }
    }
    (total, trailing)
}

/// Linear momentum of the walker, kg·m/s.
fn linear_momentum(model: &Model, s: &Joint, hip_vel: Vec2) -> Vec2 {
    let p = &model.params;
    let (m, c) = (p.leg_mass, p.leg_com);
    let mut out = [model.total_mass() * hip_vel[0], model.total_mass() * hip_vel[1]];
    for (q, qd) in [(s.q1, s.q1d), (s.q2, s.q2d)] {
        out[0] -= m * c * qd * cos(q);
        out[1] += m * c * qd * sin(q);
    }
    out
}

/// An impulsive push-off along the trailing leg just before a heel strike (Byl & Tedrake's
/// actuated compass gait): the floor pushes the trailing foot at its contact point along the
/// line to the hip, as a leg that extends would, so the push has no moment about the hip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushOff {
    /// Size of the impulse, N·s (≥ 0).
    pub impulse: f64,
    /// Unit normal of the trailing foot's floor in the impact's frame (`[0, 1]` on a level
    /// stance segment).
    pub floor_normal: Vec2,
}

impl PushOff {
    /// The impulse vector on the walker and the point it acts at, for a hip at `hip` with the
    /// trailing (old stance) leg at angle `q1`: (N·s, m).
    pub fn impulse_at(&self, model: &Model, hip: Vec2, q1: f64) -> (Vec2, Vec2) {
        let arc = model.arc_centre(hip, q1);
        let r = model.params.foot_radius;
        let point = [arc[0] - r * self.floor_normal[0], arc[1] - r * self.floor_normal[1]];
        let to_hip = [hip[0] - point[0], hip[1] - point[1]];
        let scale = self.impulse / libm::hypot(to_hip[0], to_hip[1]);
        ([scale * to_hip[0], scale * to_hip[1]], point)
    }
}

/// Impact by momentum balance: after the impact leg 2 rolls on the floor, leg 1 swings freely.
///
/// This is the map the simulation uses: its 2×2 system stays well conditioned when the legs are
/// much lighter than the hip (the floating-hip matrix then has a near-singular block).
pub fn impact_momentum_balance(model: &Model, pre: &Joint, hip: Vec2) -> Option<ImpactResult> {
    momentum_balance(model, pre, hip, None)
}

/// Impact by momentum balance after a push-off: the push-off's moments about the new contact
/// point and about the hip are added to the momenta the impact conserves, and the reported
/// contact impulse is the new contact's alone. A zero push-off is [`impact_momentum_balance`]
/// bit for bit.
pub fn impact_after_push_off(model: &Model, pre: &Joint, hip: Vec2, push: PushOff) -> Option<ImpactResult> {
    momentum_balance(model, pre, hip, (push.impulse != 0.0).then_some(push))
}

fn momentum_balance(model: &Model, pre: &Joint, hip: Vec2, push: Option<PushOff>) -> Option<ImpactResult> {
    let contact = model.sole(hip, pre.q2);
    let hip_vel_pre = model.hip_velocity(pre);
    let mut before = angular_momenta(model, pre, hip, hip_vel_pre, contact);
    let push = push.map(|p| p.impulse_at(model, hip, pre.q1));
    if let Some((j, point)) = push {
        // The push acts along the line through the hip: it changes the whole walker's momentum
        // about the new contact point, not the trailing leg's about the hip.
        before.0 += cross([point[0] - contact[0], point[1] - contact[1]], j);
    }
    // Hip velocity after the impact: leg 2 rolls on the floor.
    let hip_vel_after = |q2d: f64| model.hip_velocity(&Joint { q1: pre.q2, q1d: q2d, ..*pre });
    // Momenta after the impact are linear in (q1d, q2d); build the matrix column by column.
    let after = |q1d: f64, q2d: f64| {
        let s = Joint { q1d, q2d, ..*pre };
        angular_momenta(model, &s, hip, hip_vel_after(q2d), contact)
    };
    let c1 = after(1.0, 0.0);
    let c2 = after(0.0, 1.0);
    let det = c1.0 * c2.1 - c2.0 * c1.1;
    if !(det.is_finite() && det != 0.0) {
        return None;
    }
    let q1d = (before.0 * c2.1 - c2.0 * before.1) / det;
    let q2d = (c1.0 * before.1 - before.0 * c1.1) / det;
    let post = Joint { q1d, q2d, ..*pre };
    let hip_velocity = hip_vel_after(q2d);
    let p0 = linear_momentum(model, pre, hip_vel_pre);
    let p1 = linear_momentum(model, &post, hip_velocity);
    let mut impulse = [p1[0] - p0[0], p1[1] - p0[1]];
    if let Some((j, _)) = push {
        impulse = [impulse[0] - j[0], impulse[1] - j[1]];
    }
    // Vertical velocity of the trailing foot's lowest material point.
    let trailing_lift_speed = hip_velocity[1] + model.d * sin(pre.q1) * q1d;
    Some(ImpactResult { q1d, q2d, hip_velocity, impulse, trailing_lift_speed })
}
