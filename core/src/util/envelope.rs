//! The versioned envelope of every JSON format of the project (`biped-rl/q-table`,
//! `biped-rl/sarsa-agent`, `biped-rl/simulation`): a top-level object with `format` and `version`,
//! checked before the structure so that a foreign or newer file is named as such rather than
//! reported as a missing field.

use serde::Deserialize;
use thiserror::Error;

/// Why a document is not in the expected envelope.
#[derive(Debug, Error)]
pub enum EnvelopeError {
    /// Not JSON, or not a JSON object.
    #[error("JSON error: {0}")]
    Json(#[from] serde_json::Error),
    /// The `format` tag is missing or another one.
    #[error("wrong format tag {found}, expected \"{expected}\"")]
    WrongFormat {
        /// The tag this reader accepts.
        expected: &'static str,
        /// The tag found, as JSON text (`<missing>` if absent).
        found: String,
    },
    /// The `version` is missing or not this build's.
    #[error("unsupported {format} version {found} (supported: {supported})")]
    UnsupportedVersion {
        /// The format.
        format: &'static str,
        /// The version found, as JSON text (`<missing>` if absent).
        found: String,
        /// The version this build reads.
        supported: u32,
    },
}

/// The `format` and `version` fields, whatever their types; other fields are skipped.
#[derive(Deserialize)]
struct Header {
    format: Option<serde_json::Value>,
    version: Option<serde_json::Value>,
}

/// Checks that `text` is a JSON object with `"format": format` and `"version": version`.
pub fn check(text: &str, format: &'static str, version: u32) -> Result<(), EnvelopeError> {
    // A map, not a derived struct's sequence form: `["biped-rl/q-table", 1]` is no envelope.
    let value: serde_json::Map<String, serde_json::Value> = serde_json::from_str(text)?;
    let header: Header = serde_json::from_value(serde_json::Value::Object(value))?;
    let text_of = |v: Option<&serde_json::Value>| v.map_or_else(|| "<missing>".to_string(), |v| v.to_string());
    let found_format = header.format.as_ref();
    if found_format.and_then(serde_json::Value::as_str) != Some(format) {
        return Err(EnvelopeError::WrongFormat { expected: format, found: text_of(found_format) });
    }
    let found_version = header.version.as_ref();
    if found_version.and_then(serde_json::Value::as_u64) != Some(u64::from(version)) {
        return Err(EnvelopeError::UnsupportedVersion { format, found: text_of(found_version), supported: version });
    }
    Ok(())
}

/// Checks tags already read into typed fields (a `format` string and a `version` number).
pub fn check_tags(format: &str, version: u32, expected: &'static str, supported: u32) -> Result<(), EnvelopeError> {
    if format != expected {
        return Err(EnvelopeError::WrongFormat { expected, found: format!("{format:?}") });
    }
    if version != supported {
        return Err(EnvelopeError::UnsupportedVersion { format: expected, found: version.to_string(), supported });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_envelope_names_what_is_wrong() {
        assert!(check(r#"{"format":"a/b","version":3,"x":[1]}"#, "a/b", 3).is_ok());
        assert!(matches!(check("[\"a/b\", 3]", "a/b", 3), Err(EnvelopeError::Json(_))));
        assert!(matches!(check("not json", "a/b", 3), Err(EnvelopeError::Json(_))));
        let e = check(r#"{"format":"c/d","version":3}"#, "a/b", 3).unwrap_err();
        assert!(matches!(e, EnvelopeError::WrongFormat { ref found, .. } if found == "\"c/d\""), "{e}");
        let e = check(r#"{"version":3}"#, "a/b", 3).unwrap_err();
        assert!(matches!(e, EnvelopeError::WrongFormat { ref found, .. } if found == "<missing>"), "{e}");
        let e = check(r#"{"format":"a/b","version":"3"}"#, "a/b", 3).unwrap_err();
        assert!(matches!(e, EnvelopeError::UnsupportedVersion { ref found, .. } if found == "\"3\""), "{e}");
    }
}
