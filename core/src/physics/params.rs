//! Parameters of the walker, its PD hip controller and the simulation, with validation.
//!
//! Every quantity is in SI units (m, kg, s, rad). Defaults are the paper's values where the paper
//! gives them and the calibrated defaults of the model notes (§4, "paper" preset) where it does not.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A parameter that failed validation: which one, its value, and the rule it broke.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("invalid parameter `{name}` = {value}: {rule}")]
pub struct ParamError {
    /// Name of the parameter (the CLI flag / FMU variable name without prefix).
    pub name: &'static str,
    /// The rejected value.
    pub value: f64,
    /// What the value must satisfy.
    pub rule: &'static str,
}

pub(crate) fn check(name: &'static str, value: f64, ok: bool, rule: &'static str) -> Result<(), ParamError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(ParamError { name, value, rule })
    }
}

/// [`check`] for a count: `value` must lie in `range`, which `rule` states in words.
pub(crate) fn check_count(
    name: &'static str,
    value: u32,
    range: std::ops::RangeInclusive<u32>,
    rule: &'static str,
) -> Result<(), ParamError> {
    check(name, f64::from(value), range.contains(&value), rule)
}

/// Mechanical parameters of the planar two-link walker with circular feet.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WalkerParams {
    /// Leg length from hip to sole, m (paper: 0.4).
    pub leg_length: f64,
    /// Radius of the circular foot, m (paper: 0.1).
    pub foot_radius: f64,
    /// Mass of one leg, kg (paper: 1.0).
    pub leg_mass: f64,
    /// Inertia of one leg about its centre of mass, kg·m² (paper: 0.01).
    pub leg_inertia: f64,
    /// Distance from the hip to a leg's centre of mass along the leg, m (open; default 0.11).
    pub leg_com: f64,
    /// Point mass at the hip, kg (open; default 2.75).
    pub hip_mass: f64,
    /// Floor slope, rad, positive downhill in the walking direction (paper: 0).
    pub slope: f64,
    /// Gravitational acceleration, m/s² (default 9.81).
    pub gravity: f64,
}

impl Default for WalkerParams {
    fn default() -> Self {
        Self {
            leg_length: 0.4,
            foot_radius: 0.1,
            leg_mass: 1.0,
            leg_inertia: 0.01,
            leg_com: 0.11,
            hip_mass: 2.75,
            slope: 0.0,
            gravity: 9.81,
        }
    }
}

impl WalkerParams {
    /// Checks every field; the error names the first bad parameter.
    pub fn validate(&self) -> Result<(), ParamError> {
        check("leg_length", self.leg_length, self.leg_length > 0.0, "must be a finite length > 0")?;
        check("foot_radius", self.foot_radius, self.foot_radius >= 0.0, "must be finite and >= 0")?;
        check(
            "foot_radius",
            self.foot_radius,
            self.foot_radius < self.leg_length,
            "must be smaller than leg_length (the hip must lie above the foot's arc centre)",
        )?;
        check("leg_mass", self.leg_mass, self.leg_mass > 0.0, "must be a finite mass > 0")?;
        check("leg_inertia", self.leg_inertia, self.leg_inertia >= 0.0, "must be finite and >= 0")?;
        check(
            "leg_com",
            self.leg_com,
            (0.0..=self.leg_length).contains(&self.leg_com),
            "must lie on the leg: 0 <= leg_com <= leg_length",
        )?;
        check(
            "leg_inertia",
            self.leg_inertia,
            self.leg_inertia + self.leg_mass * self.leg_com * self.leg_com > 0.0,
            "the swing leg needs inertia about the hip: leg_inertia + leg_mass*leg_com^2 must be > 0",
        )?;
        check("hip_mass", self.hip_mass, self.hip_mass >= 0.0, "must be a finite mass >= 0")?;
        check("slope", self.slope, self.slope.abs() < 0.5, "must be finite with |slope| < 0.5 rad")?;
        check("gravity", self.gravity, self.gravity > 0.0, "must be a finite acceleration > 0")?;
        Ok(())
    }

