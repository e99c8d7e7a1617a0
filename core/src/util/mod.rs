//! Small utilities with no knowledge of the walker: portable random draws, the project's hash,
//! the versioned file envelope and bounded file reads.

pub mod draw;
pub mod envelope;
pub mod files;
pub mod hash;
