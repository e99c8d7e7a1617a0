//! The simulation the adapters drive: walker, controller and trials behind one API and one
//! serializable snapshot, the presets, the parameter table and the golden reference run.

pub mod golden;
pub mod presets;
pub mod simulation;
pub mod snapshot_postcard;
pub mod spec;
