//! Conversions across the JS boundary: configuration objects in, events and summaries out,
//! core errors as JS `Error`s that name the offending field. No logic of the model lives here.

use biped_core::physics::terrain::FloorError;
use biped_core::physics::walker::{FailureKind, SimError};
use biped_core::sim::simulation::{SimConfig, SimEvent, SimulationError, Snapshot};
use biped_core::util::coded::Coded;
use biped_core::util::envelope::EnvelopeError;
use biped_core::ParamError;
use js_sys::{Array, Object, Reflect};
use serde::Serialize;
use wasm_bindgen::prelude::*;

/// Largest seed that survives a round trip through a JS number (2^53 − 1).
pub const MAX_SAFE_SEED: u64 = (1 << 53) - 1;

/// A JS `Error` with `message`; `field` (when known) is also set as the property `error.field`.
pub fn error(message: &str, field: Option<&str>) -> js_sys::Error {
    let e = js_sys::Error::new(message);
    if let Some(f) = field {
        // Setting a property on a fresh Error object cannot fail; ignore the impossible case.
        let _ = Reflect::set(&e, &"field".into(), &f.into());
    }
    e
}

/// A parameter error: the message and `error.field` name the parameter.
pub fn param_error(e: &ParamError) -> js_sys::Error {
    error(&e.to_string(), Some(e.name))
}

/// A core simulation error (parameter errors keep their field name).
pub fn sim_error(context: &str, e: &SimulationError) -> js_sys::Error {
    match e {
        SimulationError::Param(p) => param_error(p),
        other => error(&format!("{context}: {other}"), None),
    }
}

/// An error of the hybrid simulation during `advance`.
pub fn step_error(e: &SimError) -> js_sys::Error {
    match e {
        SimError::Param(p) => param_error(p),
        SimError::BadInterval(_) => error(&e.to_string(), Some("dt")),
        other => error(&format!("advance: {other}"), None),
    }
}

/// Whether `v` is a plain object (not an array, not null).
fn is_record(v: &JsValue) -> bool {
    v.is_object() && !Array::is_array(v)
}

/// Reads a (partial) configuration object: missing fields take the core's defaults, an unknown
/// field or a value of the wrong type throws an `Error` naming its path (e.g. `pd.kp`), and the
/// result is validated by the core (the error names the parameter).
///
/// The object is first copied as plain data (`JSON.stringify` + `JSON.parse` in JS: getters run
/// once, `undefined` fields count as missing, NaN and ±Infinity become `null` and are refused),
/// then read with the core's serde form through serde-wasm-bindgen, so that
/// `deny_unknown_fields` and the defaults are those of the CLI's config files.
pub fn config_from_js(value: JsValue) -> Result<SimConfig, js_sys::Error> {
    if value.is_undefined() || value.is_null() {
        return Ok(SimConfig::default());
    }
    if !is_record(&value) {
        return Err(error("config must be an object (fields missing from it take their defaults)", Some("config")));
    }
    let plain = plain_copy(&value, "config must be plain data (JSON.stringify failed on it)")?;
    let config: SimConfig = from_js(plain.clone()).map_err(|(field, message)| {
        let field = if field == "." { "config".to_string() } else { field };
        // JSON has no NaN or ±Infinity: the plain copy holds `null` there, read as a unit value.
        let hint = if message.contains("unit value") { " (NaN and ±Infinity are not valid values)" } else { "" };
        error(&format!("config.{field}: {message}{hint}"), Some(&field))
    })?;
    // serde-wasm-bindgen reads only the fields a struct knows, so `deny_unknown_fields` cannot
    // act: a field that does not come back when the result is written out was not read.
    unread_field(&plain, &to_js(&config)?, "").map_or(Ok(()), |(field, known)| {
        let key = field.rsplit(['.', ']']).next().unwrap_or(&field);
        Err(error(&format!("config.{field}: unknown field `{key}`, expected one of {known}"), Some(&field)))
    })?;
    config.validate().map_err(|e| param_error(&e))?;
    if config.seed > MAX_SAFE_SEED {
        return Err(error(
            &format!("invalid parameter `seed` = {}: must be an integer in [0, 2^53 - 1] (a JS number)", config.seed),
            Some("seed"),
        ));
    }
    Ok(config)
}

