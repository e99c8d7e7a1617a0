//! The [`Snapshot`] in postcard encoding: the wasm package's
//! `Simulation.snapshot()` bytes, decoded here so that the native fuzz target and the wasm
//! binding run the same checks.

use crate::sim::simulation::{SimulationError, Snapshot, SNAPSHOT_FORMAT, SNAPSHOT_VERSION};

impl Snapshot {
    /// The snapshot as postcard bytes (the format tag and version come first).
    pub fn to_postcard(&self) -> Result<Vec<u8>, SimulationError> {
        postcard::to_allocvec(self).map_err(|e| SimulationError::Snapshot(format!("cannot encode: {e}")))
    }

    /// A snapshot from [`Snapshot::to_postcard`] bytes: the format tag and version are read
    /// first (so foreign bytes are named as such), then the whole message, with no byte left
    /// over. The contents are checked by [`crate::Simulation::from_snapshot`].
    pub fn from_postcard(bytes: &[u8]) -> Result<Self, SimulationError> {
        let foreign = |m: &dyn std::fmt::Display| SimulationError::Snapshot(format!("not a biped-rl snapshot: {m}"));
        let ((format, version), _) = postcard::take_from_bytes::<(String, u32)>(bytes).map_err(|e| foreign(&e))?;
        crate::util::envelope::check_tags(&format, version, SNAPSHOT_FORMAT, SNAPSHOT_VERSION)
            .map_err(|e| foreign(&e))?;
        let (snapshot, rest) = postcard::take_from_bytes::<Snapshot>(bytes)
            .map_err(|e| SimulationError::Snapshot(format!("corrupt snapshot: {e}")))?;
        if !rest.is_empty() {
            return Err(SimulationError::Snapshot(format!("corrupt snapshot: {} bytes after its end", rest.len())));
        }
        Ok(snapshot)
    }
}

#[cfg(test)]
mod tests {
    use crate::{SimConfig, Simulation, SimulationError, Snapshot};

    #[test]
    fn round_trip_and_foreign_truncated_or_padded_bytes_are_refused() {
        let mut sim = Simulation::new(SimConfig::default()).unwrap();
        sim.advance(0.3).unwrap();
        let bytes = sim.to_snapshot().to_postcard().unwrap();
        let back = Simulation::from_snapshot(Snapshot::from_postcard(&bytes).unwrap()).unwrap();
        assert_eq!(back.to_snapshot().to_postcard().unwrap(), bytes);
        let message = |b: &[u8]| match Snapshot::from_postcard(b) {
            Err(SimulationError::Snapshot(m)) => m,
            other => panic!("{other:?}"),
        };
        assert!(message(b"\x10biped-rl/q-table\x02").starts_with("not a biped-rl snapshot"));
        assert!(message(&bytes[..bytes.len() / 2]).starts_with("corrupt snapshot"));
        let mut padded = bytes.clone();
        padded.push(0);
        assert_eq!(message(&padded), "corrupt snapshot: 1 bytes after its end");
    }
}
