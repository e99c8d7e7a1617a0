//! The one table of FMU variables: it generates `modelDescription.xml` and the documentation,
//! and it drives `fmi2Get*`/`fmi2Set*` (value reference → accessor).
//!
//! Parameters live in [`Values`] (a [`SimConfig`] plus the FMU-level extras); their start values
//! are read from `Values::default()`, i.e. from biped-core's defaults, so the model description
//! cannot drift from the core. Outputs are read from the core's [`Observation`].

use biped_core::control::agent::AgentKind;
use biped_core::control::learning::{ChainedEpisode, ConvergedValue, RewardDeviation, Truncation, Untriggered};
use biped_core::control::sarsa::TieBreak;
use biped_core::control::trial::TrialEnd;
use biped_core::physics::params::ContactRule;
use biped_core::physics::terrain::StepDown;
use biped_core::physics::walker::{FailureCause, FailureKind};
use biped_core::sim::simulation::ControllerMode;
use biped_core::sim::spec::{self as table, Bound, Kind, ParamSpec, PARAMETERS};
use biped_core::util::coded::Coded;
use biped_core::{Observation, SimConfig};

/// Number of terrain step-down slots (`step_down_<k>_position` / `step_down_<k>_height`).
pub const STEP_DOWN_SLOTS: usize = 4;

/// Everything the host can set: parameters and inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Values {
    /// Core configuration (its `terrain` and `trial_drops` stay empty; they are built from
    /// `step_downs` and `trial_step_down` when the simulation is created).
    pub config: SimConfig,
    /// Terrain slots: an edge at `position` m where the floor drops by `height` m (0 = unused).
    pub step_downs: [StepDown; STEP_DOWN_SLOTS],
    /// Step-down of every (re)started trial, m (0 = none).
    pub trial_step_down: f64,
    /// A fall ends the simulation: `fmi2DoStep` returns `fmi2Discard` and the FMU asks to terminate.
    pub stop_on_fall: bool,
    /// `fmi2DoStep` returns early, right after the next heel strike or fall (one call per step).
    pub stop_at_heel_strike: bool,
    /// Q-table JSON file (empty: the shipped `resources/policy.json` in mode 1, a zero table in mode 2).
    pub policy_file: String,
    /// Floor profile JSON file (empty: a level floor); its segments, read and checked when it is
    /// set, are `config.floor`.
    pub floor_profile: String,
    /// Input: set-point offset added to φ_d in mode 3, rad.
    pub set_point_offset: f64,
    /// Input: step-down under the next landing foot, m (edge-triggered, see the documentation).
    pub step_down_height: f64,
    /// Input: set-point pulse φ_act of the step that starts at the heel strike where
    /// `fmi2DoStep` stopped (mode 3 with `stop_at_heel_strike`), rad.
    pub step_action: f64,
    /// Input: floor step under the next landing foot, m (> 0 up, < 0 down; edge-triggered).
    pub floor_step: f64,
    /// Input: push-off impulse along the trailing leg at each following heel strike, N·s
    /// (passed to the core when it changes).
    pub push_off: f64,
}

/// The configuration behind the FMU's start values: the recommended variant of the learning
/// study (`biped_core::sim::presets::recommended_config`), whose policy `resources/policy.json` ships.
/// The paper's walker is `resources/paper.json` with `resources/policy_paper.json`.
pub fn default_config() -> SimConfig {
    biped_core::sim::presets::recommended_config()
}

/// The start values that make the FMU start as `config` instead of [`default_config`]: every
/// numeric and Boolean parameter, as a JSON object of name → value (e.g. the paper's walker,
/// `resources/paper_start_values.json`).
pub fn start_values_json(config: &SimConfig) -> String {
    let values = Values { config: config.clone(), ..Values::default() };
    let starts: serde_json::Map<String, serde_json::Value> = VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
        .filter_map(|v| {
            let x = match v.start_in(&values)? {
                Start::Real(x) => serde_json::json!(x),
                Start::Integer(x) => serde_json::json!(x),
                Start::Boolean(x) => serde_json::json!(x),
                Start::String(_) => return None,
            };
            Some((v.name.to_string(), x))
        })
        .collect();
    serde_json::to_string_pretty(&starts).unwrap_or_default() + "\n"
}

impl Default for Values {
    fn default() -> Self {
        Self {
            config: default_config(),
            step_downs: std::array::from_fn(|k| StepDown { position: 1.0 + k as f64, height: 0.0 }),
            trial_step_down: 0.0,
            stop_on_fall: false,
            stop_at_heel_strike: false,
            policy_file: String::new(),
            floor_profile: String::new(),
            set_point_offset: 0.0,
            step_down_height: 0.0,
            step_action: 0.0,
            floor_step: 0.0,
            push_off: 0.0,
        }
    }
}

impl Values {
    /// The core configuration with the terrain and trial drops filled in from the FMU variables.
    pub fn sim_config(&self) -> SimConfig {
        let mut c = self.config.clone();
        c.terrain = self.step_downs.iter().copied().filter(|s| s.height > 0.0).collect();
        c.trial_drops = if self.trial_step_down > 0.0 { vec![self.trial_step_down] } else { Vec::new() };
        c
    }
}

/// FMI base type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    /// `fmi2Real` (f64).
    Real,
    /// `fmi2Integer` (i32).
    Integer,
    /// `fmi2Boolean` (i32, 0 or 1).
    Boolean,
    /// `fmi2String` (UTF-8).
    String,
}

impl VarType {
    /// The XML element name.
    pub fn xml(self) -> &'static str {
        match self {
            Self::Real => "Real",
            Self::Integer => "Integer",
            Self::Boolean => "Boolean",
            Self::String => "String",
        }
    }
}

/// FMI causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Set before initialisation, fixed afterwards.
    Parameter,
    /// Set by the host between communication steps.
    Input,
    /// Computed by the FMU.
    Output,
}

