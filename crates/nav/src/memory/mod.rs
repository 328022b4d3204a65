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

use crate::envelope;
use crate::error::{NavError, Result};
use crate::graph::{Assignment, Edge, NodeRule, SelectionConfig, Selector};
use crate::method::Method;
use serde::{Deserialize, Serialize};
use std::path::Path;
use tlo2m_core::Equirect;
use tlo2m_core::{Action, Se2};
use tlo2m_mapping::{MatchingFeatures, O2m, O2mBuilder, O2mConfig, PanoramaView, PinholeView, QuantizedO2m};
use tlo2m_matching::{MatchConfig, Matcher};
use tlo2m_sequence::{CameraInfo, Observation, PinholeCameraInfo, PinholeObservation};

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
pub trait PlaceJudge {
    /// `φ(I) = 1`: the place is structurally unique.
    fn localizable(&mut self, obs: &Observation) -> Result<bool>;
    /// ψ's embedding of an observation.
    fn embed(&mut self, obs: &Observation) -> Result<Vec<f32>>;
    /// `S(i, j) ∈ [0, 1]` of two embeddings.
    fn similarity(&self, a: &[f32], b: &[f32]) -> f32;
    /// Which networks these are.
    fn identity(&self) -> ModelsIdentity;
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
    /// The pinhole camera, for a walk of pinhole frames ([`MemoryBuilder::for_pinhole`]).
    pub pinhole: Option<PinholeCameraInfo>,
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

    /// The map file's bytes (see [`Memory::write_file`]).
    pub fn to_bytes(&self) -> Result<Vec<u8>, String> {
        envelope::encode(MAP_FORMAT_VERSION, &StoredMemory::from_memory(self))
    }

    /// Reads a memory from map-file bytes; `what` names the source in errors.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, String> {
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
        stored.into_memory().map_err(|message| NavError::MapFile { path: path.to_path_buf(), message })
    }
}

/// A node map as stored: its config and its u8 codes, deflated (most class channels are unknown
/// or constant, so they shrink to almost nothing).
#[derive(Serialize, Deserialize)]
struct StoredMap {
    config: O2mConfig,
    cells: usize,
    #[serde(with = "serde_bytes")]
    deflated: Vec<u8>,
}

#[derive(Serialize, Deserialize)]
struct StoredNode {
    pose: Se2,
    frame: usize,
    observations: usize,
    map: StoredMap,
}

#[derive(Serialize, Deserialize)]
struct StoredMemory {
    method: Method,
    config: MemoryConfig,
    camera: CameraInfo,
    // Left out when absent, so that panorama walks' files are as before these fields.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pinhole: Option<PinholeCameraInfo>,
    nodes: Vec<StoredNode>,
    edges: Vec<Edge>,
    assignments: Vec<Assignment>,
    actions: Vec<Action>,
    bumped: Vec<bool>,
    #[serde(default, skip_serializing_if = "is_zero")]
    odometry_moves: usize,
    end_pose: Se2,
    models: ModelsIdentity,
    #[serde(default)]
    registered: usize,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// Deflate level of stored node maps (6: zlib's default; 9 saves under 5 % more here).
const DEFLATE_LEVEL: u8 = 6;

impl StoredMemory {
    fn from_memory(m: &Memory) -> Self {
        let nodes = m
            .nodes
            .iter()
            .map(|n| StoredNode {
                pose: n.pose,
                frame: n.frame,
                observations: n.observations,
                map: StoredMap {
                    config: *n.map.config(),
                    cells: n.map.codes().len(),
                    deflated: miniz_oxide::deflate::compress_to_vec(n.map.codes(), DEFLATE_LEVEL),
                },
            })
            .collect();
        Self {
            method: m.method,
            config: m.config,
            camera: m.camera,
            pinhole: m.pinhole,
            nodes,
            edges: m.edges.clone(),
            assignments: m.assignments.clone(),
            actions: m.actions.clone(),
            bumped: m.bumped.clone(),
            odometry_moves: m.odometry_moves,
            end_pose: m.end_pose,
            models: m.models.clone(),
            registered: m.registered,
        }
    }

