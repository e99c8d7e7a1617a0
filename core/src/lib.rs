//! biped-core: a planar two-link walker with curved feet, a PD hip controller and a tabular
//! Sarsa(λ) learning controller that makes it robust to step-down disturbances — the system of
//! "Reinforcement Learning Control for Biped Robot Walking on Uneven Surfaces" (Delft).
//!
//! The crate knows nothing of FMI, JavaScript or the command line; adapters translate its API.
#![forbid(unsafe_code)]

pub mod analysis;
pub mod draw;
pub mod dynamics;
pub mod endurance;
pub mod envelope;
pub mod experiments;
pub mod gait;
pub mod golden;
pub mod impact;
pub mod integrator;
pub mod learning;
pub mod params;
pub mod presets;
pub mod sarsa;
pub mod simulation;
pub mod snapshot_postcard;
pub mod spec;
pub mod study;
pub mod terrain;
pub mod trial;
pub mod walker;

pub use params::{ParamError, PdParams, SimOptions, WalkerParams};
pub use simulation::{ControllerMode, Observation, SimConfig, SimEvent, Simulation, SimulationError, Snapshot};