impl Causality {
    /// The XML attribute value.
    pub fn xml(self) -> &'static str {
        match self {
            Self::Parameter => "parameter",
            Self::Input => "input",
            Self::Output => "output",
        }
    }
}

/// FMI variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Fixed after initialisation.
    Fixed,
    /// Changes only at communication points / events.
    Discrete,
    /// Changes continuously in time.
    Continuous,
}

impl Variability {
    /// The XML attribute value.
    pub fn xml(self) -> &'static str {
        match self {
            Self::Fixed => "fixed",
            Self::Discrete => "discrete",
            Self::Continuous => "continuous",
        }
    }
}

/// How a variable is read and written.
#[derive(Clone, Copy)]
pub enum Access {
    /// A settable Real (parameter or input).
    Real(fn(&Values) -> f64, fn(&mut Values, f64)),
    /// A settable Integer parameter.
    Integer(fn(&Values) -> i32, fn(&mut Values, i32)),
    /// A settable Boolean parameter.
    Boolean(fn(&Values) -> bool, fn(&mut Values, bool)),
    /// A settable String parameter.
    String(fn(&Values) -> &str, fn(&mut Values, String)),
    /// A Real output.
    RealOut(fn(&Observation) -> f64),
    /// An Integer output.
    IntegerOut(fn(&Observation) -> i32),
    /// A Boolean output.
    BooleanOut(fn(&Observation) -> bool),
}

impl std::fmt::Debug for Access {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Real(..) => "Real",
            Self::Integer(..) => "Integer",
            Self::Boolean(..) => "Boolean",
            Self::String(..) => "String",
            Self::RealOut(_) => "RealOut",
            Self::IntegerOut(_) => "IntegerOut",
            Self::BooleanOut(_) => "BooleanOut",
        })
    }
}

/// One scalar variable of the FMU.
#[derive(Debug, Clone, Copy)]
pub struct Variable {
    /// Variable name (flat naming convention).
    pub name: &'static str,
    /// Value reference (unique over all types).
    pub vr: u32,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// Where its unit, range and description come from.
    pub meta: Meta,
    /// Accessors.
    pub access: Access,
}

/// A variable's unit, range and description.
#[derive(Debug, Clone, Copy)]
pub enum Meta {
    /// A parameter of the core's table ([`biped_core::sim::spec`]): name, unit, range, description
    /// and default (the start value) are the table's, with what the FMU adds in `note`.
    Spec {
        /// The table's entry.
        spec: &'static ParamSpec,
        /// What the FMU adds to the description (empty: nothing).
        note: &'static str,
    },
    /// An FMI Enumeration variable (read and written as an Integer in FMI 2.0, as an Int64 in
    /// FMI 3.0): its type, whose item values are its range.
    Coded {
        /// The Enumeration type.
        ty: EnumType,
        /// Human-readable description.
        description: &'static str,
    },
    /// A variable only the FMU has.
    Own {
        /// Unit (one of [`UNITS`]), if the quantity has one.
        unit: Option<&'static str>,
        /// Smallest allowed value (Real, Integer).
        min: Option<f64>,
        /// Largest allowed value (Real, Integer).
        max: Option<f64>,
        /// Human-readable description.
        description: &'static str,
    },
}

/// An FMI Enumeration type (FMI 2.0 `SimpleType`, FMI 3.0 `EnumerationType`), generated from a
/// coded enum of the core, so its item names and values are the core's.
#[derive(Debug, Clone, Copy)]
pub struct EnumType {
    /// The type's name (the core enum's), e.g. `ControllerMode`.
    pub name: &'static str,
    /// Its items in value order.
    pub items: fn() -> Vec<EnumItem>,
}

/// One item of an [`EnumType`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EnumItem {
    /// The core's name of the value.
    pub name: &'static str,
    /// Its code.
    pub value: i32,
    /// The core's description of the value.
    pub description: &'static str,
}

/// The Enumeration type of the core's coded enum `T` (code 0 as an item `none` where `T` has it).
pub const fn enum_type<T: Coded>() -> EnumType {
    EnumType { name: T::TYPE_NAME, items: enum_items::<T> }
}

fn enum_items<T: Coded>() -> Vec<EnumItem> {
    let none = T::NONE.map(|name| EnumItem { name, value: 0, description: "none" });
    none.into_iter()
        .chain(T::all().iter().map(|v| EnumItem { name: v.name(), value: v.code(), description: v.description() }))
        .collect()
}

impl EnumType {
    /// The smallest and largest item value.
    pub fn value_range(&self) -> (i32, i32) {
        let values = (self.items)().into_iter().map(|i| i.value);
        (values.clone().min().unwrap_or(0), values.max().unwrap_or(0))
    }
}

/// Every Enumeration type the variables use, in order of first use (the `TypeDefinitions`).
pub fn enum_types() -> Vec<EnumType> {
    let mut out: Vec<EnumType> = Vec::new();
    for t in VARIABLES.iter().filter_map(Variable::enumeration) {
        if !out.iter().any(|o| o.name == t.name) {
            out.push(t);
        }
    }
    out
}

/// The [`Meta`] of a variable only the FMU has.
const fn own(unit: Option<&'static str>, min: Option<f64>, max: Option<f64>, description: &'static str) -> Meta {
    Meta::Own { unit, min, max, description }
}

/// The core table's entry with the dotted `key` (white space in `key` is ignored, so that a
/// stringified field path matches); a compile error when there is none.
const fn spec_of(key: &str) -> &'static ParamSpec {
    let mut i = 0;
    while i < PARAMETERS.len() {
        if same_key(PARAMETERS[i].key.as_bytes(), key.as_bytes()) {
            return &PARAMETERS[i];
        }
        i += 1;
    }
    panic!("no parameter with this key in biped_core::sim::spec::PARAMETERS")
}

