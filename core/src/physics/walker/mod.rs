//! Hybrid simulation of the walker: swing phases integrated by DOP853, heel strikes and failures
//! located on the dense output, impacts applied, and a hook for the set-point controller.
//!
//! Rooms: `events` (what a walk reports), `state` (the serialisable state), `guards` (event
//! functions and their roots on the dense output), `stepping` (the integration frontier, the
//! swing ODE and the impacts); this file holds the `Walker` and its queries.

mod events;
mod frame;
mod guards;
mod state;
mod stepping;

pub use events::*;
use frame::Frame;
pub use guards::EventKind;
use guards::Guards;
pub use state::*;
pub use stepping::SwingOde;
use stepping::SwingOde as Ode;

use crate::physics::dynamics::{Joint, Model, Vec2};
use crate::physics::impact::{impact_after_push_off, ImpactResult, PushOff};
use crate::physics::integrator::{find_root, Dop853, StepOutcome, System, Tolerances};
use crate::physics::params::{ContactRule, ParamError, PdParams, SimOptions, WalkerParams};
use crate::physics::terrain::{FloorLine, StepDown, Terrain};
use libm::sin;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// ODE state of the swing phase: q1, q2, q1', q2', net hip work (J), absolute hip work (J).
pub type OdeState = [f64; 6];
const ERROR_COMPONENTS: usize = 4;
/// Event times are located to this accuracy, s.
pub const EVENT_TIME_TOL: f64 = 1e-13;
/// Depth of the swing sole below the floor that counts as scuffing when that is a failure, m.
pub const SCUFF_DEPTH: f64 = 1e-4;

/// The swing foot against the floor under it (slope frame).
#[derive(Debug, Clone, Copy)]
struct SwingContact {
    /// The landing segment's line (before the pending drop).
    line: FloorLine,
    /// The point of the swing foot's arc nearest that line, m.
    point: Vec2,
    /// Its height above the line (lowered by the pending drop) along the line's normal, m.
    above: f64,
    /// The rate of `above`, m/s.
    rate: f64,
}

/// The model's parameters on a segment of relative slope `slope` (rad).
fn stance_params(params: &WalkerParams, slope: f64) -> WalkerParams {
    WalkerParams { slope: params.slope + slope, ..*params }
}

/// Every segment's slope plus `walker.slope` must be a slope the model takes.
fn check_slopes(params: &WalkerParams, terrain: &Terrain) -> Result<(), ParamError> {
    let worst =
        terrain.segments().iter().map(|s| params.slope + s.slope).find(|&g| !crate::util::spec::SLOPE.admits(g));
    match worst {
        None => Ok(()),
        Some(g) => Err(ParamError {
            name: "slope",
            value: g,
            rule: format!("walker.slope plus a floor segment's slope must be {}", crate::util::spec::SLOPE.rule())
                .into(),
        }),
    }
}

/// The hybrid walker simulation.
#[derive(Debug, Clone)]
pub struct Walker {
    model: Model,
    /// The walker's parameters as given (`slope` is the slope frame's; the model's is that plus
    /// the stance segment's).
    base: WalkerParams,
    /// The stance frame (the stance segment's slope relative to the slope frame).
    frame: Frame,
    pd: PdParams,
    options: SimOptions,
    state: WalkerState,
    stepper: Dop853<6>,
    guards: Guards,
}

impl Walker {
    /// A walker at `joint` just after a heel strike at t = 0 on a floor `terrain`.
    pub fn new(
        params: WalkerParams,
        pd: PdParams,
        options: SimOptions,
        terrain: Terrain,
        joint: Joint,
    ) -> Result<Self, SimError> {
        Self::new_at(params, pd, options, terrain, joint, 0.0)
    }

