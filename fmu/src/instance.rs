//! One FMU instance in safe Rust: variables, initialisation, communication steps, FMU states.
//! The C functions (`ffi`, `fmi3::ffi`) check pointers and the state machine, then call these.

use crate::fmi2::model_description::guid;
use crate::logging::{Category, Logger};
use crate::machine::State;
use crate::state::{decode, encode, Header};
use crate::variables::{by_name, by_vr, fmu_name_of_core_param, Access, Causality, Values, VarType, Variable};
use biped_core::physics::terrain::{Segment, Terrain};
use biped_core::sim::simulation::ControllerMode;
use biped_core::util::files::{read_text, FileKind};
use biped_core::{Observation, SimEvent, Simulation, SimulationError};
use fmi_sys::fmi2::{
    fmi2CallbackFunctions, fmi2Status, fmi2Status_fmi2Discard, fmi2Status_fmi2Error, fmi2Status_fmi2Warning,
};
use std::ffi::CString;
use std::path::{Path, PathBuf};

/// Marks a live instance (checked on every call).
pub const INSTANCE_MAGIC: u64 = 0x4249_5045_445f_464d; // "BIPED_FM"
/// Relative tolerance on communication points: |t − time| ≤ `TIME_TOLERANCE` · max(1, |time|).
pub const TIME_TOLERANCE: f64 = 1e-9;
/// Name of the shipped policy in the FMU's resources.
pub const POLICY_RESOURCE: &str = "policy.json";

/// A failed (or discarded / warned) call: the status to return and the message to log.
#[derive(Debug, Clone, PartialEq)]
pub struct Fail {
    /// fmi2Warning, fmi2Discard, fmi2Error or fmi2Fatal.
    pub status: fmi2Status,
    /// What happened (logged under the status's category); empty for an early return the
    /// host asked for (`stop_at_heel_strike`), which is not logged as a status.
    pub message: String,
}

/// Result of an instance operation.
pub type Res<T = ()> = Result<T, Fail>;

/// An fmi2Error with a message.
pub fn error(message: impl Into<String>) -> Fail {
    Fail { status: fmi2Status_fmi2Error, message: message.into() }
}

/// An FMU state handed to the host (`fmi2FMUstate` points to one of these).
#[derive(Debug, Default)]
pub struct FmuState {
    /// The serialized state (see [`crate::state`]).
    pub bytes: Vec<u8>,
}

/// One FMU instance.
#[derive(Debug)]
pub struct Instance {
    /// [`INSTANCE_MAGIC`] while alive.
    pub magic: u64,
    /// The host's logger and this instance's log filter.
    pub logger: Logger,
    /// State-machine state.
    pub state: State,
    guid: String,
    resources: Resources,
    values: Values,
    start_time: f64,
    stop_time: Option<f64>,
    time: f64,
    last_successful_time: f64,
    terminate_requested: bool,
    sim: Option<Simulation>,
    /// Outputs of the current simulation state, computed when first read (None: not yet).
    obs: Option<Observation>,
    applied_step_down: f64,
    /// `floor_step` last seen at the start of a step, m.
    applied_floor_step: f64,
    /// `set_point_offset` last passed to the core, rad (NaN: pass it at the next step).
    applied_offset: f64,
    /// `push_off` last passed to the core, N·s (None: pass it at the next step); passed only
    /// when it changes, so a learning agent's own push-offs (`learning.actuator` push_off) stand.
    applied_push_off: Option<f64>,
    events: Vec<SimEvent>,
    strings: Vec<CString>,
    states: Vec<*mut FmuState>,
}

/// The FMU's resources directory, and why there is none when the host gave nothing usable
/// (messages name the host's argument: `fmuResourceLocation` in FMI 2.0, `resourcePath` in FMI 3.0).
#[derive(Debug, Clone, PartialEq)]
pub struct Resources {
    /// The directory (None: not given, or not usable).
    pub dir: Option<PathBuf>,
    /// Why there is no directory, naming the argument (None when there is one).
    pub problem: Option<String>,
    /// The host gave a location that is unusable (logged as a warning at instantiation; a
    /// missing one is legal and only matters when a resource is needed).
    pub unusable: bool,
}

impl Resources {
    fn checked(field: &str, given: Option<&str>, dir: Option<PathBuf>, what: &str) -> Self {
        let Some(given) = given.filter(|g| !g.is_empty()) else {
            let problem = format!("{field} is NULL, empty or not valid UTF-8");
            return Self { dir: None, problem: Some(problem), unusable: false };
        };
        match dir {
            Some(d) if d.is_dir() => Self { dir: Some(d), problem: None, unusable: false },
            Some(_) => {
                Self { dir: None, problem: Some(format!("{field} `{given}` is not a directory")), unusable: true }
            }
            None => Self { dir: None, problem: Some(format!("{field} `{given}` {what}")), unusable: true },
        }
    }

    /// FMI 2.0's `fmuResourceLocation`: a `file:` URI of a local directory.
    pub fn from_fmi2_uri(location: Option<&str>) -> Self {
        let dir = location.and_then(path_from_file_uri);
        Self::checked("fmuResourceLocation", location, dir, "is not a local file: URI")
    }

    /// FMI 3.0's `resourcePath`: the absolute path of a local directory.
    pub fn from_fmi3_path(path: Option<&str>) -> Self {
        Self::checked("resourcePath", path, path.map(PathBuf::from), "is not a directory")
    }

    fn problem(&self) -> &str {
        self.problem.as_deref().unwrap_or("there is no resource directory")
    }
}

