//! A small in-process FMI 2.0 host over this crate's exported C functions (the same code the
//! shared library exports), with the log messages captured: used by the concurrency and
//! endurance tests, the `endurance` example and the fuzz targets (`fuzz/`).

use crate::ffi::*;
use fmi_sys::fmi2::{
    fmi2CallbackFunctions, fmi2Component, fmi2FMUstate, fmi2Status, fmi2StatusKind_fmi2LastSuccessfulTime,
    fmi2Type_fmi2CoSimulation,
};
use std::ffi::{c_char, CString};
use std::ptr;
use std::sync::Mutex;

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
pub const OK: fmi2Status = fmi_sys::fmi2::fmi2Status_fmi2OK;
/// fmi2Error.
pub const ERROR: fmi2Status = fmi_sys::fmi2::fmi2Status_fmi2Error;
/// fmi2Fatal.
pub const FATAL: fmi2Status = fmi_sys::fmi2::fmi2Status_fmi2Fatal;

/// One FMI 2.0 instance (freed on drop).
pub struct Fmu2 {
    /// The component.
    pub c: fmi2Component,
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
    /// Instantiates without resources (errors are logged; debug logging off).
    pub fn new(name: &str) -> Self {
        let _ = log::set_logger(&CAPTURE).map(|()| log::set_max_level(log::LevelFilter::Trace));
        let name = CString::new(name).expect("instance name");
        let guid = CString::new(crate::guid()).expect("guid");
        let cb = Box::new(fmi2CallbackFunctions {
            logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: ptr::null_mut(),
        });
        // SAFETY: NUL-terminated strings and the callbacks outlive the call (the FMU copies them).
        let c = unsafe {
            fmi2Instantiate(name.as_ptr(), fmi2Type_fmi2CoSimulation, guid.as_ptr(), ptr::null(), &*cb, 0, 0)
        };
        assert!(!c.is_null(), "fmi2Instantiate failed: {:?}", take_logs());
        Self { c, _name: name, _cb: cb }
    }

    /// Setup, enter and exit initialisation with the start values.
    pub fn initialise(&mut self) -> fmi2Status {
        // SAFETY: live component.
        unsafe {
            let s = fmi2SetupExperiment(self.c, 0, 0.0, 0.0, 0, 0.0);
            if s != OK {
                return s;
            }
            let s = fmi2EnterInitializationMode(self.c);
            if s != OK {
                return s;
            }
            fmi2ExitInitializationMode(self.c)
        }
    }

