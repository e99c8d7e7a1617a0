//! The floor: `biped-rl/floor` profiles (the FMU's `floor_profile`, `Terrain::from_json`) and
//! the rough-floor generator's distributions (`RoughFloor`, read as JSON with a seed, as the
//! Python environment writes them). Property: refused with a non-empty message, or accepted
//! and round-tripping: the floor written back (`to_json`) reads back equal and writes the same
//! text; a generated floor is the same for the same seed and round-trips the same way.

use crate::mutate::{self, Rng};
use crate::{Target, Verdict};
use biped_core::physics::terrain::{RoughFloor, Terrain};
use serde::Deserialize;

/// The target (stateless: a floor is a value).
#[derive(Default)]
pub struct Floor;

impl Floor {
    /// A new target.
    pub fn new() -> Self {
        Self
    }
}

/// A generator input: its distributions and the seed.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Generated {
    rough: RoughFloor,
    seed: u64,
}

/// `Err` unless `t` writes a profile that reads back equal and writes the same text.
fn round_trips(t: &Terrain, what: &str) -> Result<(), String> {
    let j = t.to_json().map_err(|e| format!("an accepted {what} cannot be written: {e}"))?;
    let back = Terrain::from_json(&j).map_err(|e| format!("a written {what} does not read back: {e}"))?;
    if &back != t || back.to_json().ok().as_deref() != Some(&j) {
        return Err(format!("the {what} does not round-trip"));
    }
    Ok(())
}

/// A refusal, unless its message is empty or ends at a colon (says nothing).
fn refused(m: String) -> Result<Verdict, String> {
    if m.trim().is_empty() || m.trim().ends_with(':') {
        return Err(format!("an empty error message: {m:?}"));
    }
    Ok(Verdict::Refused(m))
}

impl Target for Floor {
    fn name(&self) -> &'static str {
        "floor"
    }

    fn seeds(&mut self) -> Vec<Vec<u8>> {
        let rough = RoughFloor::new(0.7, 4.0, 0.01, (0.2, 0.6), 0.02);
        let profile = rough.generate(3).and_then(|t| t.to_json()).expect("a generated floor");
        let by_hand = r#"{"format":"biped-rl/floor","version":1,"segments":[{"start":0.7,"rise":-0.036,"slope":0.0},{"start":1.2,"rise":0.005,"slope":0.02}]}"#;
        let generator = serde_json::json!({ "rough": rough, "seed": 7 }).to_string();
        vec![profile.into_bytes(), by_hand.as_bytes().to_vec(), generator.into_bytes()]
    }

    fn mutate(&mut self, input: &[u8], other: &[u8], rng: &mut Rng) -> Vec<u8> {
        mutate::json_text(input, other, rng)
    }

    fn check(&mut self, input: &[u8]) -> Result<Verdict, String> {
        let Ok(text) = std::str::from_utf8(input) else {
            // A profile is read as UTF-8 first (util::files::read_text): such bytes never reach the parser.
            return Ok(Verdict::Refused("not UTF-8".into()));
        };
        if let Ok(g) = serde_json::from_str::<Generated>(text) {
            return match g.rough.generate(g.seed) {
                Err(e) => refused(format!("generator: {e}")),
                Ok(t) => {
                    let again = g.rough.generate(g.seed).map_err(|e| format!("a second draw is refused: {e}"))?;
                    if again != t {
                        return Err("the same seed gives another floor".into());
                    }
                    round_trips(&t, "generated floor")?;
                    Ok(Verdict::Accepted)
                }
            };
        }
        match Terrain::from_json(text) {
            Err(e) => refused(format!("profile: {e}")),
            Ok(t) => {
                round_trips(&t, "profile")?;
                Ok(Verdict::Accepted)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_seeds_are_accepted_and_bad_fields_refused_by_name() {
        let mut t = Floor::new();
        for s in t.seeds() {
            assert_eq!(t.check(&s), Ok(Verdict::Accepted));
        }
        let nan = br#"{"format":"biped-rl/floor","version":1,"segments":[{"start":0.7,"rise":NaN,"slope":0.0}]}"#;
        let Ok(Verdict::Refused(m)) = t.check(nan) else { panic!("NaN accepted") };
        assert!(m.contains("segments[0].rise"), "{m}");
        // Far along the walk a segment is shorter than x's resolution: refused, not a loop.
        let far = br#"{"rough":{"start":1e17,"length":10.0,"segment_length":{"low":1.0,"high":1.0},"rise":{"low":0.0,"high":0.0},"slope":{"low":0.0,"high":0.0}},"seed":1}"#;
        let Ok(Verdict::Refused(m)) = t.check(far) else { panic!("a floor of equal starts accepted") };
        assert!(m.contains("segments"), "{m}");
    }
}
