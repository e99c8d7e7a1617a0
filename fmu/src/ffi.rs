//! The exported FMI 2.0 C functions. Each one checks its pointers, looks up the instance, checks
//! the state machine (one table: [`crate::machine::CALL_TABLE`]), runs the safe implementation in
//! [`crate::instance`] under `catch_unwind`, and logs every failure through the host's logger.
//!
//! Signatures use the bindgen types of the official headers (`fmi-sys`), and a
//! `const _: fmi2XxxTYPE = Some(fmi2Xxx);` line per function makes the compiler check them
//! against the standard's typedefs.
#![allow(non_snake_case)] // parameter names as in the standard's headers

use crate::instance::{error, Instance, Res, INSTANCE_MAGIC};
use crate::logging::{Category, Logger};
use crate::machine::{self, illegal_call_message, Call, State};
use crate::model_description::guid;
use fmi_sys::fmi2::*;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

const OK: fmi2Status = fmi2Status_fmi2OK;
const ERROR: fmi2Status = fmi2Status_fmi2Error;
const FATAL: fmi2Status = fmi2Status_fmi2Fatal;

pub(crate) fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic payload".into())
}

/// The instance behind `c`, if `c` is non-NULL and carries the live-instance magic.
///
/// # Safety
/// `c` must be NULL or a component returned by `fmi2Instantiate` and not yet freed, and the host
/// must not use it from two threads at once (FMI 2.0 rule).
unsafe fn instance<'a>(c: fmi2Component) -> Option<&'a mut Instance> {
    if c.is_null() {
        return None;
    }
    // SAFETY: per this function's contract `c` points to a live `Instance` created by
    // `Box::into_raw` in fmi2Instantiate; the magic check catches some host mistakes.
    let inst = unsafe { &mut *c.cast::<Instance>() };
    (inst.magic == INSTANCE_MAGIC).then_some(inst)
}

/// Runs `body` for the instance if `call` is allowed in its state (see [`guarded`]).
fn run(
    inst: Option<&mut Instance>,
    call: Call,
    args: impl FnOnce() -> String,
    body: impl FnOnce(&mut Instance) -> Res,
) -> fmi2Status {
    let Some(inst) = inst else { return ERROR };
    let illegal = |state| (!machine::allowed(call, state)).then(|| illegal_call_message(call, state));
    guarded(inst, machine::rule(call).name, illegal, args, body)
}

/// The guard of every exported function of both FMI versions: logs the call (logCalls), refuses
/// it with the message `illegal` gives for the current state, runs `body`, logs a failure under
/// its status's category, and turns a panic into fmi2Fatal / fmi3Fatal (state Fatal) instead of
/// unwinding into the host. FMI 2.0 and 3.0 share the status codes.
pub(crate) fn guarded(
    inst: &mut Instance,
    name: &str,
    illegal: impl FnOnce(State) -> Option<String>,
    args: impl FnOnce() -> String,
    body: impl FnOnce(&mut Instance) -> Res,
) -> fmi2Status {
    inst.logger.debug(Category::Calls, || format!("{name}({})", args()));
    if let Some(msg) = illegal(inst.state) {
        inst.logger.status(ERROR, &msg);
        return ERROR;
    }
    match catch_unwind(AssertUnwindSafe(|| body(&mut *inst))) {
        Ok(Ok(())) => OK,
        Ok(Err(f)) => {
            // An empty message marks an early return the host asked for (stop_at_heel_strike):
            // a status, not a problem to report (the step itself is logged under logEvents).
            if !f.message.is_empty() {
                inst.logger.status(f.status, &f.message);
            }
            f.status
        }
        Err(p) => {
            inst.state = State::Fatal;
            inst.logger.status(
                FATAL,
                &format!("{name}: internal error (panic: {}); the instance is unusable", panic_text(&*p)),
            );
            FATAL
        }
    }
}

/// A slice from a host array (`n` = 0 allows NULL).
///
/// # Safety
/// If `p` is non-NULL it must be valid for reading `n` values for the duration of the call.
pub(crate) unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Res<&'a [T]> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(error(format!("`{what}` is NULL but its length is {n}")));
    }
    if n > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        return Err(error(format!("`{what}` length {n} is too large")));
    }
    // SAFETY: non-NULL, length bounded, and valid for `n` reads per this function's contract.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

