//! The command's error type and its exit codes.

use thiserror::Error;

/// Why a command did not complete. Every message is one line, printed after `error: `.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum CliError {
    /// Bad input (flag value, parameter file, grid specification): exit code 2, like clap's own
    /// usage errors.
    #[error("{0}")]
    Usage(String),
    /// The computation or its output failed (no walking gait, I/O error): exit code 1.
    #[error("{0}")]
    Runtime(String),
}

impl CliError {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Usage(_) => 2,
            Self::Runtime(_) => 1,
        }
    }

    /// A runtime error from an I/O failure on `path`.
    pub fn io(what: &str, path: &std::path::Path, e: &std::io::Error) -> Self {
        Self::Runtime(format!("cannot {what} `{}`: {e}", path.display()))
    }
}
