//! A second, independent Rust host: the packaged FMUs (`dist/BipedWalker.fmu`,
//! `dist/BipedWalker3.fmu`) imported with the `fmi` crate from crates.io (rust-fmi), which unzips
//! them, parses their model descriptions with its own schema and loads the binary for this
//! platform. Each FMU replays the compatibility package's input (`dist/compatibility/
//! BipedWalker_in.csv`, `_ref.opt`) and must reproduce `BipedWalker_ref.csv`, the native core's
//! result, bit for bit; FMI 3.0 early return and FMU states are driven through the importer's API.

#![forbid(unsafe_code)]

use biped_rust_importer::{artefact, Compatibility};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation as _, Common as _};
use fmi::fmi2::schema::ScalarVariableElement;
use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::{CoSimulation as _, Common as _, Fmi3Model as _, GetSet as _};
use fmi::schema::fmi3::VariableType;
use fmi::traits::{FmiImport, FmiStatus as _};

/// The packaged FMU at `relative`, imported by rust-fmi, and the compatibility package; `None`
/// when they have not been built: the test is then skipped (and says so on stderr), or fails
/// under `BIPED_REQUIRE_ARTEFACTS=1` (see `biped_rust_importer::artefact`).
fn imported<I: FmiImport>(relative: &str) -> Option<(I, Compatibility)> {
    let fmu = artefact(relative)?;
    let dir = artefact("dist/compatibility/BipedWalker_ref.csv")?.parent().unwrap().to_path_buf();
    let import = fmi::import::from_path(&fmu).unwrap_or_else(|e| panic!("rust-fmi cannot import {relative}: {e}"));
    Some((import, Compatibility::read(&dir).unwrap()))
}

