//! Shared by the Rust host tests.

use std::path::PathBuf;

/// The cdylib next to the test executable (`target/[<triple>/]<profile>/deps/..`), or `$BIPED_FMU_LIB`.
pub fn library_path() -> PathBuf {
    if let Some(p) = std::env::var_os("BIPED_FMU_LIB") {
        return PathBuf::from(p);
    }
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    let name = format!("{}biped_fmu{}", std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX);
    // The newest of deps/ (refreshed by every build) and the uplifted copy.
    [deps.join(&name), deps.parent().unwrap().join(&name)]
        .into_iter()
        .filter(|p| p.is_file())
        .max_by_key(|p| std::fs::metadata(p).and_then(|m| m.modified()).ok())
        .unwrap_or_else(|| {
            panic!("{name} not found next to {}; build it with `cargo build -p biped-fmu`", exe.display())
        })
}
