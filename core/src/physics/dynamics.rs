//! Swing-phase equations of motion of the curved-foot walker (model notes §1).
//!
//! `q1` is the stance leg, `q2` the swing leg, absolute angles from the floor normal; the unit
//! vector from a foot's arc centre up to the hip is `u(q) = (sin q, cos q)`. The stance foot rolls
//! without slip. Positions are in the slope frame: x along the floor (downhill positive), y normal.

use crate::physics::params::{ParamError, WalkerParams};
use libm::{cos, sin};
use serde::{Deserialize, Serialize};

/// Generalised coordinates and rates of the swing phase.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Joint {
    /// Stance leg angle, rad.
    pub q1: f64,
    /// Swing leg angle, rad.
    pub q2: f64,
    /// Stance leg rate, rad/s.
    pub q1d: f64,
    /// Swing leg rate, rad/s.
    pub q2d: f64,
}

impl Joint {
    /// Hip angle φ_r = q1 − q2 (swing leg ahead is positive), rad.
    #[inline]
    pub fn hip_angle(&self) -> f64 {
        self.q1 - self.q2
    }
    /// Hip angle rate, rad/s.
    #[inline]
    pub fn hip_rate(&self) -> f64 {
        self.q1d - self.q2d
    }
}

/// A 2-D point or vector, m (or m/s).
pub type Vec2 = [f64; 2];

/// The walker's mechanics with derived constants precomputed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Model {
    /// The parameters this model was built from.
    pub params: WalkerParams,
    /// Hip to foot arc centre, m.
    pub d: f64,
    k: f64,
    m_total: f64,
    m11_const: f64,
    m22: f64,
    g_cos: f64,
    g_sin: f64,
}