    fn into_memory(self) -> Result<Memory, String> {
        let mut nodes = Vec::with_capacity(self.nodes.len());
        for (i, n) in self.nodes.into_iter().enumerate() {
            let codes = miniz_oxide::inflate::decompress_to_vec_with_limit(&n.map.deflated, n.map.cells)
                .map_err(|e| format!("node {i}: its map does not inflate ({e:?})"))?;
            let map = QuantizedO2m::from_codes(n.map.config, codes).map_err(|e| format!("node {i}: {e}"))?;
            nodes.push(Node { pose: n.pose, frame: n.frame, observations: n.observations, map });
        }
        let n = nodes.len();
        if let Some(e) = self.edges.iter().find(|e| e.from >= n || e.to >= n) {
            return Err(format!("edge {}→{} names a node beyond the {n} stored", e.from, e.to));
        }
        if self.actions.len() != self.bumped.len() {
            return Err(format!("{} actions but {} bumper flags", self.actions.len(), self.bumped.len()));
        }
        Ok(Memory {
            method: self.method,
            config: self.config,
            camera: self.camera,
            pinhole: self.pinhole,
            nodes,
            edges: self.edges,
            assignments: self.assignments,
            actions: self.actions,
            bumped: self.bumped,
            odometry_moves: self.odometry_moves,
            end_pose: self.end_pose,
            models: self.models,
            registered: self.registered,
        })
    }
}

/// Matches `query` (a map's matching features) against `reference` (another's) and returns the
/// pose found when the registration accepts it: confident, and within the gates around `prior`
/// (the dead-reckoned pose in the reference's frame) of `sigma` (the prior's standard deviations
/// of position, metres, and heading, radians).
fn try_register(
    matcher: &mut Matcher,
    reference: &MatchingFeatures,
    query: &[&[f32]],
    prior: Se2,
    (sigma, yaw_sigma): (f64, f64),
    cfg: &RegistrationConfig,
) -> Result<Option<Se2>> {
    let rs = reference.channel_slices();
    let m = matcher.match_maps(&rs, query, &reference.weights).map_err(NavError::mapping)?;
    let found = m.reference_from_query;
    let innovation = found.distance_to(&prior);
    let yaw_ok =
        tlo2m_core::wrap_angle(found.yaw - prior.yaw).abs() <= cfg.yaw_gate_rad + cfg.gate_sigmas * yaw_sigma;
    let accepted = m.score > 0.0
        && yaw_ok
        && ((m.confidence >= cfg.near_confidence && innovation <= cfg.near_gate_m)
            || (m.confidence >= cfg.min_confidence && innovation <= cfg.gate_m + cfg.gate_sigmas * sigma));
    Ok(accepted.then_some(found))
}

/// The previous observation, for registering the next one when the node map does not reach.
struct PreviousObservation {
    /// Its (registered) pose, walk frame.
    pose: Se2,
    /// Its uncertainty relative to the node then grown (metres, radians).
    uncertainty: (f64, f64),
    /// Its map's matching features (computed once, when it was the query).
    features: MatchingFeatures,
}

/// One frame as the builder maps it.
enum Frame<'a> {
    /// A panorama: mapped with the panorama path, judged by φ/ψ.
    Panorama { view: PanoramaView<'a>, obs: &'a Observation },
    /// A pinhole RGB-D frame: mapped with the pinhole path.
    Pinhole(PinholeView<'a>),
    /// A prebuilt local O2M of a frame: fused with [`O2m::integrate_map`].
    Map(O2m),
}

impl Frame<'_> {
    /// The frame's own map (its body frame).
    fn own_map(&self, builder: &mut O2mBuilder, config: O2mConfig) -> Result<O2m> {
        match self {
            Frame::Panorama { view, .. } => builder.from_panorama(config, view).map_err(NavError::mapping),
            Frame::Pinhole(view) => builder.from_pinhole(config, view).map_err(NavError::mapping),
            Frame::Map(m) => Ok(m.clone()),
        }
    }

