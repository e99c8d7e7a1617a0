//! The exported FMI 3.0 C functions (all 75 of `fmi3Functions.h`). Each checks its pointers,
//! looks up the instance, checks the FMI 3.0 state machine (one table:
//! [`super::machine::CALL_TABLE`]), runs the shared safe implementation in
//! [`crate::instance`] under `catch_unwind`, and logs every failure through `logMessage`.
//!
//! Signatures use fmi-sys's bindgen types of the official FMI 3.0 headers, and a
//! `const _: fmi3XxxTYPE = Some(fmi3Xxx);` line per function makes the compiler check them.
#![allow(non_snake_case)] // parameter names as in the standard's headers

use super::machine::{self, illegal_call_message, Call};
use super::model_description::{instantiation_token, type_name, TIME_VR};
use crate::ffi::{c_str, fmu_state, guarded, panic_text, slice, slice_mut, vr_list, write_out};
use crate::instance::{error, Instance, Res, Resources};
use crate::logging::{Category, Logger};
use crate::variables::by_vr;
use fmi_sys::fmi3::*;
use std::ffi::c_char;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;

const OK: fmi3Status = fmi3Status_fmi3OK;
const ERROR: fmi3Status = fmi3Status_fmi3Error;
const FATAL: fmi3Status = fmi3Status_fmi3Fatal;
const DISCARD: fmi3Status = fmi3Status_fmi3Discard;

// The shared instance reports FMI 2.0 status codes; FMI 3.0 uses the same numbers.
const _: () = assert!(
    fmi_sys::fmi2::fmi2Status_fmi2OK == OK
        && fmi_sys::fmi2::fmi2Status_fmi2Warning == fmi3Status_fmi3Warning
        && fmi_sys::fmi2::fmi2Status_fmi2Discard == DISCARD
        && fmi_sys::fmi2::fmi2Status_fmi2Error == ERROR
        && fmi_sys::fmi2::fmi2Status_fmi2Fatal == FATAL
);

/// Marks a live FMI 3.0 instance (an FMI 2.0 component passed here is rejected).
pub const INSTANCE3_MAGIC: u64 = 0x4249_5045_445f_4633; // "BIPED_F3"

/// One FMI 3.0 instance: the shared [`Instance`] plus what `fmi3InstantiateCoSimulation` chose.
#[derive(Debug)]
pub struct Instance3 {
    magic: u64,
    /// The shared instance (variables, steps, FMU states).
    pub inner: Instance,
    /// The importer allows `fmi3DoStep` to return early (at heel strikes and falls).
    pub early_return_allowed: bool,
}

impl Drop for Instance3 {
    fn drop(&mut self) {
        self.magic = 0;
    }
}

/// The instance behind `c`, if `c` is non-NULL and carries the live FMI 3.0 magic.
///
/// # Safety
/// `c` must be NULL or an instance returned by `fmi3InstantiateCoSimulation` and not yet freed,
/// not used from two threads at once.
unsafe fn instance<'a>(c: fmi3Instance) -> Option<&'a mut Instance3> {
    if c.is_null() {
        return None;
    }
    // SAFETY: per this function's contract `c` points to a live `Instance3` created by
    // `Box::into_raw` in fmi3InstantiateCoSimulation; the magic check catches some host mistakes.
    let inst = unsafe { &mut *c.cast::<Instance3>() };
    (inst.magic == INSTANCE3_MAGIC).then_some(inst)
}

/// Runs `body` on the shared instance if `call` is allowed in its state (the guard of both
/// versions: [`crate::ffi::guarded`]).
fn run(
    inst: Option<&mut Instance3>,
    call: Call,
    args: impl FnOnce() -> String,
    body: impl FnOnce(&mut Instance) -> Res,
) -> fmi3Status {
    let Some(inst) = inst else { return ERROR };
    let illegal = |state| (!machine::allowed(call, state)).then(|| illegal_call_message(call, state));
    guarded(&mut inst.inner, machine::rule(call).name, illegal, args, body)
}

/// `vr=[...]` for the call log.
///
/// # Safety
/// `vr` must be NULL or valid for `n` reads.
unsafe fn vr_args(vr: *const fmi3ValueReference, n: usize) -> String {
    // SAFETY: forwarded contract.
    format!("vr={}", unsafe { slice(vr, n, "vr") }.map(vr_list).unwrap_or_default())
}

/// Every variable is a scalar: `nValues` must equal `nValueReferences`.
fn check_counts(func: &str, n_refs: usize, n_values: usize) -> Res {
    if n_refs == n_values {
        Ok(())
    } else {
        Err(error(format!(
            "{func}: nValues = {n_values} but nValueReferences = {n_refs}; every variable of this FMU is a scalar"
        )))
    }
}

/// What value reference `vr` is, for a call of another type `ty`.
fn not_of_type(vr: u32, ty: &str) -> String {
    let found =
        if vr == TIME_VR { Some(("Float64", "time")) } else { by_vr(vr).map(|v| (type_name(v.var_type()), v.name)) };
    match found {
        Some((t, name)) => format!("value reference {vr} is the {t} variable `{name}`, not a {ty} variable"),
        None => format!("unknown value reference {vr}"),
    }
}

/// A batch for a type this FMU has no variable of: empty is fine, anything else is an error.
fn no_such_type(func: &str, ty: &str, vr: &[fmi3ValueReference]) -> Res {
    match vr.first() {
        None => Ok(()),
        Some(&v) => Err(error(format!("{func}: element 0: {} (this FMU has no {ty} variables)", not_of_type(v, ty)))),
    }
}

