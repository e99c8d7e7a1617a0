//! Replays every committed finding (`fuzz/regressions/<target>/*`) and every target's seeds:
//! each must now satisfy its target's property. A short deterministic fuzz run of each target
//! checks that the driver runs and finds nothing.

use biped_fuzz::{all_targets, fuzz, run_one};
use std::path::Path;
use std::time::Duration;

#[test]
fn committed_findings_and_seeds_satisfy_their_properties() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("regressions");
    let mut replayed = 0;
    for mut t in all_targets() {
        let dir = root.join(t.name());
        let mut inputs: Vec<(String, Vec<u8>)> =
            t.seeds().into_iter().enumerate().map(|(i, s)| (format!("seed {i}"), s)).collect();
        if let Ok(entries) = std::fs::read_dir(&dir) {
            for e in entries.flatten() {
                inputs.push((e.path().display().to_string(), std::fs::read(e.path()).unwrap()));
            }
        }
        for (what, input) in inputs {
            if let Err(m) = run_one(t.as_mut(), &input) {
                panic!("{} {what}: {m}", t.name());
            }
            replayed += 1;
        }
    }
    assert!(replayed >= 5);
}

#[test]
fn a_short_deterministic_run_of_every_target_finds_nothing() {
    for mut t in all_targets() {
        let s = fuzz(t.as_mut(), Duration::from_secs(60), 300, 7);
        assert_eq!(s.executions, 300, "{}", t.name());
        assert!(s.refused > 0, "{}: mutants are refused", t.name());
        assert!(s.findings.is_empty(), "{}: {:?}", t.name(), s.findings.iter().map(|f| &f.message).collect::<Vec<_>>());
    }
}
