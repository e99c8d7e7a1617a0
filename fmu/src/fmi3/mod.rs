//! The FMI 3.0 Co-Simulation adapter: the same model, variables and FMU states as the FMI 2.0
//! one, exported as the `fmi3*` functions of the same shared library.
//!
//! * [`model_description`]: the FMI 3.0 `modelDescription.xml` from [`crate::variables::VARIABLES`].
//! * [`machine`]: FMI 3.0's table of allowed states per function.
//! * [`ffi`]: the exported C functions; [`names`]: FMI 3.0 wording of the shared messages.
//! * [`docs`]: `documentation/index.html` of the FMI 3.0 FMU.

pub mod docs;
pub mod ffi;
pub mod machine;
pub mod model_description;
pub mod names;
