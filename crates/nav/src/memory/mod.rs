//! The agent's memory of its outbound walk — the TLO2M: nodes holding O2Ms, edges holding
//! dead-reckoned relative poses — built online by Algorithm 1 ([`MemoryBuilder`]), and its map
//! file (`.tlo2m`).
//!
//! A node's map lives in the body frame of the observation that opened it (its centre is the
//! map's origin). Every observation assigned to the node is integrated into it at the pose dead
//! reckoning gives relative to the node (paper: "Integrate(o_c, o(t_k)) represents the addition of
//! two O2M … with reference to the relative expected location of t_k on o_c").
//!
//! Besides the simulator's panoramas and commanded actions ([`MemoryBuilder::observe`],
//! [`MemoryBuilder::moved`]), the builder takes frames of other cameras and odometry increments
//! (a recorded RGB-D walk): [`MemoryBuilder::observe_pinhole`] (a pinhole RGB-D frame),
//! [`MemoryBuilder::observe_map`] (any prebuilt local O2M of a frame, fused with
//! [`O2m::integrate_map`]) and [`MemoryBuilder::moved_by`]. For such frames:
//! - *Node rule.* φ and ψ were trained on 64 × 256 panoramas, so they are asked only of panoramas;
//!   a walk whose first frame is not one falls back to the distance rule, recorded in the memory's
//!   config (as when no judge is given). A learned rule already in use refuses such a frame.
//! - *Odometry is required.* Dead reckoning comes from the increments given to `moved_by` (their
//!   deviations from the caller, or [`MemoryBuilder::odometry_sigma`]). Without odometry the pose
//!   stays where it is, and the registration alone would have to carry it: not supported.
//! - *Registration* runs as for panoramas when enabled, but narrow views are not registered
//!   reliably: each frame's known wedge matches the node map's own wedge best at no motion
//!   (`tests/frames.rs`: with exact odometry a 4 m walk ends up near its start). Callers should
//!   disable it for pinhole frames (the CLI does unless asked).
//! - *Actions.* Such a walk commands none: [`Memory::actions`] and [`Memory::bumped`] stay empty,
//!   [`Memory::odometry_moves`] counts the increments, and [`Memory::outbound_actions`] (the
//!   sparsity's denominator) counts both; an edge's `actions` counts the frames between its nodes.

mod builder;
mod stored;

pub use builder::MemoryBuilder;
pub(crate) use builder::{integrate_rig, rig_map, rig_views};

use crate::envelope;
use crate::error::{MapFormatError, NavError, Result};
use crate::graph::{Assignment, Edge, SelectionConfig};
use crate::method::Method;
use serde::{Deserialize, Serialize};
use std::path::Path;
use stored::StoredMemory;
use tlo2m_core::{Action, Se2};
use tlo2m_mapping::{O2m, O2mConfig, QuantizedO2m};
use tlo2m_sequence::{CameraInfo, Observation, PinholeCameraInfo, PinholeRig};

/// Format version of `.tlo2m` files written by this build.
pub const MAP_FORMAT_VERSION: u32 = 1;

/// The learned networks a memory was built with, by identity (name and content hash), so a map
/// file says which φ and ψ chose its nodes.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct ModelsIdentity {
    /// φ (localizability), e.g. `phi.safetensors sha256:…`; `None` when not used.
    pub phi: Option<String>,
    /// ψ (similarity); `None` when not used.
    pub psi: Option<String>,
}

/// φ and ψ as Algorithm 1 asks them. Implemented by the learned networks; tests script it.
pub trait PlaceJudge: Send {
    /// `φ(I) = 1`: the place is structurally unique.
    fn localizable(&mut self, obs: &Observation) -> Result<bool>;
    /// ψ's embedding of an observation.
    fn embed(&mut self, obs: &Observation) -> Result<Vec<f32>>;
    /// `S(i, j) ∈ [0, 1]` of two embeddings.
    fn similarity(&self, a: &[f32], b: &[f32]) -> f32;
    /// Which networks these are.
    fn identity(&self) -> ModelsIdentity;
}

/// A judge lent to a builder ([`MemoryBuilder::new`]).
impl<J: PlaceJudge + ?Sized> PlaceJudge for &mut J {
    fn localizable(&mut self, obs: &Observation) -> Result<bool> {
        (**self).localizable(obs)
    }
    fn embed(&mut self, obs: &Observation) -> Result<Vec<f32>> {
        (**self).embed(obs)
    }
    fn similarity(&self, a: &[f32], b: &[f32]) -> f32 {
        (**self).similarity(a, b)
    }
    fn identity(&self) -> ModelsIdentity {
        (**self).identity()
    }
}

/// Settings of a memory: node selection, the maps, and the registration of observations.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MemoryConfig {
    /// Node selection (the method adjusts `th_dist` and the rule, see [`Method::selection`]).
    pub selection: SelectionConfig,
    /// The node maps.
    pub o2m: O2mConfig,
    /// Registration of each observation against the node being grown.
    pub registration: RegistrationConfig,
}

