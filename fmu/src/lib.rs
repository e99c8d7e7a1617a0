//! biped-fmu: the FMI 2.0 and FMI 3.0 Co-Simulation FMU `BipedWalker` over biped-core's [`Simulation`].
//!
//! The crate builds a `cdylib` (the FMU binary, exporting every FMI 2.0 and FMI 3.0 function) and an `rlib`
//! (the variable table, model description and documentation generators, used by the
//! `biped-fmu-files` binary and the tests).
//!
//! The two versions are two adapters over one model. What both share sits at the crate root:
//! * [`variables`]: the one table of variables (drives the XML, the docs and get/set).
//! * [`instance`]: one instance in safe Rust; [`state`]: the serialized FMU state;
//!   [`logging`]: the log categories and the host's logger.
//! * [`machine`]: the instance's states and the shape of a call table (allowed states per function).
//! * `c_api`: the shapes of the C functions (the guard, host arrays, typed get/set, FMU-state bodies).
//! * [`xml`], [`html`]: the parts of the model description and the documentation page both write.
//!
//! What only one version has sits in its folder:
//! * [`fmi2`]: FMI 2.0's C functions, call table, model description (and GUID) and documentation.
//! * [`fmi3`]: FMI 3.0's C functions, call table, model description (and instantiation token),
//!   documentation and wording.
//!
//! A test host over the exported functions is the dev-only crate `biped-fmu-host` (fmu/host/),
//! so the shipped library does not contain it.
//!
//! [`Simulation`]: biped_core::Simulation

mod c_api;
pub mod fmi2;
pub mod fmi3;
pub mod html;
pub mod instance;
pub mod logging;
pub mod machine;
pub mod state;
pub mod variables;
pub mod xml;

pub use fmi2::docs::documentation_html;
pub use fmi2::model_description::{guid, model_description_xml};

/// The FMI model identifier (name of the shared library and of the C symbols' FMU).
pub const MODEL_IDENTIFIER: &str = "BipedWalker";
/// Default experiment: start time, s.
pub const DEFAULT_START_TIME: f64 = 0.0;
/// Default experiment: stop time, s.
pub const DEFAULT_STOP_TIME: f64 = 20.0;
/// Default experiment: communication step size, s.
pub const DEFAULT_STEP_SIZE: f64 = 0.001;
