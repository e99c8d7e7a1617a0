//! The fuzz targets, one entry point each.

pub mod fmu_state;
pub mod params;
pub mod policy_json;
pub mod snapshot;
pub mod variables;
