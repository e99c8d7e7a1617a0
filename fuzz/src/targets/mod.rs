//! The fuzz targets, one entry point each.

pub mod floor;
pub mod fmu_state;
pub mod params;
pub mod policy_json;
pub mod snapshot;
pub mod variables;

/// The FMU the FMU targets drive: biped-fmu's exported FMI 2.0 functions, linked in.
pub(crate) const BIPED: biped_fmu_host::Fmi2Functions =
    biped_fmu_host::fmi2_functions!(biped_fmu::fmi2::ffi, biped_fmu::guid);