/// A mutable slice from a host array (`n` = 0 allows NULL).
///
/// # Safety
/// If `p` is non-NULL it must be valid for writing `n` values and not aliased during the call.
pub(crate) unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Res<&'a mut [T]> {
    if n == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(error(format!("`{what}` is NULL but its length is {n}")));
    }
    if n > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        return Err(error(format!("`{what}` length {n} is too large")));
    }
    // SAFETY: non-NULL, length bounded, valid and unaliased for `n` writes per the contract.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// Writes through a host out-pointer.
///
/// # Safety
/// If non-NULL, `p` must be valid for one write.
pub(crate) unsafe fn write_out<T>(p: *mut T, v: T, what: &str) -> Res {
    if p.is_null() {
        return Err(error(format!("`{what}` is NULL")));
    }
    // SAFETY: non-NULL and valid for one write per the contract.
    unsafe { p.write(v) };
    Ok(())
}

/// A host C string as UTF-8 (`None` for NULL or invalid UTF-8).
///
/// # Safety
/// If non-NULL, `p` must point to a NUL-terminated string valid for the call.
pub(crate) unsafe fn c_str<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        return None;
    }
    // SAFETY: non-NULL and NUL-terminated per the contract.
    unsafe { CStr::from_ptr(p) }.to_str().ok()
}

pub(crate) fn vr_list(vr: &[fmi2ValueReference]) -> String {
    let v: Vec<String> = vr.iter().take(16).map(|x| x.to_string()).collect();
    if vr.len() > 16 {
        format!("[{}, …] ({} values)", v.join(", "), vr.len())
    } else {
        format!("[{}]", v.join(", "))
    }
}

// ---------------------------------------------------------------------------------------------
// Inquire version numbers and platform

/// Returns "default" (the standard's platform tag for these headers).
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}
const _: fmi2GetTypesPlatformTYPE = Some(fmi2GetTypesPlatform);

/// Returns "2.0".
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}
const _: fmi2GetVersionTYPE = Some(fmi2GetVersion);

// ---------------------------------------------------------------------------------------------
// Creation, destruction, logging

/// Creates an instance: Co-Simulation only, the GUID must match. Returns NULL (logged) on error.
///
/// # Safety
/// Pointers as the FMI 2.0 standard requires (strings NUL-terminated, `functions` valid).
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() {
        return ptr::null_mut();
    }
    // SAFETY: non-NULL; the host passes a valid callback struct (copied, so it need not outlive us).
    let callbacks = unsafe { *functions };
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the host passes NULL or NUL-terminated strings.
        let (name, guid_arg, res) = unsafe { (c_str(instanceName), c_str(fmuGUID), c_str(fmuResourceLocation)) };
        let log = Logger::new(callbacks, name.unwrap_or("BipedWalker"), loggingOn != 0);
        let fail = |msg: &str| {
            log.status(ERROR, &format!("fmi2Instantiate: {msg}"));
            ptr::null_mut()
        };
        let name = match name {
            Some(n) if !n.is_empty() => n,
            _ => return fail("instanceName must be a non-empty UTF-8 string"),
        };
        if fmuType != fmi2Type_fmi2CoSimulation {
            return fail("this FMU supports Co-Simulation only (fmuType must be fmi2CoSimulation)");
        }
        let ours = guid();
        match guid_arg {
            Some(g) if g == ours => {}
            Some(g) => {
                return fail(&format!(
                    "fmuGUID {g} does not match this binary's GUID {ours} (modelDescription.xml and binary differ)"
                ))
            }
            None => return fail("fmuGUID is NULL"),
        }
        if !fmuResourceLocation.is_null() && res.is_none() {
            log.log(fmi2Status_fmi2Warning, Category::StatusWarning, "fmuResourceLocation is not valid UTF-8; ignored");
        }
        let inst = Box::new(Instance::new(name, callbacks, loggingOn != 0, res));
        inst.logger.debug(Category::Calls, || {
            format!("fmi2Instantiate(instanceName={name}, fmuResourceLocation={})", res.unwrap_or("NULL"))
        });
        Box::into_raw(inst).cast::<std::ffi::c_void>()
    }));
    result.unwrap_or_else(|p| {
        Logger::new(callbacks, "BipedWalker", true)
            .status(FATAL, &format!("fmi2Instantiate: internal error (panic: {})", panic_text(&*p)));
        ptr::null_mut()
    })
}
const _: fmi2InstantiateTYPE = Some(fmi2Instantiate);