/// `a == b` with the spaces of `b` skipped.
const fn same_key(a: &[u8], b: &[u8]) -> bool {
    let (mut i, mut j) = (0, 0);
    loop {
        while j < b.len() && b[j] == b' ' {
            j += 1;
        }
        match (i < a.len(), j < b.len()) {
            (false, false) => return true,
            (true, true) if a[i] == b[j] => {
                i += 1;
                j += 1;
            }
            _ => return false,
        }
    }
}

/// A start value of a variable.
#[derive(Debug, Clone, PartialEq)]
pub enum Start {
    /// Real start value.
    Real(f64),
    /// Integer start value.
    Integer(i32),
    /// Boolean start value.
    Boolean(bool),
    /// String start value.
    String(String),
}

impl Variable {
    /// The FMI base type.
    pub fn var_type(&self) -> VarType {
        match self.access {
            Access::Real(..) | Access::RealOut(_) => VarType::Real,
            Access::Integer(..) | Access::IntegerOut(_) => VarType::Integer,
            Access::Boolean(..) | Access::BooleanOut(_) => VarType::Boolean,
            Access::String(..) => VarType::String,
        }
    }

    /// Start value (from the core defaults), or `None` for outputs (initial = calculated).
    pub fn start(&self) -> Option<Start> {
        self.start_in(&Values::default())
    }

    /// Start value when the FMU starts from `values` (read by the accessor; for a parameter of
    /// the core's table that is its value in `values.config`), or `None` for outputs.
    pub fn start_in(&self, values: &Values) -> Option<Start> {
        match self.access {
            Access::Real(get, _) => Some(Start::Real(get(values))),
            Access::Integer(get, _) => Some(Start::Integer(get(values))),
            Access::Boolean(get, _) => Some(Start::Boolean(get(values))),
            Access::String(get, _) => Some(Start::String(get(values).to_string())),
            _ => None,
        }
    }

    /// The Enumeration type, for an Enumeration variable.
    pub fn enumeration(&self) -> Option<EnumType> {
        match self.meta {
            Meta::Coded { ty, .. } => Some(ty),
            _ => None,
        }
    }

    /// Unit (one of [`UNITS`]), if the quantity has one.
    pub fn unit(&self) -> Option<&'static str> {
        match self.meta {
            Meta::Coded { .. } => None,
            Meta::Spec { spec, .. } if spec.unit.is_empty() => None,
            Meta::Spec { spec, .. } => {
                let ascii = spec.unit_ascii();
                UNITS.iter().map(|(name, _)| *name).find(|name| *name == ascii)
            }
            Meta::Own { unit, .. } => unit,
        }
    }

    /// Smallest allowed value (Real, Integer); FMI's bound is inclusive, so a parameter the
    /// core refuses at its bound (e.g. `> 0`) says so in its description.
    pub fn min(&self) -> Option<f64> {
        match self.meta {
            Meta::Spec { spec, .. } => spec.min.map(Bound::value),
            Meta::Coded { ty, .. } => Some(f64::from(ty.value_range().0)),
            Meta::Own { min, .. } => min,
        }
    }

    /// Largest allowed value (Real, Integer), as [`Variable::min`].
    pub fn max(&self) -> Option<f64> {
        match self.meta {
            Meta::Spec { spec, .. } => spec.max.map(Bound::value),
            Meta::Coded { ty, .. } => Some(f64::from(ty.value_range().1)),
            Meta::Own { max, .. } => max,
        }
    }

    /// Human-readable description. For a parameter of the core's table: the table's line, its
    /// unit, its range in words where a bound is exclusive (FMI's min and max are inclusive), and the
    /// FMU's note.
    pub fn description(&self) -> std::borrow::Cow<'static, str> {
        let (spec, note) = match self.meta {
            Meta::Own { description, .. } | Meta::Coded { description, .. } => return description.into(),
            Meta::Spec { spec, note } => (spec, note),
        };
        let mut text = spec.doc.to_string();
        if let Some(u) = self.unit() {
            text = format!("{text}, {u}");
        }
        if matches!(spec.min, Some(Bound::Exclusive(_))) || matches!(spec.max, Some(Bound::Exclusive(_))) {
            text = format!("{text}, range {}", spec.range_text());
        }
        if !note.is_empty() {
            text = format!("{text}; {note}");
        }
        text.into()
    }

    /// Whether `x` lies within `[min, max]` (and is finite).
    pub fn in_range(&self, x: f64) -> bool {
        x.is_finite() && self.min().is_none_or(|m| x >= m) && self.max().is_none_or(|m| x <= m)
    }

    /// The allowed range as text, e.g. `[0, 0.5]`.
    pub fn range_text(&self) -> String {
        let integer = self.var_type() == VarType::Integer;
        let f = |b: Option<f64>, inf: &str| {
            b.map_or(inf.to_string(), |x| if integer { format!("{}", x as i64) } else { fmt_f64(x) })
        };
        format!("[{}, {}]", f(self.min(), "-inf"), f(self.max(), "inf"))
    }
}

/// Shortest round-trip text of `x` (`1e-10`, `0.4`, `3.0`): how the table's numbers are written
/// in messages, the model description (valid as `xs:double`) and the documentation.
pub fn fmt_f64(x: f64) -> String {
    format!("{x:?}")
}

/// Units used by the variables: (name, exponents of kg, m, s, rad).
pub const UNITS: &[(&str, [i32; 4])] = &[
    ("m", [0, 1, 0, 0]),
    ("kg", [1, 0, 0, 0]),
    ("s", [0, 0, 1, 0]),
    ("rad", [0, 0, 0, 1]),
    ("rad/s", [0, 0, -1, 1]),
    ("N.m", [1, 2, -2, 0]),
    ("kg.m2", [1, 2, 0, 0]),
    ("m/s2", [0, 1, -2, 0]),
    ("N.m/rad", [1, 2, -2, -1]),
    ("N.m.s/rad", [1, 2, -1, -1]),
    ("J", [1, 2, -2, 0]),
    ("N.s", [1, 1, -1, 0]),
];

const P: Causality = Causality::Parameter;
const FIXED: Variability = Variability::Fixed;

