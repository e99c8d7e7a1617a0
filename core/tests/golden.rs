//! Determinism reference: the digest of `biped_core::sim::golden::reference_run` natively must equal
//! the committed value; the same check runs in wasm32 under Node and Chromium (`wasm/tests/`).

use biped_core::sim::golden::{reference_run, GOLDEN_DIGEST};

#[test]
fn reference_run_matches_the_committed_digest() {
    let report = reference_run().expect("the reference run works");
    println!("golden digest: {} ({report:?})", report.digest());
    assert!(report.pd_fell, "PD alone must fall at the reference 36 mm step-down");
    assert_eq!(
        report.digest(),
        GOLDEN_DIGEST,
        "the reference run changed; if intended, set GOLDEN_DIGEST in core/src/sim/golden.rs to the value printed above"
    );
}
