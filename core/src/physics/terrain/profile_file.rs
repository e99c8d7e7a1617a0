//! The floor's JSON form, format tag [`FLOOR_FORMAT`], version [`FLOOR_VERSION`]:
//!
//! ```json
//! {"format":"biped-rl/floor","version":1,
//!  "segments":[{"start":0.7,"rise":-0.036,"slope":0.0},{"start":1.2,"rise":0.005,"slope":0.02}]}
//! ```
//!
//! The same form is written inside a simulation snapshot. Reading checks the size
//! ([`MAX_FLOOR_PROFILE_BYTES`]), the envelope, then the structure (unknown fields refused; a
//! wrong type, a missing field or the segment limit named by its path, e.g. `segments[3].rise`),
//! then every segment's ranges and order ([`Terrain::from_segments`]). The segment list is read
//! with a counting visitor, so a list beyond [`MAX_FLOOR_SEGMENTS`] stops at the first extra.

use super::{FloorError, Segment, Terrain};
use crate::util::envelope::{self, EnvelopeError};
use crate::util::spec::{MAX_FLOOR_PROFILE_BYTES, MAX_FLOOR_SEGMENTS};
use serde::de::{self, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Format tag of the floor profile JSON.
pub const FLOOR_FORMAT: &str = "biped-rl/floor";
/// Version of the floor profile JSON written and read by this module.
pub const FLOOR_VERSION: u32 = 1;

#[derive(Serialize)]
struct FloorFileOut<'a> {
    format: &'static str,
    version: u32,
    segments: &'a [Segment],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FloorFile {
    format: String,
    version: u32,
    segments: BoundedSegments,
}

/// A segment list read one element at a time, refused at the first beyond the limit.
struct BoundedSegments(Vec<Segment>);

impl<'de> Deserialize<'de> for BoundedSegments {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Counting;
        impl<'de> Visitor<'de> for Counting {
            type Value = BoundedSegments;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(f, "a list of at most {MAX_FLOOR_SEGMENTS} segments")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                // The size hint is the reader's claim, not a promise: cap the allocation.
                let mut out = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(1024));
                while let Some(s) = seq.next_element::<Segment>()? {
                    if out.len() == MAX_FLOOR_SEGMENTS {
                        return Err(de::Error::custom(format!(
                            "more than {MAX_FLOOR_SEGMENTS} segments (the limit of a floor)"
                        )));
                    }
                    out.push(s);
                }
                Ok(BoundedSegments(out))
            }
        }
        d.deserialize_seq(Counting)
    }
}

impl Serialize for Terrain {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        FloorFileOut { format: FLOOR_FORMAT, version: FLOOR_VERSION, segments: self.segments() }.serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for Terrain {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let file = FloorFile::deserialize(d)?;
        envelope::check_tags(&file.format, file.version, FLOOR_FORMAT, FLOOR_VERSION).map_err(de::Error::custom)?;
        Terrain::from_segments(file.segments.0).map_err(de::Error::custom)
    }
}

impl Terrain {
    /// The floor as a versioned JSON profile (see the module docs).
    pub fn to_json(&self) -> Result<String, FloorError> {
        serde_json::to_string(self).map_err(|e| FloorError::Json(e.to_string()))
    }

    /// Reads a profile written by [`Terrain::to_json`] (or by hand), exactly; the error names
    /// the size limit, the envelope, or the first bad field by its path.
    pub fn from_json(text: &str) -> Result<Self, FloorError> {
        if text.len() > MAX_FLOOR_PROFILE_BYTES {
            return Err(FloorError::TooLarge { bytes: text.len(), limit: MAX_FLOOR_PROFILE_BYTES });
        }
        let read = || {
            let mut de = serde_json::Deserializer::from_str(text);
            let file: FloorFile = serde_path_to_error::deserialize(&mut de)
                .map_err(|e| (e.path().to_string(), FloorError::Json(format!("{}: {}", e.path(), e.inner()))))?;
            de.end().map_err(|e| (String::new(), FloorError::Json(e.to_string())))?;
            Ok(file)
        };
        if let Err(e) = envelope::check(text, FLOOR_FORMAT, FLOOR_VERSION) {
            // Not JSON (a NaN, a cut-off file): the path-tracking reader names the field it stopped in.
            if let (EnvelopeError::Json(_), Err((path, named))) = (&e, read()) {
                if path != "." && !path.is_empty() {
                    return Err(named);
                }
            }
            return Err(e.into());
        }
        let file = read().map_err(|(_, e)| e)?;
        Terrain::from_segments(file.segments.0)
    }
}
