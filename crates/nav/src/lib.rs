//! The homing agent's side of tlo2m: Algorithm 1's node selection run online as the agent walks
//! out ([`MemoryBuilder`]), the memory it leaves — the TLO2M: nodes with their O2Ms, edges with
//! dead-reckoned relative poses — and its `.tlo2m` map file ([`Memory`]), A* on local maps, and
//! the homing agents that bring it back ([`homer_for`]: [`NodeHoming`], [`ReverseReplay`]).
//!
//! This crate never depends on the simulator (`tlo2m-sim`): CI's layering check enforces it, so
//! the agent cannot read ground truth even by mistake.
//!
//! ```
//! use tlo2m_core::LocalGrid;
//! use tlo2m_nav::{CellState, PlannerConfig, plan};
//! let grid = LocalGrid::new(40, 40, 0.05);
//! let cells = vec![CellState::Free; grid.len()];
//! let path = plan(&grid, &cells, (-0.5, 0.0), (0.5, 0.0), &PlannerConfig::default()).unwrap();
//! assert!((path.length_m - 1.0).abs() < 0.06);
//! ```
#![deny(missing_docs)]

pub mod envelope;
mod error;
mod graph;
mod homing;
mod learned;
mod memory;
mod method;
mod planner;

pub use error::{NavError, Result};
pub use graph::{
    Assignment, DeadReckoning, Edge, NodeRule, Selection, SelectionConfig, Selector, select_nodes,
    select_nodes_with,
};
pub use homing::{Homer, HomingConfig, HomingEvent, NodeHoming, ReverseReplay, Sensor, homer_for};
pub use learned::{DEFAULT_PHI_THRESHOLD, LearnedJudge};
pub use memory::{
    MAP_FORMAT_VERSION, Memory, MemoryBuilder, MemoryConfig, ModelsIdentity, Node, PlaceJudge,
    RegistrationConfig,
};
pub use method::Method;
pub use planner::{CellState, Path, PlannerConfig, dijkstra_reference, inflate, plan};
