//! The FMI 3.0 `modelDescription.xml`, generated from the same variable table as the FMI 2.0
//! one ([`VARIABLES`]), and the instantiation token derived from it.

use crate::variables::{default_config, enum_types, Causality, Start, Values, VarType, Variable, VARIABLES};
use crate::xml::{enumeration_items, guid_of, opening, range_attributes, start_attribute, xml_escape};
use crate::MODEL_IDENTIFIER;
use biped_core::SimConfig;
use std::fmt::Write as _;

/// Value reference of FMI 3.0's independent variable `time`, s (outside the table's 0–255).
pub const TIME_VR: u32 = 999;

/// The declared type (`<Float64Type>`, named after its quantity) of each unit in
/// [`crate::variables::UNITS`].
///
/// FMI 3.0 allows a unit either on the variable or on a declared type; the description uses
/// declared types, as the Reference FMUs do, since importers such as rust-fmi 0.8 read the unit
/// only from a type definition and refuse a `unit` attribute on a variable.
pub const QUANTITIES: &[(&str, &str)] = &[
    ("m", "Length"),
    ("kg", "Mass"),
    ("s", "Time"),
    ("rad", "Angle"),
    ("rad/s", "AngularVelocity"),
    ("N.m", "Torque"),
    ("kg.m2", "MomentOfInertia"),
    ("m/s2", "Acceleration"),
    ("N.m/rad", "RotationalStiffness"),
    ("N.m.s/rad", "RotationalDamping"),
    ("J", "Energy"),
    ("N.s", "Impulse"),
];

/// The declared type of a unit.
fn quantity_of(unit: &str) -> &'static str {
    QUANTITIES.iter().find(|(u, _)| *u == unit).map(|(_, q)| *q).expect("every unit has a declared type")
}

/// `<TypeDefinitions>`: one `<Float64Type>` per unit, one `<EnumerationType>` per coded enum
/// the variables use.
fn type_definitions(out: &mut String) {
    out.push_str("  <TypeDefinitions>\n");
    for (unit, quantity) in QUANTITIES {
        let _ = writeln!(
            out,
            "    <Float64Type name=\"{quantity}\" quantity=\"{quantity}\" unit=\"{}\"/>",
            xml_escape(unit)
        );
    }
    for ty in enum_types() {
        let _ = writeln!(out, "    <EnumerationType name=\"{}\">", ty.name);
        enumeration_items(out, &ty, "      ");
        out.push_str("    </EnumerationType>\n");
    }
    out.push_str("  </TypeDefinitions>\n");
}

/// The FMI 3.0 type name of a variable type.
pub fn type_name(t: VarType) -> &'static str {
    match t {
        VarType::Real => "Float64",
        VarType::Integer => "Int32",
        VarType::Boolean => "Boolean",
        VarType::String => "String",
    }
}

/// The FMI 3.0 type of a variable: `Enumeration` (read and written with fmi3GetInt64 and
/// fmi3SetInt64) for an Enumeration variable, else [`type_name`] of its base type.
pub fn variable_type(v: &Variable) -> &'static str {
    if v.enumeration().is_some() {
        "Enumeration"
    } else {
        type_name(v.var_type())
    }
}

fn variable(out: &mut String, v: &Variable, values: &Values) {
    let initial = match v.causality {
        Causality::Parameter => " initial=\"exact\"",
        Causality::Input => "",
        Causality::Output => " initial=\"calculated\"",
    };
    let ty = variable_type(v);
    let _ = write!(
        out,
        "    <{ty} name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"{initial}",
        xml_escape(v.name),
        v.vr,
        xml_escape(&crate::fmi3::names::fmi3_wording(&v.description())),
        v.causality.xml(),
        v.variability.xml(),
    );
    if let Some(unit) = v.unit() {
        let _ = write!(out, " declaredType=\"{}\"", quantity_of(unit));
    }
    if let Some(enumeration) = v.enumeration() {
        let _ = write!(out, " declaredType=\"{}\"", enumeration.name);
    }
    out.push_str(&range_attributes(v));
    if let Some(Start::String(start)) = v.start_in(values) {
        // FMI 3.0 gives a String's start value as a child element.
        let _ = writeln!(out, ">\n      <Start value=\"{}\"/>\n    </{ty}>", xml_escape(&start));
        return;
    }
    out.push_str(&start_attribute(v, values).unwrap_or_default());
    out.push_str("/>\n");
}

/// FMI 3.0 Co-Simulation capabilities (early return at heel strikes and falls, no Event Mode).
const COSIMULATION: &str = "canBeInstantiatedOnlyOncePerProcess=\"false\" canGetAndSetFMUState=\"true\" \
     canSerializeFMUState=\"true\" providesDirectionalDerivatives=\"false\" providesAdjointDerivatives=\"false\" \
     providesPerElementDependencies=\"false\" canHandleVariableCommunicationStepSize=\"true\" \
     maxOutputDerivativeOrder=\"0\" providesIntermediateUpdate=\"false\" mightReturnEarlyFromDoStep=\"true\" \
     canReturnEarlyAfterIntermediateUpdate=\"false\" hasEventMode=\"false\"";

