//! Shortened endurance of the FMU's lifecycle: 2,000 instantiate/step/free cycles (each leaving
//! an FMU state for fmi2FreeInstance) after 200 to warm up: the resident memory stays within
//! 1 MiB. The full 10⁴ cycles: `cargo run --release -p biped-fmu --example endurance`.

use biped_fmu::host::{instantiate_step_free, resident_kib};

#[test]
fn two_thousand_lifecycles_keep_resident_memory_flat() {
    for _ in 0..200 {
        instantiate_step_free();
    }
    let Some(before) = resident_kib() else {
        eprintln!("no /proc/self/status here: the lifecycles ran, memory was not measured");
        for _ in 0..2000 {
            instantiate_step_free();
        }
        return;
    };
    for _ in 0..2000 {
        instantiate_step_free();
    }
    let after = resident_kib().expect("VmRSS");
    println!("VmRSS after 200 warm-up cycles {before} KiB, after 2000 more {after} KiB");
    assert!(after.saturating_sub(before) < 1024, "grew from {before} KiB to {after} KiB");
}
