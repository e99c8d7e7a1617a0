//! biped-fmu-host: a small in-process FMI 2.0 host over an FMU's exported C functions, linked in
//! (the same code the shared library exports), with the log messages captured. Used by
//! biped-fmu's unit and concurrency tests, its `endurance` example and the fuzz targets (`fuzz/`);
//! a dev-only crate, so the shipped FMU does not contain it.
//!
//! The host knows no FMU: it calls the functions of an [`Fmi2Functions`] table, which
//! [`fmi2_functions!`] fills from a module of exported functions, e.g.
//! `fmi2_functions!(biped_fmu::fmi2::ffi, biped_fmu::guid)`.

use fmi_sys::fmi2::*;
use std::ffi::{c_char, CString};
use std::ptr;
use std::sync::Mutex;

/// Callbacks with `logger` (`None`, or fmi-sys's `logger::callback_logger_handler`, which
/// forwards the FMU's messages to `log`) and nothing else: no allocator (the FMU then uses its
/// own), no `stepFinished`, a null environment.
pub fn callbacks(logger: fmi2CallbackLogger) -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: ptr::null_mut(),
    }
}

/// Instantiates a Co-Simulation FMU through its loaded library `lib` (no resources, not visible,
/// no debug logging), sets up the experiment from time 0 (no tolerance, no stop time) and enters
/// Initialization Mode, asserting that each call succeeds; the caller sets its start values and
/// exits Initialization Mode.
///
/// # Safety
///
/// `lib` must be a loaded FMI 2.0 library, and `cb` must outlive the instance.
pub unsafe fn enter_initialisation(
    lib: &Fmi2Binding,
    name: &std::ffi::CStr,
    guid: &std::ffi::CStr,
    cb: &fmi2CallbackFunctions,
) -> fmi2Component {
    // SAFETY: NUL-terminated strings; the caller guarantees `lib` and the lifetime of `cb`.
    unsafe {
        let c = lib.fmi2Instantiate(name.as_ptr(), fmi2Type_fmi2CoSimulation, guid.as_ptr(), ptr::null(), cb, 0, 0);
        assert!(!c.is_null(), "fmi2Instantiate failed");
        assert_eq!(lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), fmi2Status_fmi2OK);
        assert_eq!(lib.fmi2EnterInitializationMode(c), fmi2Status_fmi2OK);
        c
    }
}

/// The FMI 2.0 functions the host calls (the fmi-sys typedefs of the standard's headers, so the
/// compiler checks each signature) and the GUID to instantiate with. Fill it with
/// [`fmi2_functions!`]; every entry is then `Some`. The host's `unsafe` calls rely on the
/// entries being one FMU's exported functions (as the macro fills them).
#[derive(Clone, Copy)]
#[allow(missing_docs)] // the fields are the standard's functions of the same name
pub struct Fmi2Functions {
    /// The FMU's GUID (of its model description).
    pub guid: fn() -> String,
    pub instantiate: fmi2InstantiateTYPE,
    pub free_instance: fmi2FreeInstanceTYPE,
    pub setup_experiment: fmi2SetupExperimentTYPE,
    pub enter_initialization_mode: fmi2EnterInitializationModeTYPE,
    pub exit_initialization_mode: fmi2ExitInitializationModeTYPE,
    pub reset: fmi2ResetTYPE,
    pub get_real_status: fmi2GetRealStatusTYPE,
    pub do_step: fmi2DoStepTYPE,
    pub set_real: fmi2SetRealTYPE,
    pub set_integer: fmi2SetIntegerTYPE,
    pub set_boolean: fmi2SetBooleanTYPE,
    pub set_string: fmi2SetStringTYPE,
    pub get_real: fmi2GetRealTYPE,
    pub get_integer: fmi2GetIntegerTYPE,
    pub get_boolean: fmi2GetBooleanTYPE,
    pub get_string: fmi2GetStringTYPE,
    pub get_fmu_state: fmi2GetFMUstateTYPE,
    pub set_fmu_state: fmi2SetFMUstateTYPE,
    pub free_fmu_state: fmi2FreeFMUstateTYPE,
    pub serialized_fmu_state_size: fmi2SerializedFMUstateSizeTYPE,
    pub serialize_fmu_state: fmi2SerializeFMUstateTYPE,
    pub deserialize_fmu_state: fmi2DeSerializeFMUstateTYPE,
}

