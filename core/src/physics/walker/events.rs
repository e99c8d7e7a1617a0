//! What a walk reports: heel strikes, failures and their vocabulary, the controller hook, errors.

use super::*;

crate::coded_enum! {
    /// How a walk failed (the paper's three kinds, and tripping on a face). Code 0 stands for no
    /// failure.
    pub enum FailureKind (none = "none") {
        /// Fell forward: stance angle beyond the limit, or no heel strike within the time limit.
        FellForward = 1 => "fell_forward": "fell forward",
        /// Fell backward: the stance leg stopped and turned back before the heel strike.
        FellBackward = 2 => "fell_backward": "fell backward",
        /// "Running": the vertical contact force turned negative (the stance foot would lift off).
        Flight = 3 => "flight": "fell in flight (the stance foot would lift off)",
        /// Tripped: the swing sole passed a step-up's face below its top (`ContactRule::Faces`).
        Tripped = 4 => "tripped": "tripped on a step-up's face",
    }
}

crate::coded_enum! {
    /// The detail behind a failure. Code 0 stands for no failure.
    pub enum FailureCause (none = "none") {
        /// The stance angle passed `SimOptions::fall_angle`.
        StanceAngleLimit = 1 => "stance_angle_limit": "the stance angle passed the fall limit",
        /// No heel strike within `SimOptions::step_time_limit`.
        StepTimeLimit = 2 => "step_time_limit": "no heel strike within the step time limit",
        /// The stance rate crossed zero.
        StanceRateZero = 3 => "stance_rate_zero": "the stance leg stopped and turned back",
        /// The normal contact force crossed zero during the swing.
        NegativeContactForce = 4 => "negative_contact_force":
            "the vertical contact force turned negative: the stance foot would leave the floor",
        /// The impact impulse would pull the floor (it must push).
        ImpactPulls = 5 => "impact_pulls": "the impact impulse would pull the floor",
        /// After the impact the new stance leg rotates backwards.
        ImpactReverses = 6 => "impact_reverses": "after the impact the new stance leg rotates backwards",
        /// After the impact the trailing foot would move into the floor.
        TrailingFootStuck = 7 => "trailing_foot_stuck": "after the impact the trailing foot would move into the floor",
        /// The swing sole passed below the floor (only with `scuff_is_failure`).
        Scuffing = 8 => "scuffing": "the swing sole passed below the floor (scuffing)",
        /// The swing sole passed a step-up's face below its top (only with `ContactRule::Faces`).
        TrippedOnFace = 9 => "tripped_on_face": "the swing sole passed a step-up's face below its top",
    }
}

/// A failure event.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Failure {
    /// Time of the failure, s.
    pub time: f64,
    /// Kind of failure (the paper's three).
    pub kind: FailureKind,
    /// What was detected.
    pub cause: FailureCause,
    /// Walker state at the failure.
    pub state: Joint,
}

/// A heel strike event with the states around it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HeelStrike {
    /// Time of the impact, s.
    pub time: f64,
    /// Number of this step since the start (1 for the first heel strike).
    pub step: u32,
    /// State just before the impact (old labels; angles from the old stance segment's normal).
    pub pre: Joint,
    /// State just after the impact, relabelled (q1 is the new stance leg; angles from the new
    /// stance segment's normal).
    pub post: Joint,
    /// Hip position at the impact, m.
    pub hip: Vec2,
    /// Contact point of the new stance foot, m.
    pub contact: Vec2,
    /// How much lower the new stance floor is than the old one, m.
    pub drop: f64,
    /// Distance from the previous footprint (touch-down point) to this one, m.
    pub step_length: f64,
    /// Duration of the step that ended here, s.
    pub step_duration: f64,
    /// Hip work during the step (net, absolute), J.
    pub hip_work: (f64, f64),
    /// Deepest penetration of the swing sole below the floor during the step (scuffing), m.
    pub scuff_depth: f64,
    /// Impact impulse (tangential, normal to the landing segment), N·s.
    pub impulse: Vec2,
    /// Largest |tangential/normal| force ratio at the stance foot seen at integrator nodes.
    pub friction_needed: f64,
    /// Push-off impulse along the trailing leg just before this impact, N·s (0: none).
    #[serde(default)]
    pub push_off: f64,
}

/// Something that happened inside an `advance` interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Event {
    /// A heel strike (the walker continues).
    HeelStrike(HeelStrike),
    /// A failure (the walker stops).
    Failure(Failure),
}

/// A rectangular set-point pulse: φ_act added to φ_d until `until`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pulse {
    /// Amplitude φ_act, rad.
    pub amplitude: f64,
    /// End time of the pulse, s (absolute).
    pub until: f64,
}

/// The controller's say at a heel strike.
pub trait HeelStrikeHook {
    /// Called after each impact (post state relabelled); returns a set-point pulse, if any.
    fn on_heel_strike(&mut self, strike: &HeelStrike) -> Option<Pulse>;

    /// Asked after [`HeelStrikeHook::on_heel_strike`]: the push-off impulse for the next heel
    /// strike, N·s, when this controller drives the push-off (`None`: the walker's input stays).
    fn push_off(&self) -> Option<f64> {
        None
    }
}

/// A hook that never acts: the PD controller alone.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoPulse;
impl HeelStrikeHook for NoPulse {
    fn on_heel_strike(&mut self, _: &HeelStrike) -> Option<Pulse> {
        None
    }
}

/// Errors of the hybrid simulation (bad requests or numerical breakdown; falls are events).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// A parameter was invalid.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The requested interval is not a finite, non-negative duration.
    #[error("advance interval must be finite and >= 0, got {0}")]
    BadInterval(f64),
    /// The step size fell below round-off.
    #[error("integrator step size underflow at t = {0} s")]
    StepUnderflow(f64),
    /// A state variable became non-finite.
    #[error("non-finite state at t = {0} s")]
    NonFinite(f64),
}