/// Frees an instance and every FMU state it still holds (NULL is ignored).
///
/// # Safety
/// `c` must be NULL or a live component of this FMU; it must not be used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: forwarded contract.
        if let Some(inst) = unsafe { instance(c) } {
            inst.logger.debug(Category::Calls, || "fmi2FreeInstance()".into());
            // SAFETY: `c` came from `Box::into_raw` in fmi2Instantiate and is freed once (the
            // host must not call fmi2FreeInstance twice); Drop clears the magic and frees states.
            drop(unsafe { Box::from_raw(c.cast::<Instance>()) });
        }
    }));
}
const _: fmi2FreeInstanceTYPE = Some(fmi2FreeInstance);

/// Switches debug logging and log categories (see the documentation for the exact rule).
///
/// # Safety
/// `categories` must hold `nCategories` NUL-terminated strings (or be NULL when 0).
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    let args = || format!("loggingOn={loggingOn}, nCategories={nCategories}");
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    run(inst, Call::SetDebugLogging, args, |inst| {
        // SAFETY: `categories` holds `nCategories` pointers per the contract.
        let cats = unsafe { slice(categories, nCategories, "categories")? };
        let mut names = Vec::with_capacity(cats.len());
        for (i, p) in cats.iter().enumerate() {
            // SAFETY: each entry is NULL or a NUL-terminated string per the contract.
            match unsafe { c_str(*p) } {
                Some(s) => names.push(s),
                None => return Err(error(format!("fmi2SetDebugLogging: category {i} is NULL or not UTF-8"))),
            }
        }
        inst.logger.set_debug_logging(loggingOn != 0, &names).map_err(|m| error(format!("fmi2SetDebugLogging: {m}")))
    })
}
const _: fmi2SetDebugLoggingTYPE = Some(fmi2SetDebugLogging);

// ---------------------------------------------------------------------------------------------
// Initialisation, termination, reset

/// Sets start time, optional stop time (checked by fmi2DoStep) and tolerance (not used: see rtol).
///
/// # Safety
/// `c` must be NULL or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    let args = || {
        format!("toleranceDefined={toleranceDefined}, tolerance={tolerance}, startTime={startTime}, stopTimeDefined={stopTimeDefined}, stopTime={stopTime}")
    };
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    run(inst, Call::SetupExperiment, args, |inst| {
        inst.setup_experiment(
            (toleranceDefined != 0).then_some(tolerance),
            startTime,
            (stopTimeDefined != 0).then_some(stopTime),
        )
    })
}
const _: fmi2SetupExperimentTYPE = Some(fmi2SetupExperiment);

/// Enters initialization mode.
///
/// # Safety
/// `c` must be NULL or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    run(inst, Call::EnterInitializationMode, String::new, |i| i.enter_initialization_mode())
}
const _: fmi2EnterInitializationModeTYPE = Some(fmi2EnterInitializationMode);

/// Builds the simulation from the parameters; an invalid combination gives fmi2Error naming the
/// parameter (the instance stays in initialization mode, so it can be fixed and retried).
///
/// # Safety
/// `c` must be NULL or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    run(inst, Call::ExitInitializationMode, String::new, |i| i.exit_initialization_mode())
}
const _: fmi2ExitInitializationModeTYPE = Some(fmi2ExitInitializationMode);

/// Terminates the simulation (values stay readable).
///
/// # Safety
/// `c` must be NULL or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    run(inst, Call::Terminate, String::new, |i| i.terminate())
}
const _: fmi2TerminateTYPE = Some(fmi2Terminate);

/// Back to the state after fmi2Instantiate (start values).
///
/// # Safety
/// `c` must be NULL or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    run(inst, Call::Reset, String::new, |i| i.reset())
}
const _: fmi2ResetTYPE = Some(fmi2Reset);

// ---------------------------------------------------------------------------------------------
// Getting and setting variables

