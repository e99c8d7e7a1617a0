//! Small utilities with no knowledge of the walker: portable random draws, the project's hash,
//! the versioned file envelope and bounded file reads, and the
//! declarations of the parameter table (below every layer, whose `validate()` checks by them).

pub mod draw;
pub mod envelope;
pub mod hash;
pub mod spec;
