//! The exported FMI 3.0 C functions (all 75 of `fmi3Functions.h`), written by the shared
//! shapes of [`crate::c_api`]: the guard looks up the instance, checks the FMI 3.0 state machine
//! (one table: [`super::machine::CALL_TABLE`]), runs the shared safe implementation in
//! [`crate::instance`] under `catch_unwind`, and logs every failure through `logMessage`.
//!
//! Signatures use fmi-sys's bindgen types of the official FMI 3.0 headers, and a
//! `const _: fmi3XxxTYPE = Some(fmi3Xxx);` line per function makes the compiler check them.
#![allow(non_snake_case)] // parameter names as in the standard's headers

use super::machine::Call;
use super::model_description::{instantiation_token, variable_type, TIME_VR};
use crate::c_api::{
    c_str, check_counts, debug_logging_function, experiment_function, export, fmu_state_functions, get_strings, getter,
    guarded, instantiate, lifecycle_functions, log_refs, lookup, not_offered, refused_instantiation, set_arrays,
    set_strings, setter, slice, write_out,
};
use crate::instance::{error, Instance, Res, Resources};
use crate::logging::{Category, Logger};
use crate::variables::by_vr;
use fmi_sys::fmi3::*;
use std::ffi::c_char;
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

/// What the shared function shapes of [`crate::c_api`] need to know of FMI 3.0.
type Handle = fmi3Instance;
type Status = fmi3Status;
type Boxed = Instance3;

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

impl crate::c_api::Boxed for Instance3 {
    fn is_live(&self) -> bool {
        self.magic == INSTANCE3_MAGIC
    }

    fn instance(&mut self) -> &mut Instance {
        &mut self.inner
    }
}

/// What value reference `vr` is, for a call of another type `ty`.
fn not_of_type(vr: u32, ty: &str) -> String {
    let found = if vr == TIME_VR { Some(("Float64", "time")) } else { by_vr(vr).map(|v| (variable_type(v), v.name)) };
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

debug_logging_function!(fmi3SetDebugLogging: fmi3SetDebugLoggingTYPE, fmi3Boolean);

// ---------------------------------------------------------------------------------------------
// Creation and destruction

refused_instantiation!(
    fmi3InstantiateModelExchange: fmi3InstantiateModelExchangeTYPE,
    "this FMU supports Co-Simulation only (use fmi3InstantiateCoSimulation)"
);
refused_instantiation!(
    fmi3InstantiateScheduledExecution: fmi3InstantiateScheduledExecutionTYPE,
    "this FMU supports Co-Simulation only (use fmi3InstantiateCoSimulation)",
    _clock_update: fmi3ClockUpdateCallback,
    _lock_preemption: fmi3LockPreemptionCallback,
    _unlock_preemption: fmi3UnlockPreemptionCallback
);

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
    let body = || {
        // SAFETY: the host passes NULL or NUL-terminated strings.
        let (name, token, res) = unsafe { (c_str(instanceName), c_str(instantiationToken), c_str(resourcePath)) };
        let log = Logger::new_fmi3(instanceEnvironment, logMessage, name.unwrap_or("BipedWalker"), loggingOn);
        let fail = |msg: &str| {
            log.status(ERROR, &format!("fmi3InstantiateCoSimulation: {msg}"));
            ptr::null_mut()
        };
        let ours = instantiation_token();
        let name = match crate::c_api::check_instantiation(name, token, &ours, "instantiationToken", "token") {
            Ok(n) => n,
            Err(m) => return fail(&m),
        };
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
    };
    instantiate("fmi3InstantiateCoSimulation", body, || {
        Logger::new_fmi3(instanceEnvironment, logMessage, "BipedWalker", true)
    })
}
const _: fmi3InstantiateCoSimulationTYPE = Some(fmi3InstantiateCoSimulation);

/// Frees an instance and every FMU state it still holds (NULL is ignored).
///
/// # Safety
/// `instance_` must be NULL or a live instance of this FMU; it must not be used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance_: fmi3Instance) {
    // SAFETY: forwarded contract.
    unsafe { crate::c_api::free::<Instance3>(instance_, "fmi3FreeInstance") }
}
const _: fmi3FreeInstanceTYPE = Some(fmi3FreeInstance);

// ---------------------------------------------------------------------------------------------
// Initialisation, termination, reset

