//! The external commands the tasks run: a command whose failure is an error that names it, and
//! what `cargo metadata` says about the workspace.

use std::ffi::OsStr;
use std::path::PathBuf;
use std::process::Command;

/// Runs `cmd` to the end; an error names `what` when it cannot start or exits with failure.
pub fn run(cmd: &mut Command, what: &str) -> Result<(), String> {
    let status = cmd.status().map_err(|e| format!("cannot run {what}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{what} failed ({status})"))
    }
}

/// `(workspace_root, target_directory)` as `<cargo> metadata` reports them (the target
/// directory honours CARGO_TARGET_DIR and `build.target-dir`).
pub fn workspace_dirs(cargo: impl AsRef<OsStr>) -> Result<(PathBuf, PathBuf), String> {
    let cargo = cargo.as_ref();
    let out = Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--no-deps"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .map_err(|e| format!("cannot run `{} metadata`: {e}", cargo.to_string_lossy()))?;
    if !out.status.success() {
        return Err(format!("`cargo metadata` failed: {}", String::from_utf8_lossy(&out.stderr)));
    }
    let v: serde_json::Value =
        serde_json::from_slice(&out.stdout).map_err(|e| format!("cannot read `cargo metadata`: {e}"))?;
    let get =
        |k: &str| v.get(k).and_then(|p| p.as_str()).map(PathBuf::from).ok_or(format!("`cargo metadata` has no {k}"));
    Ok((get("workspace_root")?, get("target_directory")?))
}
