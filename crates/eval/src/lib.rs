//! Evaluations of tlo2m. This is the one crate where the simulator's ground truth meets the
//! agent's maps: it draws poses and episodes in the simulator, runs the agent's pipeline on what
//! the agent would observe, and scores the result against the truth.
#![deny(missing_docs)]

pub mod bench;
pub mod chart;
pub mod dataset;
mod error;
pub mod faults;
pub mod homing;
pub mod homing_run;
pub mod learned;
pub mod localization;
pub mod pairs;
pub mod perf;
mod shard;
pub mod significance;
pub mod stats;

pub use error::EvalError;
pub use shard::{Shard, ShardError};
