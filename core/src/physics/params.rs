//! Parameters of the walker, its PD hip controller and the simulation, with validation.
//!
//! Every quantity is in SI units (m, kg, s, rad). Defaults are the paper's values where the paper
//! gives them and the calibrated defaults of the model notes (§4, "paper" preset) where it does not.

use serde::{Deserialize, Serialize};

use crate::util::spec as table;
pub use crate::util::spec::ParamError;

/// A relation between parameters that one row of the table cannot state (`foot_radius <
/// leg_length`): `ok` must hold and `value` be finite; `rule` says the relation in words.
pub(crate) fn check(name: &'static str, value: f64, ok: bool, rule: &'static str) -> Result<(), ParamError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(ParamError { name, value, rule: rule.into() })
    }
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
        table::LEG_LENGTH.check(self.leg_length)?;
        table::FOOT_RADIUS.check(self.foot_radius)?;
        check(
            "foot_radius",
            self.foot_radius,
            self.foot_radius < self.leg_length,
            "must be smaller than leg_length (the hip must lie above the foot's arc centre)",
        )?;
        table::LEG_MASS.check(self.leg_mass)?;
        table::LEG_INERTIA.check(self.leg_inertia)?;
        table::LEG_COM.check(self.leg_com)?;
        check(
            "leg_com",
            self.leg_com,
            self.leg_com <= self.leg_length,
            "must lie on the leg: 0 <= leg_com <= leg_length",
        )?;
        check(
            "leg_inertia",
            self.leg_inertia,
            self.leg_inertia + self.leg_mass * self.leg_com * self.leg_com > 0.0,
            "the swing leg needs inertia about the hip: leg_inertia + leg_mass*leg_com^2 must be > 0",
        )?;
        table::HIP_MASS.check(self.hip_mass)?;
        table::SLOPE.check(self.slope)?;
        table::GRAVITY.check(self.gravity)?;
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
        table::KP.check(self.kp)?;
        table::KD.check(self.kd)?;
        table::PHI_D.check(self.phi_d)?;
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

crate::coded_enum! {
    /// What a step-up's vertical face does to the swing foot (model notes §8).
    #[derive(Default)]
    pub enum ContactRule {
        /// The floor counts only where a foot lands: faces are ignored, as mid-swing scuffing is;
        /// a heel strike is the swing sole's downward crossing of the floor under it with
        /// φ_r > φ_min (the compass-gait rough-terrain convention, Byl & Tedrake).
        #[default]
        Footholds = 0 => "footholds": "faces are ignored: the floor counts only where a foot lands",
        /// A swing sole that passes a step-up's face below its top has tripped (a failure).
        Faces = 1 => "faces": "a swing sole that passes a step-up face below its top trips",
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
    /// What a step-up's face does to the swing foot (default: faces are ignored).
    pub contact_rule: ContactRule,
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
            contact_rule: ContactRule::Footholds,
            rtol: 1e-9,
            atol: 1e-11,
            max_step: 0.05,
        }
    }
}

impl SimOptions {
    /// Checks every field; the error names the first bad parameter.
    pub fn validate(&self) -> Result<(), ParamError> {
        table::PHI_MIN.check(self.phi_min)?;
        table::FALL_ANGLE.check(self.fall_angle)?;
        table::STEP_TIME_LIMIT.check(self.step_time_limit)?;
        table::RTOL.check(self.rtol)?;
        table::ATOL.check(self.atol)?;
        table::MAX_STEP.check(self.max_step)?;
        Ok(())
    }
}