/// The directory of a `file:` URI (`file:///a/b`, `file://localhost/a/b`, `file:/a/b`), percent-decoded.
pub fn path_from_file_uri(uri: &str) -> Option<PathBuf> {
    let rest = uri.strip_prefix("file:")?;
    let path = if let Some(r) = rest.strip_prefix("//") {
        // Authority: empty or localhost.
        let slash = r.find('/')?;
        let host = &r[..slash];
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return None;
        }
        &r[slash..]
    } else {
        rest
    };
    let bytes = path.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    let s = String::from_utf8(out).ok()?;
    // `file:///C:/dir` names the Windows path `C:/dir` (RFC 8089, appendix E.2).
    #[cfg(windows)]
    let s = match s.as_bytes() {
        [b'/', drive, b':', ..] if drive.is_ascii_alphabetic() => s[1..].to_string(),
        _ => s,
    };
    if s.is_empty() {
        return None;
    }
    Some(PathBuf::from(s))
}

fn describe_sim_error(e: &SimulationError) -> String {
    match e {
        SimulationError::Param(p) => {
            let fmu = fmu_name_of_core_param(p.name);
            format!("invalid parameter `{fmu}` = {}: {}", p.value, p.rule)
        }
        other => other.to_string(),
    }
}

impl Instance {
    /// A new instance (after fmi2Instantiate's argument checks).
    pub fn new(
        name: &str,
        callbacks: fmi2CallbackFunctions,
        logging_on: bool,
        resource_location: Option<&str>,
    ) -> Self {
        let logger = Logger::new(callbacks, name, logging_on);
        Self::with_logger(logger, Resources::from_fmi2_uri(resource_location), guid())
    }

    /// A new instance over any logger (the FMI 3.0 adapter passes its own), its resources
    /// (an unusable location is logged as a warning: only the shipped policy needs it) and the
    /// interface identity written into and checked in FMU states (the FMI 2.0 GUID or the FMI
    /// 3.0 instantiation token).
    pub fn with_logger(logger: Logger, resources: Resources, interface_id: String) -> Self {
        if let (true, Some(problem)) = (resources.unusable, &resources.problem) {
            logger.log(
                fmi2Status_fmi2Warning,
                Category::StatusWarning,
                &format!("{problem}; ignored (the shipped policy is unavailable, an absolute policy_file works)"),
            );
        }
        Self {
            magic: INSTANCE_MAGIC,
            logger,
            state: State::Instantiated,
            guid: interface_id,
            resources,
            values: Values::default(),
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
            last_successful_time: 0.0,
            terminate_requested: false,
            sim: None,
            obs: None,
            applied_step_down: 0.0,
            applied_floor_step: 0.0,
            applied_offset: f64::NAN,
            applied_push_off: None,
            events: Vec::new(),
            strings: Vec::new(),
            states: Vec::new(),
        }
    }

    /// The parameters and inputs.
    pub fn values(&self) -> &Values {
        &self.values
    }

    /// The running simulation (after initialisation).
    pub fn simulation(&self) -> Option<&Simulation> {
        self.sim.as_ref()
    }

    /// FMU time (the next expected communication point), s.
    pub fn time(&self) -> f64 {
        self.time
    }

    // ----- experiment and initialisation -----

