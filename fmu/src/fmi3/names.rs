//! FMI 3.0 wording of the shared instance's messages.
//!
//! The shared `Instance` serves both FMI versions and names FMI 2.0 functions in its
//! messages; the FMI 3.0 logger passes every message through [`fmi3_wording`], so an FMI 3.0
//! importer reads the names of the functions it called.

/// FMI 2.0 phrases and their FMI 3.0 counterparts, most specific first.
pub const WORDING: &[(&str, &str)] = &[
    (
        "fmi2DoStep returns fmi2Discard and fmi2GetBooleanStatus(fmi2Terminated) is true",
        "fmi3DoStep returns fmi3OK with terminateSimulation = true",
    ),
    ("fmi2GetBooleanStatus(fmi2Terminated) = true", "fmi3DoStep's terminateSimulation = true"),
    ("fmi2GetRealStatus(fmi2LastSuccessfulTime) = fall time", "fmi3Terminate must follow"),
    ("fmi2Discard, e.g. a fall with stop_on_fall", "fmi3Discard"),
    ("fmi2GetReal", "fmi3GetFloat64"),
    ("fmi2SetReal", "fmi3SetFloat64"),
    ("fmi2GetInteger", "fmi3GetInt32"),
    ("fmi2SetInteger", "fmi3SetInt32"),
    ("fmi2GetFMUstate", "fmi3GetFMUState"),
    ("fmi2SetFMUstate", "fmi3SetFMUState"),
    ("fmi2FreeFMUstate", "fmi3FreeFMUState"),
    ("fmi2SerializedFMUstateSize", "fmi3SerializedFMUStateSize"),
    ("fmi2SerializeFMUstate", "fmi3SerializeFMUState"),
    ("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState"),
    ("fmi2SetupExperiment", "fmi3EnterInitializationMode"),
    ("fmi2Instantiate", "fmi3InstantiateCoSimulation"),
    ("fmuResourceLocation", "resourcePath"),
    ("the Real variable", "the Float64 variable"),
    ("the Integer variable", "the Int32 variable"),
    ("not a Real variable", "not a Float64 variable"),
    ("not a Integer variable", "not an Int32 variable"),
    ("fmi2", "fmi3"),
];

/// `msg` with FMI 2.0 names replaced by FMI 3.0 ones.
pub fn fmi3_wording(msg: &str) -> String {
    if !msg.contains("fmi2") && !msg.contains("Real variable") && !msg.contains("Integer variable") {
        return msg.to_string();
    }
    let mut s = msg.to_string();
    for (from, to) in WORDING {
        if s.contains(from) {
            s = s.replace(from, to);
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_fmi3_functions() {
        assert_eq!(
            fmi3_wording("fmi2SetReal: element 0: value reference 9 is the Integer variable `x`, not a Real variable"),
            "fmi3SetFloat64: element 0: value reference 9 is the Int32 variable `x`, not a Float64 variable"
        );
        assert_eq!(fmi3_wording("fmi2DoStep: t = 1"), "fmi3DoStep: t = 1");
        assert_eq!(fmi3_wording("heel strike 3"), "heel strike 3");
    }
}