macro_rules! get_fn {
    ($name:ident, $ty:ident, $call:ident, $method:ident, $elem:ty) => {
        /// Reads variables by value reference (the whole batch is checked first).
        ///
        /// # Safety
        /// `vr` and `value` must be valid for `nvr` elements (or NULL when `nvr` is 0).
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut $elem,
        ) -> fmi2Status {
            // SAFETY: `vr` is valid for `nvr` reads (contract); only used for logging here.
            let args = || format!("vr={}", unsafe { slice(vr, nvr, "vr") }.map(vr_list).unwrap_or_default());
            // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
            let inst = unsafe { instance(c) };
            run(inst, Call::$call, args, |inst| {
                // SAFETY: arrays valid for `nvr` elements per the contract.
                let (vr, out) = unsafe { (slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?) };
                inst.$method(vr, out)
            })
        }
        const _: $ty = Some($name);
    };
}

get_fn!(fmi2GetReal, fmi2GetRealTYPE, GetReal, get_real, fmi2Real);
get_fn!(fmi2GetInteger, fmi2GetIntegerTYPE, GetInteger, get_integer, fmi2Integer);
get_fn!(fmi2GetBoolean, fmi2GetBooleanTYPE, GetBoolean, get_boolean, fmi2Boolean);

/// Reads String variables; the strings stay valid until the next fmi2GetString on this instance.
///
/// # Safety
/// `vr` and `value` must be valid for `nvr` elements (or NULL when `nvr` is 0).
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: `vr` valid for `nvr` reads per the contract; only used for logging here.
    let args = || format!("vr={}", unsafe { slice(vr, nvr, "vr") }.map(vr_list).unwrap_or_default());
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    run(inst, Call::GetString, args, |inst| {
        // SAFETY: arrays valid for `nvr` elements per the contract.
        let (vr, out) = unsafe { (slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?) };
        let ptrs = inst.get_string(vr)?;
        out.copy_from_slice(&ptrs);
        Ok(())
    })
}
const _: fmi2GetStringTYPE = Some(fmi2GetString);

macro_rules! set_fn {
    ($name:ident, $ty:ident, $call:ident, $method:ident, $elem:ty) => {
        /// Writes variables by value reference: the whole batch is validated (known reference,
        /// right type, settable in this state, finite and in range) before any value is applied.
        ///
        /// # Safety
        /// `vr` and `value` must be valid for `nvr` elements (or NULL when `nvr` is 0).
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const $elem,
        ) -> fmi2Status {
            let args = || {
                // SAFETY: arrays valid for `nvr` reads per the contract; only used for logging.
                let (v, x) = unsafe { (slice(vr, nvr, "vr"), slice(value, nvr, "value")) };
                format!(
                    "vr={}, value={:?}",
                    v.map(vr_list).unwrap_or_default(),
                    x.map(|x| x.to_vec()).unwrap_or_default()
                )
            };
            // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
            let inst = unsafe { instance(c) };
            run(inst, Call::$call, args, |inst| {
                // SAFETY: arrays valid for `nvr` elements per the contract.
                let (vr, vals) = unsafe { (slice(vr, nvr, "vr")?, slice(value, nvr, "value")?) };
                inst.$method(vr, vals)
            })
        }
        const _: $ty = Some($name);
    };
}

set_fn!(fmi2SetReal, fmi2SetRealTYPE, SetReal, set_real, fmi2Real);
set_fn!(fmi2SetInteger, fmi2SetIntegerTYPE, SetInteger, set_integer, fmi2Integer);
set_fn!(fmi2SetBoolean, fmi2SetBooleanTYPE, SetBoolean, set_boolean, fmi2Boolean);

/// Writes String variables (NULL or non-UTF-8 strings are rejected; the batch is checked first).
///
/// # Safety
/// `vr` and `value` must be valid for `nvr` elements (or NULL when `nvr` is 0); each string NUL-terminated.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    // SAFETY: `vr` valid for `nvr` reads per the contract; only used for logging here.
    let args = || format!("vr={}", unsafe { slice(vr, nvr, "vr") }.map(vr_list).unwrap_or_default());
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    run(inst, Call::SetString, args, |inst| {
        // SAFETY: arrays valid for `nvr` elements per the contract.
        let (vr, ptrs) = unsafe { (slice(vr, nvr, "vr")?, slice(value, nvr, "value")?) };
        let vals: Vec<Result<String, &'static str>> = ptrs
            .iter()
            .map(|p| {
                if p.is_null() {
                    Err("is NULL")
                } else {
                    // SAFETY: non-NULL, NUL-terminated per the contract.
                    unsafe { c_str(*p) }.map(str::to_string).ok_or("is not valid UTF-8")
                }
            })
            .collect();
        inst.set_string(vr, &vals)
    })
}
const _: fmi2SetStringTYPE = Some(fmi2SetString);

