//! The agent's memory of its outbound walk — the TLO2M: nodes holding O2Ms, edges holding
//! dead-reckoned relative poses — built online by Algorithm 1 ([`MemoryBuilder`]), and its map
//! file (`.tlo2m`).
//!
//! A node's map lives in the body frame of the observation that opened it (its centre is the
//! map's origin). Every observation assigned to the node is integrated into it at the pose dead
//! reckoning gives relative to the node (paper: "Integrate(o_c, o(t_k)) represents the addition of
//! two O2M … with reference to the relative expected location of t_k on o_c").

use crate::envelope;
use crate::error::{NavError, Result};
use crate::graph::{Assignment, Edge, NodeRule, SelectionConfig, Selector};
use crate::method::Method;
use serde::{Deserialize, Serialize};
use std::path::Path;
use tlo2m_core::{Action, Se2};
use tlo2m_mapping::{O2m, O2mBuilder, O2mConfig, PanoramaView, QuantizedO2m};
use tlo2m_sequence::{CameraInfo, Observation};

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

/// Settings of a memory: node selection and the maps.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MemoryConfig {
    /// Node selection (the method adjusts `th_dist` and the rule, see [`Method::selection`]).
    pub selection: SelectionConfig,
    /// The node maps.
    pub o2m: O2mConfig,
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
    /// The camera its observations came from.
    pub camera: CameraInfo,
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
    /// Dead-reckoned pose at the end of the walk (frame of the first pose).
    pub end_pose: Se2,
    /// The networks that chose the nodes.
    pub models: ModelsIdentity,
}

impl Memory {
    /// Outbound actions, `Stop` excluded (the denominator of the paper's sparsity).
    pub fn outbound_actions(&self) -> usize {
        self.actions.iter().filter(|a| **a != Action::Stop).count()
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
    nodes: Vec<StoredNode>,
    edges: Vec<Edge>,
    assignments: Vec<Assignment>,
    actions: Vec<Action>,
    bumped: Vec<bool>,
    end_pose: Se2,
    models: ModelsIdentity,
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
            nodes,
            edges: m.edges.clone(),
            assignments: m.assignments.clone(),
            actions: m.actions.clone(),
            bumped: m.bumped.clone(),
            end_pose: m.end_pose,
            models: m.models.clone(),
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
            nodes,
            edges: self.edges,
            assignments: self.assignments,
            actions: self.actions,
            bumped: self.bumped,
            end_pose: self.end_pose,
            models: self.models,
        })
    }
}

/// Algorithm 1 online: feed it each observation ([`MemoryBuilder::observe`]) and the action
/// commanded after it ([`MemoryBuilder::moved`]); [`MemoryBuilder::finish`] gives the memory.
pub struct MemoryBuilder<'j> {
    method: Method,
    config: MemoryConfig,
    camera: CameraInfo,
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
            selector: Selector::new(selection),
            judge,
            builder: O2mBuilder::new(),
            nodes: Vec::new(),
            last_dropped: None,
            last_node_embedding: None,
            actions: Vec::new(),
            bumped: Vec::new(),
        })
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
        let rule = self.selector.config().rule;
        let th_sim = self.selector.config().th_sim;
        // φ and ψ are asked only beyond th_dist (inside the selector's closure); their errors
        // are carried out of it.
        let mut judge_error = None;
        let mut embedding = None;
        let judge = &mut self.judge;
        let last_emb = &self.last_node_embedding;
        let assignment = self.selector.observe(|| {
            let Some(j) = judge.as_deref_mut() else { return true };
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
        match assignment {
            Assignment::Opens(id) => {
                let map = self.builder.from_panorama(self.config.o2m, &view).map_err(NavError::mapping)?;
                self.open_node(id, pose, map, obs, embedding)?;
            }
            Assignment::FusedInto(id) => {
                let (node, map) = &mut self.nodes[id];
                let node_from_body = node.pose.inverse().compose(&pose);
                self.builder.integrate_panorama(map, &view, node_from_body).map_err(NavError::mapping)?;
                node.observations += 1;
            }
            Assignment::Dropped => {
                self.last_dropped =
                    Some(self.builder.from_panorama(self.config.o2m, &view).map_err(NavError::mapping)?);
            }
        }
        Ok(assignment)
    }

    fn open_node(
        &mut self,
        id: usize,
        pose: Se2,
        map: O2m,
        obs: &Observation,
        embedding: Option<Vec<f32>>,
    ) -> Result<()> {
        debug_assert_eq!(id, self.nodes.len());
        let frame = self.selector.selection().assignments.len().saturating_sub(1);
        if self.config.selection.rule.uses_psi() {
            self.last_node_embedding = match (embedding, self.judge.as_deref_mut()) {
                (Some(e), _) => Some(e),
                (None, Some(j)) => Some(j.embed(obs)?),
                (None, None) => None,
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
            nodes,
            edges: selection.edges,
            assignments: selection.assignments,
            actions: self.actions,
            bumped: self.bumped,
            end_pose,
            models,
        })
    }
}