fn render(token: &str, defaults: &SimConfig) -> String {
    let values = Values { config: defaults.clone(), ..Values::default() };
    let attributes = format!("fmiVersion=\"3.0\" modelName=\"{MODEL_IDENTIFIER}\" instantiationToken=\"{token}\"");
    let mut types = String::new();
    type_definitions(&mut types);
    let mut out = opening("BipedWalker3.xml", &attributes, "", COSIMULATION, &types, crate::fmi3::names::fmi3_wording);
    out.push_str("  <ModelVariables>\n");
    let _ = writeln!(
        out,
        "    <Float64 name=\"time\" valueReference=\"{TIME_VR}\" description=\"Simulation time, s\" \
         causality=\"independent\" variability=\"continuous\" declaredType=\"{}\"/>",
        quantity_of("s")
    );
    for v in VARIABLES {
        variable(&mut out, v, &values);
    }
    out.push_str("  </ModelVariables>\n");
    out.push_str("  <ModelStructure>\n");
    let outputs: Vec<&Variable> = VARIABLES.iter().filter(|v| v.causality == Causality::Output).collect();
    for v in &outputs {
        let _ = writeln!(out, "    <Output valueReference=\"{}\"/>", v.vr);
    }
    for v in &outputs {
        let _ = writeln!(out, "    <InitialUnknown valueReference=\"{}\"/>", v.vr);
    }
    out.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    out
}

/// The instantiation token: a 128-bit hash of the FMI 3.0 description (rendered with an empty
/// token) shaped as a UUID, so any change to the interface changes it.
pub fn instantiation_token() -> String {
    guid_of(&render("", &default_config()))
}

/// The complete FMI 3.0 `modelDescription.xml`.
pub fn model_description_xml() -> String {
    model_description_xml_for(&default_config())
}

/// The FMI 3.0 `modelDescription.xml` of an FMU whose core defaults were `defaults`.
pub fn model_description_xml_for(defaults: &SimConfig) -> String {
    crate::xml::with_own_hash(|id| render(id, defaults))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::UNITS;

    #[test]
    fn token_is_the_hash_of_the_description_and_differs_from_the_fmi2_guid() {
        let t = instantiation_token();
        let xml = model_description_xml();
        assert!(xml.contains(&format!("instantiationToken=\"{t}\"")));
        assert_eq!(guid_of(&xml.replace(&t, "")), t);
        assert_ne!(t, crate::guid());
        assert!(!xml.contains("fmi2"), "FMI 2.0 names in the FMI 3.0 description");
    }

    #[test]
    fn every_table_variable_appears_once_with_its_fmi3_type() {
        let xml = model_description_xml();
        for v in VARIABLES {
            let tag = format!("<{} name=\"{}\" valueReference=\"{}\"", variable_type(v), v.name, v.vr);
            assert_eq!(xml.matches(&tag).count(), 1, "{tag}");
        }
        assert!(VARIABLES.iter().all(|v| v.vr != TIME_VR));
    }

    #[test]
    fn a_changed_default_changes_the_model_description() {
        let d = default_config();
        let changed = biped_core::sim::spec::with_value(&d, "options.rtol", 1e-8).unwrap();
        let rtol = |xml: &str| {
            let at = xml.find("<Float64 name=\"rtol\"").expect("rtol");
            xml[at..].lines().next().unwrap_or_default().to_string()
        };
        assert!(
            rtol(&model_description_xml_for(&d)).ends_with(" start=\"1e-9\"/>"),
            "{}",
            rtol(&model_description_xml())
        );
        assert!(rtol(&model_description_xml_for(&changed)).ends_with(" start=\"1e-8\"/>"));
    }

    #[test]
    fn every_unit_has_one_declared_type_and_no_variable_carries_a_unit() {
        let units: Vec<&str> = UNITS.iter().map(|(u, _)| *u).collect();
        let typed: Vec<&str> = QUANTITIES.iter().map(|(u, _)| *u).collect();
        assert_eq!(units, typed);
        let xml = model_description_xml();
        let variables = &xml[xml.find("<ModelVariables>").unwrap()..];
        assert!(!variables.contains(" unit="), "a unit on a variable instead of its declared type");
        for (_, quantity) in QUANTITIES {
            assert_eq!(xml.matches(&format!("<Float64Type name=\"{quantity}\"")).count(), 1, "{quantity}");
        }
    }

    /// The committed copy must equal the generated one.
    #[test]
    fn committed_model_description_is_up_to_date() {
        crate::xml::assert_committed("BipedWalker3.xml", &model_description_xml());
    }
}
