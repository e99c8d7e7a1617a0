//! The serialisable state of a walk and the integration frontier it carries.

use super::*;

/// The serialisable state of the walker (everything needed to continue bit-identically).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WalkerState {
    /// Time, s.
    pub time: f64,
    /// Angles and rates.
    pub joint: Joint,
    /// Stance arc centre is at x = `x0 + R q1` (stance frame), m.
    pub x0: f64,
    /// Height of the stance floor, m (in the stance frame, as `x0`).
    pub floor_y: f64,
    /// Slope of the stance segment relative to the slope frame, rad: the stance frame (in which
    /// `joint`, `x0` and `floor_y` are given) is the slope frame turned by it.
    #[serde(default)]
    pub stance_slope: f64,
    /// The floor.
    pub terrain: Terrain,
    /// A step-down to apply at the next heel strike, m (< 0: a step-up).
    pub pending_drop: f64,
    /// A step-up scheduled too late to be landed on in this swing (the sole was already below
    /// the raised floor and descending), m: it becomes the pending step at the next heel strike.
    #[serde(default)]
    pub deferred_rise: f64,
    /// Set-point offset from outside (host or external controller), rad.
    pub external_offset: f64,
    /// Active set-point pulse.
    pub pulse: Option<Pulse>,
    /// Push-off impulse along the trailing leg at each heel strike, N·s (0: none; extension,
    /// model notes §8: the energy a step-up takes must come from somewhere).
    #[serde(default)]
    pub push_off: f64,
    /// Heel strikes so far.
    pub steps: u32,
    /// Time of the last heel strike (start of this step), s.
    pub step_start: f64,
    /// Where the stance foot touched down at the start of this step (x), m.
    pub landing_x: f64,
    /// Hip work since the start (net, absolute), J, at the last event or integrator node (may lag
    /// behind `time`; `Walker::hip_work` gives it at `time`).
    pub work: (f64, f64),
    /// Hip work at the start of this step (net, absolute), J.
    pub work_at_step_start: (f64, f64),
    /// Deepest scuff of this step, m.
    pub scuff_depth: f64,
    /// Largest friction ratio of this step.
    pub friction_needed: f64,
    /// The failure, once fallen.
    pub fallen: Option<Failure>,
    /// Integrator step proposal, s (part of the state for bit-identical continuation).
    pub h_next: f64,
    /// Which physical leg (0 or 1) is the stance leg; flips at each heel strike (for drawing).
    pub stance_leg: u8,
    /// The integrator's last accepted step, which may reach beyond `time` (dense output).
    pub frontier: Option<FrontierStep>,
    /// Set-point offset the frontier step was integrated with, rad.
    pub frontier_offset: f64,
    /// An event located inside the frontier step but after `time`.
    pub pending_event: Option<PendingEvent>,
}

/// An accepted integrator step from (`t0`, `y0`) of size `h`; recomputed on restore.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FrontierStep {
    /// Start time, s.
    pub t0: f64,
    /// Start state.
    pub y0: OdeState,
    /// Step size, s.
    pub h: f64,
}

/// An event found ahead of the reported time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PendingEvent {
    /// Event time, s.
    pub time: f64,
    /// What happens.
    pub kind: EventKind,
}