experiment_function!(
    /// Enters initialization mode with the experiment's times.
    fmi3EnterInitializationMode -> EnterInitializationMode: fmi3EnterInitializationModeTYPE,
    fmi3Boolean,
    |i| i.enter_initialization_mode()
);

lifecycle_functions!(
    fmi3ExitInitializationMode: fmi3ExitInitializationModeTYPE,
    fmi3Terminate: fmi3TerminateTYPE,
    fmi3Reset: fmi3ResetTYPE,
);

// ---------------------------------------------------------------------------------------------
// Getting and setting the types this FMU has: Float64 (with `time`), Int32, Enumeration (as
// Int64), Boolean, String
// (the strings a get returns stay valid until the next fmi3GetString on the instance)

/// Float64 values, `time` (FMI 3.0's independent variable) among the table's variables.
fn get_float64(i: &mut Instance, vr: &[u32], out: &mut [f64]) -> Res {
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
}

/// Booleans as C `bool` (the shared instance reads them as 0 / 1).
fn get_boolean(i: &mut Instance, vr: &[u32], out: &mut [bool]) -> Res {
    let mut read = vec![0i32; vr.len()];
    i.get_boolean(vr, &mut read)?;
    for (slot, x) in out.iter_mut().zip(read) {
        *slot = x != 0;
    }
    Ok(())
}

/// Float64 values; `time` cannot be set.
fn set_float64(i: &mut Instance, vr: &[u32], vals: &[f64]) -> Res {
    if let Some(k) = vr.iter().position(|v| *v == TIME_VR) {
        return Err(error(format!(
            "fmi3SetFloat64: element {k}: `time` is the independent variable and cannot be set; no value was changed"
        )));
    }
    i.set_real(vr, vals)
}

/// Checks that every reference of a batch of `func` is (`enumerations`) or is not an
/// Enumeration variable: FMI 3.0 reads and writes Enumerations with the Int64 functions only,
/// Int32 variables with the Int32 functions only.
fn check_enumerations(func: &str, vr: &[u32], enumerations: bool) -> Res {
    for (k, &r) in vr.iter().enumerate() {
        match by_vr(r) {
            Some(v) if v.enumeration().is_some() != enumerations => {
                let ty = if enumerations { "Enumeration" } else { "Int32" };
                return Err(error(format!("{func}: element {k}: {}", not_of_type(r, ty))));
            }
            _ => {}
        }
    }
    Ok(())
}

/// Int32 values (no Enumeration among them).
fn get_int32(i: &mut Instance, vr: &[u32], out: &mut [i32]) -> Res {
    check_enumerations("fmi3GetInt32", vr, false)?;
    i.get_integer(vr, out)
}

/// Int32 values (no Enumeration among them).
fn set_int32(i: &mut Instance, vr: &[u32], vals: &[i32]) -> Res {
    check_enumerations("fmi3SetInt32", vr, false)?;
    i.set_integer(vr, vals)
}

/// Enumeration values as Int64 (the shared instance keeps them as Integers).
fn get_enumerations(i: &mut Instance, vr: &[u32], out: &mut [i64]) -> Res {
    check_enumerations("fmi3GetInt64", vr, true)?;
    let mut read = vec![0i32; vr.len()];
    i.get_integer(vr, &mut read)?;
    for (slot, x) in out.iter_mut().zip(read) {
        *slot = i64::from(x);
    }
    Ok(())
}

/// Enumeration values from Int64; a value no item has is refused before anything changes.
fn set_enumerations(i: &mut Instance, vr: &[u32], vals: &[i64]) -> Res {
    check_enumerations("fmi3SetInt64", vr, true)?;
    let mut narrow = Vec::with_capacity(vals.len());
    for (k, (&r, &x)) in vr.iter().zip(vals).enumerate() {
        match (by_vr(r), i32::try_from(x)) {
            (Some(v), Ok(n)) if v.in_range(f64::from(n)) => narrow.push(n),
            (v, _) => {
                let (name, range) = v.map_or(("?", String::new()), |v| (v.name, v.range_text()));
                return Err(error(format!(
                    "fmi3SetInt64: element {k}: value {x} for `{name}` is outside its range {range}; no value was changed"
                )));
            }
        }
    }
    i.set_integer(vr, &narrow)
}

