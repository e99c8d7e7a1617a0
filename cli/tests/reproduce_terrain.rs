//! `biped reproduce --terrain FILE`: the report quotes a `biped terrain` run in its section
//! "Uneven floors (beyond the paper)" with the figures linked, summary.json stays the claim
//! table, and a bad file is a usage error (exit 2) before anything is written.

use biped_core::sim::presets::recommended_config;
use biped_core::sim::simulation::SimConfig;
use biped_core::study::experiments::feedback_rule_policy;
use serde_json::Value;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("biped-reproduce-terrain-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    dir
}

fn biped(args: &[&str], paths: &[&Path]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_biped"));
    cmd.arg("--quiet").args(args);
    for p in paths {
        cmd.arg(p);
    }
    cmd.output().expect("biped runs")
}

/// A small `biped terrain` run (hand-rule policies, so nothing is trained) into `dir`.
fn small_terrain(dir: &Path) {
    fs::create_dir_all(dir).unwrap();
    let paper = dir.join("paper_q.json");
    let rec = dir.join("recommended_q.json");
    fs::write(&paper, feedback_rule_policy(&SimConfig::default(), 1.25).to_json().unwrap()).unwrap();
    fs::write(&rec, feedback_rule_policy(&recommended_config(), 1.5).to_json().unwrap()).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_biped"))
        .args(["--quiet", "terrain", "--floors", "2", "--cap", "40", "--heights", "2,6", "--ceiling-steps", "20"])
        .args(["--resolution", "0.002", "--policy-paper"])
        .arg(&paper)
        .arg("--policy-recommended")
        .arg(&rec)
        .arg("--out")
        .arg(dir.join("terrain"))
        .output()
        .expect("biped runs");
    assert!(out.status.success(), "terrain failed: {}", String::from_utf8_lossy(&out.stderr));
}

const REDUCED: [&str; 9] =
    ["reproduce", "--experiments", "2", "--trials", "10", "--map-steps", "3", "--variant-experiments", "1"];

fn mm_range(pair: &Value) -> String {
    format!("{:.2}–{:.2} mm", 1e3 * pair[0].as_f64().unwrap(), 1e3 * pair[1].as_f64().unwrap())
}

#[test]
fn the_report_quotes_the_terrain_run_and_links_its_figures() {
    let dir = temp("section");
    small_terrain(&dir);
    let terrain_json = dir.join("terrain").join("terrain.json");
    let terrain: Value = serde_json::from_str(&fs::read_to_string(&terrain_json).unwrap()).unwrap();
    let out_dir = dir.join("out");
    let out = biped(&[&REDUCED[..], &["--terrain"]].concat(), &[&terrain_json, Path::new("--out"), &out_dir]);
    assert!(out.status.success(), "reproduce failed: {}", String::from_utf8_lossy(&out.stderr));
    let report = fs::read_to_string(out_dir.join("REPORT.md")).unwrap();
    let section = report.split("## Uneven floors (beyond the paper)\n").nth(1).expect("the terrain section");
    let section = section.split("\n## ").next().unwrap();
    assert!(report.find("## Uneven floors").unwrap() < report.find("## Assumptions").unwrap());
    assert!(section.contains("`../terrain/terrain.json`"), "{section}");
    // Every walker and controller with its rough ceiling and single-step tolerances from the file.
    let controllers = terrain["controllers"].as_array().unwrap();
    assert_eq!(controllers.len(), 4);
    for c in controllers {
        let row = section
            .lines()
            .find(|l| {
                l.starts_with(&format!("| {} | {} |", c["walker"].as_str().unwrap(), c["controller"].as_str().unwrap()))
            })
            .unwrap_or_else(|| panic!("no row for {c}"));
        assert!(row.ends_with(&format!("| {} |", mm_range(&c["ceiling_m"]))), "{row}");
        for s in c["steps"].as_array().unwrap() {
            assert!(
                row.contains(&mm_range(&Value::Array(vec![s["survived_m"].clone(), s["failed_m"].clone()]))),
                "{row}"
            );
        }
    }
    assert!(section.contains("Mean first-passage time") && section.contains("**Slope range, paper walker.**"));
    // The figures are linked relative to the report, and the links resolve.
    let links: Vec<&str> =
        section.lines().filter_map(|l| l.strip_prefix("![")).filter_map(|l| l.split("](").nth(1)).collect();
    assert_eq!(links.len(), 3, "{section}");
    for link in links {
        let target = link.trim_end_matches(')');
        assert!(target.starts_with("../terrain/terrain_") && out_dir.join(target).is_file(), "{target}");
    }
    // summary.json stays the claim table (one shape; the terrain numbers are in terrain.json).
    let summary: Value = serde_json::from_str(&fs::read_to_string(out_dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary.as_array().unwrap().len(), 11);
    // Without --terrain: no section, and summary.json is the claim table alone.
    let plain = dir.join("plain");
    let out = biped(&[&REDUCED[..], &["--out"]].concat(), &[&plain]);
    assert!(out.status.success());
    assert!(!fs::read_to_string(plain.join("REPORT.md")).unwrap().contains("Uneven floors"));
    let summary: Value = serde_json::from_str(&fs::read_to_string(plain.join("summary.json")).unwrap()).unwrap();
    assert!(summary.is_array());
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_missing_or_foreign_terrain_file_is_a_usage_error_and_writes_nothing() {
    let dir = temp("errors");
    fs::create_dir_all(&dir).unwrap();
    let foreign = dir.join("foreign.json");
    fs::write(&foreign, r#"{"claims": []}"#).unwrap();
    for (file, says) in
        [(dir.join("missing.json"), "cannot read"), (foreign, "not a terrain.json"), (dir.clone(), "directory")]
    {
        let out_dir = dir.join("out");
        let out = biped(&[&REDUCED[..], &["--terrain"]].concat(), &[&file, Path::new("--out"), &out_dir]);
        assert_eq!(out.status.code(), Some(2), "{}", file.display());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--terrain") && err.contains(says), "{err}");
        assert!(!out_dir.exists(), "nothing is written for a bad --terrain");
    }
    let _ = fs::remove_dir_all(&dir);
}
