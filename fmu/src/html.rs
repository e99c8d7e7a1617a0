//! The parts of `documentation/index.html` both versions' pages share: the style sheet, the
//! default experiment, the variable tables and the rows of a call table.

use crate::machine::{table_rows, CallRule, CallTable};
use crate::variables::fmt_f64;
use crate::variables::{Causality, Start, VARIABLES};
use crate::xml::xml_escape;
use crate::{DEFAULT_START_TIME, DEFAULT_STEP_SIZE, DEFAULT_STOP_TIME};
use std::fmt::Write as _;

/// "Default experiment: start 0.0 s, stop 20.0 s, step 0.001 s" (both documentation pages).
pub(crate) fn default_experiment() -> String {
    format!(
        "Default experiment: start {} s, stop {} s, step {} s",
        fmt_f64(DEFAULT_START_TIME),
        fmt_f64(DEFAULT_STOP_TIME),
        fmt_f64(DEFAULT_STEP_SIZE)
    )
}

/// The style sheet of both documentation pages.
pub(crate) const STYLE: &str = "<style>
body { font-family: system-ui, sans-serif; max-width: 70em; margin: 2em auto; padding: 0 1em; line-height: 1.45; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.92em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.5em; vertical-align: top; text-align: left; }
th { background: #f0f0f0; } code { background: #f6f6f6; padding: 0 0.2em; }
</style>";

fn start_text(s: Option<Start>) -> String {
    match s {
        Some(Start::Real(x)) => fmt_f64(x),
        Some(Start::Integer(x)) => x.to_string(),
        Some(Start::Boolean(x)) => x.to_string(),
        Some(Start::String(s)) if s.is_empty() => "\"\"".into(),
        Some(Start::String(s)) => format!("\"{s}\""),
        None => "calculated".into(),
    }
}

pub(crate) fn variables_table(out: &mut String, causality: Causality) {
    out.push_str(
        "<table>\n<tr><th>name</th><th>vr</th><th>type</th><th>variability</th><th>unit</th><th>start</th><th>range</th><th>description</th></tr>\n",
    );
    for v in VARIABLES.iter().filter(|v| v.causality == causality) {
        let range = if v.min().is_some() || v.max().is_some() { v.range_text() } else { String::new() };
        let _ = writeln!(
            out,
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            v.name,
            v.vr,
            v.var_type().xml(),
            v.variability.xml(),
            v.unit().unwrap_or(""),
            xml_escape(&start_text(v.start())),
            range,
            xml_escape(&v.description())
        );
    }
    out.push_str("</table>\n");
}

/// The rows of a call table and the end of the page (shared by both versions' documentation).
pub(crate) fn call_table<C: CallTable>(o: &mut String, table: &[CallRule<C>]) {
    for (name, states, note) in table_rows(table) {
        let _ = writeln!(o, "<tr><td><code>{name}</code></td><td>{states}</td><td>{}</td></tr>", xml_escape(note));
    }
    o.push_str("</table>\n</body></html>\n");
}

/// The rules of `policy_file` paths (both versions): where a relative path resolves, what `..`
/// does, and which files are read (biped_core::util::files); `exit` names the version's
/// ExitInitializationMode function.
pub(crate) fn policy_file_rules(exit: &str) -> String {
    let limit_mib = biped_core::util::files::FileKind::Policy.limit() / (1024 * 1024);
    format!(
        r#"<h2>Policy files (<code>policy_file</code>)</h2>
<p>A relative path names a file under the FMU's <code>resources/</code> directory (found through
<code>fmuResourceLocation</code>, or FMI 3.0's <code>resourcePath</code>) and may not contain <code>..</code>: a
relative path that would leave <code>resources/</code> is refused. An absolute path, or a <code>file:</code> URI, is the
user's choice and is read wherever it points. Either way the file must be a regular file (links are followed) of at
most {limit_mib} MiB: a directory, a FIFO, a socket, a device or a larger file is refused at once by
<code>{exit}</code> with a message naming the path and the reason, before anything is read, and the
instance stays in initialization mode, unchanged, so that another file can be set.</p>
"#
    )
}