    /// fmi2SetupExperiment.
    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Res {
        if !start.is_finite() {
            return Err(error(format!("startTime must be finite, got {start}")));
        }
        if let Some(s) = stop {
            if !s.is_finite() || s < start {
                return Err(error(format!("stopTime must be finite and >= startTime ({start}), got {s}")));
            }
        }
        if let Some(t) = tolerance {
            if !(t.is_finite() && t > 0.0) {
                return Err(error(format!("tolerance must be finite and > 0, got {t}")));
            }
            self.logger.debug(Category::Events, || {
                format!("tolerance {t} ignored: the integrator uses the parameters rtol and atol")
            });
        }
        self.start_time = start;
        self.stop_time = stop;
        self.time = start;
        self.last_successful_time = start;
        Ok(())
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Res {
        self.state = State::InitializationMode;
        Ok(())
    }

    /// The file a String parameter `var` names: absolute, a `file:` URI, or relative to the
    /// FMU's resources (never leaving them).
    fn resource_path(&self, var: &str, file: &str) -> Res<PathBuf> {
        let p = if let Some(uri_path) = file.strip_prefix("file:").and_then(|_| path_from_file_uri(file)) {
            uri_path
        } else {
            PathBuf::from(file)
        };
        if p.is_absolute() {
            return Ok(p);
        }
        // A relative path names a file of the FMU's own resources; `..` would leave them.
        if p.components().any(|c| matches!(c, std::path::Component::ParentDir)) {
            return Err(error(format!(
                "{var} `{file}` is relative and contains `..`: a relative path names a file \
                 under the FMU's resources/ and may not leave it (give an absolute path or a file: URI \
                 for a file elsewhere)"
            )));
        }
        match &self.resources.dir {
            Some(dir) => Ok(dir.join(p)),
            None => Err(error(format!(
                "{var} `{file}` is relative but the FMU has no resource directory ({})",
                self.resources.problem()
            ))),
        }
    }

    /// The segments of the floor profile `file` (empty: a level floor), read as a policy file
    /// is (bounded) and checked by the core; the error names the file and the field.
    fn read_floor(&self, file: &str) -> Result<Vec<Segment>, String> {
        if file.is_empty() {
            return Ok(Vec::new());
        }
        let path = self.resource_path("floor_profile", file).map_err(|f| f.message)?;
        let text = read_text(&path, FileKind::FloorProfile).map_err(|e| format!("floor_profile: {e}"))?;
        let floor = Terrain::from_json(&text).map_err(|e| format!("floor_profile `{}`: {e}", path.display()))?;
        self.logger.debug(Category::Events, || {
            format!("read the floor profile {} ({} segments)", path.display(), floor.segments().len())
        });
        Ok(floor.segments().to_vec())
    }

    fn load_policy(&self, sim: &mut Simulation, path: &Path, what: &str) -> Res {
        // Bounded: a device, a FIFO or a huge file is refused before it is read (issue 23).
        let text = read_text(path, FileKind::Policy).map_err(|e| error(format!("{what}: {e}")))?;
        sim.load_policy_json(&text).map_err(|e| error(format!("{what} `{}`: {e}", path.display())))?;
        self.logger.debug(Category::Events, || format!("loaded the policy {}", path.display()));
        Ok(())
    }

    /// Builds the simulation from the current parameters if it is not built yet.
    fn ensure_sim(&mut self) -> Res {
        if self.sim.is_some() {
            return Ok(());
        }
        let v = &self.values;
        if v.stop_on_fall && v.config.restart_after_fall {
            return Err(error(
                "invalid parameter combination: `stop_on_fall` and `restart_after_fall` are both true \
                 (a fall can either stop the simulation or restart a trial)",
            ));
        }
        let config = v.sim_config();
        let mut sim = Simulation::new(config).map_err(|e| error(describe_sim_error(&e)))?;
        if !v.policy_file.is_empty() {
            let path = self.resource_path("policy_file", &v.policy_file.clone())?;
            self.load_policy(&mut sim, &path, "policy_file")?;
        } else if v.config.mode == ControllerMode::Learned {
            let dir = self.resources.dir.as_ref().ok_or_else(|| {
                error(format!(
                    "controller_mode 1 needs the shipped policy but {}; set policy_file to a Q-table file",
                    self.resources.problem()
                ))
            })?;
            let path = dir.join(POLICY_RESOURCE);
            self.load_policy(&mut sim, &path, "the shipped policy")?;
        }
        self.obs = None;
        self.applied_offset = f64::NAN;
        self.applied_push_off = None;
        self.sim = Some(sim);
        Ok(())
    }

    fn apply_inputs(&mut self) -> Res {
        let Some(sim) = self.sim.as_mut() else { return Err(error("no simulation (internal error)")) };
        let v = &self.values;
        if v.set_point_offset != self.applied_offset {
            sim.set_external_offset(v.set_point_offset).map_err(|e| error(format!("set_point_offset: {e}")))?;
            self.applied_offset = v.set_point_offset;
        }
        let h = v.step_down_height;
        if h != self.applied_step_down {
            if h > 0.0 {
                sim.schedule_step_down(h).map_err(|e| error(format!("step_down_height: {e}")))?;
                let t = self.time;
                self.logger.debug(Category::Events, || {
                    format!("t = {t} s: step-down of {h} m scheduled under the next landing foot")
                });
            }
            self.applied_step_down = h;
        }
        let rise = v.floor_step;
        if rise != self.applied_floor_step {
            if rise != 0.0 {
                sim.schedule_floor_step(rise).map_err(|e| error(format!("floor_step: {e}")))?;
                let t = self.time;
                self.logger.debug(Category::Events, || {
                    format!("t = {t} s: floor step of {rise} m scheduled under the next landing foot")
                });
            }
            self.applied_floor_step = rise;
        }
        let push = v.push_off;
        if self.applied_push_off != Some(push) {
            sim.set_push_off(push).map_err(|e| error(format!("push_off: {e}")))?;
            self.applied_push_off = Some(push);
        }
        Ok(())
    }

    /// fmi2ExitInitializationMode: builds the core simulation from the collected parameters.
    pub fn exit_initialization_mode(&mut self) -> Res {
        self.ensure_sim().map_err(|f| error(format!("fmi2ExitInitializationMode: {}", f.message)))?;
        self.applied_step_down = 0.0;
        self.applied_floor_step = 0.0;
        self.apply_inputs()?;
        self.obs = None;
        self.time = self.start_time;
        self.last_successful_time = self.start_time;
        self.terminate_requested = false;
        self.state = State::StepComplete;
        Ok(())
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Res {
        self.state = State::Terminated;
        Ok(())
    }

    /// fmi2Reset: back to the state after fmi2Instantiate (start values, no simulation); the
    /// logging settings and the FMU states the host holds are kept.
    pub fn reset(&mut self) -> Res {
        self.values = Values::default();
        self.start_time = 0.0;
        self.stop_time = None;
        self.time = 0.0;
        self.last_successful_time = 0.0;
        self.terminate_requested = false;
        self.sim = None;
        self.obs = None;
        self.applied_step_down = 0.0;
        self.applied_floor_step = 0.0;
        self.applied_offset = f64::NAN;
        self.applied_push_off = None;
        self.events.clear();
        self.strings.clear();
        self.state = State::Instantiated;
        Ok(())
    }

    // ----- variables -----

    /// The variable `vr` if it has type `ty` (the fast path of every get/set).
    #[inline]
    fn find(vr: u32, ty: VarType) -> Option<&'static Variable> {
        by_vr(vr).filter(|v| v.var_type() == ty)
    }

    #[cold]
    fn lookup(vr: u32, ty: VarType) -> Result<&'static Variable, String> {
        match by_vr(vr) {
            None => Err(format!("unknown value reference {vr}")),
            Some(v) if v.var_type() != ty => Err(format!(
                "value reference {vr} is the {} variable `{}`, not a {} variable",
                v.var_type().xml(),
                v.name,
                ty.xml()
            )),
            Some(v) => Ok(v),
        }
    }

    fn check_settable(&self, v: &Variable) -> Result<(), String> {
        match v.causality {
            Causality::Output => Err(format!("`{}` is an output and cannot be set", v.name)),
            Causality::Parameter if !matches!(self.state, State::Instantiated | State::InitializationMode) => {
                Err(format!(
                    "`{}` is a fixed parameter: it can only be set before fmi2ExitInitializationMode (state is {})",
                    v.name,
                    self.state.name()
                ))
            }
            _ => Ok(()),
        }
    }

