//! End-to-end tests of the gait finder through `cycle` and `walk`, and of `biped continue`.

mod common;

use common::{biped, json, num, tmpdir};
use serde_json::Value;
use std::fs;

const COMPASS: &[&str] = &[
    "--passive",
    "--foot-radius",
    "0",
    "--leg-length",
    "1",
    "--leg-com",
    "0.5",
    "--leg-mass",
    "5",
    "--hip-mass",
    "10",
    "--leg-inertia",
    "0",
    "--slope",
    "0.0525",
];
const ROD: &[&str] = &["--leg-com", "0.2", "--hip-mass", "0", "--kp", "2", "--kd", "0.5", "--phi-d", "0.8"];

/// `cycle` with no guess finds a stable gait, and `walk` (which starts on the nominal gait)
/// walks exactly that gait: every step has the cycle's length and duration and ω_dv ≈ 0.
fn cycle_and_walk_agree(flags: &[&str], seconds: &str) {
    let mut args = vec!["--json", "cycle", "--no-figures"];
    args.extend_from_slice(flags);
    let c = json(&args);
    assert_eq!(c["stable"], Value::Bool(true), "{flags:?}: {c}");
    let mut args = vec!["--json", "walk", "--seconds", seconds];
    args.extend_from_slice(flags);
    let w = json(&args);
    assert!(w["failure"].is_null(), "{flags:?}: {}", w["failure"]);
    let strikes = w["strikes"].as_array().unwrap();
    assert!(strikes.len() >= 4, "{flags:?}: {} strikes", strikes.len());
    assert!((num(&w, "omega_st") - num(&c, "omega_st")).abs() < 1e-9);
    for s in strikes {
        assert!((num(s, "step_length") - num(&c, "step_length")).abs() < 1e-6, "{flags:?}: {s}");
        assert!((num(s, "step_duration") - num(&c, "period")).abs() < 1e-6, "{flags:?}: {s}");
        assert!(num(s, "omega_dv").abs() < 1e-6, "{flags:?}: {s}");
    }
}

#[test]
fn cycle_and_walk_agree_on_the_issues_cases() {
    cycle_and_walk_agree(COMPASS, "5");
    cycle_and_walk_agree(ROD, "3");
    cycle_and_walk_agree(&["--preset", "uniform-rod"], "3");
    cycle_and_walk_agree(&["--preset", "simplest-walker", "--slope", "0.004"], "30");
    cycle_and_walk_agree(&[], "3");
}

#[test]
fn cycle_reports_which_start_found_the_gait() {
    let c = json(&["--json", "cycle", "--no-figures", "--preset", "simplest-walker"]);
    assert_eq!(c["found_from"], "small_slope");
    let c = json(&["--json", "cycle", "--no-figures"]);
    assert_eq!(c["found_from"], "calibrated");
    assert!((num(&c, "stance_angle") + 0.2018).abs() < 5e-4);
}

#[test]
fn a_parameter_set_without_a_gait_fails_with_every_start_named() {
    let o = biped(&["cycle", "--no-figures", "--kp", "0", "--kd", "0"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("the calibrated gait") && err.contains("continuation from the defaults"), "{err}");
}

#[test]
fn continue_finds_the_simplest_walkers_period_doublings() {
    // Garcia et al. (1998): the period-1 gait of the simplest walker is stable for
    // 0 < γ < 0.015 rad and becomes chaotic through a sequence of period doublings.
    let dir = tmpdir("simplest");
    let out = dir.to_str().unwrap();
    let r = json(&[
        "--json",
        "continue",
        "--preset",
        "simplest-walker",
        "--param",
        "slope",
        "--to",
        "0.0195",
        "--out",
        out,
    ]);
    let pd: Vec<f64> = r["period_doubling"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    assert!(pd.len() >= 2, "{pd:?}");
    assert!((pd[0] - 0.015).abs() < 3e-4, "{pd:?}");
    let periods: Vec<u64> = r["branches"].as_array().unwrap().iter().map(|b| b["period"].as_u64().unwrap()).collect();
    assert_eq!(&periods[..3], &[1, 2, 4]);
    let svg = fs::read_to_string(dir.join("continuation.svg")).unwrap();
    assert!(svg.starts_with("<svg") || svg.contains("<svg"));
    let csv = fs::read_to_string(dir.join("continuation.csv")).unwrap();
    assert!(csv.starts_with("branch,period,param,orbit_step,stance_angle"));
    assert!(csv.lines().count() > 50);
}

#[test]
fn continue_in_kp_from_the_default_gait() {
    let r = json(&["--json", "continue", "--param", "kp", "--to", "6", "--no-figures", "--doublings", "0"]);
    let b = &r["branches"][0];
    let first = &b["points"][0];
    assert!((num(first, "param") - 3.0).abs() < 1e-12);
    assert!((first["section"][0].as_f64().unwrap() + 0.2018).abs() < 5e-4);
    let last = b["points"].as_array().unwrap().last().unwrap().clone();
    assert!(num(&last, "param") >= 6.0 - 1e-9, "{}", b["end"]);
}

#[test]
fn continue_rejects_a_bad_end_value() {
    let o = biped(&["continue", "--param", "hip-mass", "--to", "-1"]);
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    let o = biped(&["continue", "--param", "kp", "--to", "3"]);
    assert_eq!(o.status.code(), Some(2));
}