    /// The "uniform rod" reading of the paper (c = L/2, no hip mass); a documented alternative.
    pub fn uniform_rod() -> Self {
        Self { leg_com: 0.2, hip_mass: 0.0, ..Self::default() }
    }
}

/// The PD hip controller of the paper's eq. (1): τ = kp (φ_d + φ_act − φ_r) − kd φ_r'.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PdParams {
    /// Proportional gain, N·m/rad (calibrated default 3).
    pub kp: f64,
    /// Derivative gain, N·m·s/rad (calibrated default 0.3).
    pub kd: f64,
    /// Desired hip angle φ_d (swing leg ahead), rad (paper: 0.5 gives the most natural gait).
    pub phi_d: f64,
    /// No hip torque at all (passive dynamic walking, e.g. down a slope).
    pub passive: bool,
}

impl Default for PdParams {
    fn default() -> Self {
        Self { kp: 3.0, kd: 0.3, phi_d: 0.5, passive: false }
    }
}

impl PdParams {
    /// A passive walker (no hip torque).
    pub fn passive() -> Self {
        Self { passive: true, ..Self::default() }
    }

    /// Checks every field; the error names the first bad parameter.
    pub fn validate(&self) -> Result<(), ParamError> {
        check("kp", self.kp, self.kp >= 0.0, "must be a finite gain >= 0")?;
        check("kd", self.kd, self.kd >= 0.0, "must be a finite gain >= 0")?;
        check("phi_d", self.phi_d, self.phi_d.abs() <= 3.0, "must be a finite angle with |phi_d| <= 3 rad")?;
        Ok(())
    }

    /// Hip torque τ, N·m, for hip angle `phi_r` (rad), its rate `phi_r_dot` (rad/s) and a
    /// set-point offset `offset` (rad) added to φ_d.
    #[inline]
    pub fn torque(&self, phi_r: f64, phi_r_dot: f64, offset: f64) -> f64 {
        if self.passive {
            0.0
        } else {
            self.kp * (self.phi_d + offset - phi_r) - self.kd * phi_r_dot
        }
    }
}

/// Contact, failure-detection and integrator settings of the hybrid simulation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimOptions {
    /// A heel strike needs the hip angle above this, rad: the guard against mid-swing scuffing.
    pub phi_min: f64,
    /// Stance angle beyond which the walker has fallen forward, rad.
    pub fall_angle: f64,
    /// A step lasting longer than this has failed (fallen forward, stalled), s.
    pub step_time_limit: f64,
    /// Count the swing sole passing below the floor (scuffing) as a failure (off in the paper's reading).
    pub scuff_is_failure: bool,
    /// Relative error tolerance of the integrator.
    pub rtol: f64,
    /// Absolute error tolerance of the integrator (rad, rad/s).
    pub atol: f64,
    /// Largest integrator step, s.
    pub max_step: f64,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            phi_min: 0.1,
            fall_angle: 1.2,
            step_time_limit: 3.0,
            scuff_is_failure: false,
            rtol: 1e-9,
            atol: 1e-11,
            max_step: 0.05,
        }
    }
}

impl SimOptions {
    /// Checks every field; the error names the first bad parameter.
    pub fn validate(&self) -> Result<(), ParamError> {
        check("phi_min", self.phi_min, (0.0..1.5).contains(&self.phi_min), "must be in [0, 1.5) rad")?;
        check(
            "fall_angle",
            self.fall_angle,
            self.fall_angle > 0.0 && self.fall_angle < 1.5,
            "must be in (0, 1.5) rad",
        )?;
        check("step_time_limit", self.step_time_limit, self.step_time_limit > 0.0, "must be a finite time > 0")?;
        check("rtol", self.rtol, self.rtol >= 1e-14 && self.rtol <= 1e-2, "must be in [1e-14, 1e-2]")?;
        check("atol", self.atol, self.atol > 0.0 && self.atol <= 1e-2, "must be in (0, 1e-2]")?;
        check("max_step", self.max_step, self.max_step >= 1e-6 && self.max_step <= 1.0, "must be in [1e-6, 1] s")?;
        Ok(())
    }
}