// ---------------------------------------------------------------------------------------------
// FMU state

/// The bodies of the FMU-state functions, shared by FMI 2.0 and FMI 3.0 (`func` names the C
/// function in messages; an FMU state is a `*mut c_void` in both versions).
pub(crate) mod fmu_state {
    use super::{slice, slice_mut, write_out};
    use crate::instance::{error, FmuState, Instance, Res};
    use std::ffi::c_void;

    /// fmiGetFMUstate: a new state, or `*slot` (a state of this instance) overwritten.
    ///
    /// # Safety
    /// `slot` must be NULL or valid for one read and one write.
    pub unsafe fn get(inst: &mut Instance, slot: *mut *mut c_void, func: &str) -> Res {
        if slot.is_null() {
            return Err(error(format!("{func}: the FMU state pointer is NULL")));
        }
        // SAFETY: non-NULL and valid for a read per the contract.
        let existing = unsafe { *slot }.cast::<FmuState>();
        let p = inst.get_fmu_state(existing)?;
        // SAFETY: as above, valid for a write.
        unsafe { write_out(slot, p.cast::<c_void>(), "FMU state") }
    }

    /// fmiFreeFMUstate: frees `*slot` and sets it to NULL (a NULL `*slot` is ignored).
    ///
    /// # Safety
    /// `slot` must be NULL or valid for one read and one write.
    pub unsafe fn free(inst: &mut Instance, slot: *mut *mut c_void, func: &str) -> Res {
        if slot.is_null() {
            return Err(error(format!("{func}: the FMU state pointer is NULL")));
        }
        // SAFETY: non-NULL, valid for a read per the contract.
        let s = unsafe { *slot };
        if s.is_null() {
            return Ok(());
        }
        inst.free_fmu_state(s.cast())?;
        // SAFETY: valid for a write per the contract.
        unsafe { write_out(slot, std::ptr::null_mut(), "FMU state") }
    }

    /// fmiSerializedFMUstateSize into `size`, bytes.
    ///
    /// # Safety
    /// `size` must be NULL or valid for one write.
    pub unsafe fn size(inst: &mut Instance, state: *mut c_void, size: *mut usize) -> Res {
        let n = inst.serialized_size(state.cast())?;
        // SAFETY: valid for a write per the contract.
        unsafe { write_out(size, n, "size") }
    }

    /// fmiSerializeFMUstate into the host's `size` bytes at `buf`.
    ///
    /// # Safety
    /// `buf` must be NULL or valid for `size` writes.
    pub unsafe fn serialize(inst: &mut Instance, state: *mut c_void, buf: *mut u8, size: usize) -> Res {
        // SAFETY: valid for `size` writes per the contract.
        let buf = unsafe { slice_mut(buf, size, "serializedState")? };
        inst.serialize(state.cast(), buf)
    }

    /// fmiDeSerializeFMUstate: validates the bytes, then stores them in a new state or in `*slot`.
    ///
    /// # Safety
    /// `bytes` must be NULL or valid for `size` reads; `slot` NULL or valid for a read and a write.
    pub unsafe fn deserialize(
        inst: &mut Instance,
        bytes: *const u8,
        size: usize,
        slot: *mut *mut c_void,
        func: &str,
    ) -> Res {
        if slot.is_null() {
            return Err(error(format!("{func}: the FMU state pointer is NULL")));
        }
        // SAFETY: valid for `size` reads per the contract.
        let bytes = unsafe { slice(bytes, size, "serializedState")? };
        // SAFETY: non-NULL, valid for a read.
        let existing = unsafe { *slot }.cast::<FmuState>();
        let p = inst.deserialize(bytes, existing)?;
        // SAFETY: valid for a write.
        unsafe { write_out(slot, p.cast::<c_void>(), "FMU state") }
    }
}