    fn check_number(v: &Variable, x: f64) -> Result<(), String> {
        if !x.is_finite() {
            Err(format!("value {x} for `{}` is not finite", v.name))
        } else if !v.in_range(x) {
            Err(format!("value {x} for `{}` is outside its range {}", v.name, v.range_text()))
        } else {
            Ok(())
        }
    }

    /// Validates a whole batch, then applies it (nothing changes on error).
    fn set_batch<T: Copy>(
        &mut self,
        func: &str,
        ty: VarType,
        vrs: &[u32],
        vals: &[T],
        check: impl Fn(&Variable, T) -> Result<(), String>,
        apply: impl Fn(&Variable, &mut Values, T),
    ) -> Res {
        let mut vars = Vec::with_capacity(vrs.len());
        for (i, (&vr, &x)) in vrs.iter().zip(vals).enumerate() {
            let v = Self::lookup(vr, ty)
                .and_then(|v| self.check_settable(v).map(|_| v))
                .and_then(|v| check(v, x).map(|_| v))
                .map_err(|m| error(format!("{func}: element {i}: {m}; no value was changed")))?;
            vars.push(v);
        }
        let mut params_changed = false;
        for (v, &x) in vars.iter().zip(vals) {
            apply(v, &mut self.values, x);
            params_changed |= v.causality == Causality::Parameter;
        }
        if params_changed {
            // Rebuilt from the new parameters when needed (initialisation, outputs read in init mode).
            self.sim = None;
        }
        Ok(())
    }

    /// fmi2SetReal.
    pub fn set_real(&mut self, vrs: &[u32], vals: &[f64]) -> Res {
        self.set_batch("fmi2SetReal", VarType::Real, vrs, vals, Self::check_number, |v, vals, x| {
            if let Access::Real(_, set) = v.access {
                set(vals, x);
            }
        })
    }

    /// fmi2SetInteger.
    pub fn set_integer(&mut self, vrs: &[u32], vals: &[i32]) -> Res {
        self.set_batch(
            "fmi2SetInteger",
            VarType::Integer,
            vrs,
            vals,
            |v, x| Self::check_number(v, f64::from(x)),
            |v, vals, x| {
                if let Access::Integer(_, set) = v.access {
                    set(vals, x);
                }
            },
        )
    }

    /// fmi2SetBoolean (any non-zero value is true).
    pub fn set_boolean(&mut self, vrs: &[u32], vals: &[i32]) -> Res {
        self.set_batch(
            "fmi2SetBoolean",
            VarType::Boolean,
            vrs,
            vals,
            |_, _| Ok(()),
            |v, vals, x| {
                if let Access::Boolean(_, set) = v.access {
                    set(vals, x != 0);
                }
            },
        )
    }

    /// fmi2SetString; `vals[i]` is `Err` when the host passed NULL or invalid UTF-8. A floor
    /// profile is read and checked here, before anything changes.
    pub fn set_string(&mut self, vrs: &[u32], vals: &[Result<String, &'static str>]) -> Res {
        let floor_vr = by_name("floor_profile").map(|v| v.vr);
        let mut floor = None;
        for (i, (&vr, val)) in vrs.iter().zip(vals).enumerate() {
            // A profile is read only where it may be set (otherwise the batch below refuses).
            let settable = by_vr(vr).is_some_and(|v| self.check_settable(v).is_ok());
            if let (true, true, Ok(file)) = (Some(vr) == floor_vr, settable, val) {
                let segments = self
                    .read_floor(file)
                    .map_err(|m| error(format!("fmi2SetString: element {i}: {m}; no value was changed")))?;
                floor = Some(segments);
            }
        }
        let idx: Vec<usize> = (0..vals.len()).collect();
        self.set_batch(
            "fmi2SetString",
            VarType::String,
            vrs,
            &idx,
            |v, i| vals[i].as_ref().map(|_| ()).map_err(|e| format!("value for `{}` {e}", v.name)),
            |v, values, i| {
                if let (Access::String(_, set), Ok(s)) = (v.access, &vals[i]) {
                    set(values, s.clone());
                }
            },
        )?;
        if let Some(segments) = floor {
            self.values.config.floor = segments;
        }
        Ok(())
    }

    /// Makes outputs readable: in initialisation mode they are computed from the current parameters.
    fn outputs_ready(&mut self, func: &str) -> Res {
        if self.sim.is_none() {
            if self.state == State::InitializationMode {
                return self
                    .ensure_sim()
                    .map_err(|f| error(format!("{func}: outputs cannot be computed: {}", f.message)));
            }
            return Err(error(format!("{func}: outputs are not computed yet (state {})", self.state.name())));
        }
        Ok(())
    }

    fn get_batch<T>(
        &mut self,
        func: &str,
        ty: VarType,
        vrs: &[u32],
        out: &mut [T],
        read: impl Fn(&Variable, &Values, &Observation) -> T,
    ) -> Res {
        // Two passes (check everything, then read) without allocating.
        let mut need_outputs = false;
        for (i, &vr) in vrs.iter().enumerate() {
            match Self::find(vr, ty) {
                Some(v) => need_outputs |= v.causality == Causality::Output,
                None => {
                    let m = Self::lookup(vr, ty).err().unwrap_or_default();
                    return Err(error(format!("{func}: element {i}: {m}")));
                }
            }
        }
        let obs = if need_outputs {
            self.outputs_ready(func)?;
            match (self.obs, &self.sim) {
                (Some(o), _) => o,
                (None, Some(sim)) => *self.obs.insert(sim.observe()),
                (None, None) => return Err(error(format!("{func}: no simulation (internal error)"))),
            }
        } else {
            Observation::default()
        };
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            if let Some(v) = Self::find(vr, ty) {
                *slot = read(v, &self.values, &obs);
            }
        }
        Ok(())
    }

    /// fmi2GetReal.
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Res {
        self.get_batch("fmi2GetReal", VarType::Real, vrs, out, |v, vals, obs| match v.access {
            Access::Real(get, _) => get(vals),
            Access::RealOut(get) => get(obs),
            _ => f64::NAN,
        })
    }