/// An [`Fmi2Functions`] table of the `fmi2*` functions of module `$ffi` (a path such as
/// `biped_fmu::fmi2::ffi`) and the GUID function `$guid` (`fn() -> String`).
#[macro_export]
macro_rules! fmi2_functions {
    ($($ffi:ident)::+, $guid:expr) => {
        $crate::Fmi2Functions {
            guid: $guid,
            instantiate: Some($($ffi)::+::fmi2Instantiate),
            free_instance: Some($($ffi)::+::fmi2FreeInstance),
            setup_experiment: Some($($ffi)::+::fmi2SetupExperiment),
            enter_initialization_mode: Some($($ffi)::+::fmi2EnterInitializationMode),
            exit_initialization_mode: Some($($ffi)::+::fmi2ExitInitializationMode),
            reset: Some($($ffi)::+::fmi2Reset),
            get_real_status: Some($($ffi)::+::fmi2GetRealStatus),
            do_step: Some($($ffi)::+::fmi2DoStep),
            set_real: Some($($ffi)::+::fmi2SetReal),
            set_integer: Some($($ffi)::+::fmi2SetInteger),
            set_boolean: Some($($ffi)::+::fmi2SetBoolean),
            set_string: Some($($ffi)::+::fmi2SetString),
            get_real: Some($($ffi)::+::fmi2GetReal),
            get_integer: Some($($ffi)::+::fmi2GetInteger),
            get_boolean: Some($($ffi)::+::fmi2GetBoolean),
            get_string: Some($($ffi)::+::fmi2GetString),
            get_fmu_state: Some($($ffi)::+::fmi2GetFMUstate),
            set_fmu_state: Some($($ffi)::+::fmi2SetFMUstate),
            free_fmu_state: Some($($ffi)::+::fmi2FreeFMUstate),
            serialized_fmu_state_size: Some($($ffi)::+::fmi2SerializedFMUstateSize),
            serialize_fmu_state: Some($($ffi)::+::fmi2SerializeFMUstate),
            deserialize_fmu_state: Some($($ffi)::+::fmi2DeSerializeFMUstate),
        }
    };
}

/// The function `$field` of an [`Fmi2Functions`] table (tables come from [`fmi2_functions!`],
/// so a missing entry is a bug of the caller's table: it panics with the entry's name).
macro_rules! function {
    ($table:expr, $field:ident) => {
        $table.$field.expect(concat!("the host's FMI 2.0 table lacks ", stringify!($field)))
    };
}

static LOGS: Mutex<Vec<String>> = Mutex::new(Vec::new());

struct Capture;
impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        LOGS.lock().unwrap_or_else(|e| e.into_inner()).push(r.args().to_string());
    }
    fn flush(&self) {}
}
static CAPTURE: Capture = Capture;

/// The log messages since the last call.
pub fn take_logs() -> Vec<String> {
    std::mem::take(&mut *LOGS.lock().unwrap_or_else(|e| e.into_inner()))
}

/// fmi2OK.
pub const OK: fmi2Status = fmi2Status_fmi2OK;
/// fmi2Error.
pub const ERROR: fmi2Status = fmi2Status_fmi2Error;
/// fmi2Fatal.
pub const FATAL: fmi2Status = fmi2Status_fmi2Fatal;

/// One FMI 2.0 instance (freed on drop).
pub struct Fmu2 {
    /// The component.
    pub c: fmi2Component,
    f: Fmi2Functions,
    _name: CString,
    _cb: Box<fmi2CallbackFunctions>,
}

// SAFETY: an FMI 2.0 instance may be used from any thread as long as no two threads use it
// at once (which `&mut self` on every call ensures); it holds no thread-bound data.
unsafe impl Send for Fmu2 {}

// A state handle is never dereferenced unchecked: the FMU looks it up in its own list of
// states first and refuses any other pointer (tested), so passing one is safe.
#[allow(clippy::not_unsafe_ptr_arg_deref)]
impl Fmu2 {
    /// Instantiates the FMU of `functions` without resources (errors are logged; debug logging off).
    pub fn new(functions: Fmi2Functions, name: &str) -> Self {
        let _ = log::set_logger(&CAPTURE).map(|()| log::set_max_level(log::LevelFilter::Trace));
        let name = CString::new(name).expect("instance name");
        let guid = CString::new((functions.guid)()).expect("guid");
        let cb = Box::new(callbacks(Some(logger::callback_logger_handler)));
        // SAFETY: NUL-terminated strings and the callbacks outlive the call (the FMU copies them).
        let c = unsafe {
            function!(functions, instantiate)(
                name.as_ptr(),
                fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                ptr::null(),
                &*cb,
                0,
                0,
            )
        };
        assert!(!c.is_null(), "fmi2Instantiate failed: {:?}", take_logs());
        Self { c, f: functions, _name: name, _cb: cb }
    }