/// Any serializable value as plain JS data (objects, arrays, numbers; `None` as `null`), exact
/// for every f64.
pub fn to_js<T: Serialize + ?Sized>(value: &T) -> Result<JsValue, js_sys::Error> {
    value
        .serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(|e| error(&format!("cannot convert to JS: {e}"), None))
}

/// JSON text of plain data (`JSON.stringify`: shortest round-trip numbers, read back exactly by
/// `JSON.parse` and by serde_json in the CLI and the FMU).
pub fn to_json_text<T: Serialize + ?Sized>(value: &T) -> Result<String, js_sys::Error> {
    js_sys::JSON::stringify(&to_js(value)?)
        .ok()
        .and_then(|s| s.as_string())
        .ok_or_else(|| error("cannot convert to JSON: JSON.stringify failed", None))
}

/// Reads `T` from plain JS data with its serde form; the error is the path (`values[3]`, `.` for
/// the top) and the message.
pub fn from_js<T: serde::de::DeserializeOwned>(value: JsValue) -> Result<T, (String, String)> {
    serde_path_to_error::deserialize(serde_wasm_bindgen::Deserializer::from(value)).map_err(|e| {
        let path = e.path().to_string();
        let message = JsValue::from(e.into_inner());
        let message = message.dyn_ref::<js_sys::Error>().map_or_else(|| format!("{message:?}"), |e| e.message().into());
        (path, message)
    })
}

/// The path of the first key of the plain data `input` that is missing from `read` (the same
/// data as it came back out of the core), with the keys that were known there; `None` when every
/// key was read.
fn unread_field(input: &JsValue, read: &JsValue, path: &str) -> Option<(String, String)> {
    if Array::is_array(input) && Array::is_array(read) {
        let (input, read) = (Array::from(input), Array::from(read));
        return (0..input.length().min(read.length()))
            .find_map(|i| unread_field(&input.get(i), &read.get(i), &format!("{path}[{i}]")));
    }
    if !(is_record(input) && is_record(read)) {
        return None;
    }
    let read_keys = Object::keys(&Object::from(read.clone()));
    for key in Object::keys(&Object::from(input.clone())).iter() {
        let name = key.as_string().unwrap_or_default();
        let inner = if path.is_empty() { name.clone() } else { format!("{path}.{name}") };
        if !read_keys.includes(&key, 0) {
            let known: Vec<String> = read_keys.iter().filter_map(|k| k.as_string()).map(|k| format!("`{k}`")).collect();
            return Some((inner, known.join(", ")));
        }
        let (a, b) = (Reflect::get(input, &key).ok()?, Reflect::get(read, &key).ok()?);
        if let Some(found) = unread_field(&a, &b, &inner) {
            return Some(found);
        }
    }
    None
}

/// Deep-merges the plain object `patch` into `base` (nested objects merge, everything else —
/// numbers, strings, arrays — replaces).
pub fn merge_into(base: &JsValue, patch: &JsValue) -> Result<(), js_sys::Error> {
    if !is_record(patch) {
        return Err(error("the configuration patch must be an object", Some("config")));
    }
    let entries = Object::entries(&Object::from(patch.clone()));
    for entry in entries.iter() {
        let pair = Array::from(&entry);
        let (key, value) = (pair.get(0), pair.get(1));
        let current = Reflect::get(base, &key).unwrap_or(JsValue::UNDEFINED);
        if is_record(&value) && is_record(&current) {
            merge_into(&current, &value)?;
        } else {
            Reflect::set(base, &key, &value).map_err(|_| error("cannot merge the configuration", Some("config")))?;
        }
    }
    Ok(())
}

/// Integer code of a failure kind in the draw state: the core's code (0 none, 1 forward, 2
/// backward, 3 flight).
pub fn kind_code(k: Option<FailureKind>) -> f64 {
    f64::from(FailureKind::code_of(k))
}

/// The core's names, codes and descriptions of a coded enum as `[{ name, code, description }]`
/// in code order (code 0 first when it means "none"), for the page's texts.
pub fn vocabulary_of<T: Coded>() -> Array {
    let entry = |name: &str, code: i32, description: &str| {
        let o = Object::new();
        // Setting properties on a fresh plain object cannot fail; ignore the impossible case.
        let _ = Reflect::set(&o, &"name".into(), &name.into());
        let _ = Reflect::set(&o, &"code".into(), &code.into());
        let _ = Reflect::set(&o, &"description".into(), &description.into());
        JsValue::from(o)
    };
    let out = Array::new();
    if let Some(none) = T::NONE {
        out.push(&entry(none, 0, "none"));
    }
    for &v in T::all() {
        out.push(&entry(v.name(), v.code(), v.description()));
    }
    out
}

