//! `--params FILE`: a TOML or JSON document shaped like `biped_core::SimConfig` (sections
//! `walker`, `pd`, `options`, `learning`, `trial`, `terrain`, …), every field optional.
//!
//! The file is laid over a base configuration key by key (so a file that sets only
//! `[pd] kp = 4` keeps the preset's other values); unknown keys and wrong types are errors that
//! name the key and its line.
//!
//! ```toml
//! [walker]
//! leg_com = 0.10
//! hip_mass = 3.0
//!
//! [pd]
//! kp = 3.0
//! kd = 0.2
//! ```

use crate::error::CliError;
use biped_core::util::files::{read_text, FileKind};
use biped_core::SimConfig;
use serde_json::Value;
use std::path::Path;

/// The format of a parameter file, chosen by its extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// `.toml`
    Toml,
    /// `.json`
    Json,
}

impl Format {
    /// The format for `path`'s extension (case-insensitive).
    pub fn of(path: &Path) -> Result<Self, CliError> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("toml") => Ok(Self::Toml),
            Some("json") => Ok(Self::Json),
            _ => Err(CliError::Usage(format!(
                "params file `{}`: unknown format, the name must end in .toml or .json",
                path.display()
            ))),
        }
    }
}

/// Reads and checks the file, returning its document (as JSON values) for [`overlay`].
pub fn read(path: &Path) -> Result<Value, CliError> {
    let format = Format::of(path)?;
    let text = read_text(path, FileKind::Params).map_err(|e| CliError::Usage(format!("params file: {e}")))?;
    parse(&text, format).map_err(|msg| CliError::Usage(format!("params file `{}`: {msg}", path.display())))
}

/// Parses a document: first as a `SimConfig` (for errors that name the key and line), then as
/// a generic tree for the key-by-key overlay.
pub fn parse(text: &str, format: Format) -> Result<Value, String> {
    match format {
        Format::Toml => {
            toml::from_str::<SimConfig>(text).map_err(|e| toml_message(text, &e))?;
            let table: toml::Table = toml::from_str(text).map_err(|e| toml_message(text, &e))?;
            // TOML can spell nan and inf, JSON (the overlay's tree) cannot: name the key here.
            if let Some((key, x)) = non_finite(&table, "") {
                return Err(format!("TOML error: `{key}` = {x} is not a finite number"));
            }
            serde_json::to_value(table).map_err(|e| e.to_string())
        }
        Format::Json => {
            serde_json::from_str::<SimConfig>(text).map_err(|e| format!("JSON error: {e}"))?;
            serde_json::from_str(text).map_err(|e| format!("JSON error: {e}"))
        }
    }
}

/// The first float of `table` that is NaN or infinite, with its dotted key.
fn non_finite(table: &toml::Table, prefix: &str) -> Option<(String, f64)> {
    fn walk(v: &toml::Value, key: String) -> Option<(String, f64)> {
        match v {
            toml::Value::Float(x) if !x.is_finite() => Some((key, *x)),
            toml::Value::Table(t) => non_finite(t, &key),
            toml::Value::Array(a) => a.iter().enumerate().find_map(|(i, v)| walk(v, format!("{key}[{i}]"))),
            _ => None,
        }
    }
    table.iter().find_map(|(k, v)| walk(v, if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") }))
}

/// One-line TOML error: message with line and column.
fn toml_message(text: &str, e: &toml::de::Error) -> String {
    let msg = e.message().trim().replace('\n', "; ");
    match e.span() {
        Some(span) => {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            format!("TOML error at line {line}, column {column}: {msg}")
        }
        None => format!("TOML error: {msg}"),
    }
}

/// Lays `doc` over `base` key by key and returns the resulting configuration (not yet validated).
pub fn overlay(base: &SimConfig, doc: &Value) -> Result<SimConfig, String> {
    let mut tree = serde_json::to_value(base).map_err(|e| e.to_string())?;
    merge(&mut tree, doc);
    serde_path_to_error::deserialize(tree).map_err(|e| format!("`{}`: {}", e.path(), e.inner()))
}

/// Recursive merge: objects merge key by key, anything else replaces.
fn merge(base: &mut Value, over: &Value) {
    match (base, over) {
        (Value::Object(b), Value::Object(o)) => {
            for (k, v) in o {
                merge(b.entry(k.clone()).or_insert(Value::Null), v);
            }
        }
        (b, o) => *b = o.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_non_finite_toml_number_is_refused_by_its_key() {
        for (text, key) in [
            ("[pd]\nkp = nan\n", "`pd.kp` = NaN"),
            ("[walker]\nhip_mass = inf\n", "`walker.hip_mass` = inf"),
            ("trial_drops = [0.01, -inf]\n", "`trial_drops[1]` = -inf"),
        ] {
            let e = parse(text, Format::Toml).unwrap_err();
            assert!(e.contains(key) && e.contains("not a finite number"), "{text:?}: {e}");
        }
        assert!(parse("[pd]\nkp = 4.0\n", Format::Toml).is_ok());
    }

    #[test]
    fn an_overlay_of_the_wrong_type_names_the_key() {
        let e = overlay(&SimConfig::default(), &serde_json::json!({ "pd": { "kd": "soft" } })).unwrap_err();
        assert!(e.starts_with("`pd.kd`: invalid type"), "{e}");
    }

    #[test]
    fn overlay_keeps_unset_fields() {
        let mut base = SimConfig::default();
        base.walker.hip_mass = 3.0;
        let doc = parse("[pd]\nkp = 4\n", Format::Toml).unwrap();
        let c = overlay(&base, &doc).unwrap();
        assert_eq!(c.pd.kp, 4.0);
        assert_eq!(c.walker.hip_mass, 3.0);
        assert_eq!(c.pd.kd, base.pd.kd);
    }

    #[test]
    fn unknown_keys_name_key_and_line() {
        let e = parse("[walker]\nleg_mas = 1.0\n", Format::Toml).unwrap_err();
        assert!(e.contains("leg_mas") && e.contains("line 2"), "{e}");
        let e = parse("{\"pd\": {\"kq\": 1}}", Format::Json).unwrap_err();
        assert!(e.contains("kq"), "{e}");
    }
}