    /// A walker as [`Walker::new`] whose clock starts at `time` (s).
    pub fn new_at(
        params: WalkerParams,
        pd: PdParams,
        options: SimOptions,
        terrain: Terrain,
        joint: Joint,
        time: f64,
    ) -> Result<Self, SimError> {
        crate::physics::params::check("time", time, true, "must be finite")?;
        check_slopes(&params, &terrain)?;
        let frame = Frame::new(terrain.line_at(0.0).slope);
        let model = Model::new(stance_params(&params, frame.slope))?;
        pd.validate()?;
        options.validate()?;
        for (name, v) in [("q1", joint.q1), ("q2", joint.q2), ("q1d", joint.q1d), ("q2d", joint.q2d)] {
            crate::physics::params::check(name, v, v.abs() < 100.0, "initial state must be finite and |value| < 100")?;
        }
        // The stance contact at x = 0 of the slope frame, in the stance frame.
        let contact = frame.stance_of([0.0, terrain.height_at(0.0)]);
        let x0 = contact[0] - params.foot_radius * joint.q1;
        let state = WalkerState {
            time,
            joint,
            x0,
            floor_y: contact[1],
            stance_slope: frame.slope,
            terrain,
            pending_drop: 0.0,
            deferred_rise: 0.0,
            external_offset: 0.0,
            pulse: None,
            push_off: 0.0,
            steps: 0,
            step_start: time,
            landing_x: 0.0,
            work: (0.0, 0.0),
            work_at_step_start: (0.0, 0.0),
            scuff_depth: 0.0,
            friction_needed: 0.0,
            fallen: None,
            h_next: 1e-3,
            stance_leg: 0,
            frontier: None,
            frontier_offset: 0.0,
            pending_event: None,
        };
        Self::from_state(model, params, pd, options, state)
    }

    /// Rebuilds a walker from a saved state (the parameters are validated by the caller).
    pub fn from_parts(
        params: WalkerParams,
        pd: PdParams,
        options: SimOptions,
        state: WalkerState,
    ) -> Result<Self, SimError> {
        check_slopes(&params, &state.terrain)?;
        crate::util::spec::SEGMENT_SLOPE.check(state.stance_slope)?;
        let model = Model::new(stance_params(&params, state.stance_slope))?;
        pd.validate()?;
        options.validate()?;
        let finite = [
            state.time,
            state.joint.q1,
            state.joint.q2,
            state.joint.q1d,
            state.joint.q2d,
            state.x0,
            state.floor_y,
            state.h_next,
        ]
        .iter()
        .all(|v| v.is_finite());
        if !finite || state.h_next <= 0.0 {
            return Err(SimError::NonFinite(state.time));
        }
        Self::from_state(model, params, pd, options, state)
    }

    fn from_state(
        model: Model,
        base: WalkerParams,
        pd: PdParams,
        options: SimOptions,
        state: WalkerState,
    ) -> Result<Self, SimError> {
        let tol = Tolerances {
            rtol: options.rtol,
            atol: options.atol,
            max_step: options.max_step,
            error_components: ERROR_COMPONENTS,
        };
        let stepper = Dop853::new(tol, state.h_next);
        let frontier = state.frontier;
        let pending = state.pending_event;
        let frame = Frame::new(state.stance_slope);
        let mut w = Self { model, base, frame, pd, options, state, stepper, guards: Guards::zero() };
        match frontier {
            Some(f) => {
                // Redo the frontier step: the same inputs give the same bits, and its dense output.
                let ode = Ode { model: &w.model, pd: &w.pd, offset: w.state.frontier_offset };
                w.stepper.reset(&ode, &f.y0);
                if w.stepper.attempt(&ode, f.t0, &f.y0, f.h) != StepOutcome::Accepted {
                    return Err(SimError::NonFinite(f.t0));
                }
                w.stepper.h_next = w.state.h_next;
                let y = *w.stepper.y_new();
                let fy = *w.stepper.f_new();
                w.guards = w.guards_at(&y, &fy);
                w.state.pending_event = pending;
            }
            None => w.restart_stepper(),
        }
        Ok(w)
    }

    /// The mechanical model of the stance segment (its `params.slope` is `walker.slope` plus the
    /// stance segment's slope).
    pub fn model(&self) -> &Model {
        &self.model
    }
    /// PD gains.
    pub fn pd(&self) -> &PdParams {
        &self.pd
    }
    /// Simulation options.
    pub fn options(&self) -> &SimOptions {
        &self.options
    }
    /// The full state.
    pub fn state(&self) -> &WalkerState {
        &self.state
    }
    /// Time, s.
    pub fn time(&self) -> f64 {
        self.state.time
    }
    /// Whether the walker has fallen.
    pub fn fallen(&self) -> Option<&Failure> {
        self.state.fallen.as_ref()
    }
    /// Right-hand-side evaluations so far (a cost measure).
    pub fn evaluations(&self) -> u64 {
        self.stepper.evaluations
    }