    /// Integrates the frame into `map` at `map_from_body`.
    fn integrate_into(&self, builder: &mut O2mBuilder, map: &mut O2m, map_from_body: Se2) -> Result<()> {
        match self {
            Frame::Panorama { view, .. } => builder.integrate_panorama(map, view, map_from_body),
            Frame::Pinhole(view) => builder.integrate_pinhole(map, view, map_from_body),
            Frame::Map(m) => map.integrate_map(m, map_from_body),
        }
        .map_err(NavError::mapping)
    }

    /// What φ and ψ may be asked of (panoramas only).
    fn judge_input(&self) -> Option<&Observation> {
        match self {
            Frame::Panorama { obs, .. } => Some(obs),
            _ => None,
        }
    }
}

/// Algorithm 1 online: feed it each observation ([`MemoryBuilder::observe`]) and the action
/// commanded after it ([`MemoryBuilder::moved`]); [`MemoryBuilder::finish`] gives the memory.
/// Frames of other cameras and odometry increments: see the module docs.
pub struct MemoryBuilder<'j> {
    method: Method,
    config: MemoryConfig,
    camera: CameraInfo,
    pinhole: Option<PinholeCameraInfo>,
    selector: Selector,
    judge: Option<&'j mut dyn PlaceJudge>,
    builder: O2mBuilder,
    /// The node being grown (`o_c`) and the nodes closed before it.
    nodes: Vec<(Node, O2m)>,
    /// The last observation's map while it is dropped (it becomes a node if the walk ends there).
    last_dropped: Option<O2m>,
    last_node_embedding: Option<Vec<f32>>,
    actions: Vec<Action>,
    bumped: Vec<bool>,
    odometry_moves: usize,
    /// The deviations of the last odometry increment (`None` after an action): the step the
    /// registration against the previous observation allows.
    last_step_sigma: Option<(f64, f64)>,
    /// The registration's matcher (made on first use).
    matcher: Option<Matcher>,
    previous: Option<PreviousObservation>,
    registered: usize,
}

impl<'j> MemoryBuilder<'j> {
    /// A builder for `method`. A learned rule without `judge` falls back to the distance rule
    /// (recorded in the memory's config).
    pub fn new(
        method: Method,
        config: MemoryConfig,
        camera: CameraInfo,
        judge: Option<&'j mut dyn PlaceJudge>,
    ) -> Result<Self> {
        config.o2m.validate().map_err(|e| NavError::Config(e.to_string()))?;
        let mut selection = method.selection(&config.selection);
        if judge.is_none() && selection.rule != NodeRule::DistanceOnly {
            selection.rule = NodeRule::DistanceOnly;
        }
        let config = MemoryConfig { selection, ..config };
        Ok(Self {
            method,
            config,
            camera,
            pinhole: None,
            selector: Selector::new(selection),
            judge,
            builder: O2mBuilder::new(),
            nodes: Vec::new(),
            last_dropped: None,
            last_node_embedding: None,
            actions: Vec::new(),
            bumped: Vec::new(),
            odometry_moves: 0,
            last_step_sigma: None,
            matcher: None,
            previous: None,
            registered: 0,
        })
    }

    /// A builder for a walk of pinhole RGB-D frames taken with `camera`
    /// ([`MemoryBuilder::observe_pinhole`], [`MemoryBuilder::moved_by`]): no judge, so the
    /// distance rule (recorded in the memory's config); the memory's panoramic camera is a
    /// placeholder and its [`Memory::pinhole`] is `camera`.
    pub fn for_pinhole(method: Method, config: MemoryConfig, camera: PinholeCameraInfo) -> Result<Self> {
        let placeholder = CameraInfo {
            equirect: Equirect { width: 0, height: 0, elev_top_rad: 0.0, elev_bottom_rad: 0.0 },
            height_m: camera.height_m,
            depth_units_per_m: camera.depth_units_per_m,
            min_depth_m: 0.0,
            max_depth_m: 0.0,
        };
        let mut b = Self::new(method, config, placeholder, None)?;
        b.pinhole = Some(camera);
        Ok(b)
    }