impl Model {
    /// Builds the model, validating the parameters.
    pub fn new(params: WalkerParams) -> Result<Self, ParamError> {
        params.validate()?;
        let WalkerParams { leg_length, foot_radius: r, leg_mass: m, leg_inertia: i, leg_com: c, hip_mass: mh, .. } =
            params;
        let d = leg_length - r;
        Ok(Self {
            params,
            d,
            k: mh * d + m * (2.0 * d - c),
            m_total: mh + 2.0 * m,
            m11_const: i + mh * (d * d + r * r) + m * ((d - c) * (d - c) + d * d + 2.0 * r * r),
            m22: i + m * c * c,
            g_cos: params.gravity * cos(params.slope),
            g_sin: params.gravity * sin(params.slope),
        })
    }

    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.m_total
    }

    /// Mass matrix M(q) as (M11, M12, M22).
    #[inline]
    pub fn mass_matrix(&self, q1: f64, q2: f64) -> (f64, f64, f64) {
        let p = &self.params;
        let m11 = self.m11_const + 2.0 * p.foot_radius * self.k * cos(q1);
        let m12 = -p.leg_mass * p.leg_com * (self.d * cos(q1 - q2) + p.foot_radius * cos(q2));
        (m11, m12, self.m22)
    }

    /// Angular accelerations (q1'', q2'') under hip torque `tau` (N·m, opening the legs).
    #[inline]
    pub fn accelerations(&self, s: &Joint, tau: f64) -> (f64, f64) {
        let p = &self.params;
        let (r, m, c) = (p.foot_radius, p.leg_mass, p.leg_com);
        let (s1, c1) = libm::sincos(s.q1);
        let (s2, c2) = libm::sincos(s.q2);
        // Angle-difference identities save two transcendental calls per evaluation.
        let (s12, c12) = (s1 * c2 - c1 * s2, c1 * c2 + s1 * s2);
        let m11 = self.m11_const + 2.0 * r * self.k * c1;
        let m12 = -m * c * (self.d * c12 + r * c2);
        let m22 = self.m22;
        // sin(q + γ) = sin q cos γ + cos q sin γ, with g folded in.
        let gs1 = s1 * self.g_cos + c1 * self.g_sin;
        let gs2 = s2 * self.g_cos + c2 * self.g_sin;
        let h1 = -r * self.k * s1 * s.q1d * s.q1d
            - m * c * (self.d * s12 - r * s2) * s.q2d * s.q2d
            - (self.k * gs1 + self.m_total * r * self.g_sin);
        let h2 = m * c * self.d * s12 * s.q1d * s.q1d + m * c * gs2;
        let b1 = tau - h1;
        let b2 = -tau - h2;
        let det = m11 * m22 - m12 * m12;
        ((m22 * b1 - m12 * b2) / det, (m11 * b2 - m12 * b1) / det)
    }

    /// Kinetic energy ½ q'ᵀ M q', J.
    pub fn kinetic_energy(&self, s: &Joint) -> f64 {
        let (m11, m12, m22) = self.mass_matrix(s.q1, s.q2);
        0.5 * (m11 * s.q1d * s.q1d + 2.0 * m12 * s.q1d * s.q2d + m22 * s.q2d * s.q2d)
    }

    /// Hip position for a stance arc centre at x = `x0 + R q1` on a floor at height `floor_y`, m.
    pub fn hip(&self, s: &Joint, x0: f64, floor_y: f64) -> Vec2 {
        let r = self.params.foot_radius;
        [x0 + r * s.q1 + self.d * sin(s.q1), floor_y + r + self.d * cos(s.q1)]
    }

    /// Hip velocity during stance (rolling foot), m/s.
    pub fn hip_velocity(&self, s: &Joint) -> Vec2 {
        let r = self.params.foot_radius;
        [(r + self.d * cos(s.q1)) * s.q1d, -self.d * sin(s.q1) * s.q1d]
    }

    /// Arc centre of the foot of a leg at angle `q` for a hip at `hip`, m.
    pub fn arc_centre(&self, hip: Vec2, q: f64) -> Vec2 {
        [hip[0] - self.d * sin(q), hip[1] - self.d * cos(q)]
    }

    /// Lowest point of a foot's arc (the sole point touching a flat floor), m.
    pub fn sole(&self, hip: Vec2, q: f64) -> Vec2 {
        let a = self.arc_centre(hip, q);
        [a[0], a[1] - self.params.foot_radius]
    }

    /// Centre of mass of a leg at angle `q` for a hip at `hip`, m.
    pub fn leg_com(&self, hip: Vec2, q: f64) -> Vec2 {
        let c = self.params.leg_com;
        [hip[0] - c * sin(q), hip[1] - c * cos(q)]
    }

    /// Height of the swing sole above the stance floor, m: d (cos q1 − cos q2) (R cancels).
    #[inline]
    pub fn swing_sole_height(&self, q1: f64, q2: f64) -> f64 {
        self.d * (cos(q1) - cos(q2))
    }

    /// Potential energy, J, of the walker with its hip at `hip` (absolute slope-frame position).
    pub fn potential_energy(&self, s: &Joint, hip: Vec2) -> f64 {
        let p = &self.params;
        let height = |pt: Vec2| pt[1] * self.g_cos - pt[0] * self.g_sin;
        p.hip_mass * height(hip) + p.leg_mass * (height(self.leg_com(hip, s.q1)) + height(self.leg_com(hip, s.q2)))
    }

    /// Contact force on the stance foot (tangential, normal), N, given the accelerations.
    pub fn contact_force(&self, s: &Joint, q1dd: f64, q2dd: f64) -> Vec2 {
        self.contact_force_with(s, q1dd, q2dd, (libm::sincos(s.q1), libm::sincos(s.q2)))
    }

    /// [`Model::contact_force`] with (sin, cos) of q1 and q2 already at hand.
    pub fn contact_force_with(&self, s: &Joint, q1dd: f64, q2dd: f64, trig: ((f64, f64), (f64, f64))) -> Vec2 {
        let p = &self.params;
        let (r, m, c) = (p.foot_radius, p.leg_mass, p.leg_com);
        let (s1, c1) = trig.0;
        let hip_acc =
            [(r + self.d * c1) * q1dd - self.d * s1 * s.q1d * s.q1d, -self.d * (c1 * s.q1d * s.q1d + s1 * q1dd)];
        let mut f = [self.m_total * hip_acc[0], self.m_total * hip_acc[1]];
        for ((sq, cq), qd, qdd) in [(trig.0, s.q1d, q1dd), (trig.1, s.q2d, q2dd)] {
            // G = H − c u(q): subtract the leg's own rotation from the hip acceleration.
            f[0] -= m * c * (cq * qdd - sq * qd * qd);
            f[1] += m * c * (cq * qd * qd + sq * qdd);
        }
        [f[0] - self.m_total * self.g_sin, f[1] + self.m_total * self.g_cos]
    }
}
