//! FMI 2.0's `modelDescription.xml`, generated from [`VARIABLES`](crate::variables::VARIABLES),
//! and the GUID derived from it (the parts both versions write: [`crate::xml`]).

use crate::variables::{default_config, enum_types, index_of, Causality, Start, Values, Variable, VARIABLES};
use crate::xml::{enumeration_items, opening, range_attributes, start_attribute, with_own_hash, xml_escape};
use crate::MODEL_IDENTIFIER;
use biped_core::SimConfig;
use std::fmt::Write as _;

/// The ` unit`, ` min` and ` max` attributes of an FMI 2.0 variable.
pub(crate) fn unit_and_range_attributes(v: &Variable) -> String {
    let mut attrs = String::new();
    if let Some(u) = v.unit() {
        let _ = write!(attrs, " unit=\"{}\"", xml_escape(u));
    }
    attrs.push_str(&range_attributes(v));
    attrs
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
    crate::xml::guid_of(&render("", &default_config()))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::fmt_f64;
    use crate::xml::{assert_committed, guid_of};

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