    /// Registers `query` (the current observation's O2M) against the node being grown, else
    /// against the previous observation's map, and, when a match is accepted (see
    /// [`RegistrationConfig`]), corrects dead reckoning. Returns the query's matching features.
    fn register(&mut self, query: &O2m) -> Result<MatchingFeatures> {
        let cfg = self.config.registration;
        let features = self.method.features();
        // The query's features once, for both references and for the next observation.
        let q = query.matching_channels(features);
        let Some((node, map)) = self.nodes.last() else { return Ok(q) };
        let grid = *map.grid();
        let matcher = match &mut self.matcher {
            Some(m) => m,
            None => {
                let reach = 0.5 * (grid.width.min(grid.height) as f64) * grid.cell_m();
                let config = MatchConfig { max_translation_m: Some(reach), ..MatchConfig::default() };
                self.matcher.insert(Matcher::new(grid, config).map_err(NavError::mapping)?)
            }
        };
        let qs = q.channel_slices();
        let pose = self.selector.pose();
        let (sigma, yaw_sigma) = self.selector.uncertainty();
        let in_node = node.pose.inverse().compose(&pose);
        let node_features = map.matching_channels(features);
        if let Some(found) = try_register(matcher, &node_features, &qs, in_node, (sigma, yaw_sigma), &cfg)? {
            self.selector.correct(node.pose.compose(&found), cfg.sigma_fix_m, cfg.yaw_sigma_fix_rad);
            self.registered += 1;
            return Ok(q);
        }
        // Out of the node map's reach (another room, or behind the agent's own earlier view):
        // one step from the previous observation, whose map sees nearly the same.
        let Some(prev) = &self.previous else { return Ok(q) };
        let step = self.last_step_sigma.unwrap_or((
            self.config.selection.edge_sigma_per_m * tlo2m_core::FORWARD_STEP_M,
            self.config.selection.yaw_sigma_per_action_rad,
        ));
        let in_prev = prev.pose.inverse().compose(&pose);
        if let Some(found) = try_register(matcher, &prev.features, &qs, in_prev, step, &cfg)? {
            let (s0, y0) = prev.uncertainty;
            let yaw = (y0 * y0 + cfg.step_yaw_sigma_rad.powi(2)).sqrt();
            self.selector.correct(prev.pose.compose(&found), s0 + cfg.step_sigma_m, yaw);
            self.registered += 1;
        }
        Ok(q)
    }

    /// The believed pose now (frame of the first observation).
    pub fn pose(&self) -> Se2 {
        self.selector.pose()
    }

    /// Nodes so far.
    pub fn nodes(&self) -> usize {
        self.nodes.len()
    }

    /// Takes the observation made at the current pose and decides its fate.
    pub fn observe(&mut self, obs: &Observation) -> Result<Assignment> {
        if !self.method.uses_maps() {
            // `reverse_replay` remembers actions only.
            return Ok(Assignment::Dropped);
        }
        let view = PanoramaView::from_observation(obs, &self.camera).map_err(NavError::mapping)?;
        self.observe_any(Frame::Panorama { view, obs })
    }

    /// Takes a pinhole RGB-D frame made at the current pose (camera: the builder's, see
    /// [`MemoryBuilder::for_pinhole`]) and decides its fate; it is mapped and fused with the
    /// pinhole path. φ and ψ are not asked (see the module docs).
    pub fn observe_pinhole(&mut self, obs: &PinholeObservation) -> Result<Assignment> {
        let Some(camera) = self.pinhole else {
            return Err(NavError::Config(
                "a pinhole frame given to a memory without a pinhole camera (use MemoryBuilder::for_pinhole)"
                    .into(),
            ));
        };
        if !self.method.uses_maps() {
            return Ok(Assignment::Dropped);
        }
        self.without_judge()?;
        let view = PinholeView::from_observation(obs, &camera).map_err(NavError::mapping)?;
        self.observe_any(Frame::Pinhole(view))
    }