    /// fmi2GetInteger.
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Res {
        self.get_batch("fmi2GetInteger", VarType::Integer, vrs, out, |v, vals, obs| match v.access {
            Access::Integer(get, _) => get(vals),
            Access::IntegerOut(get) => get(obs),
            _ => 0,
        })
    }

    /// fmi2GetBoolean (writes 1 / 0).
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> Res {
        self.get_batch("fmi2GetBoolean", VarType::Boolean, vrs, out, |v, vals, obs| {
            i32::from(match v.access {
                Access::Boolean(get, _) => get(vals),
                Access::BooleanOut(get) => get(obs),
                _ => false,
            })
        })
    }

    /// fmi2GetString: the returned C strings stay valid until the next fmi2GetString call.
    pub fn get_string(&mut self, vrs: &[u32]) -> Res<Vec<*const std::ffi::c_char>> {
        let mut texts: Vec<String> = vec![String::new(); vrs.len()];
        self.get_batch("fmi2GetString", VarType::String, vrs, &mut texts, |v, vals, _| match v.access {
            Access::String(get, _) => get(vals).to_string(),
            _ => String::new(),
        })?;
        self.strings = texts.iter().map(|s| crate::logging::to_cstring(s)).collect();
        Ok(self.strings.iter().map(|c| c.as_ptr()).collect())
    }

    // ----- stepping -----

    fn log_events(&self, t0: f64, core_t0: f64) {
        if !self.logger.enabled(Category::Events) {
            return;
        }
        let at = |core_t: f64| t0 + (core_t - core_t0);
        for e in &self.events {
            let msg = match e {
                SimEvent::HeelStrike { strike, omega_dv, phi_act } => format!(
                    "t = {:.6} s: heel strike {} (step length {:.4} m, drop {:.4} m), omega_dv = {:.4} rad/s, phi_act = {:.2} rad",
                    at(strike.time),
                    strike.step,
                    strike.step_length,
                    strike.drop,
                    omega_dv,
                    phi_act
                ),
                SimEvent::Fall(f) => {
                    format!("t = {:.6} s: the walker fell ({:?}: {:?})", at(f.time), f.kind, f.cause)
                }
                SimEvent::TrialEnded(s) => format!(
                    "trial {} ended after {} steps (drop {} m, average reward {:.3}, fell: {}, converged: {})",
                    s.index + 1,
                    s.steps,
                    s.drop,
                    s.average_reward,
                    s.fell(),
                    s.converged
                ),
            };
            self.logger.log(fmi_sys::fmi2::fmi2Status_fmi2OK, Category::Events, &msg);
        }
    }

    /// fmi2DoStep from `t` (must match the FMU time) over `h` > 0 seconds.
    /// With `stop_at_heel_strike` it ends at the next heel strike (or fall) with fmi2Discard and
    /// an empty message, `fmi2LastSuccessfulTime` holding its exact time.
    pub fn do_step(&mut self, t: f64, h: f64) -> Res {
        match self.step_stopping(t, h, false, self.values.stop_at_heel_strike)? {
            Some(_) => Err(Fail { status: fmi2Status_fmi2Discard, message: String::new() }),
            None => Ok(()),
        }
    }

    /// A communication step from `t` over `h` > 0 s. With `return_early` (FMI 3.0 early return)
    /// it ends at the first heel strike or fall strictly inside the step and returns that time,
    /// s; `None` when the step reached `t + h`. (FMI 3.0 has early return for what the FMI 2.0
    /// parameter `stop_at_heel_strike` does, so the parameter does not act here.)
    pub fn step(&mut self, t: f64, h: f64, return_early: bool) -> Res<Option<f64>> {
        self.step_stopping(t, h, return_early, false)
    }

    /// [`Instance::step`], also ending at the next heel strike or fall when `stop_at_step`.
    fn step_stopping(&mut self, t: f64, h: f64, return_early: bool, stop_at_step: bool) -> Res<Option<f64>> {
        if !t.is_finite() {
            return Err(error(format!("fmi2DoStep: currentCommunicationPoint must be finite, got {t}")));
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(error(format!("fmi2DoStep: communicationStepSize must be finite and > 0, got {h}")));
        }
        let tol = TIME_TOLERANCE * self.time.abs().max(1.0);
        if (t - self.time).abs() > tol {
            return Err(error(format!(
                "fmi2DoStep: currentCommunicationPoint {t} s does not match the FMU time {} s (tolerance {tol:e} s)",
                self.time
            )));
        }
        if let Some(stop) = self.stop_time {
            if t + h > stop + TIME_TOLERANCE * stop.abs().max(1.0) {
                return Err(error(format!("fmi2DoStep: t + h = {} s is beyond the stopTime {stop} s", t + h)));
            }
        }
        self.apply_inputs()?;
        let Some(sim) = self.sim.as_mut() else { return Err(error("fmi2DoStep: no simulation (internal error)")) };
        if stop_at_step && sim.config().mode == ControllerMode::External && sim.at_heel_strike() {
            // The host chose this step's pulse at the heel strike where the last step stopped.
            let a = self.values.step_action;
            sim.set_step_action(a).map_err(|e| error(format!("fmi2DoStep: step_action = {a}: {}", e.rule)))?;
            self.obs = None;
        }
        let core_t0 = sim.time();
        self.events.clear();
        // The core integrates independently of the communication points, so a step that stops
        // at an event passes it exactly as a step through it would.
        let advanced = if stop_at_step || return_early {
            sim.advance_to_next_step(h, &mut self.events)
        } else {
            sim.advance_into(h, &mut self.events).map(|()| false)
        };
        let stopped = match advanced {
            Ok(stopped) => stopped,
            Err(e) => {
                self.state = State::Error;
                return Err(error(format!("fmi2DoStep: the simulation failed in [{t}, {}] s: {e}", t + h)));
            }
        };
        // FMI 3.0's early return is a stop strictly inside the step (`core_t0 + h` is where the
        // core ends the full step): an event on the step's end completes it.
        let stopped = stopped && (stop_at_step || sim.time() < core_t0 + h);
        // The FMU time of a stop is the core's elapsed time added to t, as for the events.
        let ended_early = stopped.then(|| t + (sim.time() - core_t0));
        self.obs = None;
        self.time = ended_early.unwrap_or(t + h);
        self.log_events(t, core_t0);
        if self.values.stop_on_fall {
            if let Some(f) = self.events.iter().find_map(|e| if let SimEvent::Fall(f) = e { Some(*f) } else { None }) {
                self.terminate_requested = true;
                self.last_successful_time = t + (f.time - core_t0);
                self.state = State::StepFailed;
                return Err(Fail {
                    status: fmi2Status_fmi2Discard,
                    message: format!(
                        "fmi2DoStep: the walker fell ({:?}, {:?}) at t = {} s; stop_on_fall is set, so the \
                         simulation ends here (fmi2GetBooleanStatus(fmi2Terminated) = true, \
                         fmi2GetRealStatus(fmi2LastSuccessfulTime) = fall time)",
                        f.kind, f.cause, self.last_successful_time
                    ),
                });
            }
        }
        self.last_successful_time = self.time;
        Ok(ended_early)
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&self) -> f64 {
        self.last_successful_time
    }

