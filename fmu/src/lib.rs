//! biped-fmu: the FMI 2.0 and FMI 3.0 Co-Simulation FMU `BipedWalker` over biped-core's [`Simulation`].
//!
//! The crate builds a `cdylib` (the FMU binary, exporting every FMI 2.0 and FMI 3.0 function) and an `rlib`
//! (the variable table, model description and documentation generators, used by the
//! `biped-fmu-files` binary and the tests).
//!
//! * [`variables`]: the one table of variables (drives the XML, the docs and get/set).
//! * [`machine`]: the state machine's table of allowed states per function.
//! * [`instance`]: one instance in safe Rust; [`ffi`]: the C functions, written by the shapes
//!   both versions share (`c_api`: the guard, host arrays, typed get/set, FMU-state bodies).
//! * [`state`]: the serialized FMU state; [`model_description`], [`docs`]: generated files.
//! * [`fmi3`]: the FMI 3.0 adapter (its own model description, call table and C functions).
//! * [`host`]: an in-process FMI 2.0 host over the C functions (tests, fuzzing, endurance).
//!
//! [`Simulation`]: biped_core::Simulation

mod c_api;
pub mod fmi2;
pub mod fmi3;
pub mod instance;
pub mod logging;
pub mod machine;
pub mod state;
pub mod variables;

// The move into fmi2/ keeps the old paths for one commit.
pub use fmi2::{docs, ffi, model_description};
pub use docs::documentation_html;
pub use model_description::{guid, model_description_xml, MODEL_IDENTIFIER};