// The event objects are built by a small JS module from numbers: one call per event, no JSON.
#[wasm_bindgen(module = "/js/events.js")]
extern "C" {
    #[wasm_bindgen(js_name = heelStrikeEvent)]
    #[allow(clippy::too_many_arguments)]
    fn heel_strike_event(
        time: f64,
        step: u32,
        omega_dv: f64,
        phi_act: f64,
        drop_height: f64,
        stance_rate: f64,
        step_length: f64,
        step_duration: f64,
        contact_x: f64,
        contact_y: f64,
        hip_x: f64,
        hip_y: f64,
        scuff_depth: f64,
        friction_needed: f64,
    ) -> JsValue;
    #[wasm_bindgen(js_name = fallEvent)]
    fn fall_event(time: f64, kind: &str, cause: &str, stance_angle: f64, stance_rate: f64) -> JsValue;
    #[wasm_bindgen(js_name = trialEndEvent)]
    fn trial_end_event(
        index: u32,
        drop_height: f64,
        steps: u32,
        average_reward: f64,
        failure: Option<&str>,
        converged: bool,
    ) -> JsValue;
}

fn event_to_js(e: &SimEvent) -> JsValue {
    match e {
        SimEvent::HeelStrike { strike: s, omega_dv, phi_act } => heel_strike_event(
            s.time,
            s.step,
            *omega_dv,
            *phi_act,
            s.drop,
            s.post.q1d,
            s.step_length,
            s.step_duration,
            s.contact[0],
            s.contact[1],
            s.hip[0],
            s.hip[1],
            s.scuff_depth,
            s.friction_needed,
        ),
        SimEvent::Fall(f) => fall_event(f.time, f.kind.name(), f.cause.name(), f.state.q1, f.state.q1d),
        SimEvent::TrialEnded(t) => {
            trial_end_event(t.index, t.drop, t.steps, t.average_reward, t.failure.map(FailureKind::name), t.converged)
        }
    }
}

#[wasm_bindgen(module = "/js/copy.js")]
extern "C" {
    #[wasm_bindgen(js_name = copyF64)]
    fn copy_f64(memory: &JsValue, ptr: u32, len: u32, out: &JsValue) -> i32;
}

thread_local! {
    /// The module's `WebAssembly.Memory`.
    static MEMORY: JsValue = wasm_bindgen::memory();
}

/// Copies `values` into the caller's `Float64Array` `out` (no JS allocation); returns the count,
/// or an `Error` naming `out` when it is not a `Float64Array` or is shorter than `min_len`.
pub fn copy_to_f64_array(values: &[f64], min_len: usize, out: &JsValue) -> Result<usize, js_sys::Error> {
    let len = u32::try_from(values.len()).map_err(|_| error("too many values to copy", Some("out")))?;
    // The values live in the wasm memory; JS reads them through a cached view of it. The
    // memory object is fetched once per thread: `wasm_bindgen::memory()` is a JS call and an
    // externref each time, most of a `drawState` call's cost.
    let ptr = values.as_ptr() as usize as u32;
    match MEMORY.with(|memory| copy_f64(memory, ptr, len, out)) {
        -1 => Err(error("invalid argument `out`: must be a Float64Array", Some("out"))),
        -2 => Err(error(&format!("invalid argument `out`: needs at least {min_len} entries"), Some("out"))),
        n => Ok(usize::try_from(n).unwrap_or(0)),
    }
}

/// A JS string argument, or an `Error` naming `name`.
pub fn string_arg(name: &str, value: &JsValue) -> Result<String, js_sys::Error> {
    value.as_string().ok_or_else(|| error(&format!("invalid argument `{name}`: must be a string"), Some(name)))
}

/// A deep copy of plain data through JSON (getters run once, under `catch`); `message` names
/// what was wrong when it is not plain data.
pub fn plain_copy(value: &JsValue, message: &str) -> Result<JsValue, js_sys::Error> {
    let text = js_sys::JSON::stringify(value)
        .ok()
        .and_then(|s| s.as_string())
        .ok_or_else(|| error(message, Some("config")))?;
    js_sys::JSON::parse(&text).map_err(|_| error(message, Some("config")))
}