/// A variable of the core's table row `$spec` (name, unit, range, description from the row;
/// a parameter, or an input of `$variability`) with accessor `$access`; `$note` is what the FMU
/// adds to the description.
macro_rules! table_var {
    ($vr:expr, $spec:expr, $variability:expr, $note:expr, $access:expr) => {
        Variable {
            name: $spec.fmu,
            vr: $vr,
            causality: if matches!($spec.kind, Kind::Input) { Causality::Input } else { P },
            variability: $variability,
            meta: Meta::Spec { spec: $spec, note: $note },
            access: $access,
        }
    };
}

/// A parameter of the core's table, by its field path in the configuration (= its dotted key):
/// name, unit, range, description and start value come from [`biped_core::sim::spec`]; `$note` is
/// what the FMU adds to the description. The value crosses as `$access` (`Real`, `Integer`,
/// `Boolean`), converted `as $fmi` from the field and `as $own` into it when the types differ.
macro_rules! config_param {
    ($access:ident, $vr:expr, $note:expr, $($field:ident).+ $(as $fmi:ty, $own:ty)?) => {
        table_var!(
            $vr,
            spec_of(stringify!($($field).+)),
            FIXED,
            $note,
            Access::$access(|v| v.config.$($field).+ $(as $fmi)?, |v, x| v.config.$($field).+ = x $(as $own)?)
        )
    };
}

/// A real parameter of the core's table (`config_param!`), with an optional note.
macro_rules! spec_param {
    ($vr:expr, $($field:ident).+ $(, $note:literal)?) => {
        config_param!(Real, $vr, concat!($($note)?), $($field).+)
    };
}

/// A whole-number parameter of the core's table, stored as `u32` in the configuration (FMI
/// Integer; the host's value is range-checked before the setter runs).
macro_rules! count_param {
    ($vr:expr, $($field:ident).+) => {
        config_param!(Integer, $vr, "", $($field).+ as i32, u32)
    };
}

/// A Boolean parameter read and written by `$get` and `$set`.
macro_rules! bool_param {
    ($name:literal, $vr:expr, $desc:literal, $get:expr, $set:expr) => {
        Variable {
            name: $name,
            vr: $vr,
            causality: P,
            variability: FIXED,
            meta: own(None, None, None, $desc),
            access: Access::Boolean($get, $set),
        }
    };
}

/// A Boolean parameter only the FMU has.
macro_rules! flag_param {
    ($name:literal, $vr:expr, $desc:literal, $($field:ident).+) => {
        bool_param!($name, $vr, $desc, |v| v.$($field).+, |v, x| v.$($field).+ = x)
    };
}

/// A Boolean parameter of the core's table.
macro_rules! table_flag {
    ($vr:expr, $($field:ident).+) => {
        config_param!(Boolean, $vr, "", $($field).+)
    };
}

/// A Boolean parameter choosing between two readings of a learning rule: true sets `$on`, false
/// `$off` (the paper's reading).
macro_rules! rule_flag {
    ($name:literal, $vr:expr, $desc:literal, $($field:ident).+, $on:expr, $off:expr) => {
        bool_param!(
            $name,
            $vr,
            $desc,
            |v| v.config.learning.$($field).+ == $on,
            |v, x| v.config.learning.$($field).+ = if x { $on } else { $off }
        )
    };
}

/// An Integer output (a count or a code), changing at events.
macro_rules! count_out {
    ($name:literal, $vr:expr, $desc:literal, $get:expr) => {
        Variable {
            name: $name,
            vr: $vr,
            causality: Causality::Output,
            variability: Variability::Discrete,
            meta: own(None, None, None, $desc),
            access: Access::IntegerOut($get),
        }
    };
}

/// A discrete Enumeration output: the code of one of the core's coded enums.
macro_rules! coded_out {
    ($name:literal, $vr:expr, $ty:ty, $desc:literal, $get:expr) => {
        Variable {
            name: $name,
            vr: $vr,
            causality: Causality::Output,
            variability: Variability::Discrete,
            meta: Meta::Coded { ty: enum_type::<$ty>(), description: $desc },
            access: Access::IntegerOut($get),
        }
    };
}

/// A fixed Enumeration parameter: the code of one of the core's coded enums at `$($field).+` of
/// the configuration (FMI range-checks the code first, so every code the setter sees is valid).
macro_rules! coded_param {
    ($name:literal, $vr:expr, $ty:ty, $desc:literal, $($field:ident).+) => {
        Variable {
            name: $name,
            vr: $vr,
            causality: P,
            variability: FIXED,
            meta: Meta::Coded { ty: enum_type::<$ty>(), description: $desc },
            access: Access::Integer(|v| v.config.$($field).+.code(), |v, x| {
                v.config.$($field).+ = <$ty>::from_code(i64::from(x)).unwrap_or_default()
            }),
        }
    };
}

/// A Real input of the core's table the host sets between communication steps (a field of
/// [`Values`]).
macro_rules! real_input {
    ($vr:expr, $spec:expr, $variability:ident, $field:ident) => {
        table_var!($vr, $spec, Variability::$variability, "", Access::Real(|v| v.$field, |v, x| v.$field = x))
    };
}

macro_rules! real_out {
    ($name:literal, $vr:expr, $unit:expr, $desc:literal, $get:expr) => {
        Variable {
            name: $name,
            vr: $vr,
            causality: Causality::Output,
            variability: Variability::Continuous,
            meta: own($unit, None, None, $desc),
            access: Access::RealOut($get),
        }
    };
}

/// The variable `step_down_$k_$field` of terrain slot `$k` (its `$field` in [`Values`]).
macro_rules! slot_var {
    ($k:literal, $vr:expr, $field:ident, $spec:expr, $note:expr) => {
        Variable {
            name: concat!("step_down_", $k, "_", stringify!($field)),
            vr: $vr,
            causality: P,
            variability: FIXED,
            meta: Meta::Spec { spec: $spec, note: $note },
            access: Access::Real(|v| v.step_downs[$k - 1].$field, |v, x| v.step_downs[$k - 1].$field = x),
        }
    };
}