// ---------------------------------------------------------------------------------------------
// Inquire version number, logging

/// Returns "3.0".
#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}
const _: fmi3GetVersionTYPE = Some(fmi3GetVersion);

/// Switches debug logging and log categories (the same rule as FMI 2.0, see the documentation).
///
/// # Safety
/// `categories` must hold `nCategories` NUL-terminated strings (or be NULL when 0).
#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance_: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    let args = || format!("loggingOn={loggingOn}, nCategories={nCategories}");
    // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
    let inst = unsafe { instance(instance_) };
    run(inst, Call::SetDebugLogging, args, |inst| {
        // SAFETY: `categories` holds `nCategories` pointers per the contract.
        let cats = unsafe { slice(categories, nCategories, "categories")? };
        let mut names = Vec::with_capacity(cats.len());
        for (i, p) in cats.iter().enumerate() {
            // SAFETY: each entry is NULL or a NUL-terminated string per the contract.
            match unsafe { c_str(*p) } {
                Some(s) => names.push(s),
                None => return Err(error(format!("fmi3SetDebugLogging: category {i} is NULL or not UTF-8"))),
            }
        }
        inst.logger.set_debug_logging(loggingOn, &names).map_err(|m| error(format!("fmi3SetDebugLogging: {m}")))
    })
}
const _: fmi3SetDebugLoggingTYPE = Some(fmi3SetDebugLogging);

// ---------------------------------------------------------------------------------------------
// Creation and destruction

/// Model Exchange is not supported: logs why and returns NULL.
///
/// # Safety
/// Pointers as the standard requires (strings NUL-terminated or NULL).
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    // SAFETY: NULL or NUL-terminated per the contract.
    let name = unsafe { c_str(instanceName) }.unwrap_or("BipedWalker");
    Logger::new_fmi3(instanceEnvironment, logMessage, name, false).status(
        ERROR,
        "fmi3InstantiateModelExchange: this FMU supports Co-Simulation only (use fmi3InstantiateCoSimulation)",
    );
    ptr::null_mut()
}
const _: fmi3InstantiateModelExchangeTYPE = Some(fmi3InstantiateModelExchange);

/// Scheduled Execution is not supported: logs why and returns NULL.
///
/// # Safety
/// Pointers as the standard requires (strings NUL-terminated or NULL).
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _clockUpdate: fmi3ClockUpdateCallback,
    _lockPreemption: fmi3LockPreemptionCallback,
    _unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    // SAFETY: NULL or NUL-terminated per the contract.
    let name = unsafe { c_str(instanceName) }.unwrap_or("BipedWalker");
    Logger::new_fmi3(instanceEnvironment, logMessage, name, false).status(
        ERROR,
        "fmi3InstantiateScheduledExecution: this FMU supports Co-Simulation only (use fmi3InstantiateCoSimulation)",
    );
    ptr::null_mut()
}
const _: fmi3InstantiateScheduledExecutionTYPE = Some(fmi3InstantiateScheduledExecution);

/// Creates a Co-Simulation instance: the instantiation token must match, `resourcePath` is the
/// FMU's resources directory (or NULL), Event Mode and intermediate variables are not offered.
/// With `earlyReturnAllowed`, `fmi3DoStep` returns at every heel strike and fall inside a step.
/// Returns NULL (logged) on error.
///
/// # Safety
/// Pointers as the FMI 3.0 standard requires (strings NUL-terminated or NULL; the vr array valid
/// for `nRequiredIntermediateVariables` reads).
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    earlyReturnAllowed: fmi3Boolean,
    _requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the host passes NULL or NUL-terminated strings.
        let (name, token, res) = unsafe { (c_str(instanceName), c_str(instantiationToken), c_str(resourcePath)) };
        let log = Logger::new_fmi3(instanceEnvironment, logMessage, name.unwrap_or("BipedWalker"), loggingOn);
        let fail = |msg: &str| {
            log.status(ERROR, &format!("fmi3InstantiateCoSimulation: {msg}"));
            ptr::null_mut()
        };
        let name = match name {
            Some(n) if !n.is_empty() => n,
            _ => return fail("instanceName must be a non-empty UTF-8 string"),
        };
        let ours = instantiation_token();
        match token {
            Some(t) if t == ours => {}
            Some(t) => {
                return fail(&format!(
                    "instantiationToken {t} does not match this binary's token {ours} (modelDescription.xml and binary differ)"
                ))
            }
            None => return fail("instantiationToken is NULL"),
        }
        if eventModeUsed {
            return fail("eventModeUsed is true but this FMU has no Event Mode (hasEventMode=false)");
        }
        if nRequiredIntermediateVariables != 0 {
            return fail(&format!(
                "{nRequiredIntermediateVariables} required intermediate variables given, but this FMU provides no \
                 intermediate update (providesIntermediateUpdate=false)"
            ));
        }
        if !resourcePath.is_null() && res.is_none() {
            log.log(fmi3Status_fmi3Warning, Category::StatusWarning, "resourcePath is not valid UTF-8; ignored");
        }
        let logger = Logger::new_fmi3(instanceEnvironment, logMessage, name, loggingOn);
        let inst = Box::new(Instance3 {
            magic: INSTANCE3_MAGIC,
            inner: Instance::with_logger(logger, Resources::from_fmi3_path(res), ours),
            early_return_allowed: earlyReturnAllowed,
        });
        inst.inner.logger.debug(Category::Calls, || {
            format!(
                "fmi3InstantiateCoSimulation(instanceName={name}, resourcePath={}, earlyReturnAllowed={earlyReturnAllowed})",
                res.unwrap_or("NULL")
            )
        });
        Box::into_raw(inst).cast::<std::ffi::c_void>()
    }));
    result.unwrap_or_else(|p| {
        Logger::new_fmi3(instanceEnvironment, logMessage, "BipedWalker", true)
            .status(FATAL, &format!("fmi3InstantiateCoSimulation: internal error (panic: {})", panic_text(&*p)));
        ptr::null_mut()
    })
}
const _: fmi3InstantiateCoSimulationTYPE = Some(fmi3InstantiateCoSimulation);

