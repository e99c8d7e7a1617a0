//! The FMI 3.0 Co-Simulation state machine: ONE table saying in which states each FMI 3.0
//! function may be called (bit masks over the instance's [`State`], as the Reference FMUs do).
//!
//! The instance's lifecycle states are shared with FMI 2.0; FMI 3.0 calls them by its own names
//! ([`state_name`]): `StepComplete` is FMI 3.0's Step Mode, `StepFailed` is Step Mode after a
//! step that asked the importer to terminate (`terminateSimulation`).

use crate::machine::{call_rule, CallRule, CallTable, State};

const INST: u16 = State::Instantiated.bit();
const INIT: u16 = State::InitializationMode.bit();
const STEP: u16 = State::StepComplete.bit();
const STOP: u16 = State::StepFailed.bit();
const TERM: u16 = State::Terminated.bit();
const ERR: u16 = State::Error.bit();
const FATAL: u16 = State::Fatal.bit();

/// Every state but Fatal (StepCanceled is never reached: FMI 3.0 has no asynchronous steps).
const ALIVE: u16 = INST | INIT | STEP | STOP | TERM | ERR;
/// States in which values can be read.
const READABLE: u16 = INIT | STEP | STOP | TERM | ERR;
/// States in which values can be written (which variables: see `Instance::set_*`).
const WRITABLE: u16 = INST | INIT | STEP;

/// An FMI 3.0 function.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[allow(missing_docs)]
pub enum Call {
    GetVersion,
    SetDebugLogging,
    InstantiateModelExchange,
    InstantiateCoSimulation,
    InstantiateScheduledExecution,
    FreeInstance,
    EnterInitializationMode,
    ExitInitializationMode,
    EnterEventMode,
    Terminate,
    Reset,
    GetFloat32,
    GetFloat64,
    GetInt8,
    GetUInt8,
    GetInt16,
    GetUInt16,
    GetInt32,
    GetUInt32,
    GetInt64,
    GetUInt64,
    GetBoolean,
    GetString,
    GetBinary,
    GetClock,
    SetFloat32,
    SetFloat64,
    SetInt8,
    SetUInt8,
    SetInt16,
    SetUInt16,
    SetInt32,
    SetUInt32,
    SetInt64,
    SetUInt64,
    SetBoolean,
    SetString,
    SetBinary,
    SetClock,
    GetNumberOfVariableDependencies,
    GetVariableDependencies,
    GetFMUState,
    SetFMUState,
    FreeFMUState,
    SerializedFMUStateSize,
    SerializeFMUState,
    DeserializeFMUState,
    GetDirectionalDerivative,
    GetAdjointDerivative,
    EnterConfigurationMode,
    ExitConfigurationMode,
    GetIntervalDecimal,
    GetIntervalFraction,
    GetShiftDecimal,
    GetShiftFraction,
    SetIntervalDecimal,
    SetIntervalFraction,
    SetShiftDecimal,
    SetShiftFraction,
    EvaluateDiscreteStates,
    UpdateDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetContinuousStateDerivatives,
    GetEventIndicators,
    GetContinuousStates,
    GetNominalsOfContinuousStates,
    GetNumberOfEventIndicators,
    GetNumberOfContinuousStates,
    EnterStepMode,
    GetOutputDerivatives,
    DoStep,
    ActivateModelPartition,
}

macro_rules! rule {
    ($($row:tt)*) => {
        call_rule!("fmi3", $($row)*)
    };
}

const NO_TYPE: &str = "";
const NO_EVENT_MODE: &str = "this FMU has no Event Mode (hasEventMode=false)";
const NO_CLOCKS: &str = "this FMU has no clocks";
const NO_ME: &str = "Model Exchange is not supported by this Co-Simulation FMU";

