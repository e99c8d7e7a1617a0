//! The declarations of every settable value (re-exported, with the readers of a configuration,
//! as [`crate::sim::spec`]): its name, its key in `SimConfig`'s serde form, its kind, SI unit,
//! accepted range and a line of documentation. They sit in the lowest layer because the
//! `validate()` of every layer checks its fields against them: a bound is written here once
//! and nowhere else. Defaults are not restated: they are the configuration's (`SimConfig::default`),
//! read through `sim::spec::value`; an input's start value is [`ParamSpec::input_start`].

use std::borrow::Cow;
use thiserror::Error;

/// A parameter that failed validation: which one, its value, and the rule it broke.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("invalid parameter `{name}` = {value}: {rule}")]
pub struct ParamError {
    /// Name of the parameter (the CLI flag / FMU variable name without prefix).
    pub name: &'static str,
    /// The rejected value.
    pub value: f64,
    /// What the value must satisfy (from the table's range, or a relation in words).
    pub rule: Cow<'static, str>,
}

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

/// What kind of value a parameter is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A real number (`f64`), set before the walk.
    Real,
    /// A whole number (`u32` in the configuration, FMI Integer).
    Integer,
    /// A yes/no switch (`bool`).
    Flag,
    /// One of a coded enum's values (its codes and names are the enum's own `ALL`).
    Enumeration,
    /// A set of a coded enum's values, written as a list of their names.
    EnumerationSet,
    /// A real number the host sets while the walk runs (FMI input, a `Simulation` setter).
    Input,
}

/// A lower and an upper end (`None`: open).
pub type Range = (Option<Bound>, Option<Bound>);

use Bound::{Exclusive as Excl, Inclusive as Incl};

/// Set-point angles (φ_d, the external offset, a pulse φ_act, the largest action), rad.
pub const SET_POINT_RANGE: Range = (Some(Incl(-3.0)), Some(Incl(3.0)));
/// Step-down heights (terrain edges, trial drops, the scheduled drop), m.
pub const STEP_DOWN_RANGE: Range = (Some(Incl(0.0)), Some(Incl(0.5)));
/// Floor slopes (the walker's global slope, a floor segment's slope relative to it, and their
/// sum on any segment), rad, positive downhill.
pub const SLOPE_RANGE: Range = (Some(Excl(-0.5)), Some(Excl(0.5)));
/// A floor segment's rise at its start (> 0 a step-up, < 0 a step-down), m.
pub const RISE_RANGE: Range = (Some(Incl(-0.5)), Some(Incl(0.5)));
/// Push-off impulses along the trailing leg (the walker's input, the largest learned action), N·s.
pub const PUSH_OFF_RANGE: Range = (Some(Incl(0.0)), Some(Incl(1.0)));
/// Most segments a floor profile may have (a longer one is refused before it is read whole).
pub const MAX_FLOOR_SEGMENTS: usize = 100_000;
/// Largest floor-profile document read, bytes (100,000 segments of 17-digit numbers fit).
pub const MAX_FLOOR_PROFILE_BYTES: usize = 16 << 20;
/// Integrator relative tolerance.
const RTOL_RANGE: Range = (Some(Incl(1e-14)), Some(Incl(1e-2)));
/// Heel-strike and fall angles, rad (below a right angle).
const PHI_MIN_RANGE: Range = (Some(Incl(0.0)), Some(Excl(1.5)));
const FALL_ANGLE_RANGE: Range = (Some(Excl(0.0)), Some(Excl(1.5)));
/// Probabilities and rates of Sarsa(λ).
const UNIT_INTERVAL: Range = (Some(Incl(0.0)), Some(Incl(1.0)));
const POSITIVE: Range = (Some(Excl(0.0)), None);
const NON_NEGATIVE: Range = (Some(Incl(0.0)), None);
const ANY: Range = (None, None);
/// A count from one to a thousand (actions, convergence steps, drops per trial).
const ONE_TO_THOUSAND: Range = (Some(Incl(1.0)), Some(Incl(1000.0)));
/// Starting action values of the linear agent, in reward units (the rewards are c − φ − ω_dv ≈ 5
/// a step and −100 a fall, so ±1000 bounds any useful start).
const INITIAL_Q_RANGE: Range = (Some(Incl(-1000.0)), Some(Incl(1000.0)));