/// Frees an instance and every FMU state it still holds (NULL is ignored).
///
/// # Safety
/// `instance_` must be NULL or a live instance of this FMU; it must not be used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance_: fmi3Instance) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: forwarded contract.
        if let Some(inst) = unsafe { instance(instance_) } {
            inst.inner.logger.debug(Category::Calls, || "fmi3FreeInstance()".into());
            // SAFETY: `instance_` came from `Box::into_raw` in fmi3InstantiateCoSimulation and is
            // freed once; Drop clears the magics and frees the FMU states.
            drop(unsafe { Box::from_raw(instance_.cast::<Instance3>()) });
        }
    }));
}
const _: fmi3FreeInstanceTYPE = Some(fmi3FreeInstance);

// ---------------------------------------------------------------------------------------------
// Initialisation, termination, reset

/// Enters initialization mode with the start time, optional stop time (checked by fmi3DoStep)
/// and tolerance (not used: see the parameter rtol).
///
/// # Safety
/// `instance_` must be NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance_: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    let args = || {
        format!("toleranceDefined={toleranceDefined}, tolerance={tolerance}, startTime={startTime}, stopTimeDefined={stopTimeDefined}, stopTime={stopTime}")
    };
    // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
    let inst = unsafe { instance(instance_) };
    run(inst, Call::EnterInitializationMode, args, |i| {
        i.setup_experiment(toleranceDefined.then_some(tolerance), startTime, stopTimeDefined.then_some(stopTime))?;
        i.enter_initialization_mode()
    })
}
const _: fmi3EnterInitializationModeTYPE = Some(fmi3EnterInitializationMode);

/// Builds the simulation and enters Step Mode; an invalid combination gives fmi3Error naming
/// the parameter (the instance stays in initialization mode, so it can be fixed and retried).
///
/// # Safety
/// `instance_` must be NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance_: fmi3Instance) -> fmi3Status {
    // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
    let inst = unsafe { instance(instance_) };
    run(inst, Call::ExitInitializationMode, String::new, |i| i.exit_initialization_mode())
}
const _: fmi3ExitInitializationModeTYPE = Some(fmi3ExitInitializationMode);

/// Terminates the simulation (values stay readable).
///
/// # Safety
/// `instance_` must be NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(instance_: fmi3Instance) -> fmi3Status {
    // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
    let inst = unsafe { instance(instance_) };
    run(inst, Call::Terminate, String::new, |i| i.terminate())
}
const _: fmi3TerminateTYPE = Some(fmi3Terminate);

/// Back to the state after instantiation (start values; the instantiation choices are kept).
///
/// # Safety
/// `instance_` must be NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(instance_: fmi3Instance) -> fmi3Status {
    // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
    let inst = unsafe { instance(instance_) };
    run(inst, Call::Reset, String::new, |i| i.reset())
}
const _: fmi3ResetTYPE = Some(fmi3Reset);

// ---------------------------------------------------------------------------------------------
// Getting and setting the types this FMU has: Float64 (with `time`), Int32, Boolean, String

/// Reads Float64 variables (`time` included); the whole batch is checked first.
///
/// # Safety
/// `valueReferences` and `values` must be valid for their counts (or NULL when 0).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance_: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: valid for `nValueReferences` reads (the function's contract); only used for logging.
    let args = || unsafe { vr_args(valueReferences, nValueReferences) };
    // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
    let inst = unsafe { instance(instance_) };
    run(inst, Call::GetFloat64, args, |i| {
        check_counts("fmi3GetFloat64", nValueReferences, nValues)?;
        // SAFETY: arrays valid for their counts per the contract.
        let (vr, out) = unsafe {
            (slice(valueReferences, nValueReferences, "valueReferences")?, slice_mut(values, nValues, "values")?)
        };
        if !vr.contains(&TIME_VR) {
            return i.get_real(vr, out);
        }
        let others: Vec<u32> = vr.iter().copied().filter(|v| *v != TIME_VR).collect();
        let mut read = vec![0.0; others.len()];
        i.get_real(&others, &mut read)?;
        let mut read = read.into_iter();
        for (slot, v) in out.iter_mut().zip(vr) {
            *slot = if *v == TIME_VR { i.time() } else { read.next().unwrap_or(f64::NAN) };
        }
        Ok(())
    })
}
const _: fmi3GetFloat64TYPE = Some(fmi3GetFloat64);

