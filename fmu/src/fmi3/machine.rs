//! The FMI 3.0 Co-Simulation state machine: ONE table saying in which states each FMI 3.0
//! function may be called (bit masks over the instance's [`State`], as the Reference FMUs do).
//!
//! The instance's lifecycle states are shared with FMI 2.0; FMI 3.0 calls them by its own names
//! ([`state_name`]): `StepComplete` is FMI 3.0's Step Mode, `StepFailed` is Step Mode after a
//! step that asked the importer to terminate (`terminateSimulation`).

use crate::machine::{call_table, CallRule, CallTable, State};

// FMI 3.0's Step Mode is the shared StepComplete; StepFailed is Step Mode after terminateSimulation.
use crate::machine::bits::{DONE as STEP, ERR, FAIL as STOP, FATAL, INIT, INST, TERM, WRITABLE};

/// Every state but Fatal (StepCanceled is never reached: FMI 3.0 has no asynchronous steps).
const ALIVE: u16 = INST | INIT | STEP | STOP | TERM | ERR;
/// States in which values can be read.
const READABLE: u16 = INIT | STEP | STOP | TERM | ERR;

const NO_TYPE: &str = "";
const NO_EVENT_MODE: &str = "this FMU has no Event Mode (hasEventMode=false)";
const NO_CLOCKS: &str = "this FMU has no clocks";
const NO_ME: &str = "Model Exchange is not supported by this Co-Simulation FMU";

const VALUES: &str = "values exist from fmi3EnterInitializationMode on";
const PARAMETERS: &str = "parameters before fmi3ExitInitializationMode";

call_table! {
    /// An FMI 3.0 function.
    "fmi3";
    ALIVE | FATAL, "needs no instance" => GetVersion;
    ALIVE, "" => SetDebugLogging;
    0, NO_ME => InstantiateModelExchange;
    0, "creates an instance" => InstantiateCoSimulation;
    0, "Scheduled Execution is not supported by this Co-Simulation FMU" => InstantiateScheduledExecution;
    ALIVE | FATAL, "always allowed (also after fmi3Fatal, so memory is not leaked)" => FreeInstance;
    INST, "only once after fmi3InstantiateCoSimulation or fmi3Reset" => EnterInitializationMode;
    INIT, "only in initialization mode" => ExitInitializationMode;
    0, NO_EVENT_MODE => EnterEventMode;
    STEP | STOP, "only in Step Mode (after fmi3ExitInitializationMode)" => Terminate;
    ALIVE, "" => Reset;
    READABLE, VALUES => GetFloat64, GetInt32, GetInt64, GetBoolean, GetString;
    READABLE, NO_TYPE => GetFloat32, GetInt8, GetUInt8, GetInt16, GetUInt16, GetUInt32, GetUInt64, GetBinary;
    WRITABLE, "parameters before fmi3ExitInitializationMode, inputs until the end" => SetFloat64;
    WRITABLE, PARAMETERS => SetInt32, SetInt64, SetBoolean, SetString;
    WRITABLE, NO_TYPE => SetFloat32, SetInt8, SetUInt8, SetInt16, SetUInt16, SetUInt32, SetUInt64, SetBinary;
    0, "not provided (providesPerElementDependencies=false)" => GetNumberOfVariableDependencies, GetVariableDependencies;
    ALIVE, "" => GetFMUState, SetFMUState, FreeFMUState, SerializedFMUStateSize, SerializeFMUState, DeserializeFMUState;
    0, "not provided (providesDirectionalDerivatives=false)" => GetDirectionalDerivative;
    0, "not provided (providesAdjointDerivatives=false)" => GetAdjointDerivative;
    0, "this FMU has no structural parameters" => EnterConfigurationMode, ExitConfigurationMode;
    0, NO_CLOCKS =>
        GetClock, SetClock, GetIntervalDecimal, GetIntervalFraction, GetShiftDecimal, GetShiftFraction,
        SetIntervalDecimal, SetIntervalFraction, SetShiftDecimal, SetShiftFraction;
    0, NO_EVENT_MODE => EvaluateDiscreteStates, UpdateDiscreteStates;
    0, NO_ME =>
        EnterContinuousTimeMode, CompletedIntegratorStep, SetTime, SetContinuousStates,
        GetContinuousStateDerivatives, GetEventIndicators, GetContinuousStates, GetNominalsOfContinuousStates,
        GetNumberOfEventIndicators, GetNumberOfContinuousStates;
    0, "only from Event Mode, which this FMU does not have (hasEventMode=false): fmi3ExitInitializationMode enters Step Mode" =>
        EnterStepMode;
    0, "not supported (maxOutputDerivativeOrder=0)" => GetOutputDerivatives;
    STEP, "only in Step Mode (after fmi3ExitInitializationMode, before fmi3Terminate, not after terminateSimulation)" =>
        DoStep;
    0, "Scheduled Execution is not supported by this Co-Simulation FMU" => ActivateModelPartition;
}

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
    use crate::fmi2::machine::Call as Call2;
    use crate::machine::assert_indexed;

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
