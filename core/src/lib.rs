//! biped-core: a planar two-link walker with curved feet, a PD hip controller and a tabular
//! Sarsa(λ) learning controller that makes it robust to step-down disturbances — the system of
//! "Reinforcement Learning Control for Biped Robot Walking on Uneven Surfaces" (Delft).
//!
//! The crate knows nothing of FMI, JavaScript or the command line; adapters translate its API.
//!
//! Its modules are layers, each using only the layers listed before it (checked by
//! `tests/layers.rs`):
//!
//! | layer | what lives there |
//! |---|---|
//! | [`util`] | the portable random draws, the hash, the versioned file envelope, bounded file reads |
//! | [`physics`] | parameters, equations of motion, impact map, floor, integrator, the hybrid walker |
//! | [`gait`] | limit cycles: the Poincaré map, Newton's method, the gait finder, continuation |
//! | [`control`] | the Q-table and Sarsa(λ), the learning controller, trials |
//! | [`sim`] | the simulation and its one snapshot, presets, the parameter table, the golden run |
//! | [`study`] | the paper's experiments and analyses: maps, learning studies, the shipped policy |
//!
//! The adapters (FMU, wasm) use the layers up to [`sim`]; [`study`] is research code for the CLI
//! and the build tasks.
#![forbid(unsafe_code)]

pub mod control;
pub mod gait;
pub mod physics;
pub mod sim;
pub mod study;
pub mod util;

pub use physics::params::{ParamError, PdParams, SimOptions, WalkerParams};
pub use sim::simulation::{ControllerMode, Observation, SimConfig, SimEvent, Simulation, SimulationError, Snapshot};