#[test]
fn fmi2_fmu_through_rust_fmi_reproduces_the_reference_result() {
    let Some((import, compat)) = imported::<Fmi2Import>("dist/BipedWalker.fmu") else { return };
    let md = import.model_description();
    assert_eq!(md.fmi_version, "2.0");
    assert_eq!(md.co_simulation.as_ref().expect("a Co-Simulation FMU").model_identifier, "BipedWalker");
    // Value references and types from the importer's own reading of modelDescription.xml.
    let typed = |name: &str| {
        let v = md.model_variable_by_name(name).unwrap_or_else(|e| panic!("{name}: {e}"));
        (v.value_reference, matches!(v.elem, ScalarVariableElement::Real(_)), v.elem.clone())
    };
    let columns: Vec<_> = compat.columns.iter().map(|n| typed(n)).collect();
    let (input_vr, input_is_real, _) = typed(&compat.input_name);
    assert!(input_is_real);

    let mut cs = import.instantiate_cs("rust-fmi", false, true).expect("fmi2Instantiate");
    assert_eq!(cs.get_version(), "2.0");
    let (start, stop, _) = compat.settings;
    cs.setup_experiment(None, start, Some(stop)).unwrap();
    cs.enter_initialization_mode().unwrap();
    cs.exit_initialization_mode().unwrap();

    let read = |cs: &mut fmi::fmi2::instance::InstanceCS, t: f64| -> Vec<f64> {
        let mut row = vec![t];
        for (vr, _, elem) in &columns {
            row.push(match elem {
                ScalarVariableElement::Real(_) => {
                    let mut v = [0.0];
                    cs.get_real(&[*vr], &mut v).unwrap();
                    v[0]
                }
                // FMI 2.0 reads an Enumeration with fmi2GetInteger.
                ScalarVariableElement::Integer(_) | ScalarVariableElement::Enumeration => {
                    let mut v = [0];
                    cs.get_integer(&[*vr], &mut v).unwrap();
                    f64::from(v[0])
                }
                ScalarVariableElement::Boolean(_) => {
                    let mut v = [0];
                    cs.get_boolean(&[*vr], &mut v).unwrap();
                    f64::from(v[0])
                }
                other => panic!("unexpected output type {other:?}"),
            });
        }
        row
    };
    // The reference run.
    let points = compat.points();
    let half = points.len() / 2;
    let mut rows = vec![read(&mut cs, points[0])];
    let replay = |cs: &mut fmi::fmi2::instance::InstanceCS, from: usize, rows: &mut Vec<Vec<f64>>| {
        for pair in points[from..].windows(2) {
            cs.set_real(&[input_vr], &[compat.input_at(pair[0])]).unwrap();
            cs.do_step(pair[0], pair[1] - pair[0], true).expect("fmi2DoStep");
            rows.push(read(cs, pair[1]));
        }
    };
    replay(&mut cs, 0, &mut rows);
    compat.check("FMI 2.0 through rust-fmi", &rows).unwrap();
    // Stepping past the stop time given to fmi2SetupExperiment is an error (FMI 2.0 §2.1.6).
    assert!(cs.do_step(stop, 0.01, true).is_err());

    // FMU state: a second run saves its state half-way as bytes; restored into a fresh instance,
    // the rest of the run is the reference again, bit for bit.
    let mut first = import.instantiate_cs("first", false, true).unwrap();
    first.setup_experiment(None, start, Some(stop)).unwrap();
    first.enter_initialization_mode().unwrap();
    first.exit_initialization_mode().unwrap();
    for pair in points[..=half].windows(2) {
        first.set_real(&[input_vr], &[compat.input_at(pair[0])]).unwrap();
        first.do_step(pair[0], pair[1] - pair[0], true).unwrap();
    }
    let state = first.get_fmu_state().unwrap();
    let bytes = first.serialize_fmu_state(&state).unwrap();
    let mut second = import.instantiate_cs("second", false, true).unwrap();
    second.setup_experiment(None, start, Some(stop)).unwrap();
    second.enter_initialization_mode().unwrap();
    second.exit_initialization_mode().unwrap();
    let restored = second.deserialize_fmu_state(&bytes).unwrap();
    second.set_fmu_state(&restored).ok().unwrap();
    let mut rest = vec![read(&mut second, points[half])];
    replay(&mut second, half, &mut rest);
    assert_eq!(rest.len(), points.len() - half);
    for (mine, theirs) in rest.iter().zip(&rows[half..]) {
        let bits = |r: &Vec<f64>| r.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(mine), bits(theirs), "the run from the restored state differs at t = {}", theirs[0]);
    }
    // Garbage bytes are refused with an error, not a crash.
    assert!(cs.deserialize_fmu_state(&bytes[..bytes.len() / 2]).is_err());
}