    /// Setup, enter and exit initialisation with the start values.
    pub fn initialise(&mut self) -> fmi2Status {
        // SAFETY: live component.
        unsafe {
            let s = function!(self.f, setup_experiment)(self.c, 0, 0.0, 0.0, 0, 0.0);
            if s != OK {
                return s;
            }
            let s = function!(self.f, enter_initialization_mode)(self.c);
            if s != OK {
                return s;
            }
            function!(self.f, exit_initialization_mode)(self.c)
        }
    }

    /// A new instance ([`Fmu2::new`]) initialised with the start values and stepped `steps`
    /// times by `h` (s); panics if any of those calls does not return fmi2OK.
    pub fn walking(functions: Fmi2Functions, name: &str, steps: u32, h: f64) -> Self {
        let mut fmu = Self::new(functions, name);
        assert_eq!(fmu.initialise(), OK, "initialise {name}");
        for k in 0..steps {
            assert_eq!(fmu.step(h), OK, "step {k} of {name}");
        }
        fmu
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_init(&mut self) -> fmi2Status {
        // SAFETY: live component.
        unsafe { function!(self.f, enter_initialization_mode)(self.c) }
    }

    /// fmi2ExitInitializationMode.
    pub fn exit_init(&mut self) -> fmi2Status {
        // SAFETY: live component.
        unsafe { function!(self.f, exit_initialization_mode)(self.c) }
    }

    /// fmi2Reset.
    pub fn reset(&mut self) -> fmi2Status {
        // SAFETY: live component.
        unsafe { function!(self.f, reset)(self.c) }
    }

    /// fmi2DoStep from the FMU's own time (fmi2LastSuccessfulTime) over `h`, s.
    pub fn step(&mut self, h: f64) -> fmi2Status {
        let mut t = 0.0;
        // SAFETY: live component; `t` is a valid out-pointer.
        unsafe {
            function!(self.f, get_real_status)(self.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t);
            function!(self.f, do_step)(self.c, t, h, 1)
        }
    }

    /// fmi2SetReal.
    pub fn set_real(&mut self, vr: &[u32], v: &[f64]) -> fmi2Status {
        // SAFETY: live component; arrays of the length passed (the shorter of the two).
        unsafe { function!(self.f, set_real)(self.c, vr.as_ptr(), vr.len().min(v.len()), v.as_ptr()) }
    }

    /// fmi2SetInteger.
    pub fn set_integer(&mut self, vr: &[u32], v: &[i32]) -> fmi2Status {
        // SAFETY: as for set_real.
        unsafe { function!(self.f, set_integer)(self.c, vr.as_ptr(), vr.len().min(v.len()), v.as_ptr()) }
    }

    /// fmi2SetBoolean.
    pub fn set_boolean(&mut self, vr: &[u32], v: &[i32]) -> fmi2Status {
        // SAFETY: as for set_real.
        unsafe { function!(self.f, set_boolean)(self.c, vr.as_ptr(), vr.len().min(v.len()), v.as_ptr()) }
    }

    /// fmi2SetString (each string NUL-terminated; any bytes otherwise).
    pub fn set_string(&mut self, vr: &[u32], v: &[CString]) -> fmi2Status {
        let ptrs: Vec<*const c_char> = v.iter().map(|s| s.as_ptr()).collect();
        // SAFETY: live component; `ptrs` point to NUL-terminated strings alive for the call.
        unsafe { function!(self.f, set_string)(self.c, vr.as_ptr(), vr.len().min(ptrs.len()), ptrs.as_ptr()) }
    }

    /// fmi2GetReal of one variable.
    pub fn get_real(&mut self, vr: u32) -> (fmi2Status, f64) {
        let mut x = 0.0;
        // SAFETY: live component; one-element arrays.
        let s = unsafe { function!(self.f, get_real)(self.c, &vr, 1, &mut x) };
        (s, x)
    }

    /// fmi2GetInteger of one variable.
    pub fn get_integer(&mut self, vr: u32) -> (fmi2Status, i32) {
        let mut x = 0;
        // SAFETY: live component; one-element arrays.
        let s = unsafe { function!(self.f, get_integer)(self.c, &vr, 1, &mut x) };
        (s, x)
    }

    /// fmi2GetBoolean of one variable.
    pub fn get_boolean(&mut self, vr: u32) -> (fmi2Status, i32) {
        let mut x = 0;
        // SAFETY: live component; one-element arrays.
        let s = unsafe { function!(self.f, get_boolean)(self.c, &vr, 1, &mut x) };
        (s, x)
    }

    /// fmi2GetString of one variable (copied out).
    pub fn get_string(&mut self, vr: u32) -> (fmi2Status, Vec<u8>) {
        let mut p: *const c_char = ptr::null();
        // SAFETY: live component; one-element arrays; the returned string is valid until the
        // next fmi2GetString and copied at once.
        unsafe {
            let s = function!(self.f, get_string)(self.c, &vr, 1, &mut p);
            let text = if p.is_null() { Vec::new() } else { std::ffi::CStr::from_ptr(p).to_bytes().to_vec() };
            (s, text)
        }
    }

    /// fmi2GetFMUstate into a new state.
    pub fn get_state(&mut self) -> (fmi2Status, fmi2FMUstate) {
        let mut st: fmi2FMUstate = ptr::null_mut();
        // SAFETY: live component; `st` is a valid in/out pointer (NULL: a new state).
        let s = unsafe { function!(self.f, get_fmu_state)(self.c, &mut st) };
        (s, st)
    }

    /// fmi2GetFMUstate overwriting `st`.
    pub fn get_state_into(&mut self, st: &mut fmi2FMUstate) -> fmi2Status {
        // SAFETY: live component; `st` is a state of this instance.
        unsafe { function!(self.f, get_fmu_state)(self.c, st) }
    }

    /// fmi2SetFMUstate.
    pub fn set_state(&mut self, st: fmi2FMUstate) -> fmi2Status {
        // SAFETY: live component; the FMU checks that `st` is one of its states.
        unsafe { function!(self.f, set_fmu_state)(self.c, st) }
    }

    /// fmi2FreeFMUstate.
    pub fn free_state(&mut self, st: &mut fmi2FMUstate) -> fmi2Status {
        // SAFETY: live component; `st` is a valid in/out pointer.
        unsafe { function!(self.f, free_fmu_state)(self.c, st) }
    }

    /// fmi2SerializedFMUstateSize and fmi2SerializeFMUstate into an exact buffer.
    pub fn serialize(&mut self, st: fmi2FMUstate) -> Result<Vec<u8>, fmi2Status> {
        let mut n = 0usize;
        // SAFETY: live component; `n` valid; `buf` has `n` bytes.
        unsafe {
            let s = function!(self.f, serialized_fmu_state_size)(self.c, st, &mut n);
            if s != OK {
                return Err(s);
            }
            let mut buf = vec![0u8; n];
            let s = function!(self.f, serialize_fmu_state)(self.c, st, buf.as_mut_ptr().cast(), n);
            if s != OK {
                return Err(s);
            }
            Ok(buf)
        }
    }

    /// fmi2DeSerializeFMUstate into a new state (NULL when refused).
    pub fn deserialize(&mut self, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
        let mut st: fmi2FMUstate = ptr::null_mut();
        // SAFETY: live component; `bytes` valid for its length; `st` a valid in/out pointer.
        let s =
            unsafe { function!(self.f, deserialize_fmu_state)(self.c, bytes.as_ptr().cast(), bytes.len(), &mut st) };
        (s, st)
    }

    /// The whole current state as bytes (get, serialize, free).
    pub fn state_bytes(&mut self) -> Result<Vec<u8>, fmi2Status> {
        let (s, mut st) = self.get_state();
        if s != OK {
            return Err(s);
        }
        let bytes = self.serialize(st);
        self.free_state(&mut st);
        bytes
    }
}

impl Drop for Fmu2 {
    fn drop(&mut self) {
        // SAFETY: frees the live component once.
        unsafe { function!(self.f, free_instance)(self.c) };
    }
}

/// One lifecycle as a master runs it: instantiate, initialise, five 1 ms steps, take an FMU
/// state and leave it for fmi2FreeInstance to free, free the instance.
pub fn instantiate_step_free(functions: Fmi2Functions) {
    let mut fmu = Fmu2::walking(functions, "cycle", 5, 1e-3);
    let (s, _left_for_free_instance) = fmu.get_state();
    assert_eq!(s, OK);
}

/// The resident memory of this process, KiB (`VmRSS` of /proc/self/status; None where there is none).
pub fn resident_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}
