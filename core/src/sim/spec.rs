//! One table of the scalar parameters that the adapters expose (CLI flags, FMU variables, the
//! wasm package's types): each one's flat name, its key in [`SimConfig`]'s serde form, its SI
//! unit, the range [`SimConfig::validate`] accepts, and a line of documentation. Defaults are not
//! restated here: they are [`SimConfig::default`]'s, read through [`value`].
//!
//! A test below holds the table to the validation: every bound is where `validate` starts to
//! refuse, so the table cannot drift from the rules the core enforces.

use crate::sim::simulation::SimConfig;
use serde_json::Value;

/// One end of a parameter's range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    /// The value itself is allowed.
    Inclusive(f64),
    /// Only values strictly beyond it are allowed.
    Exclusive(f64),
}

impl Bound {
    /// The bound's value.
    pub fn value(self) -> f64 {
        match self {
            Self::Inclusive(x) | Self::Exclusive(x) => x,
        }
    }
}

/// A scalar parameter as every adapter presents it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamSpec {
    /// Flat name, the last segment of `key` (CLI flag `--name` with `-` for `_`, FMU variable name).
    pub name: &'static str,
    /// Dotted key in the serde form of [`SimConfig`] (params files, the wasm configuration).
    pub key: &'static str,
    /// SI unit, Unicode (e.g. `N·m/rad`); empty when dimensionless.
    pub unit: &'static str,
    /// Lower end of the accepted range, if any.
    pub min: Option<Bound>,
    /// Upper end of the accepted range, if any.
    pub max: Option<Bound>,
    /// What the parameter is, in one line (no unit, no default: adapters add those).
    pub doc: &'static str,
}

impl ParamSpec {
    /// The unit in ASCII, as FMI's unit definitions spell it (`N.m/rad`, `kg.m2`, `m/s2`).
    pub fn unit_ascii(&self) -> String {
        self.unit.replace('·', ".").replace('²', "2")
    }

    /// Whether `x` lies in the range (relations to other parameters aside).
    pub fn admits(&self, x: f64) -> bool {
        let above = match self.min {
            None => true,
            Some(Bound::Inclusive(lo)) => x >= lo,
            Some(Excl(lo)) => x > lo,
        };
        let below = match self.max {
            None => true,
            Some(Bound::Inclusive(hi)) => x <= hi,
            Some(Excl(hi)) => x < hi,
        };
        x.is_finite() && above && below
    }
}

use Bound::{Exclusive as Excl, Inclusive as Incl};

/// A table row; the flat name is the key's last segment, so the two cannot disagree.
const fn spec(
    key: &'static str,
    unit: &'static str,
    min: Option<Bound>,
    max: Option<Bound>,
    doc: &'static str,
) -> ParamSpec {
    ParamSpec { name: last_segment(key), key, unit, min, max, doc }
}

