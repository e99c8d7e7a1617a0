//! Why a gait was not found: the error of every gait computation, and the finder's report of
//! what each of its starts did.

use super::SectionState;
use crate::physics::walker::SimError;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Why no limit cycle was found.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GaitError {
    /// The simulation was refused (bad parameters).
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The walker fell while settling or during the Newton iteration.
    #[error("the walker falls from the initial guess: {0}")]
    Falls(String),
    /// Newton's method did not converge.
    #[error("Newton iteration did not converge (residual {0:e})")]
    NoConvergence(f64),
    /// A gait followed through a parameter was lost on the way (a fold, a fall, an edge of the
    /// walking region).
    #[error("{0}")]
    Lost(String),
    /// No start of the gait finder reached a period-1 gait; what each start did.
    #[error("no period-1 walking gait found: {}", describe_starts(.0))]
    NoGait(Vec<StartReport>),
}

/// Which kind of start led to a gait (or failed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StartKind {
    /// The caller's guess.
    Given,
    /// The calibrated default gait, rates scaled by √(g/L).
    Calibrated,
    /// The passive small-slope approximation.
    SmallSlope,
    /// A state of the spread, simulated until the gait settled.
    Settled,
    /// Continuation from the default parameters.
    Continuation,
}

impl StartKind {
    /// A short human description.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Given => "the given guess",
            Self::Calibrated => "the calibrated gait",
            Self::SmallSlope => "the small-slope approximation",
            Self::Settled => "a settled walk",
            Self::Continuation => "continuation from the defaults",
        }
    }
}

/// What one start did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StartReport {
    /// The kind of start.
    pub kind: StartKind,
    /// The start's section state (q1 rad, q1' rad/s, q2' rad/s) before settling.
    pub guess: SectionState,
    /// What became of it.
    pub outcome: StartOutcome,
}

/// The end of one start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StartOutcome {
    /// A stable gait; its largest Floquet modulus.
    Stable(f64),
    /// An unstable gait; its largest Floquet modulus.
    Unstable(f64),
    /// No gait: why (the walker fell, Newton did not converge, ...).
    Failed(String),
    /// Not tried: why (e.g. the small-slope approximation needs a passive walker on a slope).
    Skipped(String),
}

/// One line per start, for an error message.
pub fn describe_starts(starts: &[StartReport]) -> String {
    let mut out = String::new();
    for s in starts {
        let what = match &s.outcome {
            StartOutcome::Stable(m) => format!("stable gait, |λ|max {m:.3}"),
            StartOutcome::Unstable(m) => format!("unstable gait, |λ|max {m:.3}"),
            StartOutcome::Failed(e) => e.clone(),
            StartOutcome::Skipped(e) => format!("skipped: {e}"),
        };
        if !out.is_empty() {
            out.push_str("; ");
        }
        if matches!(s.outcome, StartOutcome::Skipped(_)) {
            out.push_str(&format!("{}: {what}", s.kind.describe()));
            continue;
        }
        out.push_str(&format!(
            "{} from ({:.4}, {:.4}, {:.4}): {what}",
            s.kind.describe(),
            s.guess[0],
            s.guess[1],
            s.guess[2]
        ));
    }
    out
}