    /// Takes a prebuilt local O2M of a frame made at the current pose (its body frame; the
    /// memory's map settings) and decides its fate; a fused frame is integrated with
    /// [`O2m::integrate_map`]. φ and ψ are not asked (see the module docs).
    pub fn observe_map(&mut self, frame_map: O2m) -> Result<Assignment> {
        if *frame_map.config() != self.config.o2m {
            return Err(NavError::Config(
                "the frame's map has other settings (grid, classes, sensor model) than the memory's".into(),
            ));
        }
        if !self.method.uses_maps() {
            return Ok(Assignment::Dropped);
        }
        self.without_judge()?;
        self.observe_any(Frame::Map(frame_map))
    }

    /// Before a frame φ and ψ cannot judge: falls back to the distance rule if the walk has not
    /// started, else refuses.
    fn without_judge(&mut self) -> Result<()> {
        if self.selector.config().rule == NodeRule::DistanceOnly {
            return Ok(());
        }
        if !self.selector.use_distance_rule() {
            return Err(NavError::Config(
                "φ and ψ judge panoramas only: a walk whose node rule is learned takes no other frames"
                    .into(),
            ));
        }
        self.config.selection.rule = NodeRule::DistanceOnly;
        self.judge = None;
        Ok(())
    }

    fn observe_any(&mut self, frame: Frame<'_>) -> Result<Assignment> {
        // This observation's own map: registered first (when on), then a node's or dropped.
        let mut own = None;
        let mut own_features = None;
        if self.config.registration.enabled {
            let map = frame.own_map(&mut self.builder, self.config.o2m)?;
            own_features = Some(self.register(&map)?);
            own = Some(map);
        }
        let rule = self.selector.config().rule;
        let th_sim = self.selector.config().th_sim;
        // φ and ψ are asked only beyond th_dist (inside the selector's closure); their errors
        // are carried out of it.
        let mut judge_error = None;
        let mut embedding = None;
        let judge = &mut self.judge;
        let last_emb = &self.last_node_embedding;
        let judge_input = frame.judge_input();
        let assignment = self.selector.observe(|| {
            let (Some(j), Some(obs)) = (judge.as_deref_mut(), judge_input) else { return true };
            let mut open = false;
            if rule.uses_phi() {
                match j.localizable(obs) {
                    Ok(v) => open |= v,
                    Err(e) => judge_error = Some(e),
                }
            }
            if !open && rule.uses_psi() {
                match j.embed(obs) {
                    Ok(e) => {
                        if let Some(last) = last_emb {
                            open |= j.similarity(&e, last) < th_sim;
                        }
                        embedding = Some(e);
                    }
                    Err(e) => judge_error = Some(e),
                }
            }
            open
        });
        if let Some(e) = judge_error {
            return Err(e);
        }
        let pose = self.selector.pose();
        self.last_dropped = None;
        if let Some(features) = own_features {
            self.previous = Some(PreviousObservation { pose, uncertainty: (0.0, 0.0), features });
        }
        match assignment {
            Assignment::Opens(id) => {
                let map = match own {
                    Some(m) => m,
                    None => frame.own_map(&mut self.builder, self.config.o2m)?,
                };
                self.open_node(id, pose, map, judge_input, embedding)?;
            }
            Assignment::FusedInto(id) => {
                let (node, map) = &mut self.nodes[id];
                let node_from_body = node.pose.inverse().compose(&pose);
                frame.integrate_into(&mut self.builder, map, node_from_body)?;
                node.observations += 1;
            }
            Assignment::Dropped => {
                self.last_dropped = Some(match own {
                    Some(m) => m,
                    None => frame.own_map(&mut self.builder, self.config.o2m)?,
                });
            }
        }
        let uncertainty = self.selector.uncertainty();
        if let Some(p) = self.previous.as_mut().filter(|_| self.config.registration.enabled) {
            p.uncertainty = uncertainty;
        }
        Ok(assignment)
    }