    /// fmi2GetBooleanStatus(fmi2Terminated): the FMU asks the host to stop (a fall with stop_on_fall).
    pub fn terminate_requested(&self) -> bool {
        self.terminate_requested
    }

    // ----- FMU states -----

    fn header(&self) -> Header {
        Header {
            state: self.state,
            terminate_requested: self.terminate_requested,
            start_time: self.start_time,
            stop_time: self.stop_time,
            time: self.time,
            last_successful_time: self.last_successful_time,
            applied_step_down: self.applied_step_down,
            applied_floor_step: self.applied_floor_step,
            applied_push_off: self.applied_push_off,
        }
    }

    fn encode_into(&self, out: &mut Vec<u8>) {
        let core = self.sim.as_ref().map(|s| s.snapshot());
        encode(&self.guid, &self.header(), &self.values, core.as_deref(), out);
    }

    fn owns(&self, s: *mut FmuState) -> bool {
        !s.is_null() && self.states.contains(&s)
    }

    fn state_ref(&self, s: *mut FmuState, func: &str) -> Res<&FmuState> {
        if !self.owns(s) {
            return Err(error(format!(
                "{func}: {s:p} is not an FMU state of this instance (freed, or never returned)"
            )));
        }
        // SAFETY: `s` is in `self.states`, so it came from `Box::into_raw` in this instance and
        // has not been freed (freeing removes it from the list); the host does not use it concurrently.
        Ok(unsafe { &*s })
    }

    /// fmi2GetFMUstate: a new state, or `existing` (a state of this instance) overwritten.
    pub(crate) fn get_fmu_state(&mut self, existing: *mut FmuState) -> Res<*mut FmuState> {
        if existing.is_null() {
            let mut st = Box::<FmuState>::default();
            self.encode_into(&mut st.bytes);
            let p = Box::into_raw(st);
            self.states.push(p);
            return Ok(p);
        }
        self.state_ref(existing, "fmi2GetFMUstate")?;
        // SAFETY: checked by `state_ref` just above: a live state owned by this instance, not
        // aliased by any reference into `self`.
        let st = unsafe { &mut *existing };
        let mut bytes = std::mem::take(&mut st.bytes);
        self.encode_into(&mut bytes);
        st.bytes = bytes;
        Ok(existing)
    }

    fn apply_state(&mut self, bytes: &[u8], func: &str) -> Res {
        let d = decode(&self.guid, bytes).map_err(|m| error(format!("{func}: {m}; nothing was changed")))?;
        let h = d.header;
        self.state = h.state;
        self.terminate_requested = h.terminate_requested;
        self.start_time = h.start_time;
        self.stop_time = h.stop_time;
        self.time = h.time;
        self.last_successful_time = h.last_successful_time;
        self.applied_step_down = h.applied_step_down;
        self.applied_floor_step = h.applied_floor_step;
        self.applied_push_off = h.applied_push_off;
        self.applied_offset = f64::NAN;
        self.values = d.values;
        self.obs = None;
        self.sim = d.sim;
        self.events.clear();
        Ok(())
    }

    /// fmi2SetFMUstate.
    pub(crate) fn set_fmu_state(&mut self, s: *mut FmuState) -> Res {
        let bytes = self.state_ref(s, "fmi2SetFMUstate")?.bytes.clone();
        self.apply_state(&bytes, "fmi2SetFMUstate")
    }

    /// fmi2FreeFMUstate.
    pub(crate) fn free_fmu_state(&mut self, s: *mut FmuState) -> Res {
        self.state_ref(s, "fmi2FreeFMUstate")?;
        self.states.retain(|p| *p != s);
        // SAFETY: `s` was owned by this instance (checked) and is now removed from the list, so
        // it is freed exactly once.
        drop(unsafe { Box::from_raw(s) });
        Ok(())
    }

    /// fmi2SerializedFMUstateSize.
    pub(crate) fn serialized_size(&self, s: *mut FmuState) -> Res<usize> {
        Ok(self.state_ref(s, "fmi2SerializedFMUstateSize")?.bytes.len())
    }

