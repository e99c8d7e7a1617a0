//! One table of every settable value the adapters expose (CLI flags and help, FMU variables,
//! the wasm package's types, the docs' parameter table): its declarations are
//! [`crate::util::spec`]'s (in the lowest layer, so that every `validate()` checks by them),
//! re-exported here with the readers of a configuration — a parameter's value and default in
//! [`SimConfig`], a configuration with one value changed, the Markdown table.
//!
//! Tests below hold the table to the validation: every bound is where `validate` starts to
//! refuse, so the table cannot drift from the rules the core enforces.

pub use crate::util::spec::*;

use crate::sim::simulation::SimConfig;
use serde_json::Value;

/// The table as Markdown, with the defaults of `config` (the docs' parameter table): every
/// value that has a key in the configuration.
pub fn markdown_table(config: &SimConfig) -> String {
    let mut out =
        String::from("| parameter | params-file key | unit | range | default | what |\n|---|---|---|---|---|---|\n");
    for p in PARAMETERS.iter().filter(|p| !p.key.is_empty()) {
        let default = default_text(config, p);
        let unit = if p.unit.is_empty() { "–" } else { p.unit };
        let doc = p.doc.replace('|', "\\|");
        let range = match p.kind {
            Kind::Flag => "true / false".into(),
            Kind::Enumeration => "one of the enum's names".into(),
            Kind::EnumerationSet => "a list of the enum's names".into(),
            _ => p.range_text(),
        };
        out.push_str(&format!("| `{}` | `{}` | {unit} | {range} | {default} | {doc} |\n", p.name, p.key));
    }
    out
}

/// The default of `p` in `config` as the help texts write it (`3`, `1e-9`, `true`, `pd`); empty
/// for a list entry.
pub fn default_text(config: &SimConfig, p: &ParamSpec) -> String {
    match p.kind {
        Kind::Input => p.input_start().map_or_else(String::new, display),
        _ => match lookup(config, p.key) {
            Some(Value::Number(n)) => n.as_f64().map_or_else(String::new, display),
            Some(Value::Bool(b)) => b.to_string(),
            Some(Value::String(s)) => s,
            Some(Value::Array(items)) => items.iter().filter_map(Value::as_str).collect::<Vec<_>>().join(","),
            _ => String::new(),
        },
    }
}

/// The range and default of `p` as the help texts append them: `, range ≥ 0 [default 3]`
/// (no range when any value is accepted, no default for a list entry).
pub fn help_note(config: &SimConfig, p: &ParamSpec) -> String {
    let range = if p.min.is_some() || p.max.is_some() { format!(", range {}", p.range_text()) } else { String::new() };
    let default = default_text(config, p);
    let default = if default.is_empty() { String::new() } else { format!(" [default {default}]") };
    format!("{range}{default}")
}

fn lookup(config: &SimConfig, key: &str) -> Option<Value> {
    let tree = serde_json::to_value(config).ok()?;
    key.split('.').try_fold(&tree, |v, k| v.get(k)).cloned()
}

/// The value of the numeric parameter with dotted `key` in `config` (e.g. the default, for help texts).
pub fn value(config: &SimConfig, key: &str) -> Option<f64> {
    lookup(config, key)?.as_f64()
}