    fn open_node(
        &mut self,
        id: usize,
        pose: Se2,
        map: O2m,
        obs: Option<&Observation>,
        embedding: Option<Vec<f32>>,
    ) -> Result<()> {
        debug_assert_eq!(id, self.nodes.len());
        let frame = self.selector.selection().assignments.len().saturating_sub(1);
        if self.config.selection.rule.uses_psi() {
            self.last_node_embedding = match (embedding, self.judge.as_deref_mut(), obs) {
                (Some(e), _, _) => Some(e),
                (None, Some(j), Some(obs)) => Some(j.embed(obs)?),
                _ => None,
            };
        }
        let node = Node { pose, frame, observations: 1, map: QuantizedO2m::from_o2m(&map) };
        self.nodes.push((node, map));
        Ok(())
    }

    /// The action commanded after the last observation, and whether the bumper fired on it.
    pub fn moved(&mut self, action: Action, bumped: bool) {
        self.selector.moved(action, bumped);
        self.actions.push(action);
        self.bumped.push(bumped);
        self.last_step_sigma = None;
    }

    /// Moves by an odometry increment instead of an action: `delta` is the pose of the next
    /// frame in the frame of the last one (e.g. `odo[k].inverse().compose(&odo[k + 1])`),
    /// `sigma` its standard deviations (position, metres; heading, radians), e.g.
    /// [`MemoryBuilder::odometry_sigma`]. A non-finite or negative value is refused.
    pub fn moved_by(&mut self, delta: Se2, sigma: (f64, f64)) -> Result<()> {
        let (s, y) = sigma;
        if !(delta.is_finite() && s.is_finite() && y.is_finite() && s >= 0.0 && y >= 0.0) {
            return Err(NavError::Config(format!(
                "odometry increment {delta:?} ± ({s}, {y}): expected finite values and deviations ≥ 0"
            )));
        }
        self.selector.moved_by(delta, s, y);
        self.odometry_moves += 1;
        self.last_step_sigma = Some(sigma);
        Ok(())
    }

    /// The deviations the actions' noise model gives an odometry increment (see
    /// [`Selector::odometry_sigma`]).
    pub fn odometry_sigma(&self, delta: &Se2) -> (f64, f64) {
        self.selector.odometry_sigma(delta)
    }

    /// Ends the walk (see [`Selector::finish`] for the end rule).
    pub fn finish(mut self) -> Result<Memory> {
        let end_pose = self.selector.pose();
        let pending = self.last_dropped.take();
        let (selection, reopened) = self.selector.finish();
        if reopened && let (Some(map), Some(&pose)) = (pending, selection.node_poses.last()) {
            let frame = selection.node_frames.last().copied().unwrap_or(0);
            let node = Node { pose, frame, observations: 1, map: QuantizedO2m::from_o2m(&map) };
            self.nodes.push((node, map));
        }
        let models = self.judge.as_ref().map(|j| j.identity()).unwrap_or_default();
        let models = ModelsIdentity {
            phi: models.phi.filter(|_| self.config.selection.rule.uses_phi()),
            psi: models.psi.filter(|_| self.config.selection.rule.uses_psi()),
        };
        let nodes = self
            .nodes
            .into_iter()
            .map(|(mut node, map)| {
                node.map = QuantizedO2m::from_o2m(&map);
                node
            })
            .collect();
        Ok(Memory {
            method: self.method,
            config: self.config,
            camera: self.camera,
            pinhole: self.pinhole,
            nodes,
            edges: selection.edges,
            assignments: selection.assignments,
            actions: self.actions,
            bumped: self.bumped,
            odometry_moves: self.odometry_moves,
            end_pose,
            models,
            registered: self.registered,
        })
    }
}