/// Reads Int32 variables; the whole batch is checked first.
///
/// # Safety
/// `valueReferences` and `values` must be valid for their counts (or NULL when 0).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt32(
    instance_: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: valid for `nValueReferences` reads (the function's contract); only used for logging.
    let args = || unsafe { vr_args(valueReferences, nValueReferences) };
    // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
    let inst = unsafe { instance(instance_) };
    run(inst, Call::GetInt32, args, |i| {
        check_counts("fmi3GetInt32", nValueReferences, nValues)?;
        // SAFETY: arrays valid for their counts per the contract.
        let (vr, out) = unsafe {
            (slice(valueReferences, nValueReferences, "valueReferences")?, slice_mut(values, nValues, "values")?)
        };
        i.get_integer(vr, out)
    })
}
const _: fmi3GetInt32TYPE = Some(fmi3GetInt32);

/// Reads Boolean variables; the whole batch is checked first.
///
/// # Safety
/// `valueReferences` and `values` must be valid for their counts (or NULL when 0).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBoolean(
    instance_: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: valid for `nValueReferences` reads (the function's contract); only used for logging.
    let args = || unsafe { vr_args(valueReferences, nValueReferences) };
    // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
    let inst = unsafe { instance(instance_) };
    run(inst, Call::GetBoolean, args, |i| {
        check_counts("fmi3GetBoolean", nValueReferences, nValues)?;
        // SAFETY: arrays valid for their counts per the contract.
        let (vr, out) = unsafe {
            (slice(valueReferences, nValueReferences, "valueReferences")?, slice_mut(values, nValues, "values")?)
        };
        let mut read = vec![0i32; vr.len()];
        i.get_boolean(vr, &mut read)?;
        for (slot, x) in out.iter_mut().zip(read) {
            *slot = x != 0;
        }
        Ok(())
    })
}
const _: fmi3GetBooleanTYPE = Some(fmi3GetBoolean);

/// Reads String variables; the strings stay valid until the next fmi3GetString on this instance.
///
/// # Safety
/// `valueReferences` and `values` must be valid for their counts (or NULL when 0).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetString(
    instance_: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3String,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: valid for `nValueReferences` reads (the function's contract); only used for logging.
    let args = || unsafe { vr_args(valueReferences, nValueReferences) };
    // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
    let inst = unsafe { instance(instance_) };
    run(inst, Call::GetString, args, |i| {
        check_counts("fmi3GetString", nValueReferences, nValues)?;
        // SAFETY: arrays valid for their counts per the contract.
        let (vr, out) = unsafe {
            (slice(valueReferences, nValueReferences, "valueReferences")?, slice_mut(values, nValues, "values")?)
        };
        let ptrs = i.get_string(vr)?;
        out.copy_from_slice(&ptrs);
        Ok(())
    })
}
const _: fmi3GetStringTYPE = Some(fmi3GetString);

/// Writes Float64 variables: the whole batch is validated (known reference, right type, settable
/// in this state, finite and in range) before any value is applied; `time` cannot be set.
///
/// # Safety
/// `valueReferences` and `values` must be valid for their counts (or NULL when 0).
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance_: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    let args = || {
        // SAFETY: arrays valid for their counts per the contract; only used for logging.
        let (v, x) = unsafe { (slice(valueReferences, nValueReferences, "vr"), slice(values, nValues, "values")) };
        format!("vr={}, value={:?}", v.map(vr_list).unwrap_or_default(), x.map(|x| x.to_vec()).unwrap_or_default())
    };
    // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
    let inst = unsafe { instance(instance_) };
    run(inst, Call::SetFloat64, args, |i| {
        check_counts("fmi3SetFloat64", nValueReferences, nValues)?;
        // SAFETY: arrays valid for their counts per the contract.
        let (vr, vals) = unsafe {
            (slice(valueReferences, nValueReferences, "valueReferences")?, slice(values, nValues, "values")?)
        };
        if let Some(k) = vr.iter().position(|v| *v == TIME_VR) {
            return Err(error(format!(
                "fmi3SetFloat64: element {k}: `time` is the independent variable and cannot be set; no value was changed"
            )));
        }
        i.set_real(vr, vals)
    })
}
const _: fmi3SetFloat64TYPE = Some(fmi3SetFloat64);

/// Writes Int32 variables (the batch is validated before anything changes).
///
/// # Safety
/// `valueReferences` and `values` must be valid for their counts (or NULL when 0).
#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt32(
    instance_: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    let args = || {
        // SAFETY: arrays valid for their counts per the contract; only used for logging.
        let (v, x) = unsafe { (slice(valueReferences, nValueReferences, "vr"), slice(values, nValues, "values")) };
        format!("vr={}, value={:?}", v.map(vr_list).unwrap_or_default(), x.map(|x| x.to_vec()).unwrap_or_default())
    };
    // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
    let inst = unsafe { instance(instance_) };
    run(inst, Call::SetInt32, args, |i| {
        check_counts("fmi3SetInt32", nValueReferences, nValues)?;
        // SAFETY: arrays valid for their counts per the contract.
        let (vr, vals) = unsafe {
            (slice(valueReferences, nValueReferences, "valueReferences")?, slice(values, nValues, "values")?)
        };
        i.set_integer(vr, vals)
    })
}
const _: fmi3SetInt32TYPE = Some(fmi3SetInt32);