/// THE table of allowed states, indexed by `Call as usize`.
pub static CALL_TABLE: [CallRule<Call>; 75] = [
    rule!(GetVersion, ALIVE | FATAL, "needs no instance"),
    rule!(SetDebugLogging, ALIVE, ""),
    rule!(InstantiateModelExchange, 0, NO_ME),
    rule!(InstantiateCoSimulation, 0, "creates an instance"),
    rule!(InstantiateScheduledExecution, 0, "Scheduled Execution is not supported by this Co-Simulation FMU"),
    rule!(FreeInstance, ALIVE | FATAL, "always allowed (also after fmi3Fatal, so memory is not leaked)"),
    rule!(EnterInitializationMode, INST, "only once after fmi3InstantiateCoSimulation or fmi3Reset"),
    rule!(ExitInitializationMode, INIT, "only in initialization mode"),
    rule!(EnterEventMode, 0, NO_EVENT_MODE),
    rule!(Terminate, STEP | STOP, "only in Step Mode (after fmi3ExitInitializationMode)"),
    rule!(Reset, ALIVE, ""),
    rule!(GetFloat32, READABLE, NO_TYPE),
    rule!(GetFloat64, READABLE, "values exist from fmi3EnterInitializationMode on"),
    rule!(GetInt8, READABLE, NO_TYPE),
    rule!(GetUInt8, READABLE, NO_TYPE),
    rule!(GetInt16, READABLE, NO_TYPE),
    rule!(GetUInt16, READABLE, NO_TYPE),
    rule!(GetInt32, READABLE, "values exist from fmi3EnterInitializationMode on"),
    rule!(GetUInt32, READABLE, NO_TYPE),
    rule!(GetInt64, READABLE, NO_TYPE),
    rule!(GetUInt64, READABLE, NO_TYPE),
    rule!(GetBoolean, READABLE, "values exist from fmi3EnterInitializationMode on"),
    rule!(GetString, READABLE, "values exist from fmi3EnterInitializationMode on"),
    rule!(GetBinary, READABLE, NO_TYPE),
    rule!(GetClock, 0, NO_CLOCKS),
    rule!(SetFloat32, WRITABLE, NO_TYPE),
    rule!(SetFloat64, WRITABLE, "parameters before fmi3ExitInitializationMode, inputs until the end"),
    rule!(SetInt8, WRITABLE, NO_TYPE),
    rule!(SetUInt8, WRITABLE, NO_TYPE),
    rule!(SetInt16, WRITABLE, NO_TYPE),
    rule!(SetUInt16, WRITABLE, NO_TYPE),
    rule!(SetInt32, WRITABLE, "parameters before fmi3ExitInitializationMode"),
    rule!(SetUInt32, WRITABLE, NO_TYPE),
    rule!(SetInt64, WRITABLE, NO_TYPE),
    rule!(SetUInt64, WRITABLE, NO_TYPE),
    rule!(SetBoolean, WRITABLE, "parameters before fmi3ExitInitializationMode"),
    rule!(SetString, WRITABLE, "parameters before fmi3ExitInitializationMode"),
    rule!(SetBinary, WRITABLE, NO_TYPE),
    rule!(SetClock, 0, NO_CLOCKS),
    rule!(GetNumberOfVariableDependencies, 0, "not provided (providesPerElementDependencies=false)"),
    rule!(GetVariableDependencies, 0, "not provided (providesPerElementDependencies=false)"),
    rule!(GetFMUState, ALIVE, ""),
    rule!(SetFMUState, ALIVE, ""),
    rule!(FreeFMUState, ALIVE, ""),
    rule!(SerializedFMUStateSize, ALIVE, ""),
    rule!(SerializeFMUState, ALIVE, ""),
    rule!(DeserializeFMUState, ALIVE, ""),
    rule!(GetDirectionalDerivative, 0, "not provided (providesDirectionalDerivatives=false)"),
    rule!(GetAdjointDerivative, 0, "not provided (providesAdjointDerivatives=false)"),
    rule!(EnterConfigurationMode, 0, "this FMU has no structural parameters"),
    rule!(ExitConfigurationMode, 0, "this FMU has no structural parameters"),
    rule!(GetIntervalDecimal, 0, NO_CLOCKS),
    rule!(GetIntervalFraction, 0, NO_CLOCKS),
    rule!(GetShiftDecimal, 0, NO_CLOCKS),
    rule!(GetShiftFraction, 0, NO_CLOCKS),
    rule!(SetIntervalDecimal, 0, NO_CLOCKS),
    rule!(SetIntervalFraction, 0, NO_CLOCKS),
    rule!(SetShiftDecimal, 0, NO_CLOCKS),
    rule!(SetShiftFraction, 0, NO_CLOCKS),
    rule!(EvaluateDiscreteStates, 0, NO_EVENT_MODE),
    rule!(UpdateDiscreteStates, 0, NO_EVENT_MODE),
    rule!(EnterContinuousTimeMode, 0, NO_ME),
    rule!(CompletedIntegratorStep, 0, NO_ME),
    rule!(SetTime, 0, NO_ME),
    rule!(SetContinuousStates, 0, NO_ME),
    rule!(GetContinuousStateDerivatives, 0, NO_ME),
    rule!(GetEventIndicators, 0, NO_ME),
    rule!(GetContinuousStates, 0, NO_ME),
    rule!(GetNominalsOfContinuousStates, 0, NO_ME),
    rule!(GetNumberOfEventIndicators, 0, NO_ME),
    rule!(GetNumberOfContinuousStates, 0, NO_ME),
    rule!(EnterStepMode, 0, "only from Event Mode, which this FMU does not have (hasEventMode=false): fmi3ExitInitializationMode enters Step Mode"),
    rule!(GetOutputDerivatives, 0, "not supported (maxOutputDerivativeOrder=0)"),
    rule!(DoStep, STEP, "only in Step Mode (after fmi3ExitInitializationMode, before fmi3Terminate, not after terminateSimulation)"),
    rule!(ActivateModelPartition, 0, "Scheduled Execution is not supported by this Co-Simulation FMU"),
];

