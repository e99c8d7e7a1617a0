//! One vocabulary per coded enum: every enum declared with `coded_enum!` keeps the convention of
//! `biped_core::util::coded` (codes consecutive from 0, or from 1 after a `none`; names equal
//! to the serde names; both round-trip), and the codes that hosts already see keep their values.

use biped_core::control::agent::AgentKind;
use biped_core::control::features::Feature;
use biped_core::control::learning::Actuator;
use biped_core::control::sarsa::{TieBreak, TraceKind};
use biped_core::control::trial::TrialEnd;
use biped_core::gait::continuation::ContinuationParam;
use biped_core::physics::params::ContactRule;
use biped_core::physics::walker::{FailureCause, FailureKind};
use biped_core::sim::presets::{Preset, Semantics};
use biped_core::study::Protocol;
use biped_core::util::coded::{vocabulary_problems, Coded};
use biped_core::ControllerMode;

#[test]
fn every_coded_enum_keeps_the_convention() {
    let problems = [
        vocabulary_problems::<ControllerMode>(),
        vocabulary_problems::<TieBreak>(),
        vocabulary_problems::<FailureKind>(),
        vocabulary_problems::<FailureCause>(),
        vocabulary_problems::<TrialEnd>(),
        vocabulary_problems::<Preset>(),
        vocabulary_problems::<Semantics>(),
        vocabulary_problems::<ContinuationParam>(),
        vocabulary_problems::<Protocol>(),
        vocabulary_problems::<AgentKind>(),
        vocabulary_problems::<TraceKind>(),
        vocabulary_problems::<Feature>(),
        vocabulary_problems::<ContactRule>(),
        vocabulary_problems::<Actuator>(),
    ]
    .concat();
    assert!(problems.is_empty(), "{problems:#?}");
}

#[test]
fn the_checker_sees_a_broken_convention() {
    biped_core::coded_enum! {
        /// Codes with a gap and a name serde would not produce by itself.
        pub enum Gappy {
            /// First.
            A = 0 => "a": "first",
            /// Third code, second value.
            C = 2 => "c": "second",
        }
    }
    let problems = vocabulary_problems::<Gappy>();
    assert!(problems.iter().any(|p| p.contains("Gappy::C has code 2, the convention gives 1")), "{problems:#?}");
    assert!(problems.iter().any(|p| p.contains("code 2 is taken")), "{problems:#?}");
    assert_eq!(problems.len(), 2, "{problems:#?}");
}

#[test]
fn published_codes_keep_their_values() {
    // FMU variables controller_mode and tie_break, the FMU output trial_end, the wasm draw
    // state's failure kind: values hosts have seen since before the coded enums.
    assert_eq!([0, 1, 2, 3], ControllerMode::ALL.map(ControllerMode::code));
    assert_eq!(ControllerMode::default(), ControllerMode::Pd);
    assert_eq!([0, 1, 2], TieBreak::ALL.map(TieBreak::code));
    assert_eq!(TieBreak::default().code(), 0, "0 is the paper's reading");
    assert_eq!([1, 2, 3], TrialEnd::ALL.map(TrialEnd::code));
    assert_eq!(TrialEnd::Truncated.name(), "truncated");
    // 1–3 are the paper's kinds; 4 (tripped, on a step-up's face) came with general floors.
    assert_eq!([1, 2, 3, 4], FailureKind::ALL.map(FailureKind::code));
    assert_eq!(FailureKind::code_of(None), 0);
    assert_eq!(<FailureCause as Coded>::NONE, Some("none"));
    assert_eq!(ControllerMode::from_name("PD"), None, "names are exact");
}

#[test]
fn protocols_have_one_name() {
    // Serde once said "millimetres" where name() said "every-mm".
    assert_eq!(serde_json::to_value(Protocol::Millimetres).unwrap(), serde_json::json!("every-mm"));
    assert_eq!(serde_json::from_value::<Protocol>(serde_json::json!("millimetres")).ok(), None);
    assert_eq!(Protocol::from_name("every-mm-from-1"), Some(Protocol::MillimetresFrom1));
}
