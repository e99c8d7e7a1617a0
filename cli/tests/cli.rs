//! End-to-end tests of the built `biped` binary: results at the defaults, exit codes and error
//! messages, parameter files, thread-count independence and the files written.

mod common;

use common::{biped, json, num, stderr, stdout, tmpdir};
use serde_json::Value;
use std::fs;

#[test]
fn cycle_json_at_defaults_is_the_calibrated_stable_gait() {
    let v = json(&["cycle", "--json", "--no-figures"]);
    assert_eq!(v["stable"], Value::Bool(true));
    let omega = num(&v, "omega_st");
    assert!((omega - 1.2849).abs() <= 5e-4, "omega_st = {omega}");
    assert!((num(&v, "stance_rate") - omega).abs() < 1e-12);
    assert!((num(&v, "stance_angle") + 0.2018).abs() < 5e-4);
    assert!((num(&v, "swing_rate") - 1.0346).abs() < 5e-4);
    assert!((num(&v, "period") - 0.417).abs() < 1e-3);
    assert!((num(&v, "step_length") - 0.161).abs() < 1e-3);
    assert!((num(&v, "speed") - 0.386).abs() < 1e-3);
    let floquet: Vec<f64> = v["floquet"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert_eq!(floquet.len(), 3);
    assert!((floquet[0] - 0.770).abs() < 2e-3 && (floquet[1] - 0.241).abs() < 2e-3, "{floquet:?}");
    for key in ["hip_work_per_metre", "cost_of_transport", "friction_needed", "scuff_depth"] {
        assert!(num(&v, key).is_finite(), "{key}");
    }
    assert!((num(&v, "friction_needed") - 0.17).abs() < 0.03);
}

#[test]
fn cycle_human_output_is_a_table() {
    let o = biped(&["cycle", "--no-figures"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("ω*_st") && out.contains("1.2848") && out.contains("stable"), "{out}");
}

#[test]
fn cycle_writes_fig5_svg_and_csv() {
    let dir = tmpdir("fig5");
    let v = json(&["cycle", "--json", "--out", dir.to_str().unwrap()]);
    let files = v["files"].as_array().unwrap();
    assert_eq!(files.len(), 6, "{files:?}");
    for name in ["fig5.svg", "fig5_leg1_phase.svg", "fig5_hip_phase.svg", "fig5_angles.svg", "fig5_torque.svg"] {
        let svg = fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(svg.starts_with("<svg") && svg.contains("polyline"), "{name} is not a plot");
    }
    let csv = fs::read_to_string(dir.join("fig5.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(&header[..4], ["t", "step", "leg1_stance", "event"]);
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert!(rows.len() > 500, "one stride sampled every ms");
    // Both heel strikes of the stride appear with their exact pre- and post-impact states.
    assert_eq!(rows.iter().filter(|r| r[3] == "pre_impact").count(), 2);
    assert_eq!(rows.iter().filter(|r| r[3] == "post_impact").count(), 2);
    let t_end: f64 = rows.last().unwrap()[0].parse().unwrap();
    assert!((t_end - 2.0 * num(&v, "period")).abs() < 1e-6, "the stride lasts two steps");
    fs::remove_dir_all(dir).ok();
}

#[test]
fn terrain_json_gives_pd_step_tolerances_under_both_contact_rules() {
    // A small rough-floor study (the default one takes about a minute): the PD bisections are the default's.
    let small = ["--floors", "2", "--cap", "30", "--ceiling-steps", "20", "--heights", "3,9", "--no-slopes"];
    let v = json(&[&["terrain", "--json"][..], &small].concat());
    let controllers = v["controllers"].as_array().unwrap();
    assert_eq!(controllers.len(), 4, "PD and learned, paper walker and recommended preset");
    for c in controllers {
        assert_eq!(c["steps"].as_array().unwrap().len(), 4);
        assert_eq!(c["mfpt"].as_array().unwrap().len(), 2);
        let ceiling = c["ceiling_m"].as_array().unwrap();
        assert!(ceiling[0].as_f64().unwrap() <= ceiling[1].as_f64().unwrap());
    }
    let pd = v["pd"].as_array().unwrap();
    assert_eq!(pd.len(), 4);
    let find = |dir: &str, rule: &str| {
        let t = pd.iter().find(|t| t["direction"] == dir && t["contact_rule"] == rule).unwrap();
        (num(t, "survived_m"), num(t, "failed_m"))
    };
    // Model notes §8 (set A, footholds): PD survives a 13.4 mm step-down and fails 13.75 mm,
    // survives a 6.25 mm step-up and fails 6.56 mm. Each bisection's bracket (0.5 mm wide) must
    // hold the prototype's boundary: survived below its failure, failed above its success.
    for (dir, (ok, bad)) in [("step_down", (0.0134, 0.01375)), ("step_up", (0.00625, 0.00656))] {
        let (survived, failed) = find(dir, "footholds");
        assert!(failed - survived <= 0.0005 + 1e-12, "{dir}: {survived} {failed}");
        assert!(survived <= bad && failed >= ok, "{dir}: [{survived}, {failed}] vs [{ok}, {bad}]");
    }
    let (down, _) = find("step_down", "footholds");
    let (_, faces_failed) = find("step_up", "faces");
    assert!(faces_failed <= 0.001, "{faces_failed}");
    assert_eq!(find("step_down", "faces").0, down, "a step-down has no face");
    // The constant push-offs (default 0.1, 0.3, 0.5 N·s) add energy: each survives a higher
    // step-up than PD alone (measured 6.64, 7.03 and 7.81 mm against 6.25 mm, docs/terrain.md).
    let push = v["push_off"].as_array().unwrap();
    assert_eq!(push.iter().map(|p| num(p, "impulse")).collect::<Vec<_>>(), [0.1, 0.3, 0.5]);
    let (pd_up, _) = find("step_up", "footholds");
    for p in push {
        let up = p["steps"]
            .as_array()
            .unwrap()
            .iter()
            .find(|t| t["direction"] == "step_up" && t["contact_rule"] == "footholds")
            .unwrap();
        assert!(num(up, "survived_m") > pd_up, "push-off {}: {up} vs PD {pd_up}", p["impulse"]);
    }
    for bad in [
        &["terrain", "--upper", "0.9"][..],
        &["terrain", "--push-offs", "1.5"],
        &["terrain", "--push-offs", "nan"],
        &["terrain", "--mixed-actuator", "jet_pack"],
    ] {
        let o = biped(bad);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", stderr(&o));
    }
}

#[test]
fn tolerance_reproduces_the_papers_fact() {
    let v = json(&["tolerance", "--json"]);
    assert_eq!(v["survives_12mm"], Value::Bool(true));
    assert_eq!(v["fails_16_to_40mm"], Value::Bool(true));
    let tol = num(&v, "tolerance_m");
    assert!((0.012..0.016).contains(&tol), "tolerance {tol}");
    let heights = v["heights"].as_array().unwrap();
    assert_eq!(heights.len(), 8);
    assert!((num(&heights[0], "height_m") - 0.012).abs() < 1e-12);
    assert_eq!(heights[0]["failure"], Value::Null);
    for h in &heights[1..] {
        assert_eq!(h["survived"], Value::Bool(false));
        assert!(h["failure"].is_string(), "{h}");
    }
}

#[test]
fn bad_parameter_values_exit_2_naming_the_parameter() {
    for (flag, value, name) in [
        ("--leg-mass", "-1", "leg_mass"),
        ("--kp", "nan", "kp"),
        ("--foot-radius", "0.5", "foot_radius"),
        ("--rtol", "0", "rtol"),
        ("--phi-d", "inf", "phi_d"),
    ] {
        let o = biped(&["cycle", "--no-figures", flag, value]);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(err.contains(name) && err.contains(flag), "{flag} {value}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "one-line error: {err}");
        assert!(stdout(&o).is_empty());
        assert!(!err.contains("panicked"));
    }
    let o = biped(&["tolerance", "--json", "--hip-mass", "-3"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stdout(&o).is_empty(), "no JSON on stdout after an error");
}

#[test]
fn usage_errors_exit_2() {
    for args in [
        &["cycle", "--no-such-flag"][..],
        &["no-such-command"],
        &["cycle", "--kp", "abc"],
        &["cycle", "--preset", "z"],
        &["--threads", "0", "cycle"],
        &["stability-map", "--kp-steps", "0"],
        &["stability-map", "--kp-min", "5", "--kp-max", "1"],
        &["walk", "--seconds", "-1"],
        &["calibrate", "--leg-com-list", "0.1,0.9"],
    ] {
        let o = biped(args);
        assert_eq!(o.status.code(), Some(2), "biped {args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"));
    }
    let o = biped(&["--help"]);
    assert!(o.status.success() && stdout(&o).contains("stability-map"));
    let o = biped(&["calibrate", "--help"]);
    assert!(o.status.success() && stdout(&o).contains("floquet") && stdout(&o).contains("margin"));
}

#[test]
fn params_files_in_toml_and_json_are_read_and_flags_win() {
    let dir = tmpdir("params");
    let toml = dir.join("b.toml");
    fs::write(&toml, "# preset B\n[walker]\nleg_com = 0.10\nhip_mass = 3.0\n\n[pd]\nkp = 3\nkd = 0.2\n").unwrap();
    let json_file = dir.join("b.json");
    fs::write(&json_file, r#"{"walker": {"leg_com": 0.10, "hip_mass": 3.0}, "pd": {"kp": 3, "kd": 0.2}}"#).unwrap();
    let preset = json(&["cycle", "--json", "--no-figures", "--preset", "b"]);
    for file in [&toml, &json_file] {
        let v = json(&["cycle", "--json", "--no-figures", "--params", file.to_str().unwrap()]);
        let cfg = &v["params"]["config"];
        assert_eq!((num(&cfg["walker"], "hip_mass"), num(&cfg["walker"], "leg_com")), (3.0, 0.10));
        assert_eq!(num(&cfg["walker"], "leg_length"), 0.4, "unset keys keep their values");
        assert!((num(&v, "omega_st") - num(&preset, "omega_st")).abs() < 1e-12, "same gait as --preset b");
        // Precedence: preset < file < flags.
        let v = json(&[
            "cycle",
            "--json",
            "--no-figures",
            "--preset",
            "c",
            "--params",
            file.to_str().unwrap(),
            "--kd",
            "0.25",
        ]);
        let cfg = &v["params"]["config"];
        assert_eq!((num(&cfg["pd"], "kd"), num(&cfg["walker"], "hip_mass"), num(&cfg["pd"], "kp")), (0.25, 3.0, 3.0));
    }
    fs::remove_dir_all(dir).ok();
}

#[test]
fn bad_params_files_error_clearly() {
    let dir = tmpdir("badparams");
    let cases = [
        ("typo.toml", "[walker]\nleg_mas = 1.0\n", "leg_mas"),
        ("syntax.toml", "[walker\nleg_mass = 1\n", "TOML"),
        ("value.toml", "[walker]\nleg_mass = -2.0\n", "leg_mass"),
        ("type.json", r#"{"pd": {"kp": "three"}}"#, "JSON"),
        ("section.json", r#"{"pdd": {}}"#, "pdd"),
        ("params.yaml", "pd: {}\n", ".toml or .json"),
    ];
    for (name, text, needle) in cases {
        let path = dir.join(name);
        fs::write(&path, text).unwrap();
        let o = biped(&["cycle", "--no-figures", "--params", path.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(err.contains(needle), "{name}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{name}: one-line error: {err}");
    }
    let o = biped(&["cycle", "--params", dir.join("missing.toml").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("missing.toml"));
    fs::remove_dir_all(dir).ok();
}

#[test]
fn stability_map_csv_does_not_depend_on_the_thread_count() {
    let dir = tmpdir("map");
    let mut csvs = Vec::new();
    for threads in ["1", "2"] {
        let out = dir.join(threads);
        let args = [
            "--threads",
            threads,
            "stability-map",
            "--json",
            "--kp-min",
            "1",
            "--kp-max",
            "8",
            "--kp-steps",
            "3",
            "--kd-min",
            "0.1",
            "--kd-max",
            "1.5",
            "--kd-steps",
            "3",
            "--phi-d-list",
            "0.3,0.5",
            "--out",
            out.to_str().unwrap(),
        ];
        let v = json(&args);
        assert_eq!(v["threads"].as_u64(), Some(threads.parse().unwrap()));
        assert_eq!(v["points"].as_array().unwrap().len(), 18);
        assert!(out.join("fig4.svg").exists());
        csvs.push(fs::read_to_string(out.join("fig4.csv")).unwrap());
    }
    assert_eq!(csvs[0], csvs[1]);
    assert_eq!(csvs[0].lines().count(), 19);
    assert!(csvs[0].starts_with("phi_d,kp,kd,stable,max_floquet,speed\n"));
    assert!(csvs[0].contains(",true,"), "some points are stable:\n{}", csvs[0]);
    fs::remove_dir_all(dir).ok();
}

#[test]
fn walk_reports_heel_strikes_and_the_step_down_failure() {
    let dir = tmpdir("walk");
    let csv = dir.join("walk.csv");
    let v = json(&["walk", "--json", "--seconds", "3", "--step-down", "0.02", "--csv", csv.to_str().unwrap()]);
    let strikes = v["strikes"].as_array().unwrap();
    assert!(strikes.len() >= 3);
    assert!(num(&strikes[0], "omega_dv").abs() < 1e-6, "starts on the limit cycle");
    assert!((num(&strikes[2], "drop") - 0.02).abs() < 1e-12, "third landing is on the lower floor");
    assert_eq!(v["failure"]["kind"], "flight", "PD alone fails at 20 mm");
    let text = fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("t,q1,q2,") && text.lines().count() > 100);
    // Flat floor: no failure.
    let v = json(&["walk", "--json", "--seconds", "2"]);
    assert_eq!(v["failure"], Value::Null);
    assert_eq!(v["strikes"].as_array().unwrap().len(), 4);
    fs::remove_dir_all(dir).ok();
}

/// A 3 × 3 grid around the paper preset: the recommendation is the candidate meeting the
/// paper's fact with the smallest largest Floquet modulus, recomputed here from the CSV.
#[test]
fn calibrate_recommends_the_fastest_settling_candidate_that_meets_the_fact() {
    let dir = tmpdir("calibrate");
    let v = json(&[
        "calibrate",
        "--json",
        "--kp-min",
        "2.5",
        "--kp-max",
        "3.5",
        "--kp-steps",
        "3",
        "--kd-min",
        "0.2",
        "--kd-max",
        "0.4",
        "--kd-steps",
        "3",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(v["total"].as_u64(), Some(9));
    let csv = fs::read_to_string(dir.join("calibration.csv")).unwrap();
    let rows: Vec<Vec<String>> = csv.lines().skip(1).map(|l| l.split(',').map(str::to_string).collect()).collect();
    assert_eq!(rows.len(), 9);
    // Columns: leg_com, hip_mass, kp, kd, stable, tolerance_m, meets_paper_fact, max_floquet, …
    let meeting: Vec<&Vec<String>> = rows.iter().filter(|r| r[6] == "true").collect();
    assert_eq!(v["meeting_fact"].as_u64(), Some(meeting.len() as u64));
    assert!(!meeting.is_empty() && meeting.len() < 9, "the grid must contain both kinds: {csv}");
    for r in &meeting {
        let tol: f64 = r[5].parse().unwrap();
        assert!((0.012..0.016).contains(&tol), "meets the fact only with a 12–16 mm tolerance: {r:?}");
    }
    let best = meeting.iter().min_by(|a, b| a[7].parse::<f64>().unwrap().total_cmp(&b[7].parse().unwrap())).unwrap();
    assert_eq!(num(&v["recommended"], "kp"), best[2].parse::<f64>().unwrap());
    assert_eq!(num(&v["recommended"], "kd"), best[3].parse::<f64>().unwrap());
    assert_eq!(v["recommended"]["rank"].as_u64(), Some(1));
    // The paper preset is on this grid and meets the fact too.
    assert_eq!(v["reference"]["meets_paper_fact"], Value::Bool(true));
    fs::remove_dir_all(dir).ok();
}

#[test]
fn bench_reports_real_time_factor() {
    let v = json(&["bench", "--json", "--seconds", "2", "--reps", "2", "--skip-map"]);
    let s = &v["single_thread"];
    // The real-time factor is simulated seconds over the fastest wall time.
    let walls: Vec<f64> = s["wall_s"].as_array().unwrap().iter().map(|w| w.as_f64().unwrap()).collect();
    let fastest = walls.iter().copied().fold(f64::INFINITY, f64::min);
    assert_eq!(walls.len(), 2);
    assert!((num(s, "best_rtf") - 2.0 / fastest).abs() <= 1e-6 * num(s, "best_rtf"), "{s}");
    assert!(num(s, "rhs_per_simulated_s") > 100.0);
    // 2 s of the 0.417 s gait: exactly 4 heel strikes.
    assert_eq!(s["heel_strikes"].as_u64(), Some(4));
    assert_eq!(v["map"], Value::Null);
    assert_eq!(v["meets_target"].as_bool(), Some(num(s, "best_rtf") >= num(&v, "target_rtf")));
}

/// Every `[default …]` the help states for a parameter flag is the core's default (the help
/// is generated from the core's table; this checks the binary says so).
#[test]
fn help_defaults_are_the_cores_defaults() {
    let o = biped(&["cycle", "--help"]);
    let help = stdout(&o);
    let config = serde_json::to_value(biped_core::SimConfig::default()).unwrap();
    let mut checked = 0;
    for p in biped_cli::args::flag_rows() {
        let (flag, key) = (biped_cli::args::flag_of(p).unwrap(), p.key);
        let Some(at) = help.find(&format!("{flag} <")) else { continue };
        let text = &help[at..];
        let text = &text[..text[1..].find("\n      --").map_or(text.len(), |i| i + 1)];
        let Some(d) = text.find("[default ") else { continue };
        let stated = text[d + 9..].split(']').next().unwrap().trim();
        let value = key.split('.').fold(&config, |v, k| &v[k]);
        // An enumeration's default is a name, a set's the names joined by commas.
        if let Some(names) = value
            .as_str()
            .map(String::from)
            .or_else(|| value.as_array().map(|a| a.iter().filter_map(Value::as_str).collect::<Vec<_>>().join(",")))
        {
            assert_eq!(stated, names, "{flag}: help says {stated}, the core's default is {names}");
            checked += 1;
            continue;
        }
        let stated: f64 = stated.parse().unwrap();
        let core = value.as_f64().unwrap_or_else(|| panic!("{key}"));
        assert_eq!(stated, core, "{flag}: help says {stated}, the core's default is {core}");
        checked += 1;
    }
    assert!(checked >= 15, "only {checked} flags state a default");
}

#[test]
fn trial_lists_every_steps_reward_and_the_end() {
    let v = json(&["trial", "--json", "--step-down", "0.036"]);
    assert_eq!(v["end"], "fell");
    assert_eq!(v["failure"], "flight", "as `walk` reports for PD alone past 12 mm");
    let rec = v["records"].as_array().unwrap();
    assert_eq!(rec.len(), 4, "PD alone falls in the step after the 36 mm landing");
    assert_eq!(num(&rec[0], "reward"), 5.0 - num(&rec[0], "omega_dv"));
    assert_eq!(num(&rec[3], "reward"), -100.0);
    assert!(rec[3]["omega_dv"].is_null(), "the fall has no ω_dv");
    let p = rec.iter().map(|r| num(r, "reward")).sum::<f64>() / 4.0;
    assert!((num(&v, "average_reward") - p).abs() < 1e-12);
    let v = json(&["trial", "--json", "--step-down", "0.012"]);
    assert_eq!(v["end"], "converged");
    assert_eq!(v["records"].as_array().unwrap().len(), 20);
    let dir = tmpdir("trial");
    let bad = dir.join("q.json");
    fs::write(
        &bad,
        r#"{"format":"biped-rl/q-table","version":1,"n_states":3,"n_actions":2,"values":[[0,0],[0,0],[0,0]]}"#,
    )
    .unwrap();
    let o = biped(&["trial", "--policy", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--policy"), "{}", stderr(&o));
    let o = biped(&["trial", "--step-down", "0.7"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--step-down"), "{}", stderr(&o));
}

/// `biped learning-study --agent-kind linear` trains the linear agent on every variant (its
/// name says so) with the features and tiling of the table-driven flags; bad names are refused
/// with the valid ones.
#[test]
fn learning_study_takes_the_agent_kind_and_the_features() {
    let only = "c/walk-on-chained-coarse/chained-from-1";
    let mut args = vec!["learning-study", "--json", "--only", only, "--experiments", "1", "--trials", "4"];
    args.extend(["--agent-kind", "linear", "--features", "omega_dv,inter_leg_angle", "--tilings", "4"]);
    let v = json(&args);
    let variants = v["variants"].as_array().unwrap();
    assert_eq!(variants.len(), 1);
    assert_eq!(variants[0]["name"].as_str(), Some(format!("{only}/linear").as_str()));
    assert_eq!(variants[0]["experiments"].as_u64(), Some(1));
    let o = biped(&["learning-study", "--only", only, "--agent-kind", "tree"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("expected `table` or `linear`"), "{}", stderr(&o));
    let o = biped(&["learning-study", "--only", only, "--agent-kind", "linear", "--tilings", "3"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("tilings") && stderr(&o).contains("power of two"), "{}", stderr(&o));
}