#[test]
fn fmi3_fmu_through_rust_fmi_reproduces_the_reference_result_and_returns_early() {
    let Some((import, compat)) = imported::<Fmi3Import>("dist/BipedWalker3.fmu") else { return };
    let md = import.model_description();
    assert_eq!(md.fmi_version, "3.0");
    let variable = |name: &str| {
        let v = md.model_variables.find_by_name(name).unwrap_or_else(|| panic!("no variable {name}"));
        (v.value_reference(), v.data_type())
    };
    // rust-fmi 0.8's FMI 3.0 schema lists no Enumeration variables. Their value references come
    // from rust-fmi's reading of the FMI 2.0 FMU, generated from the same variable table (same
    // names and value references), and they are read with fmi3GetInt64 as FMI 3.0 requires; the
    // names it misses must be exactly the FMI 2.0 Enumerations, so nothing else is passed over.
    let (fmi2, _) = imported::<Fmi2Import>("dist/BipedWalker.fmu").expect("the FMI 2.0 FMU beside the FMI 3.0 one");
    let md2 = fmi2.model_description();
    let mut enumerations = Vec::new();
    let columns: Vec<_> = compat
        .columns
        .iter()
        .map(|n| match md.model_variables.find_by_name(n) {
            Some(v) => (v.value_reference(), Some(v.data_type())),
            None => {
                let v2 = md2.model_variable_by_name(n).unwrap_or_else(|e| panic!("{n}: {e}"));
                assert!(
                    matches!(v2.elem, ScalarVariableElement::Enumeration),
                    "rust-fmi misses {n}, not an Enumeration"
                );
                enumerations.push(n.clone());
                (v2.value_reference, None)
            }
        })
        .collect();
    eprintln!("FMI 3.0 Enumerations read by value reference (rust-fmi 0.8 does not list them): {enumerations:?}");
    let (input_vr, input_type) = variable(&compat.input_name);
    assert!(matches!(input_type, VariableType::FmiFloat64));
    let read = |cs: &mut fmi::fmi3::instance::InstanceCS, t: f64| -> Vec<f64> {
        let mut row = vec![t];
        for (vr, ty) in &columns {
            row.push(match ty {
                None => {
                    let mut v = [0i64];
                    cs.get_int64(&[*vr], &mut v).unwrap();
                    v[0] as f64
                }
                Some(VariableType::FmiFloat64) => {
                    let mut v = [0.0];
                    cs.get_float64(&[*vr], &mut v).unwrap();
                    v[0]
                }
                Some(VariableType::FmiInt32) => {
                    let mut v = [0];
                    cs.get_int32(&[*vr], &mut v).unwrap();
                    f64::from(v[0])
                }
                Some(VariableType::FmiBoolean) => {
                    let mut v = [false];
                    cs.get_boolean(&[*vr], &mut v).unwrap();
                    f64::from(u8::from(v[0]))
                }
                other => panic!("unexpected output type {other:?}"),
            });
        }
        row
    };
    let (start, stop, _) = compat.settings;

    // Fixed steps: the reference result, bit for bit.
    let mut cs =
        import.instantiate_cs("rust-fmi", false, true, false, false, &[]).expect("fmi3InstantiateCoSimulation");
    assert_eq!(cs.get_version(), "3.0");
    cs.enter_initialization_mode(None, start, Some(stop)).unwrap();
    cs.exit_initialization_mode().unwrap();
    let points = compat.points();
    let mut rows = vec![read(&mut cs, points[0])];
    let (mut event, mut terminate, mut early, mut reached) = (false, false, false, 0.0);
    for pair in points.windows(2) {
        cs.set_float64(&[input_vr], &[compat.input_at(pair[0])]).unwrap();
        cs.do_step(pair[0], pair[1] - pair[0], true, &mut event, &mut terminate, &mut early, &mut reached)
            .expect("fmi3DoStep");
        assert!(!early && !terminate && reached == pair[1], "no early return unless allowed");
        rows.push(read(&mut cs, pair[1]));
    }
    compat.check("FMI 3.0 through rust-fmi", &rows).unwrap();

    // Early return allowed: every heel strike ends a step early, at the heel-strike time.
    let mut cs = import.instantiate_cs("early", false, true, false, true, &[]).unwrap();
    cs.enter_initialization_mode(None, 0.0, None).unwrap();
    cs.exit_initialization_mode().unwrap();
    let (strike_time, strike_count) = (variable("last_heel_strike_time").0, variable("heel_strike_count").0);
    let (mut t, h, mut returns) = (0.0, 0.05, 0);
    while t < 3.0 {
        cs.do_step(t, h, true, &mut event, &mut terminate, &mut early, &mut reached).unwrap();
        assert!(!terminate);
        if early {
            returns += 1;
            let (mut at, mut count) = ([0.0], [0]);
            cs.get_float64(&[strike_time], &mut at).unwrap();
            cs.get_int32(&[strike_count], &mut count).unwrap();
            assert!(t < reached && reached < t + h, "{t} < {reached} < {}", t + h);
            assert_eq!(at[0], reached, "the step ends at the heel strike");
            assert_eq!(count[0], returns, "one early return per heel strike");
        } else {
            assert_eq!(reached, t + h);
        }
        t = reached;
    }
    assert!(returns >= 6, "{returns} early returns in 3 s");
}