/// The two variables of terrain slot `$k`, at `$vr` and `$vr + 1`.
macro_rules! slot {
    ($k:literal, $vr:expr) => {
        [
            slot_var!(
                $k,
                $vr,
                position,
                table::STEP_DOWN_POSITION,
                concat!("terrain slot ", $k, ", unused while its height is 0")
            ),
            slot_var!($k, $vr + 1, height, table::STEP_DOWN_HEIGHT, concat!("terrain slot ", $k, " (0 = slot unused)")),
        ]
    };
}

const M: Option<&str> = Some("m");
const RAD: Option<&str> = Some("rad");
const RADS: Option<&str> = Some("rad/s");
const S: Option<&str> = Some("s");
const NONE: Option<&str> = None;
const ZERO: Option<f64> = Some(0.0);

/// Value references: parameters 0–99, inputs 100–199, outputs 200–299.
const SLOT1: [Variable; 2] = slot!(1, 60);
const SLOT2: [Variable; 2] = slot!(2, 62);
const SLOT3: [Variable; 2] = slot!(3, 64);
const SLOT4: [Variable; 2] = slot!(4, 66);

/// Every variable of the FMU, sorted by value reference (the order of `ModelVariables`).
pub static VARIABLES: &[Variable] = TABLE;

/// Value references are below this bound (so a direct index table can map them).
pub const MAX_VR: u32 = 256;

/// `VR_INDEX[vr]` is the position of `vr` in [`VARIABLES`] (`u8::MAX`: no such variable).
const VR_INDEX: [u8; MAX_VR as usize] = {
    let mut t = [u8::MAX; MAX_VR as usize];
    let mut i = 0;
    assert!(TABLE.len() < u8::MAX as usize, "too many variables for the index table");
    while i < TABLE.len() {
        let vr = TABLE[i].vr;
        assert!(vr < MAX_VR, "value references must be below MAX_VR");
        assert!(t[vr as usize] == u8::MAX, "duplicate value reference");
        t[vr as usize] = i as u8;
        i += 1;
    }
    t
};