impl CallTable for Call {
    fn rule(self) -> &'static CallRule<Call> {
        &CALL_TABLE[self as usize]
    }

    fn state_name(state: State) -> &'static str {
        state_name(state)
    }
}

/// FMI 3.0's name of an instance state.
pub fn state_name(state: State) -> &'static str {
    match state {
        State::Instantiated => "Instantiated",
        State::InitializationMode => "InitializationMode",
        State::StepComplete => "StepMode",
        State::StepFailed => "StepMode after terminateSimulation",
        State::StepCanceled => "StepCanceled",
        State::Terminated => "Terminated",
        State::Error => "Error",
        State::Fatal => "Fatal",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::machine::{assert_indexed, Call as Call2};

    #[test]
    fn table_is_indexed_by_call() {
        assert_indexed(&CALL_TABLE);
        assert_eq!(Call::DeserializeFMUState.name(), "fmi3DeserializeFMUState");
        assert_eq!(Call::ActivateModelPartition.name(), "fmi3ActivateModelPartition");
    }

    /// The key transitions of both standards' state machines, in both tables: (FMI 2.0 function,
    /// FMI 3.0 function, state, allowed).
    #[test]
    fn key_transitions_follow_the_standards() {
        use State::*;
        let rows = [
            (Some(Call2::DoStep), Some(Call::DoStep), StepComplete, true),
            (Some(Call2::DoStep), Some(Call::DoStep), InitializationMode, false),
            (Some(Call2::DoStep), Some(Call::DoStep), StepFailed, false),
            (Some(Call2::Terminate), Some(Call::Terminate), StepFailed, true),
            (Some(Call2::SetReal), Some(Call::SetFloat64), Instantiated, true),
            (Some(Call2::GetReal), Some(Call::GetFloat64), Instantiated, false),
            (Some(Call2::FreeInstance), Some(Call::FreeInstance), Fatal, true),
            (Some(Call2::Reset), Some(Call::Reset), Fatal, false),
            (Some(Call2::GetBooleanStatus), None, StepFailed, true),
            (None, Some(Call::EnterStepMode), InitializationMode, false),
        ];
        for (two, three, state, ok) in rows {
            if let Some(c) = two {
                assert_eq!(c.allowed(state), ok, "{} in {state:?}", c.name());
            }
            if let Some(c) = three {
                assert_eq!(c.allowed(state), ok, "{} in {state:?}", c.name());
            }
        }
        let m = Call2::DoStep.refusal(Instantiated).unwrap_or_default();
        assert!(m.contains("fmi2DoStep is not allowed in state Instantiated"), "{m}");
        let m = Call::DoStep.refusal(StepFailed).unwrap_or_default();
        assert!(m.contains("fmi3DoStep is not allowed in state StepMode after terminateSimulation"), "{m}");
        assert_eq!(Call::DoStep.refusal(StepComplete), None);
    }
}
