//! Control and learning: the Q-table with Sarsa(λ), its linear function-approximation twin over
//! a tile coder, the one agent interface over both, the measured state features, the learning controller that adds a pulse to the PD set-point, and the trial
//! state machine that frames its episodes.

pub mod agent;
pub mod features;
pub mod learning;
pub mod linear_sarsa;
pub mod runner;
pub mod sarsa;
pub mod tile_coding;
pub mod trial;
