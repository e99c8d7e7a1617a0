//! The subcommands: each parses its flags, runs core analyses and presents the results.

pub mod bench;
pub mod beyond;
pub mod calibrate;
pub mod continue_;
pub mod cycle;
pub mod learning_study;
pub mod reproduce;
pub mod stability_map;
pub mod terrain;
pub mod tolerance;
pub mod trial;
pub mod walk;