    /// Sets the external set-point offset, rad (takes effect now).
    pub fn set_external_offset(&mut self, offset: f64) -> Result<(), ParamError> {
        crate::util::spec::EXTERNAL_OFFSET.check(offset)?;
        if offset != self.state.external_offset {
            self.state.external_offset = offset;
            self.restart_stepper();
        }
        Ok(())
    }

    /// Replaces the set-point pulse in effect (`None`: no pulse), for a host-side controller
    /// that chooses φ_act at the heel strike just taken; takes effect now.
    pub fn set_pulse(&mut self, pulse: Option<Pulse>) -> Result<(), ParamError> {
        if let Some(p) = pulse {
            let amp = p.amplitude;
            crate::util::spec::PULSE_AMPLITUDE.check(amp)?;
            // `until` may be +inf (the pulse lasts the whole step), never NaN.
            let until = if p.until.is_nan() { f64::NAN } else { 0.0 };
            crate::physics::params::check("pulse.until", until, true, "must be a time in s or +inf")?;
        }
        if pulse != self.state.pulse {
            self.state.pulse = pulse;
            self.restart_stepper();
        }
        Ok(())
    }

    /// Sets the push-off impulse along the trailing leg at each following heel strike, N·s
    /// (0: none); a controller that drives the push-off replaces it at each heel strike.
    pub fn set_push_off(&mut self, impulse: f64) -> Result<(), ParamError> {
        crate::util::spec::PUSH_OFF.check(impulse)?;
        self.state.push_off = impulse;
        Ok(())
    }

    /// Lowers the floor under the next landing foot by `height`, m (applied at the next heel strike).
    pub fn schedule_step_down(&mut self, height: f64) -> Result<(), ParamError> {
        crate::util::spec::SCHEDULED_STEP_DOWN.check(height)?;
        self.state.pending_drop = height;
        self.restart_stepper();
        Ok(())
    }

    /// Changes the floor under the next landing foot by `rise`, m (> 0 a step-up, < 0 a
    /// step-down; applied at the next heel strike, which is the swing sole's downward crossing
    /// of the changed floor with φ > φ_min, model notes §8).
    pub fn schedule_floor_step(&mut self, rise: f64) -> Result<(), ParamError> {
        crate::util::spec::SCHEDULED_FLOOR_STEP.check(rise)?;
        let (pending, deferred) = (self.state.pending_drop, self.state.deferred_rise);
        self.state.pending_drop = -rise;
        self.state.deferred_rise = 0.0;
        // A sole already below the raised floor on its way down can never cross it downwards:
        // under `footholds` that step-up is met by the next swing instead.
        let c = self.swing_contact(&self.ode_state());
        if rise > 0.0 && self.state.fallen.is_none() && c.above < 0.0 && c.rate < 0.0 {
            self.state.pending_drop = pending;
            self.state.deferred_rise = rise;
            if pending == 0.0 && deferred == 0.0 {
                return Ok(());
            }
        }
        self.restart_stepper();
        Ok(())
    }

    /// Set-point offset in effect at time `t`, rad.
    pub fn offset_at(&self, t: f64) -> f64 {
        let pulse = match self.state.pulse {
            Some(p) if t < p.until => p.amplitude,
            _ => 0.0,
        };
        self.state.external_offset + pulse
    }

    /// Hip torque now, N·m.
    pub fn hip_torque(&self) -> f64 {
        let j = &self.state.joint;
        if self.state.fallen.is_some() {
            return 0.0;
        }
        self.pd.torque(j.hip_angle(), j.hip_rate(), self.offset_at(self.state.time))
    }

    /// Hip position, m (absolute, slope frame).
    pub fn hip(&self) -> Vec2 {
        self.frame.slope_of(self.stance_hip())
    }

    /// Hip position in the stance frame, m.
    fn stance_hip(&self) -> Vec2 {
        self.model.hip(&self.state.joint, self.state.x0, self.state.floor_y)
    }

    /// Lowest sole points (towards the stance floor) of the stance and swing feet, m (slope frame).
    pub fn feet(&self) -> (Vec2, Vec2) {
        let hip = self.stance_hip();
        let sole = |q| self.frame.slope_of(self.model.sole(hip, q));
        (sole(self.state.joint.q1), sole(self.state.joint.q2))
    }