/// `config` with the numeric parameter of dotted `key` set to `x` (not validated; a whole
/// number for an integer parameter); None for an unknown key or a value its field cannot hold.
pub fn with_value(config: &SimConfig, key: &str, x: f64) -> Option<SimConfig> {
    let mut tree = serde_json::to_value(config).ok()?;
    let slot = key.split('.').try_fold(&mut tree, |v, k| v.get_mut(k))?;
    let integer = find_key(key).is_some_and(|p| p.kind == Kind::Integer);
    *slot = if integer && x.fract() == 0.0 && (0.0..=u32::MAX as f64).contains(&x) {
        Value::from(x as u64)
    } else {
        serde_json::Number::from_f64(x).map(Value::Number)?
    };
    serde_json::from_value(tree).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The numeric rows with a plain key (not a list entry, not an input): those a
    /// configuration holds one number for.
    fn numeric() -> impl Iterator<Item = &'static ParamSpec> {
        PARAMETERS
            .iter()
            .filter(|p| matches!(p.kind, Kind::Real | Kind::Integer) && !p.key.is_empty() && !p.key.contains('['))
            .filter(|p| p.name != "trial_drops")
    }

    #[test]
    fn names_keys_and_fmu_names_are_unique_and_every_key_is_in_the_configuration() {
        let d = SimConfig::default();
        for (i, p) in PARAMETERS.iter().enumerate() {
            let earlier = &PARAMETERS[..i];
            assert!(earlier.iter().all(|q| q.name != p.name), "{} twice", p.name);
            assert!(p.key.is_empty() || earlier.iter().all(|q| q.key != p.key), "{} twice", p.key);
            assert!(p.fmu.is_empty() || earlier.iter().all(|q| q.fmu != p.fmu), "{} twice", p.fmu);
            assert_eq!(p.key.is_empty(), p.kind == Kind::Input, "{}: only an input has no key", p.name);
            assert!(!p.cli_flag || !p.key.is_empty(), "{}: a flag sets a key", p.name);
        }
        for p in numeric() {
            assert!(p.key.ends_with(p.name), "{}: the flat name is the key's last part", p.name);
            let v = value(&d, p.key).unwrap_or_else(|| panic!("{}: no number at {}", p.name, p.key));
            assert!(p.admits(v), "{}: the default {v} is outside its own range", p.name);
        }
        for p in PARAMETERS.iter().filter(|p| p.kind == Kind::Flag) {
            assert!(matches!(lookup(&d, p.key), Some(Value::Bool(_))), "{}: no flag at {}", p.name, p.key);
        }
        for p in PARAMETERS.iter().filter(|p| p.kind == Kind::Enumeration) {
            assert!(matches!(lookup(&d, p.key), Some(Value::String(_))), "{}: no enumeration at {}", p.name, p.key);
        }
        for p in PARAMETERS.iter().filter(|p| p.kind == Kind::EnumerationSet) {
            assert!(matches!(lookup(&d, p.key), Some(Value::Array(_))), "{}: no list at {}", p.name, p.key);
        }
    }

    /// The named rows are the rows of their names (the constants index the table).
    #[test]
    fn the_named_rows_are_the_rows_they_name() {
        let named = [
            (LEG_LENGTH, "leg_length"),
            (FOOT_RADIUS, "foot_radius"),
            (LEG_MASS, "leg_mass"),
            (LEG_INERTIA, "leg_inertia"),
            (LEG_COM, "leg_com"),
            (HIP_MASS, "hip_mass"),
            (SLOPE, "slope"),
            (GRAVITY, "gravity"),
            (KP, "kp"),
            (KD, "kd"),
            (PHI_D, "phi_d"),
            (PASSIVE, "passive"),
            (PULSE_DURATION, "pulse_duration"),
            (TRIGGER, "trigger"),
            (CONVERGE_THRESHOLD, "converge_threshold"),
            (CONVERGE_STEPS, "converge_steps"),
            (ALPHA, "alpha"),
            (GAMMA, "gamma"),
            (LAMBDA, "lambda"),
            (EPSILON, "epsilon"),
            (TEMPERATURE, "temperature"),
            (STATE_MIN, "state_min"),
            (STATE_MAX, "state_max"),
            (STATE_STEP, "state_step"),
            (N_ACTIONS, "n_actions"),
            (ACTION_STEP, "action_step"),
            (REWARD_CONSTANT, "reward_constant"),
            (FAILURE_REWARD, "failure_reward"),
            (DURATION_BINS, "duration_bins"),
            (DURATION_MIN, "duration_min"),
            (DURATION_STEP, "duration_step"),
            (AGENT_KIND, "agent_kind"),
            (TRACES, "traces"),
            (FEATURES, "features"),
            (TILINGS, "tilings"),
            (HASH_SIZE, "hash_size"),
            (WIDTH_OMEGA_DV, "width_omega_dv"),
            (WIDTH_STEP_DURATION, "width_step_duration"),
            (WIDTH_STANCE_ANGLE, "width_stance_angle"),
            (WIDTH_INTER_LEG_ANGLE, "width_inter_leg_angle"),
            (WIDTH_HIP_RATE, "width_hip_rate"),
            (PHI_MIN, "phi_min"),
            (FALL_ANGLE, "fall_angle"),
            (STEP_TIME_LIMIT, "step_time_limit"),
            (SCUFF_IS_FAILURE, "scuff_is_failure"),
            (RTOL, "rtol"),
            (ATOL, "atol"),
            (MAX_STEP, "max_step"),
            (STEPS_BEFORE_DROP, "steps_before_drop"),
            (MAX_STEPS, "max_steps"),
            (EXPLORE_TRIALS, "explore_trials"),
            (DROPS_PER_TRIAL, "drops_per_trial"),
            (DROP_GAP_MIN, "drop_gap_min"),
            (DROP_GAP_MAX, "drop_gap_max"),
            (TRIAL_DROPS, "trial_drops"),
            (STEP_DOWN_POSITION, "step_down.position"),
            (STEP_DOWN_HEIGHT, "step_down.height"),
            (RESTART_AFTER_FALL, "restart_after_fall"),
            (END_TRIALS, "end_trials"),
            (CONTROLLER_MODE, "controller_mode"),
            (TIE_BREAK, "tie_break"),
            (EXTERNAL_OFFSET, "external_offset"),
            (SCHEDULED_STEP_DOWN, "step_down_height"),
            (STEP_ACTION, "step_action"),
            (PULSE_AMPLITUDE, "pulse.amplitude"),
            (SCHEDULED_FLOOR_STEP, "floor_step"),
            (CONTACT_RULE, "contact_rule"),
            (SYMMETRIC_TRIGGER, "symmetric_trigger"),
            (SIGNED_DROPS, "signed_drops"),
            (INITIAL_NO_PULSE, "initial_no_pulse"),
            (INITIAL_PULSE, "initial_pulse"),
            (ACTUATOR, "actuator"),
            (PUSH_OFF_STEP, "push_off_step"),
            (PUSH_OFF, "push_off"),
        ];
        assert_eq!(named.len(), PARAMETERS.len(), "a row without a name");
        for (row, name) in named {
            assert_eq!(row.name, name);
        }
    }

    /// The bounds shared by several rows are one declaration: the set-point angles and the
    /// step-down heights agree everywhere they are used.
    #[test]
    fn shared_ranges_are_shared() {
        for p in [PHI_D, EXTERNAL_OFFSET, STEP_ACTION, PULSE_AMPLITUDE] {
            assert_eq!((p.min, p.max), SET_POINT_RANGE, "{}", p.name);
        }
        for p in [TRIAL_DROPS, STEP_DOWN_HEIGHT, SCHEDULED_STEP_DOWN] {
            assert_eq!((p.min, p.max), STEP_DOWN_RANGE, "{}", p.name);
        }
        assert_eq!(fmu_name_of("max_steps"), "trial_max_steps");
        assert_eq!(fmu_name_of("external_offset"), "set_point_offset");
        assert_eq!(fmu_name_of("no_such"), "no_such");
        assert_eq!(find_fmu("step_down_<k>_height"), Some(STEP_DOWN_HEIGHT));
    }

    /// The list entries and inputs are checked by the table too: just beyond the range, the
    /// terrain, the trial drops and the walker's setters refuse, naming the parameter.
    #[test]
    fn list_entries_are_checked_by_their_rows() {
        let d = SimConfig::default();
        let beyond = STEP_DOWN_RANGE.1.unwrap().value() + 1e-9;
        let c = SimConfig { trial_drops: vec![beyond], ..d.clone() };
        assert_eq!(c.validate().unwrap_err().name, "trial_drops");
        let edge = crate::physics::terrain::StepDown { position: 1.0, height: beyond };
        let c = SimConfig { terrain: vec![edge], ..d.clone() };
        assert_eq!(c.validate().unwrap_err().name, "step_down.height");
        let e = PHI_D.check(SET_POINT_RANGE.1.unwrap().value() * 1.01).unwrap_err();
        assert!(e.to_string().contains("phi_d") && e.to_string().contains(&PHI_D.range_text()), "{e}");
    }

    /// Each bound is where validation starts to refuse: at an inclusive bound (or just inside an
    /// exclusive one) the configuration validates; just beyond it, validation names the parameter.
    #[test]
    fn every_bound_is_where_validation_starts_to_refuse() {
        let d = SimConfig::default();
        let nudge = |p: &ParamSpec, x: f64, up: bool| {
            let step = if p.kind == Kind::Integer { 1.0 } else { (x.abs() * 1e-9).max(1e-300) };
            if up {
                x + step
            } else {
                x - step
            }
        };
        for p in numeric() {
            for (bound, outward_up) in [(p.min, false), (p.max, true)] {
                let Some(b) = bound else { continue };
                let inside = match b {
                    Bound::Inclusive(x) => x,
                    Bound::Exclusive(x) => nudge(p, x, !outward_up),
                };
                let outside = match b {
                    Bound::Inclusive(x) => nudge(p, x, outward_up),
                    Bound::Exclusive(x) => x,
                };
                // The foot and the centre of mass must lie on the leg: to reach leg_length's own
                // bound, put both at the hip. The drop gaps are ordered: to reach the shortest
                // gap's upper bound, make the longest as long as allowed (and the shortest 0 for the
                // longest's lower bound); the actions must stay
                // set-point pulses: to reach n_actions' bound, make them all 0.
                let base = match p.name {
                    "leg_length" => SimConfig {
                        walker: crate::WalkerParams { foot_radius: 0.0, leg_com: 0.0, ..d.walker },
                        ..d.clone()
                    },
                    "drop_gap_min" => with_value(&d, "trial.drop_gap_max", DROP_GAP_MAX.max.unwrap().value()).unwrap(),
                    "drop_gap_max" => with_value(&d, "trial.drop_gap_min", 0.0).unwrap(),
                    "n_actions" => with_value(&d, "learning.action_step", 0.0).unwrap(),
                    // The grid must have 1 to 10000 intervals: a grid two of the smallest wide.
                    "state_step" => {
                        let narrow = with_value(&d, "learning.state_min", 0.0).unwrap();
                        with_value(&narrow, "learning.state_max", 2e-300).unwrap()
                    }
                    _ => d.clone(),
                };
                let ok = with_value(&base, p.key, inside).unwrap();
                assert!(ok.validate().is_ok(), "{} = {inside} should be accepted: {:?}", p.name, ok.validate());
                let Some(bad) = with_value(&d, p.key, outside) else {
                    // A count's field holds no negative number: nothing to refuse below 0.
                    assert!(p.kind == Kind::Integer && outside < 0.0, "{} = {outside}", p.name);
                    continue;
                };
                let e = bad.validate().expect_err(&format!("{} = {outside} should be refused", p.name));
                assert!(e.to_string().contains(p.name), "{} = {outside}: the error names it: {e}", p.name);
            }
        }
    }

    /// Where the table gives no bound, validation sets none either (far beyond the default is
    /// accepted), except for the two lengths bounded by the leg's length.
    #[test]
    fn an_open_end_is_open_in_validation_too() {
        let d = SimConfig::default();
        for p in numeric() {
            let v = value(&d, p.key).unwrap();
            for (bound, far) in [(p.min, v - 1e3), (p.max, v + 1e3)] {
                // Relations to other parameters bound these (the grid's intervals, the largest
                // action, the gaps' order, a count's sign).
                let related = ["state_min", "state_max", "state_step", "action_step", "drop_gap_max", "explore_trials"]
                    .contains(&p.name)
                    || (far > v && ["foot_radius", "leg_com"].contains(&p.name));
                if bound.is_some() || related {
                    continue;
                }
                let c = with_value(&d, p.key, far).unwrap();
                assert!(c.validate().is_ok(), "{} = {far}: the table has no bound there: {:?}", p.name, c.validate());
            }
        }
    }

    #[test]
    fn ranges_read_as_written_and_the_markdown_has_a_row_per_parameter() {
        let r = |n: &str| find(n).unwrap().range_text();
        assert_eq!(
            (r("slope"), r("kp"), r("leg_length"), r("trigger")),
            ("(−0.5, 0.5)".into(), "≥ 0".into(), "> 0".into(), "any".into())
        );
        assert_eq!(
            (r("alpha"), r("phi_min"), r("pulse_duration")),
            ("(0, 1]".into(), "[0, 1.5)".into(), "≤ 10".into())
        );
        let md = markdown_table(&SimConfig::default());
        assert_eq!(md.lines().count(), 2 + PARAMETERS.iter().filter(|p| !p.key.is_empty()).count());
        assert!(md.lines().skip(2).all(|l| l.matches(" | ").count() == 5), "a cell holds an unescaped |:\n{md}");
        assert!(md.contains("| `kp` | `pd.kp` | N·m/rad | ≥ 0 | 3 |"));
    }

    #[test]
    fn with_value_changes_only_that_parameter() {
        let d = SimConfig::default();
        let c = with_value(&d, "pd.kp", 3.5).unwrap();
        assert_eq!(c.pd.kp, 3.5);
        assert_eq!(SimConfig { pd: d.pd, ..c.clone() }, d);
        assert!(with_value(&d, "pd.no_such", 1.0).is_none());
        assert_eq!(unit_of("kp"), "N.m/rad");
        assert_eq!(unit_of("leg_inertia"), "kg.m2");
    }

    fn unit_of(name: &str) -> String {
        find(name).unwrap().unit_ascii()
    }
}