/// Saves the complete state (a new one, or overwriting `*FMUstate` if it is a state of this instance).
///
/// # Safety
/// `FMUstate` must be valid for one read and one write.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    // SAFETY: `FMUstate` is valid for one read and one write (the function's contract).
    run(inst, Call::GetFMUstate, String::new, |inst| unsafe { fmu_state::get(inst, FMUstate, "fmi2GetFMUstate") })
}
const _: fmi2GetFMUstateTYPE = Some(fmi2GetFMUstate);

/// Restores a state of this instance (the state machine returns to the state's mode).
///
/// # Safety
/// `c` must be NULL or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    run(inst, Call::SetFMUstate, String::new, |inst| inst.set_fmu_state(FMUstate.cast()))
}
const _: fmi2SetFMUstateTYPE = Some(fmi2SetFMUstate);

/// Frees a state and sets `*FMUstate` to NULL (a NULL `*FMUstate` is ignored).
///
/// # Safety
/// `FMUstate` must be valid for one read and one write.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    // SAFETY: `FMUstate` is valid for one read and one write (the function's contract).
    run(inst, Call::FreeFMUstate, String::new, |inst| unsafe { fmu_state::free(inst, FMUstate, "fmi2FreeFMUstate") })
}
const _: fmi2FreeFMUstateTYPE = Some(fmi2FreeFMUstate);

/// Size of the serialized state, bytes.
///
/// # Safety
/// `size` must be valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    // SAFETY: `size` is valid for one write (the function's contract).
    run(inst, Call::SerializedFMUstateSize, String::new, |inst| unsafe { fmu_state::size(inst, FMUstate, size) })
}
const _: fmi2SerializedFMUstateSizeTYPE = Some(fmi2SerializedFMUstateSize);

/// Copies the serialized state into `serializedState` (`size` ≥ fmi2SerializedFMUstateSize).
///
/// # Safety
/// `serializedState` must be valid for `size` writes.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    // SAFETY: valid for `size` writes per the contract; fmi2Byte (c_char) and u8 have the same layout.
    let body = |inst: &mut Instance| unsafe { fmu_state::serialize(inst, FMUstate, serializedState.cast(), size) };
    run(inst, Call::SerializeFMUstate, || format!("size={size}"), body)
}
const _: fmi2SerializeFMUstateTYPE = Some(fmi2SerializeFMUstate);

/// Rebuilds a state from bytes (fully validated: garbage or truncated bytes give fmi2Error).
///
/// # Safety
/// `serializedState` must be valid for `size` reads; `FMUstate` for one read and one write.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    // SAFETY: valid for `size` reads (same layout as u8) and `FMUstate` for a read and a write, per the contract.
    let body = |inst: &mut Instance| unsafe {
        fmu_state::deserialize(inst, serializedState.cast(), size, FMUstate, "fmi2DeSerializeFMUstate")
    };
    run(inst, Call::DeSerializeFMUstate, || format!("size={size}"), body)
}
const _: fmi2DeSerializeFMUstateTYPE = Some(fmi2DeSerializeFMUstate);

/// Not provided (providesDirectionalDerivative = false): fmi2Error.
///
/// # Safety
/// `c` must be NULL or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _vUnknown_ref: *const fmi2ValueReference,
    _nUnknown: usize,
    _vKnown_ref: *const fmi2ValueReference,
    _nKnown: usize,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    run(inst, Call::GetDirectionalDerivative, String::new, |_| {
        Err(error("fmi2GetDirectionalDerivative: not provided by this FMU (providesDirectionalDerivative=false)"))
    })
}
const _: fmi2GetDirectionalDerivativeTYPE = Some(fmi2GetDirectionalDerivative);

// ---------------------------------------------------------------------------------------------
// Co-Simulation

/// Not supported (canInterpolateInputs = false): fmi2Error.
///
/// # Safety
/// `c` must be NULL or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    run(inst, Call::SetRealInputDerivatives, String::new, |_| {
        Err(error("fmi2SetRealInputDerivatives: not supported (canInterpolateInputs=false)"))
    })
}
const _: fmi2SetRealInputDerivativesTYPE = Some(fmi2SetRealInputDerivatives);

/// Not supported (maxOutputDerivativeOrder = 0): fmi2Error.
///
/// # Safety
/// `c` must be NULL or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    run(inst, Call::GetRealOutputDerivatives, String::new, |_| {
        Err(error("fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder=0)"))
    })
}
const _: fmi2GetRealOutputDerivativesTYPE = Some(fmi2GetRealOutputDerivatives);

