//! The one table of FMU variables: it generates `modelDescription.xml` and the documentation,
//! and it drives `fmi2Get*`/`fmi2Set*` (value reference → accessor).
//!
//! Parameters live in [`Values`] (a [`SimConfig`] plus the FMU-level extras); their start values
//! are read from `Values::default()`, i.e. from biped-core's defaults, so the model description
//! cannot drift from the core. Outputs are read from the core's [`Observation`].

use biped_core::simulation::ControllerMode;
use biped_core::terrain::StepDown;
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
    /// Input: set-point offset added to φ_d in mode 3, rad.
    pub set_point_offset: f64,
    /// Input: step-down under the next landing foot, m (edge-triggered, see the documentation).
    pub step_down_height: f64,
    /// Input: set-point pulse φ_act of the step that starts at the heel strike where
    /// `fmi2DoStep` stopped (mode 3 with `stop_at_heel_strike`), rad.
    pub step_action: f64,
}

impl Default for Values {
    fn default() -> Self {
        Self {
            config: SimConfig::default(),
            step_downs: std::array::from_fn(|k| StepDown { position: 1.0 + k as f64, height: 0.0 }),
            trial_step_down: 0.0,
            stop_on_fall: false,
            stop_at_heel_strike: false,
            policy_file: String::new(),
            set_point_offset: 0.0,
            step_down_height: 0.0,
            step_action: 0.0,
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
    /// Unit (one of [`UNITS`]), if the quantity has one.
    pub unit: Option<&'static str>,
    /// Smallest allowed value (Real, Integer).
    pub min: Option<f64>,
    /// Largest allowed value (Real, Integer).
    pub max: Option<f64>,
    /// Human-readable description.
    pub description: &'static str,
    /// Accessors.
    pub access: Access,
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
        let v = Values::default();
        match self.access {
            Access::Real(get, _) => Some(Start::Real(get(&v))),
            Access::Integer(get, _) => Some(Start::Integer(get(&v))),
            Access::Boolean(get, _) => Some(Start::Boolean(get(&v))),
            Access::String(get, _) => Some(Start::String(get(&v).to_string())),
            _ => None,
        }
    }

    /// Whether `x` lies within `[min, max]` (and is finite).
    pub fn in_range(&self, x: f64) -> bool {
        x.is_finite() && self.min.is_none_or(|m| x >= m) && self.max.is_none_or(|m| x <= m)
    }

    /// The allowed range as text, e.g. `[0, 0.5]`.
    pub fn range_text(&self) -> String {
        let integer = self.var_type() == VarType::Integer;
        let f = |b: Option<f64>, inf: &str| {
            b.map_or(inf.to_string(), |x| {
                if integer {
                    format!("{}", x as i64)
                } else {
                    crate::model_description::fmt_f64(x)
                }
            })
        };
        format!("[{}, {}]", f(self.min, "-inf"), f(self.max, "inf"))
    }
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
];

const P: Causality = Causality::Parameter;
const FIXED: Variability = Variability::Fixed;

macro_rules! real_param {
    ($name:literal, $vr:expr, $unit:expr, $min:expr, $max:expr, $desc:literal, $($field:tt)+) => {
        Variable {
            name: $name,
            vr: $vr,
            causality: P,
            variability: FIXED,
            unit: $unit,
            min: $min,
            max: $max,
            description: $desc,
            access: Access::Real(|v| v.$($field)+, |v, x| v.$($field)+ = x),
        }
    };
}

macro_rules! real_out {
    ($name:literal, $vr:expr, $unit:expr, $desc:literal, $get:expr) => {
        Variable {
            name: $name,
            vr: $vr,
            causality: Causality::Output,
            variability: Variability::Continuous,
            unit: $unit,
            min: None,
            max: None,
            description: $desc,
            access: Access::RealOut($get),
        }
    };
}

macro_rules! slot {
    ($k:literal, $vr:expr) => {
        [
            Variable {
                name: concat!("step_down_", $k, "_position"),
                vr: $vr,
                causality: P,
                variability: FIXED,
                unit: Some("m"),
                min: None,
                max: None,
                description: concat!(
                    "Terrain slot ",
                    $k,
                    ": position of the edge along the walk (x of the landing foot), m; unused while its height is 0"
                ),
                access: Access::Real(|v| v.step_downs[$k - 1].position, |v, x| v.step_downs[$k - 1].position = x),
            },
            Variable {
                name: concat!("step_down_", $k, "_height"),
                vr: $vr + 1,
                causality: P,
                variability: FIXED,
                unit: Some("m"),
                min: Some(0.0),
                max: Some(0.5),
                description: concat!(
                    "Terrain slot ",
                    $k,
                    ": how much lower the floor is beyond the edge, m (0 = slot unused)"
                ),
                access: Access::Real(|v| v.step_downs[$k - 1].height, |v, x| v.step_downs[$k - 1].height = x),
            },
        ]
    };
}

const M: Option<&str> = Some("m");
const RAD: Option<&str> = Some("rad");
const RADS: Option<&str> = Some("rad/s");
const S: Option<&str> = Some("s");
const NONE: Option<&str> = None;
const ZERO: Option<f64> = Some(0.0);
const ONE: Option<f64> = Some(1.0);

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
    real_param!("leg_length", 0, M, ZERO, None, "Leg length from hip to sole L, m (> 0)", config.walker.leg_length),
    real_param!("foot_radius", 1, M, ZERO, None, "Radius of the circular foot R, m (0 <= R < L)", config.walker.foot_radius),
    real_param!("leg_mass", 2, Some("kg"), ZERO, None, "Mass of one leg m, kg (> 0)", config.walker.leg_mass),
    real_param!(
        "leg_inertia",
        3,
        Some("kg.m2"),
        ZERO,
        None,
        "Inertia of one leg about its centre of mass I, kg.m2",
        config.walker.leg_inertia
    ),
    real_param!(
        "leg_com",
        4,
        M,
        ZERO,
        None,
        "Distance from the hip to a leg's centre of mass c, m (0 <= c <= L)",
        config.walker.leg_com
    ),
    real_param!("hip_mass", 5, Some("kg"), ZERO, None, "Point mass at the hip M_h, kg", config.walker.hip_mass),
    real_param!(
        "slope",
        6,
        RAD,
        Some(-0.5),
        Some(0.5),
        "Floor slope gamma, rad, positive downhill in the walking direction",
        config.walker.slope
    ),
    real_param!("gravity", 7, Some("m/s2"), ZERO, None, "Gravitational acceleration g, m/s2 (> 0)", config.walker.gravity),
    // --- PD hip controller ---
    real_param!("kp", 10, Some("N.m/rad"), ZERO, None, "Proportional gain of the PD hip controller, N.m/rad", config.pd.kp),
    real_param!("kd", 11, Some("N.m.s/rad"), ZERO, None, "Derivative gain of the PD hip controller, N.m.s/rad", config.pd.kd),
    real_param!(
        "phi_d",
        12,
        RAD,
        Some(-3.0),
        Some(3.0),
        "Desired hip angle phi_d (swing leg ahead), rad",
        config.pd.phi_d
    ),
    // --- contact, failure and integrator options ---
    real_param!(
        "phi_min",
        20,
        RAD,
        ZERO,
        Some(1.5),
        "A heel strike needs the hip angle above this (guard against mid-swing scuffing), rad",
        config.options.phi_min
    ),
    real_param!(
        "fall_angle",
        21,
        RAD,
        ZERO,
        Some(1.5),
        "Stance angle beyond which the walker has fallen forward, rad",
        config.options.fall_angle
    ),
    real_param!(
        "step_time_limit",
        22,
        S,
        ZERO,
        None,
        "A step lasting longer than this is a fall (stalled), s",
        config.options.step_time_limit
    ),
    real_param!(
        "rtol",
        23,
        NONE,
        Some(1e-14),
        Some(1e-2),
        "Relative error tolerance of the DOP853 integrator (fmi2SetupExperiment's tolerance is not used)",
        config.options.rtol
    ),
    real_param!(
        "atol",
        24,
        NONE,
        ZERO,
        Some(1e-2),
        "Absolute error tolerance of the integrator (rad and rad/s)",
        config.options.atol
    ),
    real_param!("max_step", 25, S, Some(1e-6), ONE, "Largest integrator step, s", config.options.max_step),
    // --- learning controller ---
    real_param!("alpha", 30, NONE, ZERO, ONE, "Sarsa(lambda) learning rate alpha, in (0, 1]", config.learning.sarsa.alpha),
    real_param!("gamma", 31, NONE, ZERO, ONE, "Sarsa(lambda) discount factor per step", config.learning.sarsa.gamma),
    real_param!("lambda", 32, NONE, ZERO, ONE, "Eligibility trace decay lambda", config.learning.sarsa.lambda),
    real_param!(
        "epsilon",
        33,
        NONE,
        ZERO,
        ONE,
        "Probability of a Boltzmann (exploring) choice instead of the greedy one (mode 2)",
        config.learning.sarsa.epsilon
    ),
    real_param!(
        "temperature",
        34,
        NONE,
        ZERO,
        None,
        "Boltzmann temperature T (in reward units, > 0)",
        config.learning.sarsa.temperature
    ),
    real_param!(
        "pulse_duration",
        35,
        S,
        None,
        Some(10.0),
        "Duration of the set-point pulse phi_act after a heel strike, s (<= 0: until the next heel strike)",
        config.learning.pulse_duration
    ),
    real_param!(
        "trigger",
        36,
        RADS,
        None,
        None,
        "The learning controller acts only when omega_dv exceeds this, rad/s",
        config.learning.trigger
    ),
    real_param!(
        "duration_min",
        37,
        S,
        None,
        None,
        "Second state feature (extension, with duration_bins > 1): upper edge of the first step-duration bin, s",
        config.learning.duration_min
    ),
    real_param!(
        "duration_step",
        38,
        S,
        None,
        None,
        "Second state feature: width of the middle step-duration bins, s",
        config.learning.duration_step
    ),
    Variable {
        name: "duration_bins",
        vr: 39,
        causality: P,
        variability: FIXED,
        unit: None,
        min: ONE,
        max: Some(20.0),
        description: "Second state feature (extension): the last step's duration in this many bins; 1 = the paper's state (omega_dv only). The Q-table has 40 x duration_bins rows",
        access: Access::Integer(|v| v.config.learning.duration_bins as i32, |v, x| v.config.learning.duration_bins = x as u32),
    },
    // --- trials ---
    Variable {
        name: "steps_before_drop",
        vr: 40,
        causality: P,
        variability: FIXED,
        unit: None,
        min: ZERO,
        max: Some(1000.0),
        description: "Heel strikes of a trial before trial_step_down is applied (>= 1 for the first trial)",
        access: Access::Integer(|v| v.config.trial.steps_before_drop as i32, |v, x| v.config.trial.steps_before_drop = x as u32),
    },
    Variable {
        name: "trial_max_steps",
        vr: 41,
        causality: P,
        variability: FIXED,
        unit: None,
        min: ONE,
        max: Some(100_000.0),
        description: "In mode 2 (or with end_trials) a trial that neither falls nor converges ends after this many steps (truncated)",
        access: Access::Integer(|v| v.config.trial.max_steps as i32, |v, x| v.config.trial.max_steps = x as u32),
    },
    real_param!(
        "trial_step_down",
        42,
        M,
        ZERO,
        Some(0.5),
        "Step-down met by every trial (the first and each restarted one) after steps_before_drop steps, m (0 = none)",
        trial_step_down
    ),
    Variable {
        name: "explore_trials",
        vr: 43,
        causality: P,
        variability: FIXED,
        unit: None,
        min: ZERO,
        max: Some(100_000.0),
        description: "In mode 2 exploration epsilon is set to 0 once this many trials have finished (0 = keep exploring)",
        access: Access::Integer(|v| v.config.trial.explore_trials as i32, |v, x| v.config.trial.explore_trials = x as u32),
    },
    Variable {
        name: "converge_steps",
        vr: 44,
        causality: P,
        variability: FIXED,
        unit: None,
        min: ONE,
        max: Some(1000.0),
        description: "Consecutive heel strikes with |omega_dv| < converge_threshold that end a trial as converged (back on the limit cycle)",
        access: Access::Integer(|v| v.config.learning.converge_steps as i32, |v, x| v.config.learning.converge_steps = x as u32),
    },
    real_param!(
        "converge_threshold",
        45,
        RADS,
        ZERO,
        None,
        "|omega_dv| below this counts as a converged step, rad/s",
        config.learning.converge_threshold
    ),
    // --- controller mode, seed, flags, policy ---
    Variable {
        name: "controller_mode",
        vr: 50,
        causality: P,
        variability: FIXED,
        unit: None,
        min: ZERO,
        max: Some(3.0),
        description: "0 PD only / 1 learned policy (greedy) / 2 learning online (Sarsa(lambda)) / 3 external set-point (input set_point_offset)",
        access: Access::Integer(|v| v.config.mode.code(), |v, x| {
            v.config.mode = ControllerMode::from_code(i64::from(x)).unwrap_or_default()
        }),
    },
    Variable {
        name: "seed",
        vr: 51,
        causality: P,
        variability: FIXED,
        unit: None,
        min: ZERO,
        max: Some(2_147_483_647.0),
        description: "Seed of every random draw (exploration, greedy tie-breaks)",
        access: Access::Integer(|v| v.config.seed as i32, |v, x| v.config.seed = x as u64),
    },
    Variable {
        name: "passive",
        vr: 52,
        causality: P,
        variability: FIXED,
        unit: None,
        min: None,
        max: None,
        description: "No hip torque at all (passive dynamic walking, e.g. down a slope)",
        access: Access::Boolean(|v| v.config.pd.passive, |v, x| v.config.pd.passive = x),
    },
    Variable {
        name: "scuff_is_failure",
        vr: 53,
        causality: P,
        variability: FIXED,
        unit: None,
        min: None,
        max: None,
        description: "Count the swing sole passing below the floor mid-swing (scuffing) as a fall",
        access: Access::Boolean(|v| v.config.options.scuff_is_failure, |v, x| v.config.options.scuff_is_failure = x),
    },
    Variable {
        name: "restart_after_fall",
        vr: 54,
        causality: P,
        variability: FIXED,
        unit: None,
        min: None,
        max: None,
        description: "After a fall start a new trial on the limit cycle (trial_count increases); excludes stop_on_fall",
        access: Access::Boolean(|v| v.config.restart_after_fall, |v, x| v.config.restart_after_fall = x),
    },
    Variable {
        name: "stop_on_fall",
        vr: 55,
        causality: P,
        variability: FIXED,
        unit: None,
        min: None,
        max: None,
        description: "A fall stops the simulation: fmi2DoStep returns fmi2Discard and fmi2GetBooleanStatus(fmi2Terminated) is true",
        access: Access::Boolean(|v| v.stop_on_fall, |v, x| v.stop_on_fall = x),
    },
    Variable {
        name: "policy_file",
        vr: 56,
        causality: P,
        variability: FIXED,
        unit: None,
        min: None,
        max: None,
        description: "Q-table JSON (absolute, or relative to the FMU resources); empty: resources/policy.json in mode 1, a zero table in mode 2",
        access: Access::String(|v| v.policy_file.as_str(), |v, x| v.policy_file = x),
    },
    Variable {
        name: "end_trials",
        vr: 57,
        causality: P,
        variability: FIXED,
        unit: None,
        min: None,
        max: None,
        description: "Trials end on convergence and at trial_max_steps in every controller_mode (default: only in mode 2); trial_end tells how each ended and a new trial starts on the limit cycle",
        access: Access::Boolean(|v| v.config.end_trials, |v, x| v.config.end_trials = x),
    },
    Variable {
        name: "stop_at_heel_strike",
        vr: 58,
        causality: P,
        variability: FIXED,
        unit: None,
        min: None,
        max: None,
        description: "fmi2DoStep returns early right after the next heel strike or fall: fmi2Discard with fmi2GetRealStatus(fmi2LastSuccessfulTime) = its exact time, the outputs hold that step's omega_dv, last_reward and trial_end, and the FMU stays in StepComplete so the next fmi2DoStep starts there (FMI 3 early return in FMI 2 terms). One call per walking step",
        access: Access::Boolean(|v| v.stop_at_heel_strike, |v, x| v.stop_at_heel_strike = x),
    },
    // --- terrain slots ---
    SLOT1[0],
    SLOT1[1],
    SLOT2[0],
    SLOT2[1],
    SLOT3[0],
    SLOT3[1],
    SLOT4[0],
    SLOT4[1],
    // --- inputs ---
    Variable {
        name: "set_point_offset",
        vr: 100,
        causality: Causality::Input,
        variability: Variability::Continuous,
        unit: RAD,
        min: Some(-3.0),
        max: Some(3.0),
        description: "Offset added to the hip set-point phi_d, rad; used in controller_mode 3 only",
        access: Access::Real(|v| v.set_point_offset, |v, x| v.set_point_offset = x),
    },
    Variable {
        name: "step_down_height",
        vr: 101,
        causality: Causality::Input,
        variability: Variability::Discrete,
        unit: M,
        min: ZERO,
        max: Some(0.5),
        description: "Step-down under the next landing foot, m: a change to a value > 0 (seen at the start of a doStep) lowers the floor at the next heel strike",
        access: Access::Real(|v| v.step_down_height, |v, x| v.step_down_height = x),
    },
    Variable {
        name: "step_action",
        vr: 102,
        causality: Causality::Input,
        variability: Variability::Discrete,
        unit: RAD,
        min: Some(-3.0),
        max: Some(3.0),
        description: "Set-point pulse phi_act of the step that starts at the heel strike where fmi2DoStep stopped (controller_mode 3 with stop_at_heel_strike), rad: applied from that heel strike for pulse_duration and charged in that step's reward 5 - phi_act - omega_dv by the core's trial state machine; read at the start of each fmi2DoStep that begins at a heel strike",
        access: Access::Real(|v| v.step_action, |v, x| v.step_action = x),
    },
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
    Variable {
        name: "step_count",
        vr: 212,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: None,
        min: None,
        max: None,
        description: "Heel strikes in the current trial",
        access: Access::IntegerOut(|o| i32::try_from(o.steps).unwrap_or(i32::MAX)),
    },
    Variable {
        name: "trial_count",
        vr: 213,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: None,
        min: None,
        max: None,
        description: "Trials started so far (1 for the first; restarts after falls or, in mode 2, after a trial ends)",
        access: Access::IntegerOut(|o| i32::try_from(o.trials).unwrap_or(i32::MAX)),
    },
    Variable {
        name: "fallen",
        vr: 214,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: None,
        min: None,
        max: None,
        description: "The walker lies fallen (a fall is an output, not an FMI error, unless stop_on_fall)",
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
    Variable {
        name: "stance_leg",
        vr: 220,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: None,
        min: None,
        max: None,
        description: "Physical leg (0 or 1) in stance; flips at each heel strike (for drawing)",
        access: Access::IntegerOut(|o| i32::from(o.stance_leg)),
    },
    Variable {
        name: "trial_end",
        vr: 221,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: None,
        min: None,
        max: None,
        description: "How the last finished trial ended (core trial state machine): 0 none yet, 1 fell, 2 converged, 3 truncated by trial_max_steps",
        access: Access::IntegerOut(|o| o.last_trial_end),
    },
    Variable {
        name: "last_heel_strike_time",
        vr: 222,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: S,
        min: None,
        max: None,
        description: "Exact time of the last heel strike, s (0: the walk starts just after a heel strike at t = 0)",
        access: Access::RealOut(|o| o.last_heel_strike_time),
    },
    Variable {
        name: "heel_strike_count",
        vr: 223,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: None,
        min: None,
        max: None,
        description: "Heel strikes since the start, over all trials",
        access: Access::IntegerOut(|o| i32::try_from(o.heel_strikes).unwrap_or(i32::MAX)),
    },
    Variable {
        name: "trial_steps_done",
        vr: 224,
        causality: Causality::Output,
        variability: Variability::Discrete,
        unit: None,
        min: None,
        max: None,
        description: "Steps (rewards, the failure included) of the last finished trial (0 before)",
        access: Access::IntegerOut(|o| i32::try_from(o.last_trial_steps).unwrap_or(i32::MAX)),
    },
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

/// Maps a core parameter name (from `ParamError::name`) to the FMU variable(s) that set it.
pub fn fmu_name_of_core_param(name: &str) -> &str {
    match name {
        "max_steps" => "trial_max_steps",
        "trial_drops" => "trial_step_down",
        "step_down.position" => "step_down_<k>_position",
        "step_down.height" => "step_down_<k>_height",
        "external_offset" => "set_point_offset",
        other => other,
    }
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

    #[test]
    fn start_values_are_the_core_defaults_and_in_range() {
        let d = SimConfig::default();
        assert_eq!(by_name("kp").unwrap().start(), Some(Start::Real(d.pd.kp)));
        assert_eq!(by_name("leg_com").unwrap().start(), Some(Start::Real(d.walker.leg_com)));
        assert_eq!(by_name("controller_mode").unwrap().start(), Some(Start::Integer(0)));
        for v in VARIABLES {
            match v.start() {
                Some(Start::Real(x)) => assert!(v.in_range(x), "{} start {x} outside {}", v.name, v.range_text()),
                Some(Start::Integer(x)) => assert!(v.in_range(f64::from(x)), "{}", v.name),
                _ => {}
            }
            if let Some(u) = v.unit {
                assert!(UNITS.iter().any(|(n, _)| *n == u), "unit {u} of {} is not defined", v.name);
            }
        }
    }

    /// The FMU's parameters are checked against the core's parameter table: each variable
    /// named in it has the table's unit, the table's bounds as min/max (FMI bounds are inclusive,
    /// so an exclusive bound appears as its value), and the core's default as start.
    #[test]
    fn parameters_agree_with_the_core_table() {
        let d = SimConfig::default();
        let mut checked = 0;
        for spec in biped_core::spec::PARAMETERS {
            let Some(v) = by_name(spec.name) else { continue };
            let unit = (!spec.unit.is_empty()).then(|| spec.unit_ascii());
            assert_eq!(v.unit.map(str::to_string), unit, "{}: unit", v.name);
            assert_eq!(v.min, spec.min.map(biped_core::spec::Bound::value), "{}: min", v.name);
            assert_eq!(v.max, spec.max.map(biped_core::spec::Bound::value), "{}: max", v.name);
            assert_eq!(v.start(), biped_core::spec::value(&d, spec.key).map(Start::Real), "{}: start", v.name);
            checked += 1;
        }
        assert!(checked >= 20, "only {checked} of the table's parameters are FMU variables");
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
                    set(&mut vals, 2);
                    assert_eq!(get(&vals), 2, "{}", v.name);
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