/// A settable value as every adapter presents it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamSpec {
    /// Core name: the name a [`ParamError`] gives (by default the last segment of `key`; CLI
    /// flag `--name` with `-` for `_`).
    pub name: &'static str,
    /// Dotted key in the serde form of `SimConfig` (params files, the wasm configuration);
    /// `name[].field` for a field of each list entry; empty for an input.
    pub key: &'static str,
    /// What kind of value it is.
    pub kind: Kind,
    /// SI unit, Unicode (e.g. `N·m/rad`); empty when dimensionless.
    pub unit: &'static str,
    /// Lower end of the accepted range, if any.
    pub min: Option<Bound>,
    /// Upper end of the accepted range, if any.
    pub max: Option<Bound>,
    /// What the parameter is, in one line (no unit, no default: adapters add those); empty
    /// when the crate is built without the `param-docs` feature.
    pub doc: &'static str,
    /// Name of the FMU variable that sets it (`<k>` for a terrain slot's number); empty: none.
    pub fmu: &'static str,
    /// Whether the CLI has a flag `--name` for it (otherwise only a params file sets it).
    pub cli_flag: bool,
}

/// A row; the name is the key's last segment and the FMU variable has that name.
const fn row(key: &'static str, kind: Kind, unit: &'static str, range: Range, doc: &'static str) -> ParamSpec {
    let name = last_segment(key);
    ParamSpec { name, key, kind, unit, min: range.0, max: range.1, doc: kept(doc), fmu: name, cli_flag: false }
}