/// Advances from `currentCommunicationPoint` (must equal the FMU time within
/// 1e-9·max(1, |t|) s) by `communicationStepSize` > 0 s. A fall is an output; with
/// `stop_on_fall` it returns fmi2Discard and the FMU asks to terminate. With
/// `stop_at_heel_strike` it returns fmi2Discard right after the next heel strike or fall, with
/// fmi2LastSuccessfulTime at its exact time, and stays in StepComplete for the next step.
///
/// # Safety
/// `c` must be NULL or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    let args = || {
        format!(
            "currentCommunicationPoint={currentCommunicationPoint}, communicationStepSize={communicationStepSize}, noSetFMUStatePriorToCurrentPoint={noSetFMUStatePriorToCurrentPoint}"
        )
    };
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    run(inst, Call::DoStep, args, |inst| inst.do_step(currentCommunicationPoint, communicationStepSize))
}
const _: fmi2DoStepTYPE = Some(fmi2DoStep);

/// Never allowed: fmi2DoStep is synchronous, so no step is ever in progress.
///
/// # Safety
/// `c` must be NULL or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    run(inst, Call::CancelStep, String::new, |_| Ok(()))
}
const _: fmi2CancelStepTYPE = Some(fmi2CancelStep);

fn discard(msg: String) -> Res {
    Err(crate::instance::Fail { status: fmi2Status_fmi2Discard, message: msg })
}

/// fmi2DoStepStatus and fmi2PendingStatus: fmi2Discard (no asynchronous steps).
///
/// # Safety
/// `value` must be valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    run(
        inst,
        Call::GetStatus,
        || format!("kind={s}"),
        |_| {
            if value.is_null() {
                return Err(error("fmi2GetStatus: `value` is NULL"));
            }
            discard(format!(
            "fmi2GetStatus: status kind {s} is not available: fmi2DoStep never returns fmi2Pending (synchronous FMU)"
        ))
        },
    )
}
const _: fmi2GetStatusTYPE = Some(fmi2GetStatus);

/// fmi2LastSuccessfulTime: end of the last successful step (the fall time after a stop_on_fall
/// discard), s; other kinds: fmi2Discard.
///
/// # Safety
/// `value` must be valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    run(
        inst,
        Call::GetRealStatus,
        || format!("kind={s}"),
        |inst| {
            if value.is_null() {
                return Err(error("fmi2GetRealStatus: `value` is NULL"));
            }
            if s != fmi2StatusKind_fmi2LastSuccessfulTime {
                return discard(format!("fmi2GetRealStatus: only fmi2LastSuccessfulTime is available, not kind {s}"));
            }
            // SAFETY: non-NULL, valid for a write.
            unsafe { write_out(value, inst.last_successful_time(), "value") }
        },
    )
}
const _: fmi2GetRealStatusTYPE = Some(fmi2GetRealStatus);

/// No Integer status exists: fmi2Discard.
///
/// # Safety
/// `value` must be valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    run(
        inst,
        Call::GetIntegerStatus,
        || format!("kind={s}"),
        |_| {
            if value.is_null() {
                return Err(error("fmi2GetIntegerStatus: `value` is NULL"));
            }
            discard(format!("fmi2GetIntegerStatus: no integer status is defined (kind {s})"))
        },
    )
}
const _: fmi2GetIntegerStatusTYPE = Some(fmi2GetIntegerStatus);

/// fmi2Terminated: whether the FMU asks to end the simulation (a fall with stop_on_fall);
/// other kinds: fmi2Discard.
///
/// # Safety
/// `value` must be valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    run(
        inst,
        Call::GetBooleanStatus,
        || format!("kind={s}"),
        |inst| {
            if value.is_null() {
                return Err(error("fmi2GetBooleanStatus: `value` is NULL"));
            }
            if s != fmi2StatusKind_fmi2Terminated {
                return discard(format!("fmi2GetBooleanStatus: only fmi2Terminated is available, not kind {s}"));
            }
            let v = if inst.terminate_requested() { fmi2True } else { fmi2False } as fmi2Boolean;
            // SAFETY: non-NULL, valid for a write.
            unsafe { write_out(value, v, "value") }
        },
    )
}
const _: fmi2GetBooleanStatusTYPE = Some(fmi2GetBooleanStatus);