/// Registration of observations on the way out (not in the paper, which integrates each
/// observation at its dead-reckoned pose): each observation's O2M is matched against the map of
/// the node being grown before it is used, and a confident match that agrees with dead reckoning
/// within its uncertainty replaces the dead-reckoned pose. Why: dead reckoning's heading drifts
/// by several degrees per action (`rpf` of docs/protocol.md: 3° per forward step), so the ten or so
/// observations fused into a node land up to 10–20° apart (a double image that lowers every later
/// match against it), and an edge of 15 actions is often 10–30° off — a metre of error at the
/// next node's centre for a homing agent that stands at the node it just reached. Registering
/// against the node's own map keeps both to the matcher's accuracy (about 2°; the localization
/// evaluation's heading p90 is 2.3°). Registering an edge's two node maps against each other
/// afterwards does not work: the earlier node's map already holds, at their dead-reckoned poses,
/// the observations taken next to the later node, so the match reproduces dead reckoning.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RegistrationConfig {
    /// Register observations (`false`: dead reckoning only, as in the paper).
    pub enabled: bool,
    /// A match is accepted from this confidence when within `near_gate_m` of dead reckoning …
    pub near_confidence: f32,
    /// … see `near_confidence`, metres.
    pub near_gate_m: f64,
    /// … and from this confidence within `gate_m + gate_sigmas · σ` (σ: the position's
    /// standard deviation since the last fix or node).
    pub min_confidence: f32,
    /// See `min_confidence`.
    pub gate_m: f64,
    /// See `min_confidence`; the same number of σ bounds the heading.
    pub gate_sigmas: f64,
    /// Either way, within `yaw_gate_rad + gate_sigmas · σ_yaw` of the dead-reckoned heading.
    pub yaw_gate_rad: f64,
    /// Standard deviation of the position after a fix, metres.
    pub sigma_fix_m: f64,
    /// Standard deviation of the heading after a fix, radians.
    pub yaw_sigma_fix_rad: f64,
    /// Added to the previous observation's standard deviation of position by a fix against its
    /// map (one step apart), metres.
    pub step_sigma_m: f64,
    /// Added in quadrature to the previous observation's heading deviation by such a fix, radians.
    pub step_yaw_sigma_rad: f64,
}

impl Default for RegistrationConfig {
    /// The confidence tiers are the homing agent's ([`crate::HomingConfig`]), which were chosen
    /// on training houses from 4 300 matches scored against the truth.
    fn default() -> Self {
        Self {
            enabled: true,
            near_confidence: 0.03,
            near_gate_m: 0.25,
            min_confidence: 0.1,
            gate_m: 0.3,
            gate_sigmas: 2.0,
            yaw_gate_rad: 5f64.to_radians(),
            sigma_fix_m: 0.05,
            yaw_sigma_fix_rad: 2f64.to_radians(),
            step_sigma_m: 0.02,
            step_yaw_sigma_rad: 1f64.to_radians(),
        }
    }
}

impl RegistrationConfig {
    /// The registration of a walk of partial views (a pinhole camera or a rig): the default's
    /// gates with stricter confidence tiers (0.25 near dead reckoning, 0.5 within the wider
    /// gate), since a partial view matches a node's map wrongly more often than a panorama. Chosen
    /// on the training houses (`tlo2m bench --scenes train --episodes 3 --seed 11|12 --methods
    /// tlo2m --camera pinhole|rig`, 120 episodes each): front and back homed 0.950 with these
    /// tiers, 0.875 with 0.1 / 0.25, 0.917 with 0.4 / 0.7 and 0.925 without registration; one
    /// forward camera 0.400 with these and without registration alike. The default tiers (0.03 /
    /// 0.1) moved the forward camera's nodes 0.60 m from the truth at the median, 0.34 m without
    /// registration (walks of seed 11).
    pub fn for_partial_views() -> Self {
        Self { near_confidence: 0.25, min_confidence: 0.5, ..Self::default() }
    }
}

/// One node: a representative place and its local map.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Node {
    /// Dead-reckoned pose of its centre, in the frame of the walk's first pose.
    pub pose: Se2,
    /// Index of the observation that opened it.
    pub frame: usize,
    /// Observations fused into its map (the opening one included).
    pub observations: usize,
    /// Its O2M (body frame of `pose`), quantised.
    pub map: QuantizedO2m,
}

