//! `documentation/index.html` of the FMI 3.0 FMU, generated from the same tables as its model
//! description (variables, log categories, the FMI 3.0 call table).

use super::machine::CALL_TABLE;
use super::model_description::{instantiation_token, TIME_VR};
use super::names::fmi3_wording;
use crate::html::{policy_file_rules, variables_table, STYLE};
use crate::logging::CATEGORIES;
use crate::variables::Causality;
use crate::xml::xml_escape;
use crate::MODEL_IDENTIFIER;
use std::fmt::Write as _;

/// The HTML documentation page of the FMI 3.0 FMU.
pub fn documentation_html() -> String {
    let mut o = String::with_capacity(48 * 1024);
    let _ = write!(
        o,
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{MODEL_IDENTIFIER} FMI 3.0 FMU</title>
{STYLE}</head><body>
<h1>{MODEL_IDENTIFIER} — FMI 3.0 Co-Simulation FMU of biped-rl</h1>
<p>Instantiation token <code>{token}</code>, version {version}. Platforms: <code>binaries/x86_64-linux</code>,
<code>binaries/x86_64-windows</code>, <code>binaries/aarch64-linux</code> (the binaries shipped are listed in the archive).</p>

<h2>What it is</h2>
<p>The same model as the FMI 2.0 FMU <code>BipedWalker.fmu</code>: a planar two-link walker with circular feet, a PD
hip controller and a tabular Sarsa(λ) learning controller that adds a set-point pulse after each heel strike.
The FMI 2.0 and FMI 3.0 interfaces are generated from one variable table and share one implementation over
<code>biped_core::Simulation</code>: for the same parameters and communication points both give bit-identical values.
{experiment}.</p>

{policy_rules}
<h2>FMI 3.0 specifics</h2>
<ul>
<li>The independent variable <code>time</code> (value reference {TIME_VR}, s) can be read with <code>fmi3GetFloat64</code>.</li>
<li>Types: every Real of the table is a <code>Float64</code>, every Integer an <code>Int32</code>, and
<code>controller_mode</code>, <code>tie_break</code>, <code>trial_end</code>, <code>failure_kind</code> and
<code>failure_cause</code> are Enumerations (their items are the core's names), read and written with
<code>fmi3GetInt64</code> / <code>fmi3SetInt64</code>; there are no arrays, so
<code>nValues</code> must equal <code>nValueReferences</code>. The other types' get/set functions accept only empty batches.</li>
<li><code>resourcePath</code> is the directory of <code>resources/</code> (the shipped policy); it may be NULL when
<code>policy_file</code> is absolute or no policy is needed.</li>
<li><b>Early return</b> (<code>mightReturnEarlyFromDoStep</code>): when the importer instantiates with
<code>earlyReturnAllowed</code>, <code>fmi3DoStep</code> returns at the first heel strike or fall strictly inside the step with
<code>earlyReturn = true</code> and <code>lastSuccessfulTime</code> the exact event time; the outputs hold that step's
<code>omega_dv</code>, reward and trial outcome. The next step starts at <code>lastSuccessfulTime</code>. The walk is the same
as without early return: the integrator does not depend on the communication points.</li>
<li>A fall with <code>stop_on_fall</code>: <code>fmi3DoStep</code> returns <code>fmi3OK</code> with <code>terminateSimulation = true</code>
(and, with early return, <code>lastSuccessfulTime</code> the fall time); only <code>fmi3Terminate</code>, reading, <code>fmi3Reset</code>
and the FMU-state functions are allowed afterwards.</li>
<li>No Event Mode (<code>hasEventMode = false</code>; <code>eventModeUsed</code> must be false), no intermediate update, no clocks,
no derivatives. <code>fmi3ExitInitializationMode</code> enters Step Mode.</li>
<li>FMU states: <code>canGetAndSetFMUState</code> and <code>canSerializeFMUState</code>. A state holds the whole simulation (the core's
snapshot), the FMU's times, the state-machine state and every parameter and input. Bytes of another interface (the
FMI 2.0 FMU, another token), garbage or truncated bytes make <code>fmi3DeserializeFMUState</code> return <code>fmi3Error</code>.</li>
</ul>
"#,
        token = instantiation_token(),
        version = env!("CARGO_PKG_VERSION"),
        experiment = crate::html::default_experiment(),
        policy_rules = policy_file_rules("fmi3ExitInitializationMode"),
    );
    o.push_str(
        "<h2>Parameters</h2>\n<p>Types in the tables are the FMI 2.0 names: Real is Float64, Integer is Int32.</p>\n",
    );
    variables_table(&mut o, Causality::Parameter);
    o.push_str("<h2>Inputs</h2>\n");
    variables_table(&mut o, Causality::Input);
    o.push_str("<h2>Outputs</h2>\n");
    variables_table(&mut o, Causality::Output);
    o.push_str("<h2>Logging</h2>\n<table><tr><th>category</th><th>description</th></tr>\n");
    for c in &CATEGORIES {
        let _ = writeln!(
            o,
            "<tr><td><code>{}</code></td><td>{}</td></tr>",
            c.name,
            xml_escape(&fmi3_wording(c.description))
        );
    }
    o.push_str(
        "</table>\n<h2>Calling sequence (state machine)</h2>\n<p>A call in a state not listed returns \
         <code>fmi3Error</code>, logs why, and changes nothing.</p>\n<table><tr><th>function</th><th>allowed in</th><th>note</th></tr>\n",
    );
    crate::html::call_table(&mut o, &CALL_TABLE);
    o
}