/// fmi2PendingStatus: fmi2Discard (never pending).
///
/// # Safety
/// `value` must be valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
    let inst = unsafe { instance(c) };
    run(
        inst,
        Call::GetStringStatus,
        || format!("kind={s}"),
        |_| {
            if value.is_null() {
                return Err(error("fmi2GetStringStatus: `value` is NULL"));
            }
            discard(format!("fmi2GetStringStatus: no string status is available (kind {s}; nothing is pending)"))
        },
    )
}
const _: fmi2GetStringStatusTYPE = Some(fmi2GetStringStatus);

// ---------------------------------------------------------------------------------------------
// Model Exchange: not supported (Co-Simulation only). Exported so that every FMI 2.0 symbol
// resolves; each returns fmi2Error with a log message.

macro_rules! me_stub {
    ($name:ident, $ty:ident, $call:ident $(, $arg:ident : $argty:ty)*) => {
        /// Model Exchange is not supported by this Co-Simulation FMU: fmi2Error.
        ///
        /// # Safety
        /// `c` must be NULL or a live component.
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: fmi2Component $(, $arg: $argty)*) -> fmi2Status {
            $(let _ = $arg;)*
            // SAFETY: `c` is NULL or a live component of this FMU (the function's contract).
            let inst = unsafe { instance(c) };
            run(inst, Call::$call, String::new, |_| Err(error("Model Exchange is not supported")))
        }
        const _: $ty = Some($name);
    };
}

me_stub!(fmi2EnterEventMode, fmi2EnterEventModeTYPE, EnterEventMode);
me_stub!(fmi2NewDiscreteStates, fmi2NewDiscreteStatesTYPE, NewDiscreteStates, eventInfo: *mut fmi2EventInfo);
me_stub!(fmi2EnterContinuousTimeMode, fmi2EnterContinuousTimeModeTYPE, EnterContinuousTimeMode);
me_stub!(
    fmi2CompletedIntegratorStep,
    fmi2CompletedIntegratorStepTYPE,
    CompletedIntegratorStep,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean
);
me_stub!(fmi2SetTime, fmi2SetTimeTYPE, SetTime, time: fmi2Real);
me_stub!(fmi2SetContinuousStates, fmi2SetContinuousStatesTYPE, SetContinuousStates, x: *const fmi2Real, nx: usize);
me_stub!(fmi2GetDerivatives, fmi2GetDerivativesTYPE, GetDerivatives, derivatives: *mut fmi2Real, nx: usize);
me_stub!(fmi2GetEventIndicators, fmi2GetEventIndicatorsTYPE, GetEventIndicators, eventIndicators: *mut fmi2Real, ni: usize);
me_stub!(fmi2GetContinuousStates, fmi2GetContinuousStatesTYPE, GetContinuousStates, x: *mut fmi2Real, nx: usize);
me_stub!(
    fmi2GetNominalsOfContinuousStates,
    fmi2GetNominalsOfContinuousStatesTYPE,
    GetNominalsOfContinuousStates,
    x_nominal: *mut fmi2Real,
    nx: usize
);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::host::{take_logs, Fmu2};

    #[test]
    fn a_panic_becomes_fatal_is_logged_and_only_free_instance_remains() {
        let fmu = Fmu2::new("p");
        let c = fmu.c;
        // SAFETY: `c` is the live instance just created.
        let status = run(unsafe { instance(c) }, Call::Reset, String::new, |_| panic!("boom"));
        assert_eq!(status, FATAL);
        assert!(take_logs().iter().any(|m| m.contains("fmi2Reset: internal error (panic: boom)")));
        // SAFETY: `c` is still a live instance (in state Fatal); dropping `fmu` frees it.
        unsafe {
            assert_eq!(fmi2Reset(c), ERROR);
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), ERROR);
        }
        assert!(take_logs().iter().any(|m| m.contains("not allowed in state Fatal")));
    }

    #[test]
    fn version_and_platform_match_the_headers() {
        // SAFETY: both return pointers to static NUL-terminated strings.
        let (v, p) = unsafe { (CStr::from_ptr(fmi2GetVersion()), CStr::from_ptr(fmi2GetTypesPlatform())) };
        assert_eq!(v.to_bytes_with_nul(), fmi2Version);
        assert_eq!(p.to_bytes_with_nul(), fmi2TypesPlatform);
    }
}
