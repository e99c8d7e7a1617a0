//! The floor: segments along the walk, each with a start, a rise (step-ups and step-downs) and a
//! slope; a seeded generator of rough floors; the versioned JSON profile format.
//!
//! Rooms: `floor` (the segments and their O(log n) lookups), `generator` (random rough floors
//! from named distributions), `profile_file` (the `biped-rl/floor` JSON format and its limits).

mod floor;
mod generator;
mod profile_file;

pub use floor::*;
pub use generator::*;
pub use profile_file::*;

use crate::physics::params::ParamError;
use crate::util::envelope::EnvelopeError;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// One step-down: beyond `position` the floor is `height` lower (the configuration's terrain).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepDown {
    /// Position of the edge along the walk (slope frame x), m.
    pub position: f64,
    /// How much lower the floor is beyond the edge, m (≥ 0).
    pub height: f64,
}

/// Why a floor (segments, a profile document or a generator's distributions) was refused.
#[derive(Debug, Error)]
pub enum FloorError {
    /// A field is out of its range, not finite, or out of order.
    #[error("invalid floor field `{field}` = {value}: {rule}")]
    Field {
        /// The field's path in the profile (`segments[3].start`, `step.high`).
        field: String,
        /// The rejected value.
        value: f64,
        /// What it must satisfy.
        rule: String,
    },
    /// More segments than a floor may have.
    #[error("a floor has at most {limit} segments; this one has more")]
    TooManySegments {
        /// The limit ([`crate::util::spec::MAX_FLOOR_SEGMENTS`]).
        limit: usize,
    },
    /// The document is larger than a profile may be.
    #[error("a floor profile is at most {limit} bytes; this one has {bytes}")]
    TooLarge {
        /// Its size, bytes.
        bytes: usize,
        /// The limit ([`crate::util::spec::MAX_FLOOR_PROFILE_BYTES`]).
        limit: usize,
    },
    /// Not a `biped-rl/floor` document of this version.
    #[error(transparent)]
    Envelope(#[from] EnvelopeError),
    /// Malformed JSON, a wrong type, a missing or unknown field (the message names its path).
    #[error("floor profile: {0}")]
    Json(String),
}

impl FloorError {
    /// The error as a [`ParamError`] of the configuration's `floor` (the rule names the field).
    pub fn to_param_error(&self) -> ParamError {
        let value = match self {
            Self::Field { value, .. } => *value,
            Self::TooManySegments { limit } => *limit as f64,
            Self::TooLarge { bytes, .. } => *bytes as f64,
            Self::Envelope(_) | Self::Json(_) => f64::NAN,
        };
        let rule = match self {
            Self::Field { field, rule, .. } => format!("{field} {rule}"),
            other => other.to_string(),
        };
        ParamError { name: "floor", value, rule: rule.into() }
    }

    /// A field error of segment `index` from its row's check.
    pub(crate) fn field(index: usize, e: ParamError) -> Self {
        Self::Field { field: format!("segments[{index}].{}", e.name), value: e.value, rule: e.rule.into_owned() }
    }
}
