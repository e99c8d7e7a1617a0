//! `modelDescription.xml`, generated from [`VARIABLES`](crate::variables::VARIABLES), and the
//! GUID derived from it.

use crate::logging::CATEGORIES;
use crate::variables::{
    default_config, enum_types, index_of, Causality, EnumType, Start, Values, Variable, UNITS, VARIABLES,
};
use biped_core::util::hash::fnv1a64;
use biped_core::SimConfig;
use std::fmt::Write as _;

/// The FMI model identifier (name of the shared library and of the C symbols' FMU).
pub const MODEL_IDENTIFIER: &str = "BipedWalker";
/// Default experiment: start time, s.
pub const DEFAULT_START_TIME: f64 = 0.0;
/// Default experiment: stop time, s.
pub const DEFAULT_STOP_TIME: f64 = 20.0;
/// Default experiment: communication step size, s.
pub const DEFAULT_STEP_SIZE: f64 = 0.001;

pub use crate::variables::fmt_f64;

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

/// The ` unit`, ` min` and ` max` attributes of an FMI 2.0 variable.
pub(crate) fn unit_and_range_attributes(v: &Variable) -> String {
    let mut attrs = String::new();
    if let Some(u) = v.unit() {
        let _ = write!(attrs, " unit=\"{}\"", xml_escape(u));
    }
    attrs.push_str(&range_attributes(v));
    attrs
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

/// The `<Item>` lines of an Enumeration type at `indent` (the same element in FMI 2.0 and 3.0).
pub(crate) fn enumeration_items(out: &mut String, ty: &EnumType, indent: &str) {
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

/// FMI 2.0 `<TypeDefinitions>`: one `<SimpleType>` with an `<Enumeration>` per coded enum the
/// variables use.
fn type_definitions() -> String {
    let mut out = String::from("  <TypeDefinitions>\n");
    for ty in enum_types() {
        let _ = writeln!(out, "    <SimpleType name=\"{}\">\n      <Enumeration>", ty.name);
        enumeration_items(&mut out, &ty, "        ");
        out.push_str("      </Enumeration>\n    </SimpleType>\n");
    }
    out.push_str("  </TypeDefinitions>\n");
    out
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

fn scalar_variable(out: &mut String, v: &Variable, values: &Values) {
    let initial = match v.causality {
        Causality::Parameter => " initial=\"exact\"",
        Causality::Input => "",
        Causality::Output => " initial=\"calculated\"",
    };
    let _ = writeln!(
        out,
        "    <ScalarVariable name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"{initial}>",
        xml_escape(v.name),
        v.vr,
        xml_escape(&v.description()),
        v.causality.xml(),
        v.variability.xml(),
    );
    let mut attrs = unit_and_range_attributes(v);
    match v.start_in(values) {
        Some(Start::String(s)) => {
            let _ = write!(attrs, " start=\"{}\"", xml_escape(&s));
        }
        _ => attrs.push_str(&start_attribute(v, values).unwrap_or_default()),
    }
    match v.enumeration() {
        Some(ty) => {
            let _ = writeln!(out, "      <Enumeration declaredType=\"{}\"{attrs}/>", ty.name);
        }
        None => {
            let _ = writeln!(out, "      <{}{attrs}/>", v.var_type().xml());
        }
    }
    let _ = writeln!(out, "    </ScalarVariable>");
}

/// The opening both versions' descriptions share: the XML declaration, the do-not-edit comment,
/// `<fmiModelDescription>`, `<CoSimulation>`, the unit definitions, the log categories (their
/// descriptions worded by `describe`) and the default experiment. `file` is the committed copy's
/// name, `attributes` are `fmiVersion`, `modelName` and the identity (`guid` or
/// `instantiationToken`), `trailing` the attributes after the shared ones (with a leading space),
/// `cosimulation` the capabilities, `type_definitions` what follows the unit definitions (the
/// declared types).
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

/// FMI 2.0 Co-Simulation capabilities.
const COSIMULATION: &str = "canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"false\" \
     maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" canBeInstantiatedOnlyOncePerProcess=\"false\" \
     canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"true\" \
     providesDirectionalDerivative=\"false\"";

/// The model description with a given GUID text, the FMU starting from `defaults`.
fn render(guid: &str, defaults: &SimConfig) -> String {
    let values = Values { config: defaults.clone(), ..Values::default() };
    let attributes = format!("fmiVersion=\"2.0\" modelName=\"{MODEL_IDENTIFIER}\" guid=\"{guid}\"");
    let mut out = opening(
        "BipedWalker.xml",
        &attributes,
        " numberOfEventIndicators=\"0\"",
        COSIMULATION,
        &type_definitions(),
        str::to_string,
    );
    out.push_str("  <ModelVariables>\n");
    for (i, v) in VARIABLES.iter().enumerate() {
        let _ = writeln!(out, "    <!-- index {} -->", i + 1);
        scalar_variable(&mut out, v, &values);
    }
    out.push_str("  </ModelVariables>\n");
    out.push_str("  <ModelStructure>\n    <Outputs>\n");
    let outputs: Vec<&Variable> = VARIABLES.iter().filter(|v| v.causality == Causality::Output).collect();
    for v in &outputs {
        let _ = writeln!(out, "      <Unknown index=\"{}\"/>", index_of(v));
    }
    out.push_str("    </Outputs>\n    <InitialUnknowns>\n");
    for v in &outputs {
        let _ = writeln!(out, "      <Unknown index=\"{}\"/>", index_of(v));
    }
    out.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    out
}

/// The GUID: a 128-bit hash of the model description (with an empty GUID) shaped as a UUID,
/// so any change to the interface (variables, units, capabilities) changes it.
pub fn guid() -> String {
    guid_of(&render("", &default_config()))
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

/// The complete `modelDescription.xml`.
pub fn model_description_xml() -> String {
    model_description_xml_for(&default_config())
}

/// The `modelDescription.xml` of an FMU whose core defaults were `defaults` (start values are
/// the core's defaults: one changed there changes the description, and so its GUID).
pub fn model_description_xml_for(defaults: &SimConfig) -> String {
    with_own_hash(|id| render(id, defaults))
}

/// A description whose identity (GUID or instantiation token) is the hash of the description
/// rendered with an empty one (`render` takes the identity text).
pub(crate) fn with_own_hash(render: impl Fn(&str) -> String) -> String {
    render(&guid_of(&render("")))
}

/// The committed copy `modelDescription/<file>` must equal `generated`.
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guid_is_uuid_shaped_and_stable() {
        let g = guid();
        assert_eq!(g.len(), 38, "{g}");
        assert!(g.starts_with('{') && g.ends_with('}'));
        assert_eq!(&g[15..16], "8");
        let xml = model_description_xml();
        assert!(xml.contains(&format!("guid=\"{g}\"")));
        // The GUID is the hash of the description itself: any change to the body changes it.
        let body = xml.replace(&g, "");
        assert_eq!(guid_of(&body), g);
        assert_ne!(guid_of(&body.replacen("Stance leg angle", "Stance leg angle!", 1)), g);
    }

    #[test]
    fn xml_comments_have_no_double_hyphen() {
        let xml = model_description_xml();
        let mut rest = xml.as_str();
        while let Some(i) = rest.find("<!--") {
            let end = rest[i + 4..].find("-->").expect("closed comment") + i + 4;
            assert!(!rest[i + 4..end].contains("--"), "{}", &rest[i..end]);
            rest = &rest[end + 3..];
        }
    }

    #[test]
    fn floats_round_trip_in_the_xml() {
        for x in [0.4, 1e-10, 3.0, 0.001, -0.5, 2_147_483_647.0] {
            assert_eq!(fmt_f64(x).parse::<f64>().unwrap(), x);
        }
    }

    /// The start values are the core's defaults and the parameters' descriptions its table's:
    /// a default changed in the configuration changes the description (and so the GUID).
    #[test]
    fn a_changed_default_changes_the_model_description() {
        let d = default_config();
        let changed = biped_core::sim::spec::with_value(&d, "pd.kp", 3.5).unwrap();
        let (before, after) = (model_description_xml_for(&d), model_description_xml_for(&changed));
        let kp_line = |xml: &str| {
            let at = xml.find("<ScalarVariable name=\"kp\"").expect("kp");
            xml[at..].lines().nth(1).unwrap_or_default().to_string()
        };
        assert_eq!(d.pd.kp, 2.0, "the recommended walker (preset C) has kp 2");
        assert_eq!(kp_line(&before), "      <Real unit=\"N.m/rad\" min=\"0.0\" start=\"2.0\"/>");
        assert_eq!(kp_line(&after), "      <Real unit=\"N.m/rad\" min=\"0.0\" start=\"3.5\"/>");
        assert_eq!(before, model_description_xml());
        assert!(!after.contains(&guid()), "another interface, another GUID");
        let doc = biped_core::sim::spec::find("kp").unwrap().doc;
        assert!(before.contains(&format!("name=\"kp\" valueReference=\"10\" description=\"{doc}, N.m/rad\"")));
    }

    /// The committed copy must equal the generated one.
    #[test]
    fn committed_model_description_is_up_to_date() {
        assert_committed("BipedWalker.xml", &model_description_xml());
    }
}