/// Writes Boolean variables (any non-zero byte is true; the batch is validated first).
///
/// # Safety
/// `valueReferences` and `values` must be valid for their counts (or NULL when 0).
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBoolean(
    instance_: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: valid for `nValueReferences` reads (the function's contract); only used for logging.
    let args = || unsafe { vr_args(valueReferences, nValueReferences) };
    // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
    let inst = unsafe { instance(instance_) };
    run(inst, Call::SetBoolean, args, |i| {
        check_counts("fmi3SetBoolean", nValueReferences, nValues)?;
        // SAFETY: arrays valid for their counts per the contract. The values are read as bytes
        // (C `bool` has the size and alignment of u8), so a host byte other than 0 or 1 is not
        // undefined behaviour here.
        let (vr, bytes) = unsafe {
            (
                slice(valueReferences, nValueReferences, "valueReferences")?,
                slice(values.cast::<u8>(), nValues, "values")?,
            )
        };
        let vals: Vec<i32> = bytes.iter().map(|b| i32::from(*b != 0)).collect();
        i.set_boolean(vr, &vals)
    })
}
const _: fmi3SetBooleanTYPE = Some(fmi3SetBoolean);

/// Writes String variables (NULL or non-UTF-8 strings are rejected; the batch is checked first).
///
/// # Safety
/// `valueReferences` and `values` must be valid for their counts; each string NUL-terminated.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetString(
    instance_: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3String,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: valid for `nValueReferences` reads (the function's contract); only used for logging.
    let args = || unsafe { vr_args(valueReferences, nValueReferences) };
    // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
    let inst = unsafe { instance(instance_) };
    run(inst, Call::SetString, args, |i| {
        check_counts("fmi3SetString", nValueReferences, nValues)?;
        // SAFETY: arrays valid for their counts per the contract.
        let (vr, ptrs) = unsafe {
            (slice(valueReferences, nValueReferences, "valueReferences")?, slice(values, nValues, "values")?)
        };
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
        i.set_string(vr, &vals)
    })
}
const _: fmi3SetStringTYPE = Some(fmi3SetString);

// ---------------------------------------------------------------------------------------------
// Types this FMU has no variables of: an empty batch is fine, any reference is an error

macro_rules! other_type_get {
    ($name:ident, $ty:ident, $call:ident, $tyname:literal, $elem:ty) => {
        #[doc = concat!("This FMU has no ", $tyname, " variables: an empty batch is OK, any reference gives fmi3Error.")]
        ///
        /// # Safety
        /// `valueReferences` and `values` must be valid for their counts (or NULL when 0).
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            instance_: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *mut $elem,
            nValues: usize,
        ) -> fmi3Status {
            // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
            let inst = unsafe { instance(instance_) };
            run(inst, Call::$call, String::new, |_| {
                check_counts(stringify!($name), nValueReferences, nValues)?;
                // SAFETY: arrays valid for their counts per the contract.
                let (vr, _) = unsafe {
                    (
                        slice(valueReferences, nValueReferences, "valueReferences")?,
                        slice_mut(values, nValues, "values")?,
                    )
                };
                no_such_type(stringify!($name), $tyname, vr)
            })
        }
        const _: $ty = Some($name);
    };
}

macro_rules! other_type_set {
    ($name:ident, $ty:ident, $call:ident, $tyname:literal, $elem:ty) => {
        #[doc = concat!("This FMU has no ", $tyname, " variables: an empty batch is OK, any reference gives fmi3Error.")]
        ///
        /// # Safety
        /// `valueReferences` and `values` must be valid for their counts (or NULL when 0).
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            instance_: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *const $elem,
            nValues: usize,
        ) -> fmi3Status {
            // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
            let inst = unsafe { instance(instance_) };
            run(inst, Call::$call, String::new, |_| {
                check_counts(stringify!($name), nValueReferences, nValues)?;
                // SAFETY: arrays valid for their counts per the contract.
                let (vr, _) = unsafe {
                    (slice(valueReferences, nValueReferences, "valueReferences")?, slice(values, nValues, "values")?)
                };
                no_such_type(stringify!($name), $tyname, vr)
            })
        }
        const _: $ty = Some($name);
    };
}

other_type_get!(fmi3GetFloat32, fmi3GetFloat32TYPE, GetFloat32, "Float32", fmi3Float32);
other_type_get!(fmi3GetInt8, fmi3GetInt8TYPE, GetInt8, "Int8", fmi3Int8);
other_type_get!(fmi3GetUInt8, fmi3GetUInt8TYPE, GetUInt8, "UInt8", fmi3UInt8);
other_type_get!(fmi3GetInt16, fmi3GetInt16TYPE, GetInt16, "Int16", fmi3Int16);
other_type_get!(fmi3GetUInt16, fmi3GetUInt16TYPE, GetUInt16, "UInt16", fmi3UInt16);
other_type_get!(fmi3GetUInt32, fmi3GetUInt32TYPE, GetUInt32, "UInt32", fmi3UInt32);
other_type_get!(fmi3GetInt64, fmi3GetInt64TYPE, GetInt64, "Int64", fmi3Int64);
other_type_get!(fmi3GetUInt64, fmi3GetUInt64TYPE, GetUInt64, "UInt64", fmi3UInt64);
other_type_set!(fmi3SetFloat32, fmi3SetFloat32TYPE, SetFloat32, "Float32", fmi3Float32);
other_type_set!(fmi3SetInt8, fmi3SetInt8TYPE, SetInt8, "Int8", fmi3Int8);
other_type_set!(fmi3SetUInt8, fmi3SetUInt8TYPE, SetUInt8, "UInt8", fmi3UInt8);
other_type_set!(fmi3SetInt16, fmi3SetInt16TYPE, SetInt16, "Int16", fmi3Int16);
other_type_set!(fmi3SetUInt16, fmi3SetUInt16TYPE, SetUInt16, "UInt16", fmi3UInt16);
other_type_set!(fmi3SetUInt32, fmi3SetUInt32TYPE, SetUInt32, "UInt32", fmi3UInt32);
other_type_set!(fmi3SetInt64, fmi3SetInt64TYPE, SetInt64, "Int64", fmi3Int64);
other_type_set!(fmi3SetUInt64, fmi3SetUInt64TYPE, SetUInt64, "UInt64", fmi3UInt64);