    /// A new instance ([`Fmu2::new`]) initialised with the start values and stepped `steps`
    /// times by `h` (s); panics if any of those calls does not return fmi2OK.
    pub fn walking(name: &str, steps: u32, h: f64) -> Self {
        let mut fmu = Self::new(name);
        assert_eq!(fmu.initialise(), OK, "initialise {name}");
        for k in 0..steps {
            assert_eq!(fmu.step(h), OK, "step {k} of {name}");
        }
        fmu
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_init(&mut self) -> fmi2Status {
        // SAFETY: live component.
        unsafe { fmi2EnterInitializationMode(self.c) }
    }

    /// fmi2ExitInitializationMode.
    pub fn exit_init(&mut self) -> fmi2Status {
        // SAFETY: live component.
        unsafe { fmi2ExitInitializationMode(self.c) }
    }

    /// fmi2Reset.
    pub fn reset(&mut self) -> fmi2Status {
        // SAFETY: live component.
        unsafe { fmi2Reset(self.c) }
    }

    /// fmi2DoStep from the FMU's own time (fmi2LastSuccessfulTime) over `h`, s.
    pub fn step(&mut self, h: f64) -> fmi2Status {
        let mut t = 0.0;
        // SAFETY: live component; `t` is a valid out-pointer.
        unsafe {
            fmi2GetRealStatus(self.c, fmi2StatusKind_fmi2LastSuccessfulTime, &mut t);
            fmi2DoStep(self.c, t, h, 1)
        }
    }

    /// fmi2SetReal.
    pub fn set_real(&mut self, vr: &[u32], v: &[f64]) -> fmi2Status {
        // SAFETY: live component; arrays of the length passed (the shorter of the two).
        unsafe { fmi2SetReal(self.c, vr.as_ptr(), vr.len().min(v.len()), v.as_ptr()) }
    }

    /// fmi2SetInteger.
    pub fn set_integer(&mut self, vr: &[u32], v: &[i32]) -> fmi2Status {
        // SAFETY: as for set_real.
        unsafe { fmi2SetInteger(self.c, vr.as_ptr(), vr.len().min(v.len()), v.as_ptr()) }
    }

    /// fmi2SetBoolean.
    pub fn set_boolean(&mut self, vr: &[u32], v: &[i32]) -> fmi2Status {
        // SAFETY: as for set_real.
        unsafe { fmi2SetBoolean(self.c, vr.as_ptr(), vr.len().min(v.len()), v.as_ptr()) }
    }

    /// fmi2SetString (each string NUL-terminated; any bytes otherwise).
    pub fn set_string(&mut self, vr: &[u32], v: &[CString]) -> fmi2Status {
        let ptrs: Vec<*const c_char> = v.iter().map(|s| s.as_ptr()).collect();
        // SAFETY: live component; `ptrs` point to NUL-terminated strings alive for the call.
        unsafe { fmi2SetString(self.c, vr.as_ptr(), vr.len().min(ptrs.len()), ptrs.as_ptr()) }
    }

    /// fmi2GetReal of one variable.
    pub fn get_real(&mut self, vr: u32) -> (fmi2Status, f64) {
        let mut x = 0.0;
        // SAFETY: live component; one-element arrays.
        let s = unsafe { fmi2GetReal(self.c, &vr, 1, &mut x) };
        (s, x)
    }

    /// fmi2GetInteger of one variable.
    pub fn get_integer(&mut self, vr: u32) -> (fmi2Status, i32) {
        let mut x = 0;
        // SAFETY: live component; one-element arrays.
        let s = unsafe { fmi2GetInteger(self.c, &vr, 1, &mut x) };
        (s, x)
    }

    /// fmi2GetBoolean of one variable.
    pub fn get_boolean(&mut self, vr: u32) -> (fmi2Status, i32) {
        let mut x = 0;
        // SAFETY: live component; one-element arrays.
        let s = unsafe { fmi2GetBoolean(self.c, &vr, 1, &mut x) };
        (s, x)
    }

    /// fmi2GetString of one variable (copied out).
    pub fn get_string(&mut self, vr: u32) -> (fmi2Status, Vec<u8>) {
        let mut p: *const c_char = ptr::null();
        // SAFETY: live component; one-element arrays; the returned string is valid until the
        // next fmi2GetString and copied at once.
        unsafe {
            let s = fmi2GetString(self.c, &vr, 1, &mut p);
            let text = if p.is_null() { Vec::new() } else { std::ffi::CStr::from_ptr(p).to_bytes().to_vec() };
            (s, text)
        }
    }

    /// fmi2GetFMUstate into a new state.
    pub fn get_state(&mut self) -> (fmi2Status, fmi2FMUstate) {
        let mut st: fmi2FMUstate = ptr::null_mut();
        // SAFETY: live component; `st` is a valid in/out pointer (NULL: a new state).
        let s = unsafe { fmi2GetFMUstate(self.c, &mut st) };
        (s, st)
    }

    /// fmi2GetFMUstate overwriting `st`.
    pub fn get_state_into(&mut self, st: &mut fmi2FMUstate) -> fmi2Status {
        // SAFETY: live component; `st` is a state of this instance.
        unsafe { fmi2GetFMUstate(self.c, st) }
    }

    /// fmi2SetFMUstate.
    pub fn set_state(&mut self, st: fmi2FMUstate) -> fmi2Status {
        // SAFETY: live component; the FMU checks that `st` is one of its states.
        unsafe { fmi2SetFMUstate(self.c, st) }
    }

    /// fmi2FreeFMUstate.
    pub fn free_state(&mut self, st: &mut fmi2FMUstate) -> fmi2Status {
        // SAFETY: live component; `st` is a valid in/out pointer.
        unsafe { fmi2FreeFMUstate(self.c, st) }
    }

    /// fmi2SerializedFMUstateSize and fmi2SerializeFMUstate into an exact buffer.
    pub fn serialize(&mut self, st: fmi2FMUstate) -> Result<Vec<u8>, fmi2Status> {
        let mut n = 0usize;
        // SAFETY: live component; `n` valid; `buf` has `n` bytes.
        unsafe {
            let s = fmi2SerializedFMUstateSize(self.c, st, &mut n);
            if s != OK {
                return Err(s);
            }
            let mut buf = vec![0u8; n];
            let s = fmi2SerializeFMUstate(self.c, st, buf.as_mut_ptr().cast(), n);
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
        let s = unsafe { fmi2DeSerializeFMUstate(self.c, bytes.as_ptr().cast(), bytes.len(), &mut st) };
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
        unsafe { fmi2FreeInstance(self.c) };
    }
}

/// One lifecycle as a master runs it: instantiate, initialise, five 1 ms steps, take an FMU
/// state and leave it for fmi2FreeInstance to free, free the instance.
pub fn instantiate_step_free() {
    let mut fmu = Fmu2::walking("cycle", 5, 1e-3);
    let (s, _left_for_free_instance) = fmu.get_state();
    assert_eq!(s, OK);
}

/// The resident memory of this process, KiB (`VmRSS` of /proc/self/status; None where there is none).
pub fn resident_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}
