//! The FMI 2.0 Co-Simulation adapter: the parts only FMI 2.0 has, over the modules both versions
//! share (the instance, variables, FMU states, logging and C-function shapes at the crate root).
//!
//! * [`model_description`]: the FMI 2.0 `modelDescription.xml` and its GUID.
//! * [`machine`]: FMI 2.0's table of allowed states per function.
//! * [`ffi`]: the exported `fmi2*` C functions.
//! * [`docs`]: `documentation/index.html` of the FMI 2.0 FMU.

pub mod docs;
pub mod ffi;
pub mod machine;
pub mod model_description;
