//! The exported FMI 2.0 C functions. Each one is written by the shared shapes of
//! [`crate::c_api`]: the guard looks up the instance, checks the state machine (one table:
//! [`super::machine::CALL_TABLE`]), runs the safe implementation in [`crate::instance`] under
//! `catch_unwind`, and logs every failure through the host's logger.
//!
//! Signatures use the bindgen types of the official headers (`fmi-sys`), and a
//! `const _: fmi2XxxTYPE = Some(fmi2Xxx);` line per function makes the compiler check them
//! against the standard's typedefs.
#![allow(non_snake_case)] // parameter names as in the standard's headers

use super::machine::Call;
use super::model_description::guid;
use crate::c_api::{
    c_str, debug_logging_function, experiment_function, export, fmu_state_functions, get_strings, getter, instantiate,
    lifecycle_functions, set_strings, setter, write_out,
};
use crate::instance::{error, Fail, Instance, Res};
use crate::logging::{Category, Logger};
use fmi_sys::fmi2::*;
use std::ffi::c_char;
use std::ptr;

const ERROR: fmi2Status = fmi2Status_fmi2Error;

/// What the shared function shapes of [`crate::c_api`] need to know of FMI 2.0.
type Handle = fmi2Component;
type Status = fmi2Status;
type Boxed = Instance;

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
    let body = || {
        // SAFETY: the host passes NULL or NUL-terminated strings.
        let (name, guid_arg, res) = unsafe { (c_str(instanceName), c_str(fmuGUID), c_str(fmuResourceLocation)) };
        let log = Logger::new(callbacks, name.unwrap_or("BipedWalker"), loggingOn != 0);
        let fail = |msg: &str| {
            log.status(ERROR, &format!("fmi2Instantiate: {msg}"));
            ptr::null_mut()
        };
        let name = match crate::c_api::check_instantiation(name, guid_arg, &guid(), "fmuGUID", "GUID") {
            Ok(n) => n,
            Err(m) => return fail(&m),
        };
        if fmuType != fmi2Type_fmi2CoSimulation {
            return fail("this FMU supports Co-Simulation only (fmuType must be fmi2CoSimulation)");
        }
        if !fmuResourceLocation.is_null() && res.is_none() {
            log.log(fmi2Status_fmi2Warning, Category::StatusWarning, "fmuResourceLocation is not valid UTF-8; ignored");
        }
        let inst = Box::new(Instance::new(name, callbacks, loggingOn != 0, res));
        inst.logger.debug(Category::Calls, || {
            format!("fmi2Instantiate(instanceName={name}, fmuResourceLocation={})", res.unwrap_or("NULL"))
        });
        Box::into_raw(inst).cast::<std::ffi::c_void>()
    };
    instantiate("fmi2Instantiate", body, || Logger::new(callbacks, "BipedWalker", true))
}
const _: fmi2InstantiateTYPE = Some(fmi2Instantiate);

/// Frees an instance and every FMU state it still holds (NULL is ignored).
///
/// # Safety
/// `c` must be NULL or a live component of this FMU; it must not be used afterwards.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    // SAFETY: forwarded contract.
    unsafe { crate::c_api::free::<Instance>(c, "fmi2FreeInstance") }
}
const _: fmi2FreeInstanceTYPE = Some(fmi2FreeInstance);

debug_logging_function!(fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE, fmi2Boolean);

// ---------------------------------------------------------------------------------------------
// Initialisation, termination, reset

experiment_function!(fmi2SetupExperiment -> SetupExperiment: fmi2SetupExperimentTYPE, fmi2Boolean, |i| Ok(()));

export! {
    /// Enters initialization mode.
    fn fmi2EnterInitializationMode() -> EnterInitializationMode: fmi2EnterInitializationModeTYPE;
    |i| i.enter_initialization_mode()
}

lifecycle_functions!(
    fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE,
    fmi2Terminate: fmi2TerminateTYPE,
    fmi2Reset: fmi2ResetTYPE,
);

// ---------------------------------------------------------------------------------------------
// Getting and setting variables (the strings a get returns stay valid until the next fmi2GetString)

getter!(fmi2GetReal -> GetReal: fmi2GetRealTYPE, fmi2Real => Instance::get_real);
getter!(fmi2GetInteger -> GetInteger: fmi2GetIntegerTYPE, fmi2Integer => Instance::get_integer);
getter!(fmi2GetBoolean -> GetBoolean: fmi2GetBooleanTYPE, fmi2Boolean => Instance::get_boolean);
getter!(fmi2GetString -> GetString: fmi2GetStringTYPE, fmi2String => get_strings);
setter!(fmi2SetReal -> SetReal: fmi2SetRealTYPE, fmi2Real => Instance::set_real);
setter!(fmi2SetInteger -> SetInteger: fmi2SetIntegerTYPE, fmi2Integer => Instance::set_integer);
setter!(fmi2SetBoolean -> SetBoolean: fmi2SetBooleanTYPE, fmi2Boolean => Instance::set_boolean);
setter!(fmi2SetString -> SetString: fmi2SetStringTYPE, fmi2String => |i, vr, s| set_strings(i, vr, s));