/// Events as a JS array of plain objects.
pub fn events_to_js(events: &[SimEvent]) -> Array {
    let out = Array::new();
    for e in events {
        out.push(&event_to_js(e));
    }
    out
}

/// A seed from JS (a number): an integer in `0..=2^53 − 1`, so that it survives a JS number.
pub fn seed(name: &str, value: f64) -> Result<u64, js_sys::Error> {
    if value.is_finite() && value >= 0.0 && value <= MAX_SAFE_SEED as f64 && value.fract() == 0.0 {
        Ok(value as u64)
    } else {
        Err(error(&format!("invalid argument `{name}` = {value}: must be an integer in [0, 2^53 - 1]"), Some(name)))
    }
}

/// A refused floor: the message, and `error.field` naming the field when there is one.
pub fn floor_error(context: &str, e: &FloorError) -> js_sys::Error {
    let field = match e {
        FloorError::Field { field, .. } => Some(field.as_str()),
        _ => None,
    };
    error(&format!("{context}: {e}"), field)
}

/// A count from JS (a number): must be an integer in `0..=max`.
pub fn count(name: &str, value: f64, max: u32) -> Result<u32, js_sys::Error> {
    if value.is_finite() && value >= 0.0 && value <= f64::from(max) && value.fract() == 0.0 {
        Ok(value as u32)
    } else {
        Err(error(&format!("invalid argument `{name}` = {value}: must be an integer in 0..={max}"), Some(name)))
    }
}

/// A policy (`T`: a Q-table or linear weights) from its JSON text in the envelope `format`,
/// `version`: parsed by `JSON.parse` (exact for every f64), the envelope checked first so that a
/// foreign document is named as such, then read with the core's serde form (which checks the
/// shape and that every value is finite, and names the state or tile of a bad value). Read
/// without `serde_path_to_error`, unlike a configuration: its wrapper, instantiated for both
/// policy formats, cost 2.2 KB of the gzipped module.
pub fn policy_from_json<T: serde::de::DeserializeOwned>(
    json: &str,
    format_tag: &'static str,
    supported: u32,
) -> Result<T, js_sys::Error> {
    let fail = |m: &dyn std::fmt::Display| error(&format!("loadPolicy: {m}"), Some("json"));
    let value = js_sys::JSON::parse(json).map_err(|e| {
        let text = e.dyn_ref::<js_sys::Error>().map(|e| String::from(e.message())).unwrap_or_default();
        fail(&format_args!("not JSON: {text}"))
    })?;
    if !is_record(&value) {
        return Err(fail(&format_args!("not a {format_tag} document (not a JSON object)")));
    }
    let tag = |key: &str| Reflect::get(&value, &key.into()).ok().filter(|v| !v.is_undefined());
    let shown =
        |v: &Option<JsValue>| v.as_ref().and_then(|v| js_sys::JSON::stringify(v).ok()).and_then(|s| s.as_string());
    let (format, version) = (tag("format"), tag("version"));
    if format.as_ref().and_then(JsValue::as_string).as_deref() != Some(format_tag) {
        let found = shown(&format).unwrap_or_else(|| "<missing>".into());
        return Err(fail(&EnvelopeError::WrongFormat { expected: format_tag, found }));
    }
    if version.as_ref().and_then(JsValue::as_f64) != Some(f64::from(supported)) {
        let found = shown(&version).unwrap_or_else(|| "<missing>".into());
        return Err(fail(&EnvelopeError::UnsupportedVersion { format: format_tag, found, supported }));
    }
    serde_wasm_bindgen::from_value::<T>(value).map_err(|e| fail(&e))
}

/// The core's snapshot from `Simulation.snapshot()` bytes ([`Snapshot::from_postcard`]: foreign,
/// corrupt or padded bytes are named as such).
pub fn snapshot_from_bytes(bytes: &[u8]) -> Result<Snapshot, js_sys::Error> {
    Snapshot::from_postcard(bytes).map_err(|e| match e {
        SimulationError::Snapshot(m) => error(&format!("restore: {m}"), Some("bytes")),
        other => error(&format!("restore: {other}"), Some("bytes")),
    })
}
