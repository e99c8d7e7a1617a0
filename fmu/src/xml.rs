//! The parts of `modelDescription.xml` both versions write the same way: the opening (units, log
//! categories, default experiment), the attributes of a variable's range and start, XML
//! escaping, and the identity hash (FMI 2.0's GUID, FMI 3.0's instantiation token).

use crate::logging::CATEGORIES;
use crate::variables::{fmt_f64, Start, Values, Variable, UNITS};
use crate::{DEFAULT_START_TIME, DEFAULT_STEP_SIZE, DEFAULT_STOP_TIME, MODEL_IDENTIFIER};
use biped_core::util::hash::fnv1a64;
use std::fmt::Write as _;

/// Escapes text for an XML attribute value.
pub fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

fn bound(v: &Variable, x: f64) -> String {
    match v.var_type() {
        crate::variables::VarType::Integer => format!("{}", x as i64),
        _ => fmt_f64(x),
    }
}

/// The ` min` and ` max` attributes of a variable (the same in FMI 2.0 and 3.0).
pub(crate) fn range_attributes(v: &Variable) -> String {
    let mut attrs = String::new();
    if let Some(m) = v.min() {
        let _ = write!(attrs, " min=\"{}\"", bound(v, m));
    }
    if let Some(m) = v.max() {
        let _ = write!(attrs, " max=\"{}\"", bound(v, m));
    }
    attrs
}

/// The ` start` attribute of a Real, Integer or Boolean parameter or input when the FMU starts
/// from `values` (String start values differ between the versions; outputs have none).
pub(crate) fn start_attribute(v: &Variable, values: &Values) -> Option<String> {
    match v.start_in(values)? {
        Start::Real(x) => Some(format!(" start=\"{}\"", fmt_f64(x))),
        Start::Integer(x) => Some(format!(" start=\"{x}\"")),
        Start::Boolean(x) => Some(format!(" start=\"{x}\"")),
        Start::String(_) => None,
    }
}

/// `<UnitDefinitions>` of [`UNITS`] (the same in FMI 2.0 and 3.0).
fn unit_definitions(out: &mut String) {
    out.push_str("  <UnitDefinitions>\n");
    for (name, [kg, m, s, rad]) in UNITS {
        let mut base = String::new();
        for (sym, e) in [("kg", kg), ("m", m), ("s", s), ("rad", rad)] {
            if *e != 0 {
                let _ = write!(base, " {sym}=\"{e}\"");
            }
        }
        let _ = writeln!(out, "    <Unit name=\"{}\">\n      <BaseUnit{base}/>\n    </Unit>", xml_escape(name));
    }
    out.push_str("  </UnitDefinitions>\n");
}

/// `<LogCategories>`, each description worded by `describe` (FMI 3.0 names its functions).
fn log_categories(out: &mut String, describe: impl Fn(&str) -> String) {
    out.push_str("  <LogCategories>\n");
    for c in CATEGORIES {
        let _ = writeln!(
            out,
            "    <Category name=\"{}\" description=\"{}\"/>",
            c.name,
            xml_escape(&describe(c.description))
        );
    }
    out.push_str("  </LogCategories>\n");
}

/// The opening both versions' descriptions share: the XML declaration, the do-not-edit comment,
/// `<fmiModelDescription>`, `<CoSimulation>`, the unit definitions, the log categories (their
/// descriptions worded by `describe`) and the default experiment. `file` is the committed copy's
/// name, `attributes` are `fmiVersion`, `modelName` and the identity (`guid` or
/// `instantiationToken`), `trailing` the attributes after the shared ones (with a leading space),
/// `cosimulation` the capabilities, `type_definitions` what follows the unit definitions (FMI 3.0's
/// declared types; empty for FMI 2.0).
pub(crate) fn opening(
    file: &str,
    attributes: &str,
    trailing: &str,
    cosimulation: &str,
    type_definitions: &str,
    describe: impl Fn(&str) -> String,
) -> String {
    let mut out = String::with_capacity(24 * 1024);
    out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    // No double hyphen may appear inside an XML comment.
    out.push_str("<!-- Generated from the variable table of biped-fmu (fmu/src/variables.rs); do not edit.\n");
    let _ = writeln!(
        out,
        "     Regenerate modelDescription/{} with: cargo xtask fmu, option write-model-description -->",
        file
    );
    let _ = writeln!(
        out,
        "<fmiModelDescription {} \
         description=\"Planar two-link walker with curved feet, PD hip control and a Sarsa(lambda) learning controller \
         that recovers from step-downs (biped-rl)\" author=\"biped-rl\" version=\"{}\" \
         generationTool=\"biped-fmu {}\" variableNamingConvention=\"flat\"{}>",
        attributes,
        env!("CARGO_PKG_VERSION"),
        env!("CARGO_PKG_VERSION"),
        trailing,
    );
    let _ = writeln!(
        out,
        "  <CoSimulation modelIdentifier=\"{MODEL_IDENTIFIER}\" needsExecutionTool=\"false\" {}/>",
        cosimulation
    );
    unit_definitions(&mut out);
    out.push_str(type_definitions);
    log_categories(&mut out, describe);
    let _ = writeln!(
        out,
        "  <DefaultExperiment startTime=\"{}\" stopTime=\"{}\" stepSize=\"{}\"/>",
        fmt_f64(DEFAULT_START_TIME),
        fmt_f64(DEFAULT_STOP_TIME),
        fmt_f64(DEFAULT_STEP_SIZE)
    );
    out
}

/// The GUID of a model description body (rendered with an empty GUID): two FNV-1a hashes.
pub(crate) fn guid_of(body: &str) -> String {
    let a = fnv1a64(0xcbf2_9ce4_8422_2325, body.as_bytes());
    let b = fnv1a64(0x6c62_272e_07bb_0142, body.as_bytes());
    let x = (u128::from(a) << 64) | u128::from(b);
    // RFC 4122 layout with version 8 ("custom") and the RFC variant bits.
    let x = (x & !(0xf_u128 << 76)) | (0x8_u128 << 76);
    let x = (x & !(0x3_u128 << 62)) | (0x2_u128 << 62);
    let h = format!("{x:032x}");
    format!("{{{}-{}-{}-{}-{}}}", &h[0..8], &h[8..12], &h[12..16], &h[16..20], &h[20..32])
}

/// A description whose identity (GUID or instantiation token) is the hash of the description
/// rendered with an empty one (`render` takes the identity text).
pub(crate) fn with_own_hash(render: impl Fn(&str) -> String) -> String {
    render(&guid_of(&render("")))
}

/// The committed copy `modelDescription/<file>` must equal `generated`.
/// The `<Item>` lines of an Enumeration type at `indent` (the same element in FMI 2.0 and 3.0).
pub(crate) fn enumeration_items(out: &mut String, ty: &crate::variables::EnumType, indent: &str) {
    for item in (ty.items)() {
        let _ = writeln!(
            out,
            "{indent}<Item name=\"{}\" value=\"{}\" description=\"{}\"/>",
            xml_escape(item.name),
            item.value,
            xml_escape(item.description)
        );
    }
}

#[cfg(test)]
pub(crate) fn assert_committed(file: &str, generated: &str) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../modelDescription").join(file);
    let committed = std::fs::read_to_string(path).unwrap_or_default();
    assert!(
        committed == generated,
        "modelDescription/{file} is missing or out of date with fmu/src/variables.rs; \
         regenerate it with `cargo xtask fmu --write-model-description` and commit the result"
    );
}
