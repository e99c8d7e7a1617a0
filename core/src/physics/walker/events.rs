//! What a walk reports: heel strikes, failures and their vocabulary, the controller hook, errors.

use super::*;

/// How a walk failed. Every adapter uses its one serde name ([`FailureKind::name`]) and its one
/// integer code ([`FailureKind::code`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureKind {
    /// Fell forward: stance angle beyond the limit, or no heel strike within the time limit.
    FellForward,
    /// Fell backward: the stance leg stopped and turned back before the heel strike.
    FellBackward,
    /// "Running": the vertical contact force turned negative (the stance foot would lift off).
    Flight,
}

impl FailureKind {
    /// Every kind, in code order (codes 1, 2, 3).
    pub const ALL: [FailureKind; 3] = [Self::FellForward, Self::FellBackward, Self::Flight];

    /// The serde name: `fell_forward`, `fell_backward`, `flight`.
    pub fn name(self) -> &'static str {
        match self {
            Self::FellForward => "fell_forward",
            Self::FellBackward => "fell_backward",
            Self::Flight => "flight",
        }
    }

    /// The integer code: 1 fell forward, 2 fell backward, 3 flight (0 stands for no failure).
    pub fn code(self) -> u8 {
        match self {
            Self::FellForward => 1,
            Self::FellBackward => 2,
            Self::Flight => 3,
        }
    }

    /// The code of an optional failure (0: none).
    pub fn code_of(kind: Option<Self>) -> u8 {
        kind.map_or(0, Self::code)
    }
}

/// The detail behind a failure. One serde name ([`FailureCause::name`]) and one integer code
/// ([`FailureCause::code`]) for every adapter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureCause {
    /// The stance angle passed `SimOptions::fall_angle`.
    StanceAngleLimit,
    /// No heel strike within `SimOptions::step_time_limit`.
    StepTimeLimit,
    /// The stance rate crossed zero.
    StanceRateZero,
    /// The normal contact force crossed zero during the swing.
    NegativeContactForce,
    /// The impact impulse would pull the floor (it must push).
    ImpactPulls,
    /// After the impact the new stance leg rotates backwards.
    ImpactReverses,
    /// After the impact the trailing foot would move into the floor.
    TrailingFootStuck,
    /// The swing sole passed below the floor (only with `scuff_is_failure`).
    Scuffing,
}

impl FailureCause {
    /// Every cause, in code order (codes 0–7).
    pub const ALL: [FailureCause; 8] = [
        Self::StanceAngleLimit,
        Self::StepTimeLimit,
        Self::StanceRateZero,
        Self::NegativeContactForce,
        Self::ImpactPulls,
        Self::ImpactReverses,
        Self::TrailingFootStuck,
        Self::Scuffing,
    ];

    /// The serde name (`stance_angle_limit`, …).
    pub fn name(self) -> &'static str {
        match self {
            Self::StanceAngleLimit => "stance_angle_limit",
            Self::StepTimeLimit => "step_time_limit",
            Self::StanceRateZero => "stance_rate_zero",
            Self::NegativeContactForce => "negative_contact_force",
            Self::ImpactPulls => "impact_pulls",
            Self::ImpactReverses => "impact_reverses",
            Self::TrailingFootStuck => "trailing_foot_stuck",
            Self::Scuffing => "scuffing",
        }
    }

    /// The integer code: the position in [`FailureCause::ALL`].
    pub fn code(self) -> u8 {
        Self::ALL.iter().position(|c| *c == self).map_or(0, |i| i as u8)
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
    /// State just before the impact (old labels).
    pub pre: Joint,
    /// State just after the impact, relabelled (q1 is the new stance leg).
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
    /// Impact impulse (tangential, normal), N·s.
    pub impulse: Vec2,
    /// Largest |tangential/normal| force ratio at the stance foot seen at integrator nodes.
    pub friction_needed: f64,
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
