//! Names and one-line descriptions of the core's result enums for tables and JSON.

use biped_core::physics::walker::{FailureCause, FailureKind};

/// The JSON/CSV name of a failure kind (the core's one name: `fell_forward`, …).
pub fn failure_kind(kind: FailureKind) -> &'static str {
    kind.name()
}

/// A human description of a failure kind.
pub fn failure_kind_text(kind: FailureKind) -> &'static str {
    match kind {
        FailureKind::FellForward => "fell forward",
        FailureKind::FellBackward => "fell backward",
        FailureKind::Flight => "flight (\"running\")",
    }
}

/// The JSON/CSV name of a failure cause (the core's one name).
pub fn failure_cause(cause: FailureCause) -> &'static str {
    cause.name()
}

/// A human description of a failure cause.
pub fn failure_cause_text(cause: FailureCause) -> &'static str {
    match cause {
        FailureCause::StanceAngleLimit => "the stance angle passed the fall limit",
        FailureCause::StepTimeLimit => "no heel strike within the step time limit",
        FailureCause::StanceRateZero => "the stance leg stopped and turned back",
        FailureCause::NegativeContactForce => "the vertical contact force turned negative",
        FailureCause::ImpactPulls => "the impact impulse would pull the floor",
        FailureCause::ImpactReverses => "after the impact the new stance leg rotates backwards",
        FailureCause::TrailingFootStuck => "after the impact the trailing foot would move into the floor",
        FailureCause::Scuffing => "the swing sole passed below the floor (scuffing)",
    }
}

/// A length in m as millimetres with one decimal.
pub fn mm(x: f64) -> String {
    format!("{:.1} mm", x * 1e3)
}

/// Heights as millimetre ranges, e.g. "7–13 mm" or "3, 5–6 mm" ("no height" when empty).
pub fn millimetre_list(heights: &[f64]) -> String {
    let mm: Vec<i64> = heights.iter().map(|h| (h * 1e3).round() as i64).collect();
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < mm.len() {
        let mut j = i;
        while j + 1 < mm.len() && mm[j + 1] == mm[j] + 1 {
            j += 1;
        }
        parts.push(if j > i { format!("{}–{}", mm[i], mm[j]) } else { mm[i].to_string() });
        i = j + 1;
    }
    if parts.is_empty() {
        "no height".to_string()
    } else {
        format!("{} mm", parts.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn millimetre_lists_join_runs_of_millimetres() {
        assert_eq!(millimetre_list(&[0.003, 0.005, 0.006, 0.007]), "3, 5–7 mm");
        assert_eq!(millimetre_list(&[]), "no height");
    }
}
