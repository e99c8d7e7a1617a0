//! FMI 2.0's table of the states in which each function may be called.

use crate::machine::bits::*;
use crate::machine::{call_table, CallRule, CallTable, State};

/// Every state but Fatal.
const ALIVE: u16 = INST | INIT | DONE | FAIL | CANC | TERM | ERR;
/// States in which values can be read.
const READABLE: u16 = INIT | DONE | FAIL | CANC | TERM | ERR;
/// States in which the status functions answer.
const STATUS: u16 = DONE | FAIL | CANC | TERM;

call_table! {
    /// An FMI 2.0 function.
    "fmi2";
    ALIVE | FATAL, "needs no instance" => GetTypesPlatform, GetVersion;
    ALIVE, "" => SetDebugLogging;
    0, "creates an instance" => Instantiate;
    ALIVE | FATAL, "always allowed (also after fmi2Fatal, so memory is not leaked)" => FreeInstance;
    INST, "only before fmi2EnterInitializationMode" => SetupExperiment;
    INST, "only once after fmi2Instantiate or fmi2Reset" => EnterInitializationMode;
    INIT, "only in initialization mode" => ExitInitializationMode;
    DONE | FAIL | CANC, "only after initialization" => Terminate;
    ALIVE, "" => Reset;
    READABLE, "values exist from fmi2EnterInitializationMode on" => GetReal, GetInteger, GetBoolean, GetString;
    WRITABLE, "parameters before fmi2ExitInitializationMode, inputs until the end" => SetReal;
    WRITABLE, "parameters before fmi2ExitInitializationMode" => SetInteger, SetBoolean, SetString;
    ALIVE, "" => GetFMUstate, SetFMUstate, FreeFMUstate, SerializedFMUstateSize, SerializeFMUstate, DeSerializeFMUstate;
    READABLE, "not provided (providesDirectionalDerivative=false)" => GetDirectionalDerivative;
    INST | INIT | DONE, "not supported (canInterpolateInputs=false)" => SetRealInputDerivatives;
    DONE | FAIL | CANC | TERM | ERR, "not supported (maxOutputDerivativeOrder=0)" => GetRealOutputDerivatives;
    DONE, "only in StepComplete (after fmi2ExitInitializationMode, before fmi2Terminate)" => DoStep;
    0, "there is never a step in progress: fmi2DoStep is synchronous (canRunAsynchronuously=false)" => CancelStep;
    STATUS, "only after fmi2DoStep" => GetStatus, GetRealStatus, GetIntegerStatus, GetBooleanStatus, GetStringStatus;
    0, "Model Exchange is not supported by this Co-Simulation FMU" =>
        EnterEventMode, NewDiscreteStates, EnterContinuousTimeMode, CompletedIntegratorStep, SetTime,
        SetContinuousStates, GetDerivatives, GetEventIndicators, GetContinuousStates, GetNominalsOfContinuousStates;
}

impl CallTable for Call {
    fn rule(self) -> &'static CallRule<Call> {
        &CALL_TABLE[self as usize]
    }

    fn state_name(state: State) -> &'static str {
        state.name()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::machine::assert_indexed;

    #[test]
    fn table_is_indexed_by_call() {
        assert_indexed(&CALL_TABLE);
        assert_eq!(Call::DeSerializeFMUstate.name(), "fmi2DeSerializeFMUstate");
    }
}
