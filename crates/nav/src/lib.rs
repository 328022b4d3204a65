//! The homing agent's side of tlo2m: Algorithm 1's node selection run online as the agent walks
//! out ([`MemoryBuilder`]), the memory it leaves — the TLO2M: nodes with their O2Ms, edges with
//! dead-reckoned relative poses — and its `.tlo2m` map file ([`Memory`]), A* on local maps, and
//! the homing agents that bring it back ([`homer_for`]: [`NodeHoming`], [`ReverseReplay`]).
//!
//! This crate never depends on the simulator (`tlo2m-sim`): CI's layering check enforces it, so
//! the agent cannot read ground truth even by mistake.
//!
//! ```
//! use tlo2m_core::{FloorPoint, LocalGrid};
//! use tlo2m_nav::{CellState, PlannerConfig, plan};
//! let grid = LocalGrid::new(40, 40, 0.05);
//! let cells = vec![CellState::Free; grid.len()];
//! let (from, to) = (FloorPoint::new(-0.5, 0.0), FloorPoint::new(0.5, 0.0));
//! let path = plan(&grid, &cells, from, to, &PlannerConfig::default()).unwrap();
//! assert!((path.length_m - 1.0).abs() < 0.06);
//! ```
//!
//! On a robot: feed the memory each panorama and the action that followed it on the way out, then
//! ask the agent for an action each step, handing it a [`Sensor`] it asks for a frame only when it
//! localises and re-plans (here a synthetic round room stands in for the camera):
//!
//! ```
//! use tlo2m_core::{Action, Equirect};
//! use tlo2m_nav::{HomingConfig, MemoryBuilder, MemoryConfig, Method, Result, Sensor, View, homer_for};
//! use tlo2m_sequence::{CameraInfo, Observation};
//!
//! let camera = CameraInfo {
//!     equirect: Equirect::default(),
//!     height_m: 0.88,
//!     depth_units_per_m: 1000.0,
//!     min_depth_m: 0.1,
//!     max_depth_m: 10.0,
//! };
//! // A panorama in a round room 2.5 m in radius, a class on a quarter of the wall.
//! let room = || {
//!     let cam = camera.equirect;
//!     let mut obs = Observation::blank(cam.width, cam.height);
//!     for (i, depth) in obs.depth_m.iter_mut().enumerate() {
//!         let d = cam.ray_at_pixel(i % cam.width, i / cam.width);
//!         let (wall, floor) = (2.5 / d.x.hypot(d.z), if d.y < 0.0 { 0.88 / -d.y } else { f32::INFINITY });
//!         *depth = wall.min(floor);
//!         obs.semantic[i] = u8::from(wall < floor && i % cam.width < cam.width / 4);
//!     }
//!     obs
//! };
//!
//! // The way out: each observation, then the action commanded after it and its bumper.
//! let mut builder = MemoryBuilder::new(Method::DistanceOnly, MemoryConfig::default(), camera, None)?;
//! for action in [Action::MoveForward, Action::MoveForward, Action::TurnLeft, Action::MoveForward] {
//!     builder.observe(&room())?;
//!     builder.moved(action, false);
//! }
//! builder.observe(&room())?;
//! let memory = builder.finish()?;
//!
//! /// The robot's camera: grabs a frame only when the agent looks.
//! struct Camera { frame: Observation, grabbed: usize }
//! impl Sensor for Camera {
//!     fn observe(&mut self) -> Result<View<'_>> {
//!         self.grabbed += 1; // trigger the camera, wait for the frame, fill its masks
//!         Ok(View::Panorama(&self.frame))
//!     }
//! }
//! let mut sensor = Camera { frame: room(), grabbed: 0 };
//! let mut homer = homer_for(&memory, &HomingConfig::default())?;
//! let mut steps = 0;
//! loop {
//!     let action = homer.act_with(&mut sensor, false)?; // false: the bumper did not fire
//!     steps += 1;
//!     if action == Action::Stop {
//!         break;
//!     }
//!     // … send `action` to the base …
//! }
//! assert!(sensor.grabbed >= 1 && sensor.grabbed <= steps);
//! # Ok::<(), tlo2m_nav::NavError>(())
//! ```
#![deny(missing_docs)]

pub mod envelope;
mod error;
mod figure;
mod graph;
mod homing;
mod learned;
mod memory;
mod method;
mod planner;
mod recording;
pub mod rule;

pub use error::{MapFormatError, NavError, Result};
pub use graph::{
    Assignment, DeadReckoning, Edge, NodeRule, PoseSigma, Selection, SelectionConfig, Selector, select_nodes,
    select_nodes_with,
};
pub use homing::{
    Clearance, Homer, HomingConfig, HomingEvent, Localization, NoFrame, NodeHoming, ReverseReplay,
    SafetyConfig, Sensor, StopReason, View, homer_for, homer_owning,
};
pub use learned::{DEFAULT_PHI_THRESHOLD, LearnedJudge};
pub use memory::{
    MAP_FORMAT_VERSION, Memory, MemoryBuilder, MemoryConfig, ModelsIdentity, Node, PlaceJudge,
    RegistrationConfig,
};
pub use method::Method;
pub use planner::{CellState, Path, PlannerConfig, dijkstra_reference, inflate, plan};
pub use recording::{DepthCheck, Segment, TumMapped, TumMapping, map_sequence, map_tum};