    /// fmi2SerializeFMUstate into `buf` (at least the serialized size).
    pub(crate) fn serialize(&self, s: *mut FmuState, buf: &mut [u8]) -> Res {
        let st = self.state_ref(s, "fmi2SerializeFMUstate")?;
        if buf.len() < st.bytes.len() {
            return Err(error(format!(
                "fmi2SerializeFMUstate: size {} is smaller than fmi2SerializedFMUstateSize = {}",
                buf.len(),
                st.bytes.len()
            )));
        }
        buf[..st.bytes.len()].copy_from_slice(&st.bytes);
        Ok(())
    }

    /// fmi2DeSerializeFMUstate: validates the bytes completely, then stores them in a new state
    /// or in `existing`.
    pub(crate) fn deserialize(&mut self, bytes: &[u8], existing: *mut FmuState) -> Res<*mut FmuState> {
        decode(&self.guid, bytes).map_err(|m| error(format!("fmi2DeSerializeFMUstate: {m}")))?;
        if existing.is_null() {
            let p = Box::into_raw(Box::new(FmuState { bytes: bytes.to_vec() }));
            self.states.push(p);
            return Ok(p);
        }
        self.state_ref(existing, "fmi2DeSerializeFMUstate")?;
        // SAFETY: checked by `state_ref`: a live state owned by this instance.
        let st = unsafe { &mut *existing };
        st.bytes.clear();
        st.bytes.extend_from_slice(bytes);
        Ok(existing)
    }