/// This FMU has no Binary variables: an empty batch is OK, any reference gives fmi3Error.
///
/// # Safety
/// The arrays must be valid for their counts (or NULL when 0).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    instance_: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *mut usize,
    _values: *mut fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
    let inst = unsafe { instance(instance_) };
    run(inst, Call::GetBinary, String::new, |_| {
        check_counts("fmi3GetBinary", nValueReferences, nValues)?;
        // SAFETY: valid for `nValueReferences` reads per the contract.
        let vr = unsafe { slice(valueReferences, nValueReferences, "valueReferences")? };
        no_such_type("fmi3GetBinary", "Binary", vr)
    })
}
const _: fmi3GetBinaryTYPE = Some(fmi3GetBinary);

/// This FMU has no Binary variables: an empty batch is OK, any reference gives fmi3Error.
///
/// # Safety
/// The arrays must be valid for their counts (or NULL when 0).
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    instance_: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *const usize,
    _values: *const fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
    let inst = unsafe { instance(instance_) };
    run(inst, Call::SetBinary, String::new, |_| {
        check_counts("fmi3SetBinary", nValueReferences, nValues)?;
        // SAFETY: valid for `nValueReferences` reads per the contract.
        let vr = unsafe { slice(valueReferences, nValueReferences, "valueReferences")? };
        no_such_type("fmi3SetBinary", "Binary", vr)
    })
}
const _: fmi3SetBinaryTYPE = Some(fmi3SetBinary);

// ---------------------------------------------------------------------------------------------
// FMU state

/// Saves the complete state (a new one, or overwriting `*FMUState` if it is a state of this instance).
///
/// # Safety
/// `FMUState` must be valid for one read and one write.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(instance_: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
    let inst = unsafe { instance(instance_) };
    // SAFETY: `FMUState` is valid for one read and one write (the function's contract).
    run(inst, Call::GetFMUState, String::new, |i| unsafe { fmu_state::get(i, FMUState, "fmi3GetFMUState") })
}
const _: fmi3GetFMUStateTYPE = Some(fmi3GetFMUState);

/// Restores a state of this instance (the state machine returns to the state's mode).
///
/// # Safety
/// `instance_` must be NULL or a live instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(instance_: fmi3Instance, FMUState: fmi3FMUState) -> fmi3Status {
    // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
    let inst = unsafe { instance(instance_) };
    run(inst, Call::SetFMUState, String::new, |i| i.set_fmu_state(FMUState.cast()))
}
const _: fmi3SetFMUStateTYPE = Some(fmi3SetFMUState);

/// Frees a state and sets `*FMUState` to NULL (a NULL `*FMUState` is ignored).
///
/// # Safety
/// `FMUState` must be valid for one read and one write.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(instance_: fmi3Instance, FMUState: *mut fmi3FMUState) -> fmi3Status {
    // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
    let inst = unsafe { instance(instance_) };
    // SAFETY: `FMUState` is valid for one read and one write (the function's contract).
    run(inst, Call::FreeFMUState, String::new, |i| unsafe { fmu_state::free(i, FMUState, "fmi3FreeFMUState") })
}
const _: fmi3FreeFMUStateTYPE = Some(fmi3FreeFMUState);

/// Size of the serialized state, bytes.
///
/// # Safety
/// `size` must be valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance_: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
    let inst = unsafe { instance(instance_) };
    // SAFETY: `size` is valid for one write (the function's contract).
    run(inst, Call::SerializedFMUStateSize, String::new, |i| unsafe { fmu_state::size(i, FMUState, size) })
}
const _: fmi3SerializedFMUStateSizeTYPE = Some(fmi3SerializedFMUStateSize);

/// Copies the serialized state into `serializedState` (`size` ≥ fmi3SerializedFMUStateSize).
///
/// # Safety
/// `serializedState` must be valid for `size` writes.
#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance_: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
    let inst = unsafe { instance(instance_) };
    // SAFETY: valid for `size` writes per the contract.
    let body = |i: &mut Instance| unsafe { fmu_state::serialize(i, FMUState, serializedState, size) };
    run(inst, Call::SerializeFMUState, || format!("size={size}"), body)
}
const _: fmi3SerializeFMUStateTYPE = Some(fmi3SerializeFMUState);

/// Rebuilds a state from bytes (fully validated: garbage, truncated or FMI 2.0 bytes give fmi3Error).
///
/// # Safety
/// `serializedState` must be valid for `size` reads; `FMUState` for one read and one write.
#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance_: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
    let inst = unsafe { instance(instance_) };
    // SAFETY: valid for `size` reads and `FMUState` for a read and a write, per the contract.
    let body = |i: &mut Instance| unsafe {
        fmu_state::deserialize(i, serializedState, size, FMUState, "fmi3DeserializeFMUState")
    };
    run(inst, Call::DeserializeFMUState, || format!("size={size}"), body)
}
const _: fmi3DeserializeFMUStateTYPE = Some(fmi3DeserializeFMUState);

