//! Small utilities with no knowledge of the walker: portable random draws, the project's hash,
//! the versioned file envelope, bounded file reads and the coded-enum declaration.

pub mod coded;
pub mod draw;
pub mod envelope;
pub mod files;
pub mod hash;