/// What the agent remembers of its walk.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Memory {
    /// The method that built it.
    pub method: Method,
    /// The settings, with the node rule actually used (`distance_only` when a learned rule was
    /// asked for without the networks).
    pub config: MemoryConfig,
    /// The panoramic camera its observations came from (for a walk of pinhole frames a
    /// placeholder of 0 × 0 pixels: such a memory is drawn and inspected, not homed on panoramas).
    pub camera: CameraInfo,
    /// The pinhole camera, for a walk of pinhole frames ([`MemoryBuilder::for_pinhole`],
    /// [`MemoryBuilder::for_rig`]).
    pub pinhole: Option<PinholeCameraInfo>,
    /// The yaws of a rig's cameras (each of its frames held one image of `pinhole` per yaw,
    /// [`MemoryBuilder::for_rig`]); empty for a single camera looking ahead (a TUM recording's).
    #[serde(default)]
    pub pinhole_yaws_rad: Vec<f32>,
    /// Nodes in walk order (node 0 is the start).
    pub nodes: Vec<Node>,
    /// Edges between consecutive nodes.
    pub edges: Vec<Edge>,
    /// What happened to each observation.
    pub assignments: Vec<Assignment>,
    /// Commanded outbound actions (the last one `Stop` when the walk ended with it).
    pub actions: Vec<Action>,
    /// Whether each commanded action was blocked (the bumper).
    pub bumped: Vec<bool>,
    /// Odometry increments the walk moved by instead of actions ([`MemoryBuilder::moved_by`]).
    pub odometry_moves: usize,
    /// Dead-reckoned pose at the end of the walk (frame of the first pose).
    pub end_pose: Se2,
    /// The networks that chose the nodes.
    pub models: ModelsIdentity,
    /// Observations whose dead-reckoned pose was corrected by registration.
    pub registered: usize,
}

impl Memory {
    /// Outbound actions, `Stop` excluded, plus the odometry increments of a walk without actions
    /// (the denominator of the paper's sparsity).
    pub fn outbound_actions(&self) -> usize {
        self.actions.iter().filter(|a| **a != Action::Stop).count() + self.odometry_moves
    }

    /// One line about the memory: `tlo2m (localizability_or_similarity rule), 9 nodes for 61
    /// UNIT (sparsity 0.148), 40 of 62 frames registered`, with `unit` naming what the sparsity
    /// divides by (`actions`, `odometry steps`).
    pub fn summary(&self, unit: &str) -> String {
        format!(
            "{} ({} rule), {} nodes for {} {unit} (sparsity {:.3}), {} of {} frames registered",
            self.method,
            self.config.selection.rule,
            self.nodes.len(),
            self.outbound_actions(),
            self.nodes.len() as f64 / self.outbound_actions().max(1) as f64,
            self.registered,
            self.assignments.len(),
        )
    }

    /// The node maps fused into one O2M of the whole path (the paper's Fig. 1, left), on a grid
    /// of the nodes' cell size covering every node map (at most `max_cells` a side; farther
    /// parts are cut). The map's frame is centred on the nodes' bounding box, axes as the walk's
    /// first pose; returns the map and its frame's pose in the walk frame. `None` without nodes.
    pub fn path_map(&self, max_cells: usize) -> Result<Option<(O2m, Se2)>> {
        let Some(first) = self.nodes.first() else { return Ok(None) };
        let cfg = *first.map.config();
        let g = cfg.grid;
        let half = 0.5 * (g.width.max(g.height) as f64) * g.cell_m();
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for n in &self.nodes {
            for (k, v) in [n.pose.x, n.pose.z].into_iter().enumerate() {
                lo[k] = lo[k].min(v - half);
                hi[k] = hi[k].max(v + half);
            }
        }
        let centre = Se2::new(0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.0);
        let cells =
            |k: usize| (((hi[k] - lo[k]) / g.cell_m()).ceil() as usize + 2).clamp(1, max_cells.max(1));
        let grid = tlo2m_core::LocalGrid::new(cells(0), cells(1), g.cell_m());
        let mut map = O2m::new(O2mConfig { grid, ..cfg }).map_err(NavError::mapping)?;
        for n in &self.nodes {
            let node_map = n.map.to_o2m().map_err(NavError::mapping)?;
            map.integrate_map(&node_map, centre.inverse().compose(&n.pose)).map_err(NavError::mapping)?;
        }
        Ok(Some((map, centre)))
    }

    /// The pinhole rig its frames came from (a single camera looking ahead when no yaws were
    /// recorded); `None` for a walk of panoramas.
    pub fn rig(&self) -> Option<PinholeRig> {
        Some(PinholeRig::recorded(self.pinhole?, &self.pinhole_yaws_rad))
    }

    /// The map file's bytes (see [`Memory::write_file`]).
    pub fn to_bytes(&self) -> Result<Vec<u8>, MapFormatError> {
        envelope::encode(MAP_FORMAT_VERSION, &StoredMemory::from_memory(self))
    }

    /// Reads a memory from map-file bytes.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, MapFormatError> {
        let (_, stored): (u32, StoredMemory) = envelope::decode(bytes, MAP_FORMAT_VERSION)?;
        stored.into_memory()
    }

    /// Writes the memory as a `.tlo2m` map file, atomically.
    pub fn write_file(&self, path: &Path) -> Result<()> {
        envelope::write_file(path, MAP_FORMAT_VERSION, &StoredMemory::from_memory(self))
    }

    /// Reads a `.tlo2m` map file; a damaged, truncated or future-version file is refused with
    /// an error naming it.
    pub fn read_file(path: &Path) -> Result<Self> {
        let (_, stored): (u32, StoredMemory) = envelope::read_file(path, MAP_FORMAT_VERSION)?;
        stored.into_memory().map_err(|source| NavError::MapFile { path: path.to_path_buf(), source })
    }
}
