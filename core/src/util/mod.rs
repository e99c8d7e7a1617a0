//! Small utilities with no knowledge of the walker: portable random draws, the project's hash,
//! the versioned file envelope, bounded file reads, the coded-enum declaration, and the
//! declarations of the parameter table (below every layer, whose `validate()` checks by them).

pub mod coded;
pub mod draw;
pub mod envelope;
pub mod files;
pub mod hash;
pub mod spec;
