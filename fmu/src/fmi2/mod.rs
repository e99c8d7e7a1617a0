//! The FMI 2.0 Co-Simulation adapter: its model description, documentation page and C functions.

pub mod docs;
pub mod ffi;
pub mod model_description;
