//! Rewrites `wasm/src/types.d.ts`, the TypeScript declarations generated from the serde types
//! (see `biped_wasm::typescript`): `cargo run -p biped-wasm --example write_types` (native only).

#[cfg(not(target_arch = "wasm32"))]
fn main() -> Result<(), String> {
    let text = biped_wasm::typescript::declarations()?;
    let path = biped_wasm::typescript::types_path();
    std::fs::write(&path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}

/// The generator reads the sources from disk: there is nothing to run inside wasm.
#[cfg(target_arch = "wasm32")]
fn main() {}