getter!(fmi3GetFloat64 -> GetFloat64: fmi3GetFloat64TYPE, fmi3Float64, nValues => get_float64);
getter!(fmi3GetInt32 -> GetInt32: fmi3GetInt32TYPE, fmi3Int32, nValues => get_int32);
getter!(fmi3GetInt64 -> GetInt64: fmi3GetInt64TYPE, fmi3Int64, nValues => get_enumerations);
getter!(fmi3GetBoolean -> GetBoolean: fmi3GetBooleanTYPE, fmi3Boolean, nValues => get_boolean);
getter!(fmi3GetString -> GetString: fmi3GetStringTYPE, fmi3String, nValues => get_strings);
setter!(fmi3SetFloat64 -> SetFloat64: fmi3SetFloat64TYPE, fmi3Float64, nValues => set_float64);
setter!(fmi3SetInt32 -> SetInt32: fmi3SetInt32TYPE, fmi3Int32, nValues => set_int32);
setter!(fmi3SetInt64 -> SetInt64: fmi3SetInt64TYPE, fmi3Int64, nValues => set_enumerations);
setter!(fmi3SetString -> SetString: fmi3SetStringTYPE, fmi3String, nValues => |i, vr, s| set_strings(i, vr, s));

export! {
    /// Writes Boolean variables (any non-zero byte is true; the batch is validated first).
    fn fmi3SetBoolean(vr: *const fmi3ValueReference, n_refs: usize, values: *const fmi3Boolean, nValues: usize)
        -> SetBoolean: fmi3SetBooleanTYPE;
    log log_refs(vr, n_refs);
    |i| {
        // The values are read as bytes (C `bool` has the size and alignment of u8), so a host
        // byte other than 0 or 1 is not undefined behaviour here.
        let (refs, bytes) = set_arrays("fmi3SetBoolean", vr, n_refs, values.cast::<u8>(), nValues)?;
        let vals: Vec<i32> = bytes.iter().map(|b| i32::from(*b != 0)).collect();
        i.set_boolean(refs, &vals)
    }
}

// ---------------------------------------------------------------------------------------------
// Types this FMU has no variables of: an empty batch is fine, any reference is an error

macro_rules! other_type {
    ($get:ident -> $get_call:ident: $get_ty:ident, $set:ident -> $set_call:ident: $set_ty:ident, $name:literal, $elem:ty) => {
        getter!($get -> $get_call: $get_ty, $elem, nValues => |_, vr, _| no_such_type(stringify!($get), $name, vr));
        setter!($set -> $set_call: $set_ty, $elem, nValues => |_, vr, _| no_such_type(stringify!($set), $name, vr));
    };
}

other_type!(fmi3GetFloat32 -> GetFloat32: fmi3GetFloat32TYPE, fmi3SetFloat32 -> SetFloat32: fmi3SetFloat32TYPE, "Float32", fmi3Float32);
other_type!(fmi3GetInt8 -> GetInt8: fmi3GetInt8TYPE, fmi3SetInt8 -> SetInt8: fmi3SetInt8TYPE, "Int8", fmi3Int8);
other_type!(fmi3GetUInt8 -> GetUInt8: fmi3GetUInt8TYPE, fmi3SetUInt8 -> SetUInt8: fmi3SetUInt8TYPE, "UInt8", fmi3UInt8);
other_type!(fmi3GetInt16 -> GetInt16: fmi3GetInt16TYPE, fmi3SetInt16 -> SetInt16: fmi3SetInt16TYPE, "Int16", fmi3Int16);
other_type!(fmi3GetUInt16 -> GetUInt16: fmi3GetUInt16TYPE, fmi3SetUInt16 -> SetUInt16: fmi3SetUInt16TYPE, "UInt16", fmi3UInt16);
other_type!(fmi3GetUInt32 -> GetUInt32: fmi3GetUInt32TYPE, fmi3SetUInt32 -> SetUInt32: fmi3SetUInt32TYPE, "UInt32", fmi3UInt32);
other_type!(fmi3GetUInt64 -> GetUInt64: fmi3GetUInt64TYPE, fmi3SetUInt64 -> SetUInt64: fmi3SetUInt64TYPE, "UInt64", fmi3UInt64);

/// A Binary batch: the counts must agree; an empty one is fine, any reference an error.
///
/// # Safety
/// `vr` must be NULL or valid for `n_refs` reads (the values are never touched).
unsafe fn no_binary(func: &str, vr: *const fmi3ValueReference, n_refs: usize, n_values: usize) -> Res {
    check_counts(func, n_refs, n_values)?;
    // SAFETY: forwarded contract.
    let refs = unsafe { slice(vr, n_refs, "vr")? };
    no_such_type(func, "Binary", refs)
}

