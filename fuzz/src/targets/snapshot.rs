//! The wasm package's snapshot restore path, natively: postcard bytes through
//! `Snapshot::from_postcard` and `Simulation::from_snapshot` (what `Simulation.restore` runs).
//! Property: refused with an error, or accepted, and the restored simulation steps without a
//! panic and its own snapshot restores to the same bytes (before and after the step).

use crate::mutate::{self, Rng};
use crate::{Target, Verdict};
use biped_core::sim::simulation::ControllerMode;
use biped_core::{SimConfig, Simulation, Snapshot};

/// The target.
#[derive(Default)]
pub struct PostcardSnapshot;

impl PostcardSnapshot {
    /// A new target.
    pub fn new() -> Self {
        Self
    }
}

fn restore(bytes: &[u8]) -> Result<Simulation, String> {
    let snap = Snapshot::from_postcard(bytes).map_err(|e| e.to_string())?;
    Simulation::from_snapshot(snap).map_err(|e| e.to_string())
}

fn round_trip(sim: &Simulation, what: &str) -> Result<(), String> {
    let b1 = sim.to_snapshot().to_postcard().map_err(|e| format!("{what}: cannot write: {e}"))?;
    let again = restore(&b1).map_err(|e| format!("{what}: its own snapshot is refused: {e}"))?;
    let b2 = again.to_snapshot().to_postcard().map_err(|e| format!("{what}: cannot write again: {e}"))?;
    if b1 != b2 {
        return Err(format!("{what}: the snapshot does not round-trip"));
    }
    Ok(())
}

impl Target for PostcardSnapshot {
    fn name(&self) -> &'static str {
        "snapshot"
    }

    fn seeds(&mut self) -> Vec<Vec<u8>> {
        let fresh = Simulation::new(SimConfig::default()).expect("default simulation");
        let mut learning =
            Simulation::new(SimConfig { mode: ControllerMode::Learning, end_trials: true, ..SimConfig::default() })
                .expect("learning simulation");
        learning.schedule_step_down(0.03).expect("step-down");
        learning.advance(2.0).expect("walk");
        learning.train_trials(1).expect("a trial");
        [fresh, learning].iter().map(|s| s.to_snapshot().to_postcard().expect("seed")).collect()
    }

    fn mutate(&mut self, input: &[u8], other: &[u8], rng: &mut Rng) -> Vec<u8> {
        if rng.one_in(2) {
            return mutate::bytes(input, other, rng);
        }
        // Structured: the decoded snapshot's tree (as JSON values), mutated, encoded again.
        let Ok(snap) = Snapshot::from_postcard(input) else { return mutate::bytes(input, other, rng) };
        let Ok(mut tree) = serde_json::to_value(&snap) else { return mutate::bytes(input, other, rng) };
        mutate::json_tree(&mut tree, rng);
        match serde_json::from_value::<Snapshot>(tree).ok().and_then(|s| s.to_postcard().ok()) {
            Some(b) => b,
            None => mutate::bytes(input, other, rng),
        }
    }

    fn check(&mut self, input: &[u8]) -> Result<Verdict, String> {
        let mut sim = match restore(input) {
            Ok(s) => s,
            Err(m) if m.trim().is_empty() => return Err("an empty error message".into()),
            Err(m) => return Ok(Verdict::Refused(m)),
        };
        round_trip(&sim, "restored")?;
        // A fall or a failed step is an answer; a panic (caught by the driver) is a finding.
        let _ = sim.advance(0.005);
        round_trip(&sim, "stepped")?;
        Ok(Verdict::Accepted)
    }
}