// ---------------------------------------------------------------------------------------------
// Co-Simulation

/// Advances from `currentCommunicationPoint` (must equal the FMU time within 1e-9·max(1, |t|) s)
/// by `communicationStepSize` > 0 s. With `earlyReturnAllowed` it returns at the first heel
/// strike or fall inside the step (`earlyReturn` true, `lastSuccessfulTime` its exact time, s).
/// A fall with `stop_on_fall` sets `terminateSimulation` (status fmi3OK; fmi3Terminate must follow).
///
/// # Safety
/// `instance_` must be NULL or a live instance; each out-pointer valid for one write.
#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    instance_: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    let (t, h) = (currentCommunicationPoint, communicationStepSize);
    let args = || {
        format!("currentCommunicationPoint={t}, communicationStepSize={h}, noSetFMUStatePriorToCurrentPoint={noSetFMUStatePriorToCurrentPoint}")
    };
    // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
    let inst = unsafe { instance(instance_) };
    let early_return_allowed = inst.as_deref().is_some_and(|i| i.early_return_allowed);
    run(inst, Call::DoStep, args, |i| {
        for (null, name) in [
            (eventHandlingNeeded.is_null(), "eventHandlingNeeded"),
            (terminateSimulation.is_null(), "terminateSimulation"),
            (earlyReturn.is_null(), "earlyReturn"),
            (lastSuccessfulTime.is_null(), "lastSuccessfulTime"),
        ] {
            if null {
                return Err(error(format!("fmi3DoStep: `{name}` is NULL")));
            }
        }
        let early = match i.step(t, h, early_return_allowed) {
            Ok(early) => early.is_some(),
            // A fall with stop_on_fall: FMI 3.0 reports it as terminateSimulation, not as an error.
            Err(f) if f.status == DISCARD && i.terminate_requested() => {
                i.logger.log(OK, Category::Events, &f.message);
                early_return_allowed && i.time() < t + h
            }
            Err(f) => return Err(f),
        };
        let terminate = i.terminate_requested();
        let reached = i.time();
        // SAFETY: each pointer was checked non-NULL above and is valid for one write (contract).
        unsafe {
            write_out(eventHandlingNeeded, false, "eventHandlingNeeded")?;
            write_out(terminateSimulation, terminate, "terminateSimulation")?;
            write_out(earlyReturn, early, "earlyReturn")?;
            write_out(lastSuccessfulTime, reached, "lastSuccessfulTime")
        }
    })
}
const _: fmi3DoStepTYPE = Some(fmi3DoStep);

// ---------------------------------------------------------------------------------------------
// Everything this Co-Simulation FMU does not offer (Model Exchange, Scheduled Execution, Event
// Mode, clocks, derivatives, dependencies, configuration mode). Exported so that every FMI 3.0
// symbol resolves; the table allows none of them in any state, so each logs why and returns
// fmi3Error.

macro_rules! never {
    ($name:ident, $ty:ident, $call:ident $(, $arg:ident : $argty:ty)*) => {
        /// Not offered by this Co-Simulation FMU: fmi3Error with a log message (see the call table).
        ///
        /// # Safety
        /// `instance_` must be NULL or a live instance.
        #[no_mangle]
        pub unsafe extern "C" fn $name(instance_: fmi3Instance $(, $arg: $argty)*) -> fmi3Status {
            $(let _ = $arg;)*
            // SAFETY: `instance_` is NULL or a live instance of this FMU (the function's contract).
            let inst = unsafe { instance(instance_) };
            run(inst, Call::$call, String::new, |_| {
                Err(error(concat!(stringify!($name), " is not offered by this FMU")))
            })
        }
        const _: $ty = Some($name);
    };
}