    /// Total mechanical energy (kinetic + potential), J. The stance frame is the slope frame
    /// turned about its origin, so the potential's level is the same in every stance frame.
    pub fn energy(&self) -> f64 {
        let j = &self.state.joint;
        self.model.kinetic_energy(j) + self.model.potential_energy(j, self.stance_hip())
    }

    /// The walker's floor.
    pub fn terrain(&self) -> &Terrain {
        &self.state.terrain
    }

    fn ode_state(&self) -> OdeState {
        let j = &self.state.joint;
        [j.q1, j.q2, j.q1d, j.q2d, self.state.work.0, self.state.work.1]
    }

    /// Restarts the integrator at the reported state (after an impact or an input change): the
    /// frontier beyond the reported time is discarded.
    fn restart_stepper(&mut self) {
        self.sync_work();
        self.state.frontier = None;
        self.state.pending_event = None;
        let y = self.ode_state();
        let ode = Ode { model: &self.model, pd: &self.pd, offset: self.offset_at(self.state.time) };
        self.stepper.h_next = self.state.h_next;
        self.stepper.reset(&ode, &y);
        let mut f = [0.0; 6];
        ode.rhs(&y, &mut f);
        self.guards = self.guards_at(&y, &f);
    }

    /// Landing floor height under the swing foot at state `y`, m (absolute), with the pending drop.
    fn landing_floor(&self, y: &OdeState) -> f64 {
        if self.frame.is_level() {
            let x = self.state.x0 + self.model.params.foot_radius * y[0] + self.model.d * (sin(y[0]) - sin(y[1]));
            let line = self.state.terrain.line_at(x);
            if line.slope == 0.0 {
                return self.floor_under(x);
            }
        }
        let c = self.swing_contact(y);
        c.line.height_at(c.point[0]) - self.state.pending_drop
    }

    /// Height of the floor the swing foot would land on at `x`, with the pending drop, m.
    fn floor_under(&self, x: f64) -> f64 {
        self.state.terrain.height_at(x) - self.state.pending_drop
    }

    /// Where the swing foot's arc meets the floor under it, in the slope frame (general
    /// geometry: a sloped stance frame or a sloped landing segment).
    fn swing_contact(&self, y: &OdeState) -> SwingContact {
        self.swing_contact_on(y, None)
    }

    /// [`Walker::swing_contact`] against the floor line `on` (a face's limit from one side), or
    /// against the segment under the foot.
    fn swing_contact_on(&self, y: &OdeState, on: Option<FloorLine>) -> SwingContact {
        let (r, d) = (self.model.params.foot_radius, self.model.d);
        let ((s1, c1), (s2, c2)) = (libm::sincos(y[0]), libm::sincos(y[1]));
        let centre_s = [self.state.x0 + r * y[0] + d * (s1 - s2), self.state.floor_y + r + d * (c1 - c2)];
        let rate_s = [r * y[2] + d * (c1 * y[2] - c2 * y[3]), d * (-s1 * y[2] + s2 * y[3])];
        let centre = self.frame.slope_of(centre_s);
        let velocity = self.frame.slope_of(rate_s);
        // The segment under the contact point: first guessed under the arc centre, then taken
        // under the point of the arc whose normal is that segment's (one refinement).
        let line = on.unwrap_or_else(|| {
            let first = self.state.terrain.line_at(centre[0]);
            self.state.terrain.line_at(centre[0] - r * first.normal()[0])
        });
        let n = line.normal();
        let point = [centre[0] - r * n[0], centre[1] - r * n[1]];
        let above = (centre[0] - line.x) * n[0] + (centre[1] - (line.y - self.state.pending_drop)) * n[1] - r;
        SwingContact { line, point, above, rate: velocity[0] * n[0] + velocity[1] * n[1] }
    }

    /// Landing floor under the swing foot now (absolute), m.
    pub fn landing_floor_now(&self) -> f64 {
        self.landing_floor(&self.ode_state())
    }

    /// Set-point pulse φ_act of the learning controller in effect now, rad (0 when none).
    pub fn phi_act_now(&self) -> f64 {
        self.offset_at(self.state.time) - self.state.external_offset
    }
}
