//! `documentation/index.html` of the FMI 2.0 FMU, generated from the same tables as the model
//! description (the parts both versions' pages share: [`crate::html`]).

use super::machine::CALL_TABLE;
use super::model_description::guid;
use crate::html::{call_table, default_experiment, policy_file_rules, variables_table, STYLE};
use crate::logging::CATEGORIES;
use crate::variables::Causality;
use crate::xml::xml_escape;
use crate::MODEL_IDENTIFIER;
use std::fmt::Write as _;

/// The HTML documentation page.
pub fn documentation_html() -> String {
    let mut o = String::with_capacity(48 * 1024);
    let _ = write!(
        o,
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{MODEL_IDENTIFIER} FMU</title>
{STYLE}</head><body>
<h1>{MODEL_IDENTIFIER} — FMI 2.0 Co-Simulation FMU of biped-rl</h1>
<p>GUID <code>{guid}</code>, version {version}. Platforms: <code>binaries/linux64/{MODEL_IDENTIFIER}.so</code>, <code>binaries/win64/{MODEL_IDENTIFIER}.dll</code>.
The same model as an FMI 3.0 Co-Simulation FMU (with early return at heel strikes): <code>{MODEL_IDENTIFIER}3.fmu</code>.</p>

<h2>What it is</h2>
<p>A planar two-link walker (no knees, circular feet that roll without slip) on a flat floor with
step-downs, driven at the hip by a PD controller <i>τ = kp (φ<sub>d</sub> + φ<sub>act</sub> − φ<sub>r</sub>) − kd φ̇<sub>r</sub></i>.
A learning controller (tabular Sarsa(λ), the paper “Reinforcement Learning Control for Biped Robot Walking on
Uneven Surfaces”) reads <i>ω<sub>dv</sub></i>, the deviation of the stance-leg rate just after each heel strike from its
nominal value, and adds a short set-point pulse <i>φ<sub>act</sub></i> ∈ {{0, 0.1, …, 2.0}} rad so that the walker recovers
from a step-down instead of falling. Swing phases are integrated by DOP853 (tolerances <code>rtol</code>, <code>atol</code>);
heel strikes and falls are located on the dense output and impacts are plastic. The FMU is a thin adapter over
<code>biped_core::Simulation</code>: what it computes is bit-identical to the native library for the same parameters
and communication steps.</p>
<p><b>Which walker.</b> The start values are the <i>recommended</i> configuration of biped-rl's learning study
(<code>resources/recommended.json</code>, a <code>SimConfig</code>): the walker preset C, ω<sub>dv</sub> in 0.25 rad/s
intervals, and <code>resources/policy.json</code>, the policy trained for it, walks the paper's test scenario and
overcomes every step-down of 1–40 mm. The paper's own walker is <code>resources/paper.json</code>: set its parameters
and <code>policy_file = "policy_paper.json"</code> (its policy, trained with the paper's reading of the learning rules).
The learning rules of mode 2 are parameters too (<code>converged_walks_on</code>, <code>truncation_bootstraps</code>,
<code>chain_untriggered</code>, <code>episode_per_drop</code>, <code>reward_absolute_deviation</code>, <code>tie_break</code>;
false or 0 is the paper's reading), so those start values give the paper's learning as well.</p>
<p>{experiment}. The walker starts on its nominal limit
cycle just after a heel strike at the start time. Communication steps may vary
(<code>canHandleVariableCommunicationStepSize</code>); each <code>fmi2DoStep</code> must start at the FMU's time within
1e-9·max(1, |t|) s and have a step &gt; 0 (and end before the stop time if one was set).</p>

<h2>Controller modes (<code>controller_mode</code>)</h2>
<table>
<tr><th>code</th><th>mode</th><th>behaviour</th></tr>
<tr><td>0</td><td>PD only</td><td>The PD controller alone (the paper's baseline). Rewards are still computed.</td></tr>
<tr><td>1</td><td>learned policy</td><td>Greedy action of a Q-table, no exploration, no updates. The table is
<code>policy_file</code>, or when that is empty the trained policy shipped in <code>resources/policy.json</code>
(found through <code>fmuResourceLocation</code>).</td></tr>
<tr><td>2</td><td>learning online</td><td>Sarsa(λ) explores (ε, T) and updates the table while walking. A trial ends on a
fall, after 10 steps back on the limit cycle, or at <code>trial_max_steps</code>; the next trial then starts on the limit
cycle (with <code>trial_step_down</code> after <code>steps_before_drop</code> steps). Starts from a zero table, or from
<code>policy_file</code> if set.</td></tr>
<tr><td>3</td><td>external set-point</td><td>The input <code>set_point_offset</code> is added to φ<sub>d</sub>: a controller in the host
closes the loop.</td></tr>
</table>

{policy_rules}
<h2>Step-downs</h2>
<ul>
<li><b>Terrain parameters</b> <code>step_down_k_position</code>/<code>step_down_k_height</code> (k = 1…4): beyond the edge the
floor is lower by the height; a slot with height 0 is unused.</li>
<li><b>Input</b> <code>step_down_height</code>, edge-triggered. At the start of every <code>fmi2DoStep</code> (and at
<code>fmi2ExitInitializationMode</code>, compared with 0) the FMU compares the input with the value it saw last time. If it
changed and the new value is &gt; 0, the floor under the <i>next landing foot</i> is lowered by that value at the next
heel strike. It is lowered once, relative to the floor the walker stands on. Setting the same value again does nothing.
To get a second drop of the same height, set 0 for at least one communication step first. A change made before the
pending drop was applied replaces it. Changes to 0 schedule nothing.</li>
<li><b>Trials</b>: <code>trial_step_down</code> &gt; 0 lowers the floor after <code>steps_before_drop</code> heel strikes of every trial
(the first one and each restarted one; use <code>steps_before_drop</code> ≥ 1).</li>
</ul>

<h2>How a fall is reported</h2>
<p>A fall (forward, backward, or “flight”, i.e. the contact force turning negative; also a step longer than
<code>step_time_limit</code>) is a result of the simulation, not an error. The output <code>fallen</code> becomes true,
<code>last_reward</code> is −100, and the walker lies where it fell while time passes. <code>fmi2DoStep</code> still returns
<code>fmi2OK</code>. With <code>restart_after_fall</code> a new trial starts on the limit cycle (<code>trial_count</code> increases,
<code>fallen</code> becomes false again). With <code>stop_on_fall</code> (it cannot be combined with <code>restart_after_fall</code>)
the <code>fmi2DoStep</code> in which the fall happens returns <code>fmi2Discard</code> and logs it under <code>logStatusDiscard</code>.
<code>fmi2GetBooleanStatus(fmi2Terminated)</code> then returns true and <code>fmi2GetRealStatus(fmi2LastSuccessfulTime)</code>
returns the fall time. The instance is in StepFailed, where values can be read and
<code>fmi2Terminate</code>/<code>fmi2Reset</code>/<code>fmi2SetFMUstate</code> are allowed. Numerical breakdown of the integrator
returns <code>fmi2Error</code> (state Error). An internal panic returns <code>fmi2Fatal</code> (state Fatal, only
<code>fmi2FreeInstance</code>). A panic never unwinds into the host.</p>

<h2>One call per walking step: <code>stop_at_heel_strike</code></h2>
<p>With the parameter <code>stop_at_heel_strike</code>, <code>fmi2DoStep</code> returns right after the next heel strike
or fall inside the requested interval, with <code>fmi2Discard</code> (not logged as a status: the host asked for it), and
<code>fmi2GetRealStatus(fmi2LastSuccessfulTime)</code> returns the exact time of the event. The outputs then hold that step:
<code>omega_dv</code>, <code>last_reward</code>, <code>last_heel_strike_time</code> and, when the step ended a trial
(<code>end_trials</code>), <code>trial_end</code> and a larger <code>trial_count</code>. Unlike the Discard of
<code>stop_on_fall</code>, the instance stays in StepComplete and the next <code>fmi2DoStep</code> starts at the event time
(FMI 3.0's early return, expressed with FMI 2.0 statuses). An interval without a heel strike or fall returns
<code>fmi2OK</code> as usual. In <code>controller_mode</code> 3 the input <code>step_action</code> is the set-point pulse of the
step that starts at that heel strike: it is read at the start of each <code>fmi2DoStep</code> that begins at a heel strike,
applied for <code>pulse_duration</code>, and charged in the next reward 5 − φ_act − ω_dv by the core's trial state machine,
exactly as the learning controller's own pulses are.</p>

<h2>Parameters</h2>
<p>All parameters have variability <code>fixed</code>. They can be set after <code>fmi2Instantiate</code> and in initialization mode.
<code>fmi2ExitInitializationMode</code> builds the simulation from them: it finds the limit cycle and loads the policy. If the
combination is invalid (e.g. <code>leg_com</code> &gt; <code>leg_length</code>), it returns <code>fmi2Error</code> with a message that names
the parameter, and the instance stays in initialization mode so that the value can be fixed. Each value is also checked
when it is set: it must be finite and inside the range below. If any value of a batch is invalid, <code>fmi2Error</code> is
returned and no value of the batch is changed. Outputs read in initialization mode are computed from the current
parameters.</p>
"#,
        guid = guid(),
        version = env!("CARGO_PKG_VERSION"),
        experiment = default_experiment(),
        policy_rules = policy_file_rules("fmi2ExitInitializationMode"),
    );
    variables_table(&mut o, Causality::Parameter);
    o.push_str("<h2>Inputs</h2>\n");
    variables_table(&mut o, Causality::Input);
    o.push_str("<h2>Outputs</h2>\n<p>All outputs have <code>initial=\"calculated\"</code> and are <code>InitialUnknowns</code>.</p>\n");
    variables_table(&mut o, Causality::Output);
    o.push_str(
        r#"<h2>FMU state and serialization</h2>
<p><code>canGetAndSetFMUstate</code> and <code>canSerializeFMUstate</code> are true. A state holds everything: the plant,
the controller, the Q-table, the eligibility traces, the random generators and the trial statistics (the core's single
serde snapshot). It also holds the FMU's time and next communication point, the last successful time, the
terminate flag, the state-machine state and every parameter and input value. Restoring a state and continuing gives
bit-identical results. <code>fmi2GetFMUstate</code> reuses the state passed in <code>*FMUstate</code> when it is not NULL.
States the host did not free are freed by <code>fmi2FreeInstance</code>.
The serialized bytes are a small binary header: magic <code>BPDFMUST</code>, format version 3, total length, the GUID,
state-machine state, flags, the times and the last <code>step_down_height</code>, <code>floor_step</code> and
<code>push_off</code> inputs passed to the core, the parameter and input values in table order, then the core's versioned JSON
snapshot and an FNV-1a checksum. Garbage, truncated, corrupted or foreign bytes (another GUID) make
<code>fmi2DeSerializeFMUstate</code> return <code>fmi2Error</code>, and nothing is changed.</p>

<h2>Logging</h2>
<table><tr><th>category</th><th>description</th></tr>
"#,
    );
    for c in &CATEGORIES {
        let _ = writeln!(o, "<tr><td><code>{}</code></td><td>{}</td></tr>", c.name, xml_escape(c.description));
    }
    o.push_str(
        r#"</table>
<p>Messages are UTF-8 and passed to the logger through <code>"%s"</code>. The status categories are always reported,
unless they are switched off by name with <code>fmi2SetDebugLogging(fmi2False, n, names)</code>. The debug categories
(<code>logEvents</code>, <code>logCalls</code>, <code>logAll</code>) need <code>loggingOn</code>. <code>fmi2SetDebugLogging(on, 0, NULL)</code>
switches all debug categories. With names and <code>on</code> true, only the named debug categories are enabled. With
<code>on</code> false, the named categories are disabled. An unknown name is an error.</p>

<h2>Calling sequence (state machine)</h2>
<p>Each function checks the state in one table. A call in any other state returns <code>fmi2Error</code>, logs why, and
changes nothing. Invalid arguments (NULL pointers, unknown value references, wrong types, non-finite or out-of-range
values, bad FMU states) also return <code>fmi2Error</code> with a log message, and the instance stays usable.
Many instances can live in one process and in several threads (there is no global mutable state).</p>
<table><tr><th>function</th><th>allowed in</th><th>note</th></tr>
"#,
    );
    call_table(&mut o, &CALL_TABLE);
    o
}
