//! `biped reproduce` on reduced counts: the claim table has both columns, every verdict follows
//! from the numbers behind it (recomputed here from `reproduction.json`), and the recommended
//! variant is the one the study's rule picks.

use serde_json::Value;
use std::fs;
use std::process::Command;

fn run_reduced(name: &str) -> (Value, Value, String) {
    let dir = std::env::temp_dir().join(format!("biped-reproduce-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_biped"))
        .args(["--quiet", "reproduce", "--experiments", "3", "--trials", "20", "--map-steps", "3"])
        .args(["--variant-experiments", "2", "--out"])
        .arg(&dir)
        .output()
        .expect("biped runs");
    assert!(out.status.success(), "reproduce failed: {}", String::from_utf8_lossy(&out.stderr));
    let read = |f: &str| fs::read_to_string(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
    let rep: Value = serde_json::from_str(&read("reproduction.json")).expect("reproduction.json");
    let summary: Value = serde_json::from_str(&read("summary.json")).expect("summary.json");
    let report = read("REPORT.md");
    let _ = fs::remove_dir_all(&dir);
    (rep, summary, report)
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn claim_verdicts_follow_from_the_numbers_in_both_columns() {
    let (rep, summary, report) = run_reduced("claims");
    let claims = summary.as_array().expect("summary is a list");
    assert_eq!(claims.len(), 11);
    for c in claims {
        for key in ["claim", "paper", "ours", "recommended"] {
            assert!(c[key].as_str().is_some_and(|s| !s.is_empty()), "{key} missing in {c}");
        }
    }
    let find = |start: &str| {
        claims
            .iter()
            .find(|c| c["claim"].as_str().unwrap().starts_with(start))
            .unwrap_or_else(|| panic!("no claim starting `{start}`"))
    };
    for (col, holds_key) in [("faithful", "holds"), ("recommended", "recommended_holds")] {
        let c = &rep[col];
        // Fig. 8, trial 1: P < 0 and at least 80 % of the experiments fall.
        let p1 = num(&c["fixed"]["mean"][0]);
        let fell1 = num(&c["fixed"]["fell_fraction"][0]);
        let expected = p1 < 0.0 && fell1 >= 0.8;
        assert_eq!(find("Fig. 8: at the start")[holds_key].as_bool(), Some(expected), "{col}: Fig. 8 start");
        // Robust to 40 mm: at least 90 % of the Fig. 9 policies overcome every height 1–40 mm.
        let n = c["random"]["runs"].as_array().unwrap().len() as f64;
        let passes = num(&c["all_heights_passes"]);
        let expected = passes >= 0.9 * n;
        assert_eq!(find("learning makes the biped robust")[holds_key].as_bool(), Some(expected), "{col}: 40 mm");
        // The scenario: at least 90 % of the policies walk it.
        let expected = num(&c["scenario_passes"]) >= 0.9 * n;
        assert_eq!(find("test scenario")[holds_key].as_bool(), Some(expected), "{col}: scenario");
        // Natural gait: no action on a flat floor.
        let expected = num(&c["flat_learned"]["actions"]) == 0.0;
        assert_eq!(find("the learning controller keeps")[holds_key].as_bool(), Some(expected), "{col}: gait");
        // Pulses after step-downs PD absorbs: only absorbed heights are listed, and the
        // unavoidable ones are absorbed heights too.
        let b = &c["pulse_bound"];
        let flags = |key: &str| b[key].as_array().unwrap().iter().map(|f| f.as_bool().unwrap()).collect::<Vec<_>>();
        let (absorbed, unavoidable) = (flags("absorbed"), flags("unavoidable"));
        let heights: Vec<f64> = b["heights"].as_array().unwrap().iter().map(num).collect();
        assert!(unavoidable.iter().zip(&absorbed).all(|(u, a)| !u || *a), "{col}: unavoidable but not absorbed");
        let listed = |key: &str| c["pulses"][key].as_array().unwrap().iter().map(num).collect::<Vec<f64>>();
        for h in listed("pulsed") {
            let i = heights.iter().position(|x| (x - h).abs() < 1e-12).expect("a tried height");
            assert!(absorbed[i], "{col}: {h} m is listed but PD alone does not overcome it");
        }
        // The avoidable pulses are those after heights the bound does not call unavoidable.
        let expected: Vec<f64> = listed("pulsed")
            .into_iter()
            .filter(|h| !heights.iter().zip(&unavoidable).any(|(x, u)| *u && x == h))
            .collect();
        assert_eq!(listed("avoidable"), expected, "{col}");
    }
    assert!(report.contains("* **Pulses after step-downs PD alone overcomes.**"));
    // The PD claim is labelled as calibrated, and the report has no fixed discussion prose.
    assert!(find("PD alone overcomes only")["claim"].as_str().unwrap().contains("calibrated"));
    assert!(!report.contains("Non-convergence is rewarded"));
    assert!(report.contains("| faithful | holds | recommended"));
}

#[test]
fn the_recommended_variant_is_the_best_by_the_documented_rule() {
    let (rep, _, report) = run_reduced("rule");
    let study = rep["study"].as_array().expect("study");
    assert!(study.len() >= 9, "the study covers presets × semantics × protocols");
    assert_eq!(study[0]["name"], "paper/faithful/paper-heights");
    let key = |v: &Value| {
        let n = num(&v["experiments"]);
        let need = (0.9 * n).ceil();
        let fell = num(&v["greedy_fell"]);
        let keeps = fell <= 0.02 && num(&v["all_heights_to_40"]) >= need && num(&v["scenario_passes"]) >= need;
        (keeps, num(&v["both"]) as i64, -((fell * 1e9) as i64))
    };
    let i = rep["recommended_index"].as_u64().unwrap() as usize;
    for (j, v) in study.iter().enumerate() {
        // Strictly better rows come later only if they tie: the first best wins.
        assert!(key(v) <= key(&study[i]), "variant {j} `{}` beats the recommended one", v["name"]);
        if j < i {
            assert!(key(v) < key(&study[i]), "earlier variant {j} ties the recommended one");
        }
    }
    assert_eq!(rep["recommended"]["name"], study[i]["name"]);
    assert!(report.contains(&format!("`{}` **(recommended)**", study[i]["name"].as_str().unwrap())));
}