never!(fmi3EnterEventMode, fmi3EnterEventModeTYPE, EnterEventMode);
never!(fmi3GetClock, fmi3GetClockTYPE, GetClock, vr: *const fmi3ValueReference, n: usize, v: *mut fmi3Clock);
never!(fmi3SetClock, fmi3SetClockTYPE, SetClock, vr: *const fmi3ValueReference, n: usize, v: *const fmi3Clock);
never!(
    fmi3GetNumberOfVariableDependencies,
    fmi3GetNumberOfVariableDependenciesTYPE,
    GetNumberOfVariableDependencies,
    vr: fmi3ValueReference,
    n: *mut usize
);
never!(
    fmi3GetVariableDependencies,
    fmi3GetVariableDependenciesTYPE,
    GetVariableDependencies,
    dependent: fmi3ValueReference,
    element_of_dependent: *mut usize,
    independents: *mut fmi3ValueReference,
    element_of_independents: *mut usize,
    kinds: *mut fmi3DependencyKind,
    n: usize
);
never!(
    fmi3GetDirectionalDerivative,
    fmi3GetDirectionalDerivativeTYPE,
    GetDirectionalDerivative,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
    seed: *const fmi3Float64,
    n_seed: usize,
    sensitivity: *mut fmi3Float64,
    n_sensitivity: usize
);
never!(
    fmi3GetAdjointDerivative,
    fmi3GetAdjointDerivativeTYPE,
    GetAdjointDerivative,
    unknowns: *const fmi3ValueReference,
    n_unknowns: usize,
    knowns: *const fmi3ValueReference,
    n_knowns: usize,
    seed: *const fmi3Float64,
    n_seed: usize,
    sensitivity: *mut fmi3Float64,
    n_sensitivity: usize
);
never!(fmi3EnterConfigurationMode, fmi3EnterConfigurationModeTYPE, EnterConfigurationMode);
never!(fmi3ExitConfigurationMode, fmi3ExitConfigurationModeTYPE, ExitConfigurationMode);
never!(
    fmi3GetIntervalDecimal,
    fmi3GetIntervalDecimalTYPE,
    GetIntervalDecimal,
    vr: *const fmi3ValueReference,
    n: usize,
    intervals: *mut fmi3Float64,
    qualifiers: *mut fmi3IntervalQualifier
);
never!(
    fmi3GetIntervalFraction,
    fmi3GetIntervalFractionTYPE,
    GetIntervalFraction,
    vr: *const fmi3ValueReference,
    n: usize,
    counters: *mut fmi3UInt64,
    resolutions: *mut fmi3UInt64,
    qualifiers: *mut fmi3IntervalQualifier
);
never!(
    fmi3GetShiftDecimal,
    fmi3GetShiftDecimalTYPE,
    GetShiftDecimal,
    vr: *const fmi3ValueReference,
    n: usize,
    shifts: *mut fmi3Float64
);
never!(
    fmi3GetShiftFraction,
    fmi3GetShiftFractionTYPE,
    GetShiftFraction,
    vr: *const fmi3ValueReference,
    n: usize,
    counters: *mut fmi3UInt64,
    resolutions: *mut fmi3UInt64
);
never!(
    fmi3SetIntervalDecimal,
    fmi3SetIntervalDecimalTYPE,
    SetIntervalDecimal,
    vr: *const fmi3ValueReference,
    n: usize,
    intervals: *const fmi3Float64
);
never!(
    fmi3SetIntervalFraction,
    fmi3SetIntervalFractionTYPE,
    SetIntervalFraction,
    vr: *const fmi3ValueReference,
    n: usize,
    counters: *const fmi3UInt64,
    resolutions: *const fmi3UInt64
);
never!(
    fmi3SetShiftDecimal,
    fmi3SetShiftDecimalTYPE,
    SetShiftDecimal,
    vr: *const fmi3ValueReference,
    n: usize,
    shifts: *const fmi3Float64
);
never!(
    fmi3SetShiftFraction,
    fmi3SetShiftFractionTYPE,
    SetShiftFraction,
    vr: *const fmi3ValueReference,
    n: usize,
    counters: *const fmi3UInt64,
    resolutions: *const fmi3UInt64
);
never!(fmi3EvaluateDiscreteStates, fmi3EvaluateDiscreteStatesTYPE, EvaluateDiscreteStates);
never!(
    fmi3UpdateDiscreteStates,
    fmi3UpdateDiscreteStatesTYPE,
    UpdateDiscreteStates,
    need_update: *mut fmi3Boolean,
    terminate: *mut fmi3Boolean,
    nominals_changed: *mut fmi3Boolean,
    values_changed: *mut fmi3Boolean,
    next_defined: *mut fmi3Boolean,
    next_time: *mut fmi3Float64
);
never!(fmi3EnterContinuousTimeMode, fmi3EnterContinuousTimeModeTYPE, EnterContinuousTimeMode);
never!(
    fmi3CompletedIntegratorStep,
    fmi3CompletedIntegratorStepTYPE,
    CompletedIntegratorStep,
    no_set_prior: fmi3Boolean,
    enter_event_mode: *mut fmi3Boolean,
    terminate: *mut fmi3Boolean
);
never!(fmi3SetTime, fmi3SetTimeTYPE, SetTime, time: fmi3Float64);
never!(fmi3SetContinuousStates, fmi3SetContinuousStatesTYPE, SetContinuousStates, x: *const fmi3Float64, n: usize);
never!(
    fmi3GetContinuousStateDerivatives,
    fmi3GetContinuousStateDerivativesTYPE,
    GetContinuousStateDerivatives,
    dx: *mut fmi3Float64,
    n: usize
);
never!(fmi3GetEventIndicators, fmi3GetEventIndicatorsTYPE, GetEventIndicators, z: *mut fmi3Float64, n: usize);
never!(fmi3GetContinuousStates, fmi3GetContinuousStatesTYPE, GetContinuousStates, x: *mut fmi3Float64, n: usize);
never!(
    fmi3GetNominalsOfContinuousStates,
    fmi3GetNominalsOfContinuousStatesTYPE,
    GetNominalsOfContinuousStates,
    nominals: *mut fmi3Float64,
    n: usize
);
never!(fmi3GetNumberOfEventIndicators, fmi3GetNumberOfEventIndicatorsTYPE, GetNumberOfEventIndicators, n: *mut usize);
never!(
    fmi3GetNumberOfContinuousStates,
    fmi3GetNumberOfContinuousStatesTYPE,
    GetNumberOfContinuousStates,
    n: *mut usize
);
never!(fmi3EnterStepMode, fmi3EnterStepModeTYPE, EnterStepMode);
never!(
    fmi3GetOutputDerivatives,
    fmi3GetOutputDerivativesTYPE,
    GetOutputDerivatives,
    vr: *const fmi3ValueReference,
    n: usize,
    orders: *const fmi3Int32,
    values: *mut fmi3Float64,
    n_values: usize
);
never!(
    fmi3ActivateModelPartition,
    fmi3ActivateModelPartitionTYPE,
    ActivateModelPartition,
    clock: fmi3ValueReference,
    activation_time: fmi3Float64
);
