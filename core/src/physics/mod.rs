//! The plant: parameters, equations of motion, the heel-strike impact map, the floor, the
//! integrator and the hybrid walker that joins them.

pub mod dynamics;
pub mod impact;
pub mod integrator;
pub mod params;
pub mod terrain;
pub mod walker;