export! {
    /// This FMU has no Binary variables: an empty batch is OK, any reference gives fmi3Error.
    fn fmi3GetBinary(vr: *const fmi3ValueReference, n_refs: usize, _sizes: *mut usize, _values: *mut fmi3Binary, nValues: usize)
        -> GetBinary: fmi3GetBinaryTYPE;
    |_| no_binary("fmi3GetBinary", vr, n_refs, nValues)
}

export! {
    /// This FMU has no Binary variables: an empty batch is OK, any reference gives fmi3Error.
    fn fmi3SetBinary(vr: *const fmi3ValueReference, n_refs: usize, _sizes: *const usize, _values: *const fmi3Binary, nValues: usize)
        -> SetBinary: fmi3SetBinaryTYPE;
    |_| no_binary("fmi3SetBinary", vr, n_refs, nValues)
}

// ---------------------------------------------------------------------------------------------
// FMU state

fmu_state_functions!(
    fmi3FMUState, fmi3Byte;
    fmi3GetFMUState -> GetFMUState: fmi3GetFMUStateTYPE,
    fmi3SetFMUState -> SetFMUState: fmi3SetFMUStateTYPE,
    fmi3FreeFMUState -> FreeFMUState: fmi3FreeFMUStateTYPE,
    fmi3SerializedFMUStateSize -> SerializedFMUStateSize: fmi3SerializedFMUStateSizeTYPE,
    fmi3SerializeFMUState -> SerializeFMUState: fmi3SerializeFMUStateTYPE,
    fmi3DeserializeFMUState -> DeserializeFMUState: fmi3DeserializeFMUStateTYPE,
);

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
    let Some(inst) = (unsafe { lookup::<Instance3>(instance_) }) else { return ERROR };
    let early_return_allowed = inst.early_return_allowed;
    guarded(&mut inst.inner, Call::DoStep, args, |i| {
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

not_offered!(fmi3EnterEventMode -> EnterEventMode: fmi3EnterEventModeTYPE);
not_offered!(fmi3GetClock -> GetClock: fmi3GetClockTYPE, vr: *const fmi3ValueReference, n: usize, v: *mut fmi3Clock);
not_offered!(fmi3SetClock -> SetClock: fmi3SetClockTYPE, vr: *const fmi3ValueReference, n: usize, v: *const fmi3Clock);
not_offered!(fmi3GetNumberOfVariableDependencies -> GetNumberOfVariableDependencies: fmi3GetNumberOfVariableDependenciesTYPE,
    vr: fmi3ValueReference, n: *mut usize);
not_offered!(fmi3GetVariableDependencies -> GetVariableDependencies: fmi3GetVariableDependenciesTYPE,
    dependent: fmi3ValueReference, element_of_dependent: *mut usize, independents: *mut fmi3ValueReference, element_of_independents: *mut usize, kinds: *mut fmi3DependencyKind, n: usize);
not_offered!(fmi3GetDirectionalDerivative -> GetDirectionalDerivative: fmi3GetDirectionalDerivativeTYPE,
    unknowns: *const fmi3ValueReference, n_unknowns: usize, knowns: *const fmi3ValueReference, n_knowns: usize, seed: *const fmi3Float64, n_seed: usize, sensitivity: *mut fmi3Float64, n_sensitivity: usize);
not_offered!(fmi3GetAdjointDerivative -> GetAdjointDerivative: fmi3GetAdjointDerivativeTYPE,
    unknowns: *const fmi3ValueReference, n_unknowns: usize, knowns: *const fmi3ValueReference, n_knowns: usize, seed: *const fmi3Float64, n_seed: usize, sensitivity: *mut fmi3Float64, n_sensitivity: usize);
not_offered!(fmi3EnterConfigurationMode -> EnterConfigurationMode: fmi3EnterConfigurationModeTYPE);
not_offered!(fmi3ExitConfigurationMode -> ExitConfigurationMode: fmi3ExitConfigurationModeTYPE);
not_offered!(fmi3GetIntervalDecimal -> GetIntervalDecimal: fmi3GetIntervalDecimalTYPE,
    vr: *const fmi3ValueReference, n: usize, intervals: *mut fmi3Float64, qualifiers: *mut fmi3IntervalQualifier);
not_offered!(fmi3GetIntervalFraction -> GetIntervalFraction: fmi3GetIntervalFractionTYPE,
    vr: *const fmi3ValueReference, n: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64, qualifiers: *mut fmi3IntervalQualifier);
not_offered!(fmi3GetShiftDecimal -> GetShiftDecimal: fmi3GetShiftDecimalTYPE,
    vr: *const fmi3ValueReference, n: usize, shifts: *mut fmi3Float64);
not_offered!(fmi3GetShiftFraction -> GetShiftFraction: fmi3GetShiftFractionTYPE,
    vr: *const fmi3ValueReference, n: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64);
not_offered!(fmi3SetIntervalDecimal -> SetIntervalDecimal: fmi3SetIntervalDecimalTYPE,
    vr: *const fmi3ValueReference, n: usize, intervals: *const fmi3Float64);
not_offered!(fmi3SetIntervalFraction -> SetIntervalFraction: fmi3SetIntervalFractionTYPE,
    vr: *const fmi3ValueReference, n: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64);
not_offered!(fmi3SetShiftDecimal -> SetShiftDecimal: fmi3SetShiftDecimalTYPE,
    vr: *const fmi3ValueReference, n: usize, shifts: *const fmi3Float64);
not_offered!(fmi3SetShiftFraction -> SetShiftFraction: fmi3SetShiftFractionTYPE,
    vr: *const fmi3ValueReference, n: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64);
not_offered!(fmi3EvaluateDiscreteStates -> EvaluateDiscreteStates: fmi3EvaluateDiscreteStatesTYPE);
not_offered!(fmi3UpdateDiscreteStates -> UpdateDiscreteStates: fmi3UpdateDiscreteStatesTYPE,
    need_update: *mut fmi3Boolean, terminate: *mut fmi3Boolean, nominals_changed: *mut fmi3Boolean, values_changed: *mut fmi3Boolean, next_defined: *mut fmi3Boolean, next_time: *mut fmi3Float64);
not_offered!(fmi3EnterContinuousTimeMode -> EnterContinuousTimeMode: fmi3EnterContinuousTimeModeTYPE);
not_offered!(fmi3CompletedIntegratorStep -> CompletedIntegratorStep: fmi3CompletedIntegratorStepTYPE,
    no_set_prior: fmi3Boolean, enter_event_mode: *mut fmi3Boolean, terminate: *mut fmi3Boolean);
not_offered!(fmi3SetTime -> SetTime: fmi3SetTimeTYPE, time: fmi3Float64);
not_offered!(fmi3SetContinuousStates -> SetContinuousStates: fmi3SetContinuousStatesTYPE,
    x: *const fmi3Float64, n: usize);
not_offered!(fmi3GetContinuousStateDerivatives -> GetContinuousStateDerivatives: fmi3GetContinuousStateDerivativesTYPE,
    dx: *mut fmi3Float64, n: usize);
not_offered!(fmi3GetEventIndicators -> GetEventIndicators: fmi3GetEventIndicatorsTYPE, z: *mut fmi3Float64, n: usize);
not_offered!(fmi3GetContinuousStates -> GetContinuousStates: fmi3GetContinuousStatesTYPE,
    x: *mut fmi3Float64, n: usize);
not_offered!(fmi3GetNominalsOfContinuousStates -> GetNominalsOfContinuousStates: fmi3GetNominalsOfContinuousStatesTYPE,
    nominals: *mut fmi3Float64, n: usize);
not_offered!(fmi3GetNumberOfEventIndicators -> GetNumberOfEventIndicators: fmi3GetNumberOfEventIndicatorsTYPE,
    n: *mut usize);
not_offered!(fmi3GetNumberOfContinuousStates -> GetNumberOfContinuousStates: fmi3GetNumberOfContinuousStatesTYPE,
    n: *mut usize);
not_offered!(fmi3EnterStepMode -> EnterStepMode: fmi3EnterStepModeTYPE);
not_offered!(fmi3GetOutputDerivatives -> GetOutputDerivatives: fmi3GetOutputDerivativesTYPE,
    vr: *const fmi3ValueReference, n: usize, orders: *const fmi3Int32, values: *mut fmi3Float64, n_values: usize);
not_offered!(fmi3ActivateModelPartition -> ActivateModelPartition: fmi3ActivateModelPartitionTYPE,
    clock: fmi3ValueReference, activation_time: fmi3Float64);