/// The part of a dotted key after its last `.` (`pd.kp` → `kp`), at compile time.
const fn last_segment(key: &'static str) -> &'static str {
    let bytes = key.as_bytes();
    let mut start = bytes.len();
    while start > 0 && bytes[start - 1] != b'.' {
        start -= 1;
    }
    match core::str::from_utf8(bytes.split_at(start).1) {
        Ok(name) => name,
        // Unreachable: the split is just after an ASCII `.` (or at the start).
        Err(_) => panic!("a key's last segment is not UTF-8"),
    }
}

/// The table, grouped as the configuration is (walker, PD, learning, integrator options).
pub const PARAMETERS: &[ParamSpec] = &[
    spec("walker.leg_length", "m", Some(Excl(0.0)), None, "Leg length from hip to sole L"),
    spec("walker.foot_radius", "m", Some(Incl(0.0)), None, "Radius of the circular foot R (< leg_length)"),
    spec("walker.leg_mass", "kg", Some(Excl(0.0)), None, "Mass of one leg m"),
    spec("walker.leg_inertia", "kg·m²", Some(Incl(0.0)), None, "Inertia of one leg about its centre of mass I"),
    spec(
        "walker.leg_com",
        "m",
        Some(Incl(0.0)),
        None,
        "Distance c from the hip to a leg's centre of mass (≤ leg_length)",
    ),
    spec("walker.hip_mass", "kg", Some(Incl(0.0)), None, "Point mass M_h at the hip"),
    spec("walker.slope", "rad", Some(Excl(-0.5)), Some(Excl(0.5)), "Floor slope γ, positive downhill"),
    spec("walker.gravity", "m/s²", Some(Excl(0.0)), None, "Gravitational acceleration g"),
    spec("pd.kp", "N·m/rad", Some(Incl(0.0)), None, "Proportional gain kp of the PD hip controller"),
    spec("pd.kd", "N·m·s/rad", Some(Incl(0.0)), None, "Derivative gain kd of the PD hip controller"),
    spec("pd.phi_d", "rad", Some(Incl(-3.0)), Some(Incl(3.0)), "Desired hip angle φ_d (swing leg ahead)"),
    spec(
        "learning.pulse_duration",
        "s",
        None,
        Some(Incl(10.0)),
        "Duration of the learning controller's set-point pulse (≤ 0: until the next heel strike)",
    ),
    spec("learning.trigger", "rad/s", None, None, "The agent acts only when ω_dv exceeds this"),
    spec(
        "learning.converge_threshold",
        "rad/s",
        Some(Excl(0.0)),
        None,
        "A trial converges after consecutive steps with |ω_dv| below this",
    ),
    spec("learning.sarsa.alpha", "", Some(Excl(0.0)), Some(Incl(1.0)), "Sarsa(λ) learning rate α"),
    spec("learning.sarsa.gamma", "", Some(Incl(0.0)), Some(Incl(1.0)), "Sarsa(λ) discount factor γ per step"),
    spec("learning.sarsa.lambda", "", Some(Incl(0.0)), Some(Incl(1.0)), "Eligibility trace decay λ"),
    spec("learning.sarsa.epsilon", "", Some(Incl(0.0)), Some(Incl(1.0)), "Exploration probability ε (Max-Boltzmann)"),
    spec("learning.sarsa.temperature", "", Some(Excl(0.0)), None, "Boltzmann temperature T, in reward units"),
    spec("options.phi_min", "rad", Some(Incl(0.0)), Some(Excl(1.5)), "A heel strike needs the hip angle above this"),
    spec(
        "options.fall_angle",
        "rad",
        Some(Excl(0.0)),
        Some(Excl(1.5)),
        "Stance angle beyond which the walker has fallen forward",
    ),
    spec("options.step_time_limit", "s", Some(Excl(0.0)), None, "A step lasting longer than this has failed"),
    spec("options.rtol", "", Some(Incl(1e-14)), Some(Incl(1e-2)), "Relative tolerance of the DOP853 integrator"),
    spec("options.atol", "", Some(Excl(0.0)), Some(Incl(1e-2)), "Absolute tolerance of the integrator (rad and rad/s)"),
    spec("options.max_step", "s", Some(Incl(1e-6)), Some(Incl(1.0)), "Largest integrator step"),
];

/// A parameter value as a person writes it in a help text: 3, 0.3, 1e-9.
pub fn display(x: f64) -> String {
    if x != 0.0 && x.abs() < 1e-3 {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

impl ParamSpec {
    /// The accepted range in words: `> 0`, `≥ 0`, `(−0.5, 0.5)`, `[0, 1]`, `≤ 10`, `any`.
    pub fn range_text(&self) -> String {
        let num = |x: f64| if x < 0.0 { format!("−{}", display(-x)) } else { display(x) };
        match (self.min, self.max) {
            (None, None) => "any".into(),
            (Some(Bound::Inclusive(lo)), None) => format!("≥ {}", num(lo)),
            (Some(Bound::Exclusive(lo)), None) => format!("> {}", num(lo)),
            (None, Some(Bound::Inclusive(hi))) => format!("≤ {}", num(hi)),
            (None, Some(Bound::Exclusive(hi))) => format!("< {}", num(hi)),
            (Some(lo), Some(hi)) => {
                let open = if matches!(lo, Bound::Inclusive(_)) { '[' } else { '(' };
                let close = if matches!(hi, Bound::Inclusive(_)) { ']' } else { ')' };
                format!("{open}{}, {}{close}", num(lo.value()), num(hi.value()))
            }
        }
    }
}

/// The table as Markdown, with the defaults of `config` (the README's parameter table).
pub fn markdown_table(config: &SimConfig) -> String {
    let mut out =
        String::from("| parameter | params-file key | unit | range | default | what |\n|---|---|---|---|---|---|\n");
    for p in PARAMETERS {
        let default = value(config, p.key).map_or_else(String::new, display);
        let unit = if p.unit.is_empty() { "–" } else { p.unit };
        let doc = p.doc.replace('|', "\\|");
        out.push_str(&format!("| `{}` | `{}` | {unit} | {} | {default} | {doc} |\n", p.name, p.key, p.range_text()));
    }
    out
}

/// The entry whose serde key is `key`.
pub fn find_key(key: &str) -> Option<&'static ParamSpec> {
    PARAMETERS.iter().find(|p| p.key == key)
}

/// The entry named `name`.
pub fn find(name: &str) -> Option<&'static ParamSpec> {
    PARAMETERS.iter().find(|p| p.name == name)
}

/// The value of the parameter with dotted `key` in `config` (e.g. the default, for help texts).
pub fn value(config: &SimConfig, key: &str) -> Option<f64> {
    let tree = serde_json::to_value(config).ok()?;
    key.split('.').try_fold(&tree, |v, k| v.get(k)).and_then(Value::as_f64)
}

/// `config` with the parameter of dotted `key` set to `x` (not validated); None for an unknown key.
pub fn with_value(config: &SimConfig, key: &str, x: f64) -> Option<SimConfig> {
    let mut tree = serde_json::to_value(config).ok()?;
    let slot = key.split('.').try_fold(&mut tree, |v, k| v.get_mut(k))?;
    *slot = serde_json::Number::from_f64(x).map(Value::Number)?;
    serde_json::from_value(tree).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_keys_are_unique_and_every_key_is_a_number_of_the_configuration() {
        let d = SimConfig::default();
        for (i, p) in PARAMETERS.iter().enumerate() {
            assert!(PARAMETERS[..i].iter().all(|q| q.name != p.name && q.key != p.key), "{} twice", p.name);
            assert!(p.key.ends_with(p.name), "{}: the flat name is the key's last part", p.name);
            let v = value(&d, p.key).unwrap_or_else(|| panic!("{}: no number at {}", p.name, p.key));
            assert!(p.admits(v), "{}: the default {v} is outside its own range", p.name);
        }
    }

    /// Each bound is where validation starts to refuse: at an inclusive bound (or just inside an
    /// exclusive one) the configuration validates; just beyond it, validation names the parameter.
    #[test]
    fn every_bound_is_where_validation_starts_to_refuse() {
        let d = SimConfig::default();
        let nudge = |x: f64, up: bool| {
            let step = (x.abs() * 1e-9).max(1e-300);
            if up {
                x + step
            } else {
                x - step
            }
        };
        for p in PARAMETERS {
            for (bound, outward_up) in [(p.min, false), (p.max, true)] {
                let Some(b) = bound else { continue };
                let inside = match b {
                    Bound::Inclusive(x) => x,
                    Bound::Exclusive(x) => nudge(x, !outward_up),
                };
                let outside = match b {
                    Bound::Inclusive(x) => nudge(x, outward_up),
                    Bound::Exclusive(x) => x,
                };
                // The foot and the centre of mass must lie on the leg: to reach leg_length's own
                // bound, put both at the hip.
                let base = if p.name == "leg_length" {
                    SimConfig {
                        walker: crate::WalkerParams { foot_radius: 0.0, leg_com: 0.0, ..d.walker },
                        ..d.clone()
                    }
                } else {
                    d.clone()
                };
                let ok = with_value(&base, p.key, inside).unwrap();
                assert!(ok.validate().is_ok(), "{} = {inside} should be accepted: {:?}", p.name, ok.validate());
                let bad = with_value(&d, p.key, outside).unwrap();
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
        for p in PARAMETERS {
            let v = value(&d, p.key).unwrap();
            for (bound, far) in [(p.min, v - 1e3), (p.max, v + 1e3)] {
                if bound.is_some() || (far > v && ["foot_radius", "leg_com"].contains(&p.name)) {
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
        assert_eq!(md.lines().count(), 2 + PARAMETERS.len());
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