const TABLE: &[Variable] = &[
    // --- plant (core WalkerParams) ---
    spec_param!(0, walker.leg_length),
    spec_param!(1, walker.foot_radius),
    spec_param!(2, walker.leg_mass),
    spec_param!(3, walker.leg_inertia),
    spec_param!(4, walker.leg_com),
    spec_param!(5, walker.hip_mass),
    spec_param!(6, walker.slope),
    spec_param!(7, walker.gravity),
    // --- PD hip controller ---
    spec_param!(10, pd.kp),
    spec_param!(11, pd.kd),
    spec_param!(12, pd.phi_d),
    // --- contact, failure and integrator options ---
    spec_param!(20, options.phi_min),
    spec_param!(21, options.fall_angle),
    spec_param!(22, options.step_time_limit),
    spec_param!(23, options.rtol, "fmi2SetupExperiment's tolerance is not used"),
    spec_param!(24, options.atol),
    spec_param!(25, options.max_step),
    // --- learning controller ---
    spec_param!(30, learning.sarsa.alpha),
    spec_param!(31, learning.sarsa.gamma),
    spec_param!(32, learning.sarsa.lambda),
    spec_param!(33, learning.sarsa.epsilon, "used in controller_mode 2"),
    spec_param!(34, learning.sarsa.temperature, "used in controller_mode 2"),
    spec_param!(35, learning.pulse_duration),
    spec_param!(36, learning.trigger),
    spec_param!(37, learning.duration_min),
    spec_param!(38, learning.duration_step),
    count_param!(39, learning.duration_bins),
    // --- trials ---
    count_param!(40, trial.steps_before_drop),
    count_param!(41, trial.max_steps),
    table_var!(
        42,
        table::TRIAL_DROPS,
        FIXED,
        "0 = none",
        Access::Real(|v| v.trial_step_down, |v, x| v.trial_step_down = x)
    ),
    count_param!(43, trial.explore_trials),
    count_param!(44, learning.converge_steps),
    spec_param!(45, learning.converge_threshold),
    spec_param!(46, learning.state_step),
    // --- controller mode, seed, flags, policy ---
    coded_param!("controller_mode", 50, ControllerMode, "Which controller drives the hip set-point (pd, learned greedy policy, learning online with Sarsa(lambda), external set-point from input set_point_offset)", mode),
    Variable {
        name: "seed",
        vr: 51,
        causality: P,
        variability: FIXED,
        meta: own(None, ZERO, Some(2_147_483_647.0), "Seed of every random draw (exploration, greedy tie-breaks)"),
        access: Access::Integer(|v| v.config.seed as i32, |v, x| v.config.seed = x as u64),
    },
    table_flag!(52, pd.passive),
    table_flag!(53, options.scuff_is_failure),
    table_flag!(54, restart_after_fall),
    flag_param!("stop_on_fall", 55, "A fall stops the simulation: fmi2DoStep returns fmi2Discard and fmi2GetBooleanStatus(fmi2Terminated) is true", stop_on_fall),
    Variable {
        name: "policy_file",
        vr: 56,
        causality: P,
        variability: FIXED,
        meta: own(None, None, None, "Policy JSON, a Q-table (agent_kind table) or linear weights (agent_kind linear), absolute or relative to the FMU resources; empty: resources/policy.json in mode 1 (a Q-table), a zero table or zero weights in mode 2"),
        access: Access::String(|v| v.policy_file.as_str(), |v, x| v.policy_file = x),
    },
    table_flag!(57, end_trials),
    flag_param!("stop_at_heel_strike", 58, "fmi2DoStep returns early right after the next heel strike or fall: fmi2Discard with fmi2GetRealStatus(fmi2LastSuccessfulTime) = its exact time, the outputs hold that step's omega_dv, last_reward and trial_end, and the FMU stays in StepComplete so the next fmi2DoStep starts there (FMI 3 early return in FMI 2 terms). One call per walking step", stop_at_heel_strike),
    // --- terrain slots ---
    SLOT1[0],
    SLOT1[1],
    SLOT2[0],
    SLOT2[1],
    SLOT3[0],
    SLOT3[1],
    SLOT4[0],
    SLOT4[1],
    // --- learning rules (false / 0: the paper's reading; the start values: the recommended one) ---
    rule_flag!("converged_walks_on", 70, "A trial's return to the limit cycle is worth walking on along the nominal gait (target r + gamma^n c/(1 - gamma)) to the pending action; false: a terminal transition (target r), the paper's reading", converged_value, ConvergedValue::WalkOn, ConvergedValue::Terminal),
    rule_flag!("truncation_bootstraps", 71, "A trial cut by trial_max_steps is truncated, not terminated: the pending action bootstraps from the current state's value; false: terminal", truncation, Truncation::Bootstrap, Truncation::Terminal),
    rule_flag!("chain_untriggered", 72, "Heel strikes at which the agent is not triggered are chained into the pending transition as one semi-Markov step (sum of gamma^j r_j, bootstrap gamma^n); false: skipped, the paper's reading", untriggered, Untriggered::Chain, Untriggered::Skip),
    rule_flag!("episode_per_drop", 73, "With several drops per trial, each drop starts a learning episode (the pending action is bootstrapped when the next drop comes); false: the trial is one episode", chained_episode, ChainedEpisode::Drop, ChainedEpisode::Trial),
    rule_flag!("reward_absolute_deviation", 74, "The step reward charges |omega_dv| instead of omega_dv (paper eq. 5: signed)", reward_deviation, RewardDeviation::Absolute, RewardDeviation::Signed),
    coded_param!("tie_break", 75, TieBreak, "How greedy ties between actions are broken", learning.sarsa.tie_break),
    // --- the learning agent (table or linear Sarsa(lambda); the linear agent's features are
    // its default, omega_dv and the step duration) ---
    coded_param!("agent_kind", 76, AgentKind, "Which agent learns and acts in controller_modes 1 and 2: the Q-table (policy_file a biped-rl/q-table) or linear Sarsa(lambda) over tile-coded features (policy_file a biped-rl/linear-weights)", learning.agent_kind),
    count_param!(77, learning.linear.tilings),
    count_param!(78, learning.linear.hash_size),
    spec_param!(79, learning.linear.width_omega_dv),
    spec_param!(80, learning.linear.width_step_duration),
    spec_param!(81, learning.linear.width_stance_angle),
    spec_param!(82, learning.linear.width_inter_leg_angle),
    spec_param!(83, learning.linear.width_hip_rate),
    // --- the floor (a profile of segments; faces of step-ups) ---
    Variable {
        name: "floor_profile",
        vr: 84,
        causality: P,
        variability: FIXED,
        meta: own(None, None, None, "Floor profile JSON (biped-rl/floor: segments of start, rise and slope), absolute or relative to the FMU resources; read and checked when it is set (a bad profile is an error naming its field and changes nothing); empty: a level floor. The step_down_<k> slots are added onto it"),
        access: Access::String(|v| v.floor_profile.as_str(), |v, x| v.floor_profile = x),
    },
    coded_param!("contact_rule", 85, ContactRule, "What a step-up's vertical face does to the swing foot: footholds (ignored: the floor counts only where a foot lands) or faces (a swing sole passing a face below its top trips, failure_kind tripped)", options.contact_rule),
    // --- inputs ---
    real_input!(100, table::EXTERNAL_OFFSET, Continuous, set_point_offset),
    real_input!(101, table::SCHEDULED_STEP_DOWN, Discrete, step_down_height),
    real_input!(102, table::STEP_ACTION, Discrete, step_action),
    real_input!(103, table::SCHEDULED_FLOOR_STEP, Discrete, floor_step),
    real_input!(104, table::PUSH_OFF, Discrete, push_off),
    // --- outputs ---
    real_out!("q1", 200, RAD, "Stance leg angle from the floor normal, rad", |o| o.q1),
    real_out!("q2", 201, RAD, "Swing leg angle from the floor normal, rad", |o| o.q2),
    real_out!("q1d", 202, RADS, "Stance leg angular rate, rad/s", |o| o.q1d),
    real_out!("q2d", 203, RADS, "Swing leg angular rate, rad/s", |o| o.q2d),
    real_out!("hip_angle", 204, RAD, "Hip angle phi_r = q1 - q2 (swing leg ahead > 0), rad", |o| o.hip_angle),
    real_out!("hip_torque", 205, Some("N.m"), "Hip torque of the PD controller, N.m", |o| o.hip_torque),
    real_out!("hip_x", 206, M, "Hip position along the walk, m", |o| o.hip[0]),
    real_out!("hip_y", 207, M, "Hip height, m", |o| o.hip[1]),
    real_out!("stance_foot_x", 208, M, "Stance sole point x, m", |o| o.stance_foot[0]),
    real_out!("stance_foot_y", 209, M, "Stance sole point y, m", |o| o.stance_foot[1]),
    real_out!("swing_foot_x", 210, M, "Swing sole point x, m", |o| o.swing_foot[0]),
    real_out!("swing_foot_y", 211, M, "Swing sole point y, m", |o| o.swing_foot[1]),
    count_out!("step_count", 212, "Heel strikes in the current trial", |o| i32::try_from(o.steps).unwrap_or(i32::MAX)),
    count_out!("trial_count", 213, "Trials started so far (1 for the first; restarts after falls or, in mode 2, after a trial ends)", |o| i32::try_from(o.trials).unwrap_or(i32::MAX)),
    Variable {
        name: "fallen",
        vr: 214,
        causality: Causality::Output,
        variability: Variability::Discrete,
        meta: own(None, None, None, "The walker lies fallen (a fall is an output, not an FMI error, unless stop_on_fall)"),
        access: Access::BooleanOut(|o| o.fallen),
    },
    real_out!("omega_dv", 215, RADS, "omega_dv at the last heel strike: q1d after impact minus its nominal value, rad/s", |o| {
        o.omega_dv
    }),
    real_out!("phi_act", 216, RAD, "Set-point pulse of the learning controller in effect now, rad", |o| o.phi_act),
    real_out!("last_reward", 217, NONE, "Reward of the last step (5 - phi_act(k-1) - omega_dv(k); -100 on a fall), also when that step ended a trial", |o| {
        o.last_reward
    }),
    real_out!("trial_average_reward", 218, NONE, "Average reward per step of the last finished trial (0 before)", |o| {
        o.last_trial_average_reward
    }),
    real_out!("energy", 219, Some("J"), "Mechanical energy (kinetic + potential), J", |o| o.energy),
    count_out!("stance_leg", 220, "Physical leg (0 or 1) in stance; flips at each heel strike (for drawing)", |o| i32::from(o.stance_leg)),
    coded_out!("trial_end", 221, TrialEnd, "How the last finished trial ended (core trial state machine; none before the first)", |o| o.last_trial_end),
    Variable {
        name: "last_heel_strike_time",
        vr: 222,
        causality: Causality::Output,
        variability: Variability::Discrete,
        meta: own(S, None, None, "Exact time of the last heel strike, s (0: the walk starts just after a heel strike at t = 0)"),
        access: Access::RealOut(|o| o.last_heel_strike_time),
    },
    count_out!("heel_strike_count", 223, "Heel strikes since the start, over all trials", |o| i32::try_from(o.heel_strikes).unwrap_or(i32::MAX)),
    count_out!("trial_steps_done", 224, "Steps (rewards, the failure included) of the last finished trial (0 before)", |o| i32::try_from(o.last_trial_steps).unwrap_or(i32::MAX)),
    coded_out!("failure_kind", 225, FailureKind, "How the walker lying fallen fell (none while it walks)", |o| o.failure_kind),
    coded_out!("failure_cause", 226, FailureCause, "What was detected when the walker lying fallen fell (none while it walks)", |o| o.failure_cause),
    real_out!("floor_height", 227, M, "Height of the floor under the hip, m (slope frame; a scheduled floor step not yet landed is not counted)", |o| o.floor_height),
    real_out!("floor_slope", 228, RAD, "Slope of the floor segment under the hip relative to the parameter slope, rad, positive downhill", |o| o.floor_slope),
];

