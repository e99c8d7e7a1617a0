//! Helpers of the end-to-end tests: run the built `biped` binary and read what it printed.

// Each test binary uses a part of these.
#![allow(dead_code)]

use serde_json::Value;
use std::fs;
use std::path::PathBuf;
use std::process::{Command, Output};

pub fn biped(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_biped")).args(args).output().expect("the biped binary runs")
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs a command that must succeed and print exactly one JSON document on stdout.
pub fn json(args: &[&str]) -> Value {
    let o = biped(args);
    assert!(o.status.success(), "biped {args:?} failed: {}", stderr(&o));
    serde_json::from_str(&stdout(&o))
        .unwrap_or_else(|e| panic!("stdout of {args:?} is not JSON ({e}):\n{}", stdout(&o)))
}

/// A fresh, empty directory for one test.
pub fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("biped-cli-test-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).expect("create temp dir");
    d
}

/// The number at `key` of a JSON object.
pub fn num(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("`{key}` is not a number in {v}"))
}
