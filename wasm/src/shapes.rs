//! The plain JS objects the package returns, as serde types with JS (camelCase) names: the one
//! source of their TypeScript declarations (generated into `types.d.ts` by [`crate::typescript`]),
//! of the objects `to_js` builds, and the reference the event builders of `js/events.js` are
//! tested against. Their contents are the core's; only the names are JS's. The core's own serde
//! types cross as they are (the configuration, `TrialSummary`), with the core's names.

use biped_core::control::trial::TrialSummary;
use biped_core::physics::walker::{FailureCause, FailureKind};
use biped_core::sim::simulation::SimEvent;
use serde::Serialize;

/// The nominal limit cycle of the PD gait.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(serde::Deserialize))]
#[serde(rename_all = "camelCase")]
pub struct NominalGait {
    /// Stance rate just after the heel strike ω*_st, rad/s.
    pub omega_st: f64,
    /// Step period, s.
    pub period: f64,
    /// Step length, m.
    pub step_length: f64,
    /// Walking speed, m/s.
    pub speed: f64,
    /// Moduli of the Floquet multipliers, largest first.
    pub floquet_moduli: Vec<f64>,
    /// Whether every multiplier lies inside the unit circle.
    pub stable: bool,
}

/// The `type` tag of a [`HeelStrikeEvent`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(serde::Deserialize))]
pub enum HeelStrikeTag {
    /// The tag.
    #[serde(rename = "heelStrike")]
    HeelStrike,
}

/// The `type` tag of a [`FallEvent`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(serde::Deserialize))]
pub enum FallTag {
    /// The tag.
    #[serde(rename = "fall")]
    Fall,
}

/// The `type` tag of a [`TrialEndEvent`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(serde::Deserialize))]
pub enum TrialEndTag {
    /// The tag.
    #[serde(rename = "trialEnd")]
    TrialEnd,
}

/// A heel strike: ω_dv and the pulse φ_act the controller chose; positions in m, times in s.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(serde::Deserialize))]
#[serde(rename_all = "camelCase")]
pub struct HeelStrikeEvent {
    /// `"heelStrike"`.
    #[serde(rename = "type")]
    pub tag: HeelStrikeTag,
    /// Time of the impact, s.
    pub time: f64,
    /// Number of this step since the start (1 for the first heel strike).
    pub step: u32,
    /// Stance rate after the impact minus the nominal ω*_st, rad/s.
    pub omega_dv: f64,
    /// Set-point pulse chosen for this step, rad (0: none).
    pub phi_act: f64,
    /// How much lower the new stance floor is than the old one, m (0: level).
    pub drop: f64,
    /// Stance rate just after the impact, rad/s.
    pub stance_rate: f64,
    /// Distance from the previous footprint (touch-down point) to this one, m.
    pub step_length: f64,
    /// Duration of the step that ended here, s.
    pub step_duration: f64,
    /// Contact point of the new stance foot, x, m.
    pub contact_x: f64,
    /// Contact point of the new stance foot, y, m.
    pub contact_y: f64,
    /// Hip x at the impact, m.
    pub hip_x: f64,
    /// Hip y at the impact, m.
    pub hip_y: f64,
    /// Deepest penetration of the swing sole below the floor during the step (scuffing), m.
    pub scuff_depth: f64,
    /// Largest |tangential/normal| force ratio at the stance foot seen at integrator nodes.
    pub friction_needed: f64,
}

/// A fall, with its kind and the detected cause.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(not(target_arch = "wasm32"), derive(serde::Deserialize))]
#[serde(rename_all = "camelCase")]
pub struct FallEvent {
    /// `"fall"`.
    #[serde(rename = "type")]
    pub tag: FallTag,
    /// Time of the detected failure, s.
    pub time: f64,
    /// How it fell.
    pub kind: FailureKind,
    /// What was detected.
    pub cause: FailureCause,
    /// Stance leg angle at the failure, rad.
    pub stance_angle: f64,
    /// Stance leg rate at the failure, rad/s.
    pub stance_rate: f64,
}

/// The end of a trial (in a simulation that ends trials): the tag, then the fields of the core's
/// [`TrialSummary`] (its serde names, as `trials()` returns them).
/// Declared in TypeScript as `{ type: "trialEnd" } & TrialSummary` ([`TRIAL_END_EVENT`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialEndEvent {
    /// `"trialEnd"`.
    #[serde(rename = "type")]
    pub tag: TrialEndTag,
    /// The trial's summary.
    #[serde(flatten)]
    pub summary: TrialSummary,
}

/// The TypeScript declaration of [`TrialEndEvent`]: name, tag type and the flattened summary.
pub const TRIAL_END_EVENT: (&str, &str, &str) = ("TrialEndEvent", "TrialEndTag", "TrialSummary");

/// The members of the `SimEvent` union that `Simulation.advance` returns.
pub const SIM_EVENT_UNION: (&str, [&str; 3]) = ("SimEvent", ["HeelStrikeEvent", "FallEvent", "TrialEndEvent"]);

/// An event of the core as the plain object `Simulation.advance` returns (built by `js/events.js`
/// from numbers for speed; this is the reference it is tested against).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum JsEvent {
    /// A heel strike.
    HeelStrike(HeelStrikeEvent),
    /// A fall.
    Fall(FallEvent),
    /// A trial end.
    TrialEnd(TrialEndEvent),
}

impl From<&SimEvent> for JsEvent {
    fn from(e: &SimEvent) -> Self {
        match e {
            SimEvent::HeelStrike { strike: s, omega_dv, phi_act } => Self::HeelStrike(HeelStrikeEvent {
                tag: HeelStrikeTag::HeelStrike,
                time: s.time,
                step: s.step,
                omega_dv: *omega_dv,
                phi_act: *phi_act,
                drop: s.drop,
                stance_rate: s.post.q1d,
                step_length: s.step_length,
                step_duration: s.step_duration,
                contact_x: s.contact[0],
                contact_y: s.contact[1],
                hip_x: s.hip[0],
                hip_y: s.hip[1],
                scuff_depth: s.scuff_depth,
                friction_needed: s.friction_needed,
            }),
            SimEvent::Fall(f) => Self::Fall(FallEvent {
                tag: FallTag::Fall,
                time: f.time,
                kind: f.kind,
                cause: f.cause,
                stance_angle: f.state.q1,
                stance_rate: f.state.q1d,
            }),
            SimEvent::TrialEnded(t) => Self::TrialEnd(TrialEndEvent { tag: TrialEndTag::TrialEnd, summary: *t }),
        }
    }
}