/// A doc line as the table keeps it: the line with the `param-docs` feature (the CLI's help, the
/// model descriptions, docs/parameters.md), empty without it (the wasm module, which never shows
/// them, is about 4 KB smaller gzipped without their text).
const fn kept(doc: &'static str) -> &'static str {
    if cfg!(feature = "param-docs") {
        doc
    } else {
        ""
    }
}

/// A real parameter that the CLI also sets by a flag.
const fn flag(key: &'static str, unit: &'static str, range: Range, doc: &'static str) -> ParamSpec {
    ParamSpec { cli_flag: true, ..row(key, Kind::Real, unit, range, doc) }
}

/// A real parameter set by params file and FMU variable only.
const fn real(key: &'static str, unit: &'static str, range: Range, doc: &'static str) -> ParamSpec {
    row(key, Kind::Real, unit, range, doc)
}

/// A whole-number parameter.
const fn count(key: &'static str, range: Range, doc: &'static str) -> ParamSpec {
    row(key, Kind::Integer, "", range, doc)
}

/// A real input the host sets while walking (no configuration key).
const fn input(
    name: &'static str,
    fmu: &'static str,
    unit: &'static str,
    range: Range,
    doc: &'static str,
) -> ParamSpec {
    ParamSpec { name, key: "", fmu, ..row("", Kind::Input, unit, range, doc) }
}

impl ParamSpec {
    /// The same row under another core name (its [`ParamError`] name).
    const fn named(self, name: &'static str) -> Self {
        Self { name, ..self }
    }

    /// The same row set by the FMU variable `fmu` (empty: none).
    const fn fmu(self, fmu: &'static str) -> Self {
        Self { fmu, ..self }
    }

    /// The same row with a CLI flag.
    const fn with_flag(self) -> Self {
        Self { cli_flag: true, ..self }
    }

    /// The unit in ASCII, as FMI's unit definitions spell it (`N.m/rad`, `kg.m2`, `m/s2`).
    pub fn unit_ascii(&self) -> String {
        self.unit.replace('·', ".").replace('²', "2")
    }

    /// Whether `x` lies in the range (relations to other parameters aside).
    pub fn admits(&self, x: f64) -> bool {
        let above = match self.min {
            None => true,
            Some(Incl(lo)) => x >= lo,
            Some(Excl(lo)) => x > lo,
        };
        let below = match self.max {
            None => true,
            Some(Incl(hi)) => x <= hi,
            Some(Excl(hi)) => x < hi,
        };
        x.is_finite() && above && below
    }

    /// The accepted range in words: `> 0`, `≥ 0`, `(−0.5, 0.5)`, `[0, 1]`, `≤ 10`, `any`.
    pub fn range_text(&self) -> String {
        let num = |x: f64| if x < 0.0 { format!("−{}", display(-x)) } else { display(x) };
        match (self.min, self.max) {
            (None, None) => "any".into(),
            (Some(Incl(lo)), None) => format!("≥ {}", num(lo)),
            (Some(Excl(lo)), None) => format!("> {}", num(lo)),
            (None, Some(Incl(hi))) => format!("≤ {}", num(hi)),
            (None, Some(Excl(hi))) => format!("< {}", num(hi)),
            (Some(lo), Some(hi)) => {
                let open = if matches!(lo, Incl(_)) { '[' } else { '(' };
                let close = if matches!(hi, Incl(_)) { ']' } else { ')' };
                format!("{open}{}, {}{close}", num(lo.value()), num(hi.value()))
            }
        }
    }

    /// What an accepted value is, after "must be": `in [0, 0.5] m`, `finite and > 0 s`, `finite`.
    pub fn rule(&self) -> String {
        let unit = if self.unit.is_empty() { String::new() } else { format!(" {}", self.unit) };
        match (self.min, self.max) {
            (None, None) => "finite".into(),
            (Some(_), Some(_)) => format!("in {}{unit}", self.range_text()),
            _ => format!("finite and {}{unit}", self.range_text()),
        }
    }

    /// `Ok` when `x` is in the range; otherwise the error naming this parameter and its range.
    pub fn check(&self, x: f64) -> Result<(), ParamError> {
        if self.admits(x) {
            Ok(())
        } else {
            Err(ParamError { name: self.name, value: x, rule: format!("must be {}", self.rule()).into() })
        }
    }

    /// [`ParamSpec::check`] for a count.
    pub fn check_count(&self, n: u32) -> Result<(), ParamError> {
        self.check(f64::from(n))
    }

    /// The start value of an input (the host has set nothing yet: no offset, no drop, no pulse).
    pub fn input_start(&self) -> Option<f64> {
        (self.kind == Kind::Input).then_some(0.0)
    }
}

/// A parameter value as a person writes it in a help text: 3, 0.3, 1e-9.
pub fn display(x: f64) -> String {
    if x != 0.0 && x.abs() < 1e-3 {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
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

/// The row at `i` of [`PARAMETERS`] (a compile error past its end), for the named rows below.
const fn at(i: usize) -> &'static ParamSpec {
    &PARAMETERS[i]
}

/// The walker's geometry and mass.
pub const LEG_LENGTH: &ParamSpec = at(0);
/// Foot radius.
pub const FOOT_RADIUS: &ParamSpec = at(1);
/// Leg mass.
pub const LEG_MASS: &ParamSpec = at(2);
/// Leg inertia.
pub const LEG_INERTIA: &ParamSpec = at(3);
/// Leg centre of mass.
pub const LEG_COM: &ParamSpec = at(4);
/// Hip mass.
pub const HIP_MASS: &ParamSpec = at(5);
/// Floor slope.
pub const SLOPE: &ParamSpec = at(6);
/// Gravity.
pub const GRAVITY: &ParamSpec = at(7);
/// PD gains and set-point.
pub const KP: &ParamSpec = at(8);
/// Derivative gain.
pub const KD: &ParamSpec = at(9);
/// Set-point φ_d.
pub const PHI_D: &ParamSpec = at(10);
/// Passive walking.
pub const PASSIVE: &ParamSpec = at(11);
/// Learning: pulse, trigger, convergence.
pub const PULSE_DURATION: &ParamSpec = at(12);
/// Trigger.
pub const TRIGGER: &ParamSpec = at(13);
/// Convergence threshold.
pub const CONVERGE_THRESHOLD: &ParamSpec = at(14);
/// Consecutive converged steps.
pub const CONVERGE_STEPS: &ParamSpec = at(15);
/// Sarsa(λ) learning rate.
pub const ALPHA: &ParamSpec = at(16);
/// Discount factor.
pub const GAMMA: &ParamSpec = at(17);
/// Trace decay.
pub const LAMBDA: &ParamSpec = at(18);
/// Exploration.
pub const EPSILON: &ParamSpec = at(19);
/// Boltzmann temperature.
pub const TEMPERATURE: &ParamSpec = at(20);
/// State grid and actions.
pub const STATE_MIN: &ParamSpec = at(21);
/// Upper end of the state grid.
pub const STATE_MAX: &ParamSpec = at(22);
/// State interval width.
pub const STATE_STEP: &ParamSpec = at(23);
/// Number of actions.
pub const N_ACTIONS: &ParamSpec = at(24);
/// Action spacing.
pub const ACTION_STEP: &ParamSpec = at(25);
/// Reward constant.
pub const REWARD_CONSTANT: &ParamSpec = at(26);
/// Failure reward.
pub const FAILURE_REWARD: &ParamSpec = at(27);
/// Duration bins.
pub const DURATION_BINS: &ParamSpec = at(28);
/// First duration bin edge.
pub const DURATION_MIN: &ParamSpec = at(29);
/// Duration bin width.
pub const DURATION_STEP: &ParamSpec = at(30);
/// Which agent learns.
pub const AGENT_KIND: &ParamSpec = at(31);
/// Trace kind.
pub const TRACES: &ParamSpec = at(32);
/// The linear agent's features.
pub const FEATURES: &ParamSpec = at(33);
/// Number of tilings.
pub const TILINGS: &ParamSpec = at(34);
/// Hash table size.
pub const HASH_SIZE: &ParamSpec = at(35);
/// Tile width of ω_dv.
pub const WIDTH_OMEGA_DV: &ParamSpec = at(36);
/// Tile width of the step duration.
pub const WIDTH_STEP_DURATION: &ParamSpec = at(37);
/// Tile width of the stance angle.
pub const WIDTH_STANCE_ANGLE: &ParamSpec = at(38);
/// Tile width of the inter-leg angle.
pub const WIDTH_INTER_LEG_ANGLE: &ParamSpec = at(39);
/// Tile width of the hip rate.
pub const WIDTH_HIP_RATE: &ParamSpec = at(40);
/// Options: contact, failure, integrator.
pub const PHI_MIN: &ParamSpec = at(41);
/// Fall angle.
pub const FALL_ANGLE: &ParamSpec = at(42);
/// Step time limit.
pub const STEP_TIME_LIMIT: &ParamSpec = at(43);
/// Scuffing as failure.
pub const SCUFF_IS_FAILURE: &ParamSpec = at(44);
/// Relative tolerance.
pub const RTOL: &ParamSpec = at(45);
/// Absolute tolerance.
pub const ATOL: &ParamSpec = at(46);
/// Largest step.
pub const MAX_STEP: &ParamSpec = at(47);
/// Trials.
pub const STEPS_BEFORE_DROP: &ParamSpec = at(48);
/// Step cap.
pub const MAX_STEPS: &ParamSpec = at(49);
/// Exploration trials.
pub const EXPLORE_TRIALS: &ParamSpec = at(50);
/// Drops per trial.
pub const DROPS_PER_TRIAL: &ParamSpec = at(51);
/// Shortest gap.
pub const DROP_GAP_MIN: &ParamSpec = at(52);
/// Longest gap.
pub const DROP_GAP_MAX: &ParamSpec = at(53);
/// Each trial drop.
pub const TRIAL_DROPS: &ParamSpec = at(54);
/// Terrain edge position.
pub const STEP_DOWN_POSITION: &ParamSpec = at(55);
/// Terrain edge height.
pub const STEP_DOWN_HEIGHT: &ParamSpec = at(56);
/// Simulation-level switches.
pub const RESTART_AFTER_FALL: &ParamSpec = at(57);
/// Trials end in every mode.
pub const END_TRIALS: &ParamSpec = at(58);
/// Controller mode.
pub const CONTROLLER_MODE: &ParamSpec = at(59);
/// Greedy tie-break.
pub const TIE_BREAK: &ParamSpec = at(60);
/// Inputs: the external set-point offset.
pub const EXTERNAL_OFFSET: &ParamSpec = at(61);
/// The scheduled step-down.
pub const SCHEDULED_STEP_DOWN: &ParamSpec = at(62);
/// The host's pulse.
pub const STEP_ACTION: &ParamSpec = at(63);
/// The walker's pulse amplitude (same range as the host's).
pub const PULSE_AMPLITUDE: &ParamSpec = at(64);
/// The scheduled floor step, signed.
pub const SCHEDULED_FLOOR_STEP: &ParamSpec = at(65);
/// What a step-up's face does to the swing foot.
pub const CONTACT_RULE: &ParamSpec = at(66);
/// The symmetric trigger |ω_dv| > trigger (learning extension).
pub const SYMMETRIC_TRIGGER: &ParamSpec = at(67);
/// Signed trial drops (mixed floors).
pub const SIGNED_DROPS: &ParamSpec = at(68);
/// The linear agent's starting value of Q(s, 0), no pulse.
pub const INITIAL_NO_PULSE: &ParamSpec = at(69);
/// The linear agent's starting value of Q(s, a) for the pulses a ≥ 1.
pub const INITIAL_PULSE: &ParamSpec = at(70);
/// What the learned action drives: the hip pulse or the push-off.
pub const ACTUATOR: &ParamSpec = at(71);
/// Spacing of the learned push-off actions, N·s.
pub const PUSH_OFF_STEP: &ParamSpec = at(72);
/// The push-off impulse along the trailing leg at each heel strike (input), N·s.
pub const PUSH_OFF: &ParamSpec = at(73);

/// A field of a floor segment: no `SimConfig` key (floors come from profile files and the
/// generator), so it stays out of [`PARAMETERS`]; `name` is the field's serde name.
const fn segment_field(name: &'static str, unit: &'static str, range: Range, doc: &'static str) -> ParamSpec {
    ParamSpec { name, key: "", fmu: "", ..row("", Kind::Real, unit, range, doc) }
}

/// A floor segment's start: where it begins along the walk (slope-frame x), m.
pub const SEGMENT_START: ParamSpec = segment_field("start", "m", ANY, "Start of a floor segment along the walk");
/// A floor segment's rise at its start, m.
pub const SEGMENT_RISE: ParamSpec =
    segment_field("rise", "m", RISE_RANGE, "Height step at a segment's start (> 0 a step-up, < 0 a step-down)");
/// A floor segment's slope relative to `walker.slope`, rad.
pub const SEGMENT_SLOPE: ParamSpec =
    segment_field("slope", "rad", SLOPE_RANGE, "Slope of a floor segment relative to walker.slope, positive downhill");

/// The table, grouped as the configuration is (walker, PD, learning, options, trials, switches),
/// then the inputs. The named constants above index it; a test holds names and indices together.
pub const PARAMETERS: &[ParamSpec] = &[
    flag("walker.leg_length", "m", POSITIVE, "Leg length from hip to sole L"),
    flag("walker.foot_radius", "m", NON_NEGATIVE, "Radius of the circular foot R (< leg_length)"),
    flag("walker.leg_mass", "kg", POSITIVE, "Mass of one leg m"),
    flag("walker.leg_inertia", "kg·m²", NON_NEGATIVE, "Inertia of one leg about its centre of mass I"),
    flag("walker.leg_com", "m", NON_NEGATIVE, "Distance c from the hip to a leg's centre of mass (≤ leg_length)"),
    flag("walker.hip_mass", "kg", NON_NEGATIVE, "Point mass M_h at the hip"),
    flag("walker.slope", "rad", SLOPE_RANGE, "Floor slope γ, positive downhill"),
    flag("walker.gravity", "m/s²", POSITIVE, "Gravitational acceleration g"),
    flag("pd.kp", "N·m/rad", NON_NEGATIVE, "Proportional gain kp of the PD hip controller"),
    flag("pd.kd", "N·m·s/rad", NON_NEGATIVE, "Derivative gain kd of the PD hip controller"),
    flag("pd.phi_d", "rad", SET_POINT_RANGE, "Desired hip angle φ_d (swing leg ahead)"),
    row("pd.passive", Kind::Flag, "", ANY, "No hip torque at all (passive dynamic walking, e.g. down a slope)").with_flag(),
    flag(
        "learning.pulse_duration",
        "s",
        (None, Some(Incl(10.0))),
        "Duration of the learning controller's set-point pulse (≤ 0: until the next heel strike)",
    ),
    real("learning.trigger", "rad/s", ANY, "The agent acts only when ω_dv exceeds this"),
    real(
        "learning.converge_threshold",
        "rad/s",
        POSITIVE,
        "A trial converges after consecutive steps with |ω_dv| below this",
    ),
    count(
        "learning.converge_steps",
        ONE_TO_THOUSAND,
        "Consecutive heel strikes with |omega_dv| < converge_threshold that end a trial as converged (back on the limit cycle)",
    ),
    real("learning.sarsa.alpha", "", (Some(Excl(0.0)), Some(Incl(1.0))), "Sarsa(λ) learning rate α"),
    real("learning.sarsa.gamma", "", UNIT_INTERVAL, "Sarsa(λ) discount factor γ per step"),
    real("learning.sarsa.lambda", "", UNIT_INTERVAL, "Eligibility trace decay λ"),
    real("learning.sarsa.epsilon", "", UNIT_INTERVAL, "Exploration probability ε (Max-Boltzmann)"),
    real("learning.sarsa.temperature", "", POSITIVE, "Boltzmann temperature T, in reward units"),
    real("learning.state_min", "rad/s", ANY, "Lower end of the agent's ω_dv grid (< state_max)").fmu(""),
    real("learning.state_max", "rad/s", ANY, "Upper end of the agent's ω_dv grid").fmu(""),
    real(
        "learning.state_step",
        "rad/s",
        POSITIVE,
        "Width of the omega_dv intervals of the agent's state over [state_min, state_max] (the paper: 0.1, 40 intervals; the recommended policy: 0.25, 16); a policy file must have as many rows",
    ),
    count("learning.n_actions", ONE_TO_THOUSAND, "Number of actions, φ_act = 0, action_step, 2·action_step, …")
        .fmu(""),
    real("learning.action_step", "rad", NON_NEGATIVE, "Spacing of the actions (the largest is within the set-point range)")
        .fmu(""),
    real("learning.reward_constant", "", ANY, "Reward constant c of a step, c − φ_act − ω_dv").fmu(""),
    real("learning.failure_reward", "", ANY, "Reward of a fall").fmu(""),
    count(
        "learning.duration_bins",
        (Some(Incl(1.0)), Some(Incl(20.0))),
        "Second state feature (extension): the last step's duration in this many bins; 1 = the paper's state (omega_dv only). The Q-table has (state_max - state_min) / state_step x duration_bins rows",
    ),
    real(
        "learning.duration_min",
        "s",
        POSITIVE,
        "Second state feature (extension, with duration_bins > 1): upper edge of the first step-duration bin",
    ),
    real("learning.duration_step", "s", POSITIVE, "Second state feature: width of the middle step-duration bins"),
    row("learning.agent_kind", Kind::Enumeration, "", ANY, "Which agent learns the pulses: the Q-table or linear Sarsa(λ) over tile-coded features")
        .with_flag(),
    row("learning.sarsa.traces", Kind::Enumeration, "", ANY, "Eligibility traces of the visited pair: replacing or accumulating").fmu("").with_flag(),
    row(
        "learning.linear.features",
        Kind::EnumerationSet,
        "",
        ANY,
        "The linear agent's state: 1 to 4 of the measured features omega_dv, step_duration, stance_angle, inter_leg_angle, hip_rate",
    )
    .fmu("").with_flag(),
    count(
        "learning.linear.tilings",
        (Some(Incl(1.0)), Some(Incl(64.0))),
        "Offset tilings of the linear agent's tile coder, a power of two; the step size is alpha / tilings",
    )
    .with_flag(),
    count(
        "learning.linear.hash_size",
        (Some(Incl(0.0)), Some(Incl(16_777_216.0))),
        "Hash the linear agent's tile indices into this many weights per action (0: dense, no hashing)",
    )
    .with_flag(),
    real("learning.linear.width_omega_dv", "rad/s", POSITIVE, "Tile width of the feature omega_dv").with_flag(),
    real("learning.linear.width_step_duration", "s", POSITIVE, "Tile width of the feature step_duration").with_flag(),
    real("learning.linear.width_stance_angle", "rad", POSITIVE, "Tile width of the feature stance_angle").with_flag(),
    real("learning.linear.width_inter_leg_angle", "rad", POSITIVE, "Tile width of the feature inter_leg_angle").with_flag(),
    real("learning.linear.width_hip_rate", "rad/s", POSITIVE, "Tile width of the feature hip_rate").with_flag(),
    flag("options.phi_min", "rad", PHI_MIN_RANGE, "A heel strike needs the hip angle above this"),
    flag("options.fall_angle", "rad", FALL_ANGLE_RANGE, "Stance angle beyond which the walker has fallen forward"),
    flag("options.step_time_limit", "s", POSITIVE, "A step lasting longer than this has failed"),
    row(
        "options.scuff_is_failure",
        Kind::Flag,
        "",
        ANY,
        "Count the swing sole passing below the floor mid-swing (scuffing) as a fall",
    )
    .with_flag(),
    flag("options.rtol", "", RTOL_RANGE, "Relative tolerance of the DOP853 integrator"),
    flag("options.atol", "", (Some(Excl(0.0)), Some(Incl(1e-2))), "Absolute tolerance of the integrator (rad and rad/s)"),
    flag("options.max_step", "s", (Some(Incl(1e-6)), Some(Incl(1.0))), "Largest integrator step"),
    count(
        "trial.steps_before_drop",
        (Some(Incl(0.0)), ONE_TO_THOUSAND.1),
        "Heel strikes of a trial before its step-down is applied (>= 1 for the first trial)",
    ),
    count(
        "trial.max_steps",
        (Some(Incl(1.0)), Some(Incl(100_000.0))),
        "A trial that neither falls nor converges ends after this many steps (truncated)",
    )
    .fmu("trial_max_steps"),
    count(
        "trial.explore_trials",
        NON_NEGATIVE,
        "While learning, exploration epsilon is set to 0 once this many trials have finished (0 = keep exploring)",
    ),
    count("trial.drops_per_trial", ONE_TO_THOUSAND, "Step-downs per trial (paper: 1)").fmu(""),
    real(
        "trial.drop_gap_min",
        "s",
        (Some(Incl(0.0)), Some(Incl(100.0))),
        "Shortest gap between a landing on a lowered floor and the next drop",
    )
    .fmu(""),
    real("trial.drop_gap_max", "s", (Some(Incl(0.0)), Some(Incl(100.0))), "Longest such gap (≥ drop_gap_min)").fmu(""),
    real("trial_drops", "m", STEP_DOWN_RANGE, "Step-down met by every (re)started trial after steps_before_drop steps")
        .fmu("trial_step_down"),
    real("terrain[].position", "m", ANY, "Position of a terrain edge along the walk (x of the landing foot)")
        .named("step_down.position")
        .fmu("step_down_<k>_position"),
    real("terrain[].height", "m", STEP_DOWN_RANGE, "How much lower the floor is beyond a terrain edge")
        .named("step_down.height")
        .fmu("step_down_<k>_height"),
    row(
        "restart_after_fall",
        Kind::Flag,
        "",
        ANY,
        "After a fall start a new trial on the limit cycle (trial_count increases); excludes stop_on_fall",
    ),
    row(
        "end_trials",
        Kind::Flag,
        "",
        ANY,
        "Trials end on convergence and at trial_max_steps in every controller_mode (default: only in mode 2); trial_end tells how each ended and a new trial starts on the limit cycle",
    ),
    row("mode", Kind::Enumeration, "", ANY, "How the hip set-point is chosen").named("controller_mode").fmu("controller_mode"),
    row("learning.sarsa.tie_break", Kind::Enumeration, "", ANY, "How greedy ties are broken"),
    input(
        "external_offset",
        "set_point_offset",
        "rad",
        SET_POINT_RANGE,
        "Offset added to the hip set-point phi_d; used in controller_mode 3 only",
    ),
    input(
        "step_down_height",
        "step_down_height",
        "m",
        STEP_DOWN_RANGE,
        "Step-down under the next landing foot: a change to a value > 0 (seen at the start of a doStep) lowers the floor at the next heel strike",
    ),
    input(
        "step_action",
        "step_action",
        "rad",
        SET_POINT_RANGE,
        "Set-point pulse phi_act of the step that starts at the heel strike where fmi2DoStep stopped (controller_mode 3 with stop_at_heel_strike): applied from that heel strike for pulse_duration and charged in that step's reward 5 - phi_act - omega_dv by the core's trial state machine; read at the start of each fmi2DoStep that begins at a heel strike",
    ),
    input("pulse.amplitude", "", "rad", SET_POINT_RANGE, "Amplitude φ_act of a set-point pulse the host puts in effect"),
    input(
        "floor_step",
        "floor_step",
        "m",
        RISE_RANGE,
        "Floor step under the next landing foot (> 0 a step-up, < 0 a step-down): a change to a non-zero value (seen at the start of a doStep) changes the floor at the next heel strike",
    ),
    row(
        "options.contact_rule",
        Kind::Enumeration,
        "",
        ANY,
        "What a step-up's vertical face does to the swing foot: footholds (ignored, the floor counts only where a foot lands) or faces (a swing sole passing a face below its top trips)",
    )
    .with_flag(),
    row(
        "learning.symmetric_trigger",
        Kind::Flag,
        "",
        ANY,
        "Symmetric trigger (extension): the agent acts when |omega_dv| exceeds the trigger, also after slow steps (false: the paper's omega_dv > trigger)",
    )
    .fmu("")
    .with_flag(),
    row(
        "trial.signed_drops",
        Kind::Flag,
        "",
        ANY,
        "Mixed floors (extension): each trial drop is a step-down or, with probability 1/2, a step-up of the same height",
    )
    .fmu("")
    .with_flag(),
    real(
        "learning.linear.initial_no_pulse",
        "",
        INITIAL_Q_RANGE,
        "Starting value of the linear agent's Q(s, 0) (no pulse, PD alone) in every state, in reward units: each weight of action 0 starts at this / tilings (0: zero start)",
    )
    .fmu("")
    .with_flag(),
    real(
        "learning.linear.initial_pulse",
        "",
        INITIAL_Q_RANGE,
        "Starting value of the linear agent's Q(s, a) for every pulse a >= 1 in every state, in reward units (0: zero start)",
    )
    .fmu("")
    .with_flag(),
    row(
        "learning.actuator",
        Kind::Enumeration,
        "",
        ANY,
        "What the learned action drives (extension): hip_pulse (the paper's set-point pulse) or push_off (an impulse along the trailing leg just before the next heel strike); the reward charges action a as a * action_step either way",
    )
    .fmu("")
    .with_flag(),
    real(
        "learning.push_off_step",
        "N·s",
        (Some(Excl(0.0)), Some(Incl(1.0))),
        "Spacing of the push-off actions (learning.actuator push_off): action a pushes a * push_off_step",
    )
    .fmu("")
    .with_flag(),
    input(
        "push_off",
        "push_off",
        "N·s",
        PUSH_OFF_RANGE,
        "Push-off impulse along the trailing leg just before each heel strike (extension; 0: none), until changed; a learning controller with learning.actuator push_off sets it at each heel strike",
    ),
];

/// The entry whose serde key is `key`.
pub fn find_key(key: &str) -> Option<&'static ParamSpec> {
    PARAMETERS.iter().find(|p| !p.key.is_empty() && p.key == key)
}

/// The entry whose core name is `name`.
pub fn find(name: &str) -> Option<&'static ParamSpec> {
    PARAMETERS.iter().find(|p| p.name == name)
}

/// The entry set by the FMU variable `fmu` (`step_down_<k>_height` for any slot's).
pub fn find_fmu(fmu: &str) -> Option<&'static ParamSpec> {
    PARAMETERS.iter().find(|p| !p.fmu.is_empty() && p.fmu == fmu)
}

/// The FMU variable(s) that set the core parameter `name` (from a [`ParamError`]); `name`
/// itself when the table has no FMU variable for it.
pub fn fmu_name_of(name: &str) -> &str {
    find(name).map(|p| p.fmu).filter(|f| !f.is_empty()).unwrap_or(name)
}