// ---------------------------------------------------------------------------------------------
// FMU state

fmu_state_functions!(
    fmi2FMUstate, fmi2Byte;
    fmi2GetFMUstate -> GetFMUstate: fmi2GetFMUstateTYPE,
    fmi2SetFMUstate -> SetFMUstate: fmi2SetFMUstateTYPE,
    fmi2FreeFMUstate -> FreeFMUstate: fmi2FreeFMUstateTYPE,
    fmi2SerializedFMUstateSize -> SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE,
    fmi2SerializeFMUstate -> SerializeFMUstate: fmi2SerializeFMUstateTYPE,
    fmi2DeSerializeFMUstate -> DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE,
);

export! {
    /// Not provided (providesDirectionalDerivative = false): fmi2Error.
    fn fmi2GetDirectionalDerivative(
        _vUnknown_ref: *const fmi2ValueReference,
        _nUnknown: usize,
        _vKnown_ref: *const fmi2ValueReference,
        _nKnown: usize,
        _dvKnown: *const fmi2Real,
        _dvUnknown: *mut fmi2Real,
    ) -> GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE;
    |_| Err(error("fmi2GetDirectionalDerivative: not provided by this FMU (providesDirectionalDerivative=false)"))
}

// ---------------------------------------------------------------------------------------------
// Co-Simulation

export! {
    /// Not supported (canInterpolateInputs = false): fmi2Error.
    fn fmi2SetRealInputDerivatives(
        _vr: *const fmi2ValueReference,
        _nvr: usize,
        _order: *const fmi2Integer,
        _value: *const fmi2Real,
    ) -> SetRealInputDerivatives: fmi2SetRealInputDerivativesTYPE;
    |_| Err(error("fmi2SetRealInputDerivatives: not supported (canInterpolateInputs=false)"))
}

export! {
    /// Not supported (maxOutputDerivativeOrder = 0): fmi2Error.
    fn fmi2GetRealOutputDerivatives(
        _vr: *const fmi2ValueReference,
        _nvr: usize,
        _order: *const fmi2Integer,
        _value: *mut fmi2Real,
    ) -> GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE;
    |_| Err(error("fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder=0)"))
}

export! {
    /// Advances from `currentCommunicationPoint` (must equal the FMU time within
    /// 1e-9·max(1, |t|) s) by `communicationStepSize` > 0 s. A fall is an output; with
    /// `stop_on_fall` it returns fmi2Discard and the FMU asks to terminate. With
    /// `stop_at_heel_strike` it returns fmi2Discard right after the next heel strike or fall, with
    /// fmi2LastSuccessfulTime at its exact time, and stays in StepComplete for the next step.
    fn fmi2DoStep(
        currentCommunicationPoint: fmi2Real,
        communicationStepSize: fmi2Real,
        noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    ) -> DoStep: fmi2DoStepTYPE;
    log format!(
        "currentCommunicationPoint={currentCommunicationPoint}, communicationStepSize={communicationStepSize}, noSetFMUStatePriorToCurrentPoint={noSetFMUStatePriorToCurrentPoint}"
    );
    |i| i.do_step(currentCommunicationPoint, communicationStepSize)
}

export! {
    /// Never allowed: fmi2DoStep is synchronous, so no step is ever in progress.
    fn fmi2CancelStep() -> CancelStep: fmi2CancelStepTYPE;
    |_| Ok(())
}

/// A status function's answer: `value` must be non-NULL; `read` gives the value of `kind`, or
/// `None` when this FMU has no such status (then fmi2Discard with `missing` as the message).
///
/// # Safety
/// `value` must be NULL or valid for one write.
unsafe fn status_of<T>(
    value: *mut T,
    func: &str,
    read: impl FnOnce() -> Option<T>,
    missing: impl FnOnce() -> String,
) -> Res {
    if value.is_null() {
        return Err(error(format!("{func}: `value` is NULL")));
    }
    match read() {
        // SAFETY: non-NULL, valid for a write per the contract.
        Some(v) => unsafe { write_out(value, v, "value") },
        None => Err(Fail { status: fmi2Status_fmi2Discard, message: format!("{func}: {}", missing()) }),
    }
}

export! {
    /// fmi2DoStepStatus and fmi2PendingStatus: fmi2Discard (no asynchronous steps).
    fn fmi2GetStatus(s: fmi2StatusKind, value: *mut fmi2Status) -> GetStatus: fmi2GetStatusTYPE;
    log format!("kind={s}");
    |_| status_of(value, "fmi2GetStatus", || None, || {
        format!("status kind {s} is not available: fmi2DoStep never returns fmi2Pending (synchronous FMU)")
    })
}