    /// Frees every FMU state still held (at fmi2FreeInstance).
    pub fn free_all_states(&mut self) {
        for p in self.states.drain(..) {
            // SAFETY: every pointer in the list came from `Box::into_raw` and is freed once here.
            drop(unsafe { Box::from_raw(p) });
        }
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        self.magic = 0;
        self.free_all_states();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cb() -> fmi2CallbackFunctions {
        biped_fmu_host::callbacks(None)
    }

    #[test]
    fn file_uris() {
        assert_eq!(path_from_file_uri("file:///tmp/a%20b/resources"), Some(PathBuf::from("/tmp/a b/resources")));
        assert_eq!(path_from_file_uri("file://localhost/x/"), Some(PathBuf::from("/x/")));
        assert_eq!(path_from_file_uri("file:/x"), Some(PathBuf::from("/x")));
        assert_eq!(path_from_file_uri("http://x/y"), None);
        assert_eq!(path_from_file_uri("file://otherhost/x"), None);
        assert_eq!(path_from_file_uri("file:///bad%zz"), None);
        #[cfg(windows)]
        assert_eq!(path_from_file_uri("file:///C:/a%20b/res"), Some(PathBuf::from("C:/a b/res")));
    }

    /// An instance initialised after `set` gave its parameters in initialization mode.
    fn initialised_with(set: impl FnOnce(&mut Instance)) -> Instance {
        let mut i = Instance::new("t", cb(), false, None);
        i.setup_experiment(None, 0.0, None).unwrap();
        i.enter_initialization_mode().unwrap();
        set(&mut i);
        i.exit_initialization_mode().unwrap();
        i
    }

    fn initialised() -> Instance {
        initialised_with(|_| {})
    }

    fn vr(name: &str) -> u32 {
        crate::variables::by_name(name).unwrap().vr
    }

    #[test]
    fn batches_are_validated_before_anything_changes() {
        let mut i = Instance::new("t", cb(), false, None);
        let kp = crate::variables::by_name("kp").unwrap().vr;
        let kd = crate::variables::by_name("kd").unwrap().vr;
        let before = i.values().config.pd.kp;
        assert_ne!(before, 5.0);
        let e = i.set_real(&[kp, kd], &[5.0, f64::NAN]).unwrap_err();
        assert!(e.message.contains("not finite"), "{}", e.message);
        assert_eq!(i.values().config.pd.kp, before);
        assert!(i.set_real(&[kp, 9999], &[5.0, 1.0]).unwrap_err().message.contains("unknown value reference 9999"));
        assert!(i.set_real(&[200], &[1.0]).unwrap_err().message.contains("is an output"));
        assert!(i.set_integer(&[kp], &[1]).unwrap_err().message.contains("not a Integer"));
        i.set_real(&[kp], &[5.0]).unwrap();
        assert_eq!(i.values().config.pd.kp, 5.0);
    }

    #[test]
    fn communication_points_are_checked_with_a_tolerance() {
        let mut i = initialised();
        let h = 0.001;
        let mut t = 0.0;
        for n in 0..50 {
            let next = f64::from(n + 1) * h;
            i.do_step(t, next - t).unwrap();
            t = next;
        }
        assert!(i.do_step(t + 1e-3, h).is_err());
        assert!(i.do_step(t, 0.0).is_err());
        assert!(i.do_step(t, -1.0).is_err());
        assert!(i.do_step(t * (1.0 + 1e-12), h).is_ok());
    }

    #[test]
    fn stop_at_heel_strike_returns_at_each_step_and_keeps_stepping() {
        let mut i = initialised_with(|i| {
            i.set_boolean(&[vr("stop_at_heel_strike"), vr("end_trials")], &[1, 1]).unwrap();
            i.set_integer(&[vr("controller_mode")], &[3]).unwrap();
        });
        let outputs = [vr("last_heel_strike_time"), vr("last_reward"), vr("omega_dv")];
        let mut out = [0.0; 3];
        let mut t = 0.0;
        for k in 1..=4 {
            // The second step carries a pulse: the core charges it in that step's reward.
            let phi = if k == 2 { 0.5 } else { 0.0 };
            i.set_real(&[vr("step_action")], &[phi]).unwrap();
            let e = i.do_step(t, 10.0).unwrap_err();
            assert_eq!(e.status, fmi2Status_fmi2Discard);
            assert!(e.message.is_empty(), "an asked-for early return is not logged: {}", e.message);
            assert_eq!(i.state, State::StepComplete);
            i.get_real(&outputs, &mut out).unwrap();
            assert_eq!(i.last_successful_time(), out[0], "stops exactly at heel strike {k}");
            assert_eq!(i.time(), out[0]);
            assert!(out[0] > t + 0.2 && out[0] < t + 1.0, "one walking step, not more: {t} -> {}", out[0]);
            assert_eq!(out[1], 5.0 - phi - out[2], "reward of step {k}");
            let mut steps = [0];
            i.get_integer(&[vr("step_count")], &mut steps).unwrap();
            assert_eq!(steps[0], k);
            t = out[0];
        }
        // A short interval without a heel strike completes normally.
        i.do_step(t, 0.01).unwrap();
        // step_action is taken only at a heel strike; elsewhere the step goes on unchanged.
        i.set_real(&[vr("step_action")], &[1.0]).unwrap();
        assert_eq!(i.do_step(t + 0.01, 10.0).unwrap_err().status, fmi2Status_fmi2Discard);
        i.get_real(&outputs, &mut out).unwrap();
        assert_eq!(out[1], 5.0 - out[2], "no pulse was charged: the step had begun");
    }

    /// FMI 3.0 early return ends a step at a fall of any cause, a step that outlasts
    /// `step_time_limit` included, exactly at its time; the walk at the communication points is
    /// the one of full steps.
    #[test]
    fn early_return_stops_at_a_step_time_limit_fall() {
        // PD alone stalls in the step after a 30 mm step-down: that step lasts over 0.5 s.
        let start =
            || initialised_with(|i| i.set_real(&[vr("step_time_limit"), vr("trial_step_down")], &[0.5, 0.03]).unwrap());
        let (mut early, mut full) = (start(), start());
        let mut t = 0.0;
        let stop = loop {
            let stop = early.step(t, 1.0, true).unwrap();
            if let Some(SimEvent::Fall(f)) = early.events.iter().find(|e| matches!(e, SimEvent::Fall(_))) {
                break (stop, *f);
            }
            t = early.time();
            assert!(t < 10.0, "no fall");
        };
        let (at, fall) = stop;
        assert_eq!(fall.cause, biped_core::physics::walker::FailureCause::StepTimeLimit);
        assert_eq!((at, early.time()), (Some(fall.time), fall.time), "the step ended at the fall");
        assert!(fall.time < t + 1.0);
        // The same walk in full steps of 1 s reaches the next grid point with the same state.
        let next = fall.time.floor() + 1.0;
        for k in 0..next as u32 {
            full.step(f64::from(k), 1.0, false).unwrap();
        }
        early.step(early.time(), next - early.time(), true).unwrap();
        let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
        let q = [vr("q1"), vr("q2"), vr("q1d"), vr("q2d")];
        early.get_real(&q, &mut a).unwrap();
        full.get_real(&q, &mut b).unwrap();
        assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
    }

    /// The push-off of each heel strike in the events of the instance's next step (1 s, ending
    /// early at a heel strike).
    fn push_offs_of_step(i: &mut Instance) -> Vec<f64> {
        i.step(i.time(), 1.0, true).unwrap();
        i.events
            .iter()
            .filter_map(|e| if let SimEvent::HeelStrike { strike, .. } = e { Some(strike.push_off) } else { None })
            .collect()
    }

    #[test]
    fn push_off_reaches_the_core_at_the_next_step_and_travels_in_fmu_states() {
        let mut i = initialised();
        assert_eq!(push_offs_of_step(&mut i), [0.0], "none by default");
        i.set_real(&[vr("push_off")], &[0.3]).unwrap();
        assert_eq!(push_offs_of_step(&mut i), [0.3]);
        for bad in [f64::NAN, -0.1, 1.5] {
            let e = i.set_real(&[vr("push_off")], &[bad]).unwrap_err();
            assert!(e.message.contains("`push_off`") && e.message.contains("no value was changed"), "{}", e.message);
        }
        assert_eq!(i.values().push_off, 0.3);
        // A change not yet passed to the core is passed after the state is restored.
        i.set_real(&[vr("push_off")], &[0.2]).unwrap();
        let s = i.get_fmu_state(std::ptr::null_mut()).unwrap();
        let first = push_offs_of_step(&mut i);
        i.set_fmu_state(s).unwrap();
        assert_eq!(push_offs_of_step(&mut i), first);
        assert_eq!(first, [0.2]);
        i.free_fmu_state(s).unwrap();
    }

    #[test]
    fn with_stop_on_fall_a_fall_still_ends_the_simulation() {
        let mut i = initialised_with(|i| {
            i.set_boolean(&[vr("stop_at_heel_strike"), vr("stop_on_fall")], &[1, 1]).unwrap();
            i.set_real(&[vr("trial_step_down")], &[0.036]).unwrap();
        });
        let mut t = 0.0;
        for _ in 0..3 {
            assert!(i.do_step(t, 10.0).unwrap_err().message.is_empty());
            assert_eq!(i.state, State::StepComplete);
            t = i.last_successful_time();
        }
        // PD alone falls in the step after the 36 mm landing: the stop_on_fall discard, logged.
        let e = i.do_step(t, 10.0).unwrap_err();
        assert!(e.message.contains("fell"), "{}", e.message);
        assert_eq!(i.state, State::StepFailed);
        assert!(i.terminate_requested() && i.last_successful_time() > t);
    }

    #[test]
    fn invalid_combination_names_the_parameter_and_keeps_initialisation_mode() {
        let mut i = Instance::new("t", cb(), false, None);
        i.enter_initialization_mode().unwrap();
        let leg_com = crate::variables::by_name("leg_com").unwrap().vr;
        i.set_real(&[leg_com], &[0.45]).unwrap();
        let e = i.exit_initialization_mode().unwrap_err();
        assert!(e.message.contains("`leg_com`"), "{}", e.message);
        assert_eq!(i.state, State::InitializationMode);
        i.set_real(&[leg_com], &[0.11]).unwrap();
        i.exit_initialization_mode().unwrap();
    }
}
