//! Control and learning: the Q-table with Sarsa(λ), the learning controller that adds a pulse to
//! the PD set-point, and the trial state machine that frames its episodes.

pub mod learning;
pub mod runner;
pub mod sarsa;
pub mod trial;