/// The variable with value reference `vr`.
pub fn by_vr(vr: u32) -> Option<&'static Variable> {
    let i = *VR_INDEX.get(usize::try_from(vr).ok()?)?;
    VARIABLES.get(usize::from(i))
}

/// The variable named `name`.
pub fn by_name(name: &str) -> Option<&'static Variable> {
    VARIABLES.iter().find(|v| v.name == name)
}

/// 1-based index of a variable in `ModelVariables` (for `ModelStructure`).
pub fn index_of(var: &Variable) -> usize {
    VARIABLES.iter().position(|v| v.vr == var.vr).map_or(0, |i| i + 1)
}

/// Maps a core parameter name (from `ParamError::name`) to the FMU variable(s) that set it
/// (the core table's FMU names).
pub fn fmu_name_of_core_param(name: &str) -> &str {
    table::fmu_name_of(name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_references_are_sorted_and_unique_and_names_unique() {
        for w in VARIABLES.windows(2) {
            assert!(w[0].vr < w[1].vr, "{} ({}) must come before {} ({})", w[0].name, w[0].vr, w[1].name, w[1].vr);
        }
        for v in VARIABLES {
            assert_eq!(by_vr(v.vr).map(|x| x.name), Some(v.name));
        }
        assert!(by_vr(MAX_VR).is_none() && by_vr(u32::MAX).is_none() && by_vr(99).is_none());
        let mut names: Vec<_> = VARIABLES.iter().map(|v| v.name).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), VARIABLES.len());
    }

    /// The paper's start values give the paper's configuration, learning rules included, and
    /// differ from the defaults.
    #[test]
    fn start_values_json_round_trips_a_configuration() {
        let paper = SimConfig::default();
        let starts: serde_json::Map<String, serde_json::Value> =
            serde_json::from_str(&start_values_json(&paper)).unwrap();
        let mut values = Values::default();
        for (name, x) in &starts {
            let v = by_name(name).unwrap();
            match v.access {
                Access::Real(_, set) => set(&mut values, x.as_f64().unwrap()),
                Access::Integer(_, set) => set(&mut values, x.as_i64().unwrap() as i32),
                Access::Boolean(_, set) => set(&mut values, x.as_bool().unwrap()),
                _ => panic!("{name}"),
            }
        }
        assert_eq!(values.config, paper);
        assert_ne!(Values::default().config, paper);
        // Every learning rule is a variable: the recommended ones are not the paper's.
        let (d, p) = (default_config().learning, paper.learning);
        assert_ne!((d.converged_value, d.truncation, d.untriggered), (p.converged_value, p.truncation, p.untriggered));
    }

    #[test]
    fn start_values_are_the_recommended_configuration_and_in_range() {
        let d = default_config();
        assert_ne!(d, SimConfig::default(), "the FMU starts as the recommended variant, not the paper's walker");
        assert_eq!(by_name("kp").unwrap().start(), Some(Start::Real(d.pd.kp)));
        assert_eq!(by_name("leg_com").unwrap().start(), Some(Start::Real(d.walker.leg_com)));
        assert_eq!(by_name("controller_mode").unwrap().start(), Some(Start::Integer(0)));
        for v in VARIABLES {
            match v.start() {
                Some(Start::Real(x)) => assert!(v.in_range(x), "{} start {x} outside {}", v.name, v.range_text()),
                Some(Start::Integer(x)) => assert!(v.in_range(f64::from(x)), "{}", v.name),
                _ => {}
            }
            if let Meta::Own { unit: Some(u), .. } = v.meta {
                assert!(UNITS.iter().any(|(n, _)| *n == u), "unit {u} of {} is not defined", v.name);
            }
            if let Meta::Spec { spec, .. } = v.meta {
                assert_eq!(
                    v.unit().is_some(),
                    !spec.unit.is_empty(),
                    "unit {} of {} is not defined",
                    spec.unit,
                    v.name
                );
            }
        }
    }

    /// Every row of the core's table with an FMU name is that FMU variable (four for a terrain
    /// slot's), named, ranged and started as the table says; the rows with a key in the
    /// configuration read and write its field (set through the key, read through the variable,
    /// and back). The enumerations' rows are the enum declarations' (their variables are coded
    /// by the enum).
    #[test]
    fn the_core_table_parameters_are_variables_with_its_keys() {
        let d = default_config();
        for spec in PARAMETERS.iter().filter(|p| !p.fmu.is_empty() && p.kind != Kind::Enumeration) {
            let found: Vec<_> =
                VARIABLES.iter().filter(|v| matches!(v.meta, Meta::Spec { spec: s, .. } if s == spec)).collect();
            let slots = spec.fmu.contains("<k>");
            assert_eq!(
                found.len(),
                if slots { STEP_DOWN_SLOTS } else { 1 },
                "{} is {} FMU variables",
                spec.name,
                found.len()
            );
            for (k, v) in found.iter().enumerate() {
                let name = spec.fmu.replace("<k>", &(k + 1).to_string());
                assert_eq!(v.name, name);
                assert_eq!(
                    v.unit().map(str::to_string),
                    (!spec.unit.is_empty()).then(|| spec.unit_ascii()),
                    "{}",
                    v.name
                );
                assert_eq!((v.min(), v.max()), (spec.min.map(Bound::value), spec.max.map(Bound::value)), "{}", v.name);
                assert_eq!(v.causality == Causality::Input, spec.kind == Kind::Input, "{}", v.name);
            }
            let v = found[0];
            match (spec.kind, v.access) {
                (Kind::Real, Access::Real(get, set)) if !spec.key.contains('[') && spec.name != "trial_drops" => {
                    assert_eq!(v.start(), table::value(&d, spec.key).map(Start::Real), "{}", v.name);
                    let x = table::value(&d, spec.key).unwrap() + 0.125;
                    let config = table::with_value(&d, spec.key, x).unwrap();
                    let mut values = Values { config, ..Values::default() };
                    assert_eq!(get(&values), x, "{}: the getter reads {}", v.name, spec.key);
                    set(&mut values, x + 1.0);
                    assert_eq!(table::value(&values.config, spec.key), Some(x + 1.0), "{}: the setter", v.name);
                }
                (Kind::Integer, Access::Integer(get, set)) => {
                    let x = table::value(&d, spec.key).unwrap();
                    assert_eq!(v.start(), Some(Start::Integer(x as i32)), "{}", v.name);
                    let mut values = Values::default();
                    set(&mut values, x as i32 + 1);
                    assert_eq!(table::value(&values.config, spec.key), Some(x + 1.0), "{}: the setter", v.name);
                    assert_eq!(get(&values), x as i32 + 1, "{}", v.name);
                }
                (Kind::Flag, Access::Boolean(get, set)) => {
                    let mut values = Values::default();
                    let was = get(&values);
                    set(&mut values, !was);
                    assert_eq!(table::default_text(&values.config, spec), (!was).to_string(), "{}: the setter", v.name);
                }
                (Kind::Real | Kind::Input, Access::Real(..)) => {}
                (kind, access) => panic!("{}: a {kind:?} row with a {access:?} variable", v.name),
            }
        }
    }

    #[test]
    fn descriptions_of_table_parameters_come_from_the_table() {
        let kp = by_name("kp").unwrap();
        assert_eq!(kp.description(), "Proportional gain kp of the PD hip controller, N.m/rad");
        let leg = by_name("leg_length").unwrap();
        assert_eq!(leg.description(), "Leg length from hip to sole L, m, range > 0", "an exclusive bound is named");
        assert!(by_name("rtol").unwrap().description().ends_with("; fmi2SetupExperiment's tolerance is not used"));
        let slot = by_name("step_down_2_height").unwrap();
        assert_eq!(
            slot.description(),
            "How much lower the floor is beyond a terrain edge, m; terrain slot 2 (0 = slot unused)"
        );
    }

    #[test]
    fn setters_write_what_getters_read() {
        let mut vals = Values::default();
        for v in VARIABLES {
            match v.access {
                Access::Real(get, set) => {
                    set(&mut vals, 0.25);
                    assert_eq!(get(&vals), 0.25, "{}", v.name);
                }
                Access::Integer(get, set) => {
                    // A value the variable takes: an Enumeration's last item, else 2.
                    let x = v.enumeration().and_then(|e| (e.items)().last().map(|i| i.value)).unwrap_or(2);
                    set(&mut vals, x);
                    assert_eq!(get(&vals), x, "{}", v.name);
                }
                Access::Boolean(get, set) => {
                    set(&mut vals, true);
                    assert!(get(&vals), "{}", v.name);
                }
                Access::String(get, set) => {
                    set(&mut vals, "x.json".into());
                    assert_eq!(get(&vals), "x.json", "{}", v.name);
                }
                _ => {}
            }
        }
    }

    #[test]
    fn terrain_slots_and_trial_drop_build_the_core_config() {
        let mut v = Values::default();
        assert!(v.sim_config().terrain.is_empty());
        v.step_downs[2].height = 0.03;
        v.trial_step_down = 0.02;
        let c = v.sim_config();
        assert_eq!(c.terrain.len(), 1);
        assert_eq!(c.terrain[0].position, 3.0);
        assert_eq!(c.trial_drops, vec![0.02]);
    }
}
