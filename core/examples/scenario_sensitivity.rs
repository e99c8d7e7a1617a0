//! How sensitive is the test-scenario promise to the learning settings of the shipped variant?
//!
//! Trains the Fig. 9 protocol (20 experiments × 150 trials) of `study::shipped_variant()` for each
//! seed, with `key=value` overrides, and counts the greedy policies that walk the test scenario,
//! that overcome every step-down of 1–40 mm with a return to the cycle, and both. `--hand-rules`
//! instead tries the monotone feedback rules φ_act = clip(k (ω_dv − offset), 0, 2) on the same
//! walker, to show whether a policy over ω_dv alone can walk the scenario at all.
//!
//!     cargo run --release -p biped-core --example scenario_sensitivity -- gap_max=3 seeds=1,7,13
//!
//! `--detail` prints, for each policy that breaks a promise, where it breaks it.
//!
//! Keys: trials (150: the paper's; exploration stops at the same fraction), semantics (a study semantics name), seeds, alpha, gamma, lambda, epsilon, temperature,
//! drops_per_trial, gap_min, gap_max (s), duration_bins, duration_min, duration_step (s),
//! state_step, state_max (rad/s), n_actions, action_step (rad), trigger (rad/s), pulse_duration (s),
//! converge_steps,
//! max_mm (training heights 1..=max_mm), min_height (m).
use biped_core::sim::presets::Preset;
use biped_core::sim::presets::Semantics;
use biped_core::sim::simulation::SimConfig;
use biped_core::study::experiments::{
    check_policy, feedback_rule_policy_from, millimetre_heights, run_scenario, Scenario,
};
use biped_core::study::{self, Protocol, StudyVariant};

fn main() {
    if let Err(e) = run() {
        eprintln!("scenario_sensitivity: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut v = study::shipped_variant();
    let mut seeds = vec![1u64, 7, 13];
    let mut trials = 150;
    let detail = args.iter().any(|a| a == "--detail");
    for a in args.iter().filter(|a| !a.starts_with("--")) {
        let (key, text) = a.split_once('=').ok_or_else(|| format!("`{a}`: expected key=value"))?;
        if key == "semantics" {
            let s =
                Semantics::ALL.into_iter().find(|s| s.name() == text).ok_or(format!("unknown semantics `{text}`"))?;
            let keep = v.config.clone();
            v = study::variant(&SimConfig::default(), Preset::C, s, Protocol::ChainedLongFrom1);
            v.config.trial = keep.trial;
            continue;
        }
        if key == "seeds" {
            seeds = text
                .split(',')
                .map(|s| s.parse().map_err(|_| format!("seeds: `{s}` is not an integer")))
                .collect::<Result<_, _>>()?;
            continue;
        }
        let x: f64 = text.parse().map_err(|_| format!("{key}: `{text}` is not a number"))?;
        if key == "trials" {
            trials = x as u32;
            continue;
        }
        set(&mut v, key, x)?;
    }
    v.config.validate().map_err(|e| e.to_string())?;
    if args.iter().any(|a| a == "--hand-rules") {
        return hand_rules(&v);
    }
    let (mut scenario, mut heights, mut both, mut n) = (0, 0, 0, 0);
    for &seed in &seeds {
        let curve = study::experiment(&v, 20, trials, seed).run().map_err(|e| e.to_string())?;
        let mut line = String::new();
        for r in &curve.runs {
            let (h, s) = study::keeps_promises(&v.config, &r.q).map_err(|e| e.to_string())?;
            if detail && !(h && s) {
                print_detail(&v.config, &r.q)?;
            }
            (heights, scenario, both, n) =
                (heights + u32::from(h), scenario + u32::from(s), both + u32::from(h && s), n + 1);
            line.push(match (h, s) {
                (true, true) => 'B',
                (false, true) => 's',
                (true, false) => 'h',
                _ => '.',
            });
        }
        println!("  seed {seed:3}: {line}  (B both, s scenario only, h heights only)");
    }
    println!("{}: scenario {scenario}/{n}, 1–40 mm {heights}/{n}, both {both}/{n}", args.join(" "));
    Ok(())
}

fn set(v: &mut StudyVariant, key: &str, x: f64) -> Result<(), String> {
    let (l, t) = (&mut v.config.learning, &mut v.config.trial);
    match key {
        "alpha" => l.sarsa.alpha = x,
        "gamma" => l.sarsa.gamma = x,
        "lambda" => l.sarsa.lambda = x,
        "epsilon" => l.sarsa.epsilon = x,
        "temperature" => l.sarsa.temperature = x,
        "drops_per_trial" => t.drops_per_trial = x as u32,
        "gap_min" => t.drop_gap_min = x,
        "gap_max" => t.drop_gap_max = x,
        "duration_bins" => l.duration_bins = x as u32,
        "duration_min" => l.duration_min = x,
        "duration_step" => l.duration_step = x,
        "state_step" => l.state_step = x,
        "state_max" => l.state_max = x,
        "n_actions" => l.n_actions = x as u32,
        "action_step" => l.action_step = x,
        "trigger" => l.trigger = x,
        "pulse_duration" => l.pulse_duration = x,
        "converge_steps" => l.converge_steps = x as u32,
        "max_mm" => v.heights = (1..=x as u32).map(|mm| f64::from(mm) * 1e-3).collect(),
        "min_height" => v.heights.retain(|h| *h >= x - 1e-12),
        _ => return Err(format!("unknown key `{key}`")),
    }
    Ok(())
}

/// Where a policy breaks a promise: the scenario's drops met, and each height of 1–40 mm it does
/// not overcome (fell, or walked on without returning to the cycle) with its largest pulse.
fn print_detail(config: &SimConfig, q: &biped_core::control::sarsa::QTable) -> Result<(), String> {
    let sc = run_scenario(config, Some(q), &Scenario::default()).map_err(|e| e.to_string())?;
    let hc = check_policy(config, Some(q), &millimetre_heights(40)).map_err(|e| e.to_string())?;
    let missed: Vec<String> = (0..hc.heights.len())
        .filter(|&i| !hc.survived[i])
        .map(|i| {
            let how = if hc.walked_on[i] { "no return" } else { "fell" };
            format!("{:.0} mm {how} (pulse {:.1})", hc.heights[i] * 1e3, hc.largest_pulse[i])
        })
        .collect();
    println!("    scenario: {} of 15 drops met; missed heights: {}", sc.drops_met, missed.join(", "));
    Ok(())
}

fn hand_rules(v: &StudyVariant) -> Result<(), String> {
    for k in [0.8, 1.0, 1.2, 1.5, 2.0, 2.5] {
        for offset in [0.0, 0.1, 0.2] {
            let q = feedback_rule_policy_from(&v.config, k, offset);
            let sc = run_scenario(&v.config, Some(&q), &Scenario::default()).map_err(|e| e.to_string())?;
            let hc = check_policy(&v.config, Some(&q), &millimetre_heights(40)).map_err(|e| e.to_string())?;
            println!(
                "k {k:.1}, offset {offset:.1} rad/s: scenario {} ({} of 15 drops met), 1–40 mm back on the cycle {}/40, no fall {}/40",
                if sc.passed() { "walked" } else { "fell" },
                sc.drops_met,
                hc.survived.iter().filter(|s| **s).count(),
                hc.walked_on.iter().filter(|s| **s).count()
            );
        }
    }
    Ok(())
}