export! {
    /// fmi2LastSuccessfulTime: end of the last successful step (the fall time after a stop_on_fall
    /// discard), s; other kinds: fmi2Discard.
    fn fmi2GetRealStatus(s: fmi2StatusKind, value: *mut fmi2Real) -> GetRealStatus: fmi2GetRealStatusTYPE;
    log format!("kind={s}");
    |i| status_of(value, "fmi2GetRealStatus", || {
        (s == fmi2StatusKind_fmi2LastSuccessfulTime).then(|| i.last_successful_time())
    }, || format!("only fmi2LastSuccessfulTime is available, not kind {s}"))
}

export! {
    /// No Integer status exists: fmi2Discard.
    fn fmi2GetIntegerStatus(s: fmi2StatusKind, value: *mut fmi2Integer) -> GetIntegerStatus: fmi2GetIntegerStatusTYPE;
    log format!("kind={s}");
    |_| status_of(value, "fmi2GetIntegerStatus", || None, || format!("no integer status is defined (kind {s})"))
}

export! {
    /// fmi2Terminated: whether the FMU asks to end the simulation (a fall with stop_on_fall);
    /// other kinds: fmi2Discard.
    fn fmi2GetBooleanStatus(s: fmi2StatusKind, value: *mut fmi2Boolean) -> GetBooleanStatus: fmi2GetBooleanStatusTYPE;
    log format!("kind={s}");
    |i| status_of(value, "fmi2GetBooleanStatus", || {
        (s == fmi2StatusKind_fmi2Terminated).then(|| fmi2Boolean::from(i.terminate_requested()))
    }, || format!("only fmi2Terminated is available, not kind {s}"))
}

export! {
    /// fmi2PendingStatus: fmi2Discard (never pending).
    fn fmi2GetStringStatus(s: fmi2StatusKind, value: *mut fmi2String) -> GetStringStatus: fmi2GetStringStatusTYPE;
    log format!("kind={s}");
    |_| status_of(value, "fmi2GetStringStatus", || None, || {
        format!("no string status is available (kind {s}; nothing is pending)")
    })
}

// ---------------------------------------------------------------------------------------------
// Model Exchange: not supported (Co-Simulation only). Exported so that every FMI 2.0 symbol
// resolves; the call table allows none of them, so each returns fmi2Error with a log message.

crate::c_api::not_offered!(fmi2EnterEventMode -> EnterEventMode: fmi2EnterEventModeTYPE);
crate::c_api::not_offered!(fmi2NewDiscreteStates -> NewDiscreteStates: fmi2NewDiscreteStatesTYPE, eventInfo: *mut fmi2EventInfo);
crate::c_api::not_offered!(fmi2EnterContinuousTimeMode -> EnterContinuousTimeMode: fmi2EnterContinuousTimeModeTYPE);
crate::c_api::not_offered!(
    fmi2CompletedIntegratorStep -> CompletedIntegratorStep: fmi2CompletedIntegratorStepTYPE,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean
);
crate::c_api::not_offered!(fmi2SetTime -> SetTime: fmi2SetTimeTYPE, time: fmi2Real);
crate::c_api::not_offered!(fmi2SetContinuousStates -> SetContinuousStates: fmi2SetContinuousStatesTYPE, x: *const fmi2Real, nx: usize);
crate::c_api::not_offered!(fmi2GetDerivatives -> GetDerivatives: fmi2GetDerivativesTYPE, derivatives: *mut fmi2Real, nx: usize);
crate::c_api::not_offered!(fmi2GetEventIndicators -> GetEventIndicators: fmi2GetEventIndicatorsTYPE, eventIndicators: *mut fmi2Real, ni: usize);
crate::c_api::not_offered!(fmi2GetContinuousStates -> GetContinuousStates: fmi2GetContinuousStatesTYPE, x: *mut fmi2Real, nx: usize);
crate::c_api::not_offered!(
    fmi2GetNominalsOfContinuousStates -> GetNominalsOfContinuousStates: fmi2GetNominalsOfContinuousStatesTYPE,
    x_nominal: *mut fmi2Real,
    nx: usize
);

#[cfg(test)]
mod tests {
    use super::*;
    use biped_fmu_host::{fmi2_functions, take_logs, Fmi2Functions, Fmu2};
    use std::ffi::CStr;

    #[test]
    fn a_panic_becomes_fatal_is_logged_and_only_free_instance_remains() {
        const THIS_FMU: Fmi2Functions = fmi2_functions!(super, crate::guid);
        let fmu = Fmu2::new(THIS_FMU, "p");
        let c = fmu.c;
        // SAFETY: `c` is the live instance just created.
        let status = unsafe { crate::c_api::guard::<Instance, _>(c, Call::Reset, String::new, |_| panic!("boom")) };
        assert_eq!(status, fmi2Status_fmi2Fatal);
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
