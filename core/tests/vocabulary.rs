//! One vocabulary per core enum that adapters expose: the serde name is `name()`, and the
//! integer code counts up in `ALL` order, so the CLI, the FMU and the wasm package need no
//! encodings of their own.

use biped_core::physics::walker::{FailureCause, FailureKind};
use biped_core::ControllerMode;
use serde::Serialize;
use std::fmt::Debug;

/// Every value of `all` serializes to its `name`, and its `code` is `first` plus its position.
fn assert_one_name_and_one_code<T: Serialize + Copy + Debug>(
    all: &[T],
    name: fn(T) -> &'static str,
    code: fn(T) -> i64,
    first: i64,
) {
    for (i, &v) in all.iter().enumerate() {
        assert_eq!(serde_json::to_value(v).unwrap(), serde_json::json!(name(v)), "{v:?}");
        assert_eq!(code(v), first + i as i64, "{v:?}");
    }
}

#[test]
fn controller_modes_have_one_name_and_one_code() {
    assert_one_name_and_one_code(&ControllerMode::ALL, ControllerMode::name, |m| i64::from(m.code()), 0);
    for m in ControllerMode::ALL {
        assert_eq!(ControllerMode::from_name(m.name()), Some(m));
        assert_eq!(ControllerMode::from_code(i64::from(m.code())), Some(m));
    }
    assert_eq!(ControllerMode::from_name("PD"), None);
}

#[test]
fn failure_enums_have_one_name_and_one_code() {
    assert_one_name_and_one_code(&FailureKind::ALL, FailureKind::name, |k| i64::from(k.code()), 1);
    assert_eq!(FailureKind::code_of(None), 0);
    assert_one_name_and_one_code(&FailureCause::ALL, FailureCause::name, |c| i64::from(c.code()), 0);
}

#[test]
fn tie_break_rules_have_one_code() {
    use biped_core::control::sarsa::TieBreak;
    for (i, t) in TieBreak::ALL.into_iter().enumerate() {
        assert_eq!(i64::from(t.code()), i as i64, "{t:?}");
        assert_eq!(TieBreak::from_code(i as i64), Some(t));
    }
    assert_eq!(TieBreak::from_code(TieBreak::ALL.len() as i64), None);
    assert_eq!(TieBreak::from_code(-1), None);
    assert_eq!(TieBreak::default().code(), 0, "0 is the paper's reading");
}
