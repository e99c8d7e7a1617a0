//! Writing results to stdout (human text or JSON) and output files to disk.
//!
//! With `--json`, stdout carries exactly one JSON document and nothing else; progress and
//! notes go to stderr. A closed stdout (e.g. `biped cycle | head -1`) is not an error.

use crate::error::CliError;
use serde::Serialize;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Options shared by every command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Global {
    /// Print machine-readable JSON on stdout instead of tables.
    pub json: bool,
    /// Never show progress bars.
    pub quiet: bool,
}

impl Global {
    /// Whether progress bars must stay hidden (JSON output or `--quiet`).
    pub fn hide_progress(&self) -> bool {
        self.json || self.quiet
    }
}

/// Writes `text` to stdout; a broken pipe is silently accepted.
pub fn print(text: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(CliError::Runtime(format!("cannot write to stdout: {e}"))),
    }
}

/// Prints `value` as pretty JSON (non-finite numbers become `null`) followed by a newline.
pub fn print_json<T: Serialize>(value: &T) -> Result<(), CliError> {
    let mut s = serde_json::to_string_pretty(value)
        .map_err(|e| CliError::Runtime(format!("cannot serialise the result as JSON: {e}")))?;
    s.push('\n');
    print(&s)
}

/// Prints either the JSON document or the human-readable text.
pub fn emit<T: Serialize>(global: &Global, value: &T, human: impl FnOnce() -> String) -> Result<(), CliError> {
    if global.json {
        print_json(value)
    } else {
        print(&human())
    }
}

/// Creates `dir` (and its parents) if needed.
pub fn ensure_dir(dir: &Path) -> Result<(), CliError> {
    std::fs::create_dir_all(dir).map_err(|e| CliError::io("create directory", dir, &e))
}

/// Writes `contents` to `path`, creating the parent directory.
pub fn write_file(path: &Path, contents: &str) -> Result<PathBuf, CliError> {
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        ensure_dir(parent)?;
    }
    std::fs::write(path, contents).map_err(|e| CliError::io("write", path, &e))?;
    Ok(path.to_path_buf())
}

/// Paths as display strings (for JSON).
pub fn path_strings(paths: &[PathBuf]) -> Vec<String> {
    paths.iter().map(|p| p.display().to_string()).collect()
}
