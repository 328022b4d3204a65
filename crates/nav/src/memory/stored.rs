//! The map file's stored form of a [`Memory`]: its fields as written to a `.tlo2m` file, each
//! node map's u8 codes deflated, and the checks a read file passes before it becomes a memory.

use super::{Memory, MemoryConfig, ModelsIdentity, Node};
use crate::error::{MapFormatError, Result};
use crate::graph::{Assignment, Edge};
use crate::method::Method;
use serde::{Deserialize, Serialize};
use tlo2m_core::{Action, Se2};
use tlo2m_mapping::{O2mConfig, QuantizedO2m};
use tlo2m_sequence::{CameraInfo, PinholeCameraInfo, PinholeRig};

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
pub(super) struct StoredMemory {
    method: Method,
    config: MemoryConfig,
    camera: CameraInfo,
    // Left out when absent, so that panorama walks' files are as before these fields.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pinhole: Option<PinholeCameraInfo>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pinhole_yaws_rad: Vec<f32>,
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
    pub(super) fn from_memory(m: &Memory) -> Self {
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
            pinhole_yaws_rad: m.pinhole_yaws_rad.clone(),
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

    pub(super) fn into_memory(self) -> Result<Memory, MapFormatError> {
        let mut nodes = Vec::with_capacity(self.nodes.len());
        // What the node maps will hold once inflated, against the memory budget, before any is.
        let mut total = 0u64;
        for (i, n) in self.nodes.iter().enumerate() {
            let node_err = |message: String| MapFormatError::Node { node: i, message };
            n.map.config.validate().map_err(|e| node_err(e.to_string()))?;
            let expected = tlo2m_mapping::NUM_CHANNELS * n.map.config.grid.len();
            if n.map.cells != expected {
                return Err(node_err(format!(
                    "its map claims {} codes, its grid has {expected}",
                    n.map.cells
                )));
            }
            total = total.saturating_add(expected as u64);
            tlo2m_core::budget::bytes(|| format!("the node maps up to node {i}"), &[total])
                .map_err(|e| MapFormatError::Inconsistent(e.to_string()))?;
        }
        for (i, n) in self.nodes.into_iter().enumerate() {
            let codes = miniz_oxide::inflate::decompress_to_vec_with_limit(&n.map.deflated, n.map.cells)
                .map_err(|e| MapFormatError::Node {
                    node: i,
                    // The status only: the error also holds the bytes inflated so far.
                    message: format!("its map does not inflate ({:?})", e.status),
                })?;
            let map = QuantizedO2m::from_codes(n.map.config, codes)
                .map_err(|e| MapFormatError::Node { node: i, message: e.to_string() })?;
            if !n.pose.is_finite() {
                return Err(MapFormatError::Node {
                    node: i,
                    message: format!("its pose {:?} is not finite", n.pose),
                });
            }
            nodes.push(Node { pose: n.pose, frame: n.frame, observations: n.observations, map });
        }
        let n = nodes.len();
        if let Some(e) = self.edges.iter().find(|e| e.from >= n || e.to >= n) {
            return Err(MapFormatError::Inconsistent(format!(
                "edge {}→{} names a node beyond the {n} stored",
                e.from, e.to
            )));
        }
        if !self.end_pose.is_finite() {
            return Err(MapFormatError::Inconsistent(format!(
                "the end pose {:?} is not finite",
                self.end_pose
            )));
        }
        if let Some(e) = self
            .edges
            .iter()
            .find(|e| !(e.from_to.is_finite() && e.sigma_m.is_finite() && e.yaw_sigma_rad.is_finite()))
        {
            return Err(MapFormatError::Inconsistent(format!("edge {}→{} is not finite", e.from, e.to)));
        }
        if !self.pinhole_yaws_rad.is_empty() {
            let Some(camera) = self.pinhole else {
                return Err(MapFormatError::Inconsistent(
                    "camera yaws of a pinhole rig, but no pinhole camera".into(),
                ));
            };
            PinholeRig::at_yaws(camera, self.pinhole_yaws_rad.clone())
                .validate()
                .map_err(|e| MapFormatError::Inconsistent(format!("its pinhole rig: {e}")))?;
        }
        if self.actions.len() != self.bumped.len() {
            return Err(MapFormatError::Inconsistent(format!(
                "{} actions but {} bumper flags",
                self.actions.len(),
                self.bumped.len()
            )));
        }
        Ok(Memory {
            method: self.method,
            config: self.config,
            camera: self.camera,
            pinhole: self.pinhole,
            pinhole_yaws_rad: self.pinhole_yaws_rad,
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
