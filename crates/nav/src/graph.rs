//! The TLO2M graph and Algorithm 1's node selection (paper §III-C), driven by dead reckoning.
//!
//! Algorithm 1 as printed, with the points it leaves open decided here:
//! - *The start is a node.* `N ← N ∪ o(t_1)`, `LastNode ← t_1`: node 0 sits at the first pose.
//! - *When `o_c` is reset.* The printed loop appends `o_c` when a new node opens at `t_k`; we read
//!   that as: the current node's map is `o_c` (its own observation fused with the nearby ones),
//!   it is closed then, and `o_c ← o(t_k)` starts the new node's map at `t_k`.
//! - *Observations far from the last node that open no node* (`dist ≥ th_dist` but `φ = 0` and
//!   `S ≥ th_sim`) are not fused: the printed algorithm integrates only when `dist < th_dist`.
//! - *The end must be reachable from the last node.* Homing starts where the walk ended, so the
//!   last pose always becomes a node when it is not within `th_dist` of the last node.
//!
//! `dist(t_i, t_j)` is the expected distance from the commanded actions (the dead-reckoned pose
//! change, never the true pose). Edges hold the dead-reckoned relative pose between consecutive
//! nodes and a standard deviation that grows with the distance walked between them.
//!
//! The learned rules (φ: localizability, ψ: similarity) enter through [`NodeRule`]; until the
//! networks exist, [`NodeRule::DistanceOnly`] opens a node whenever `dist ≥ th_dist` (the
//! `distance_only` variant).

use serde::{Deserialize, Serialize};
use tlo2m_core::{Action, Se2};

/// Dead reckoning: the pose the agent believes it has, composed from the nominal motion of the
/// actions it commanded (the bumper stops the believed motion of a blocked step).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DeadReckoning {
    /// Believed pose in the frame of the first pose.
    pub pose: Se2,
    /// Distance believed walked, metres.
    pub walked_m: f64,
}

impl DeadReckoning {
    /// Advances by one commanded action; `bumped` (the action was blocked) drops its translation.
    pub fn step(&mut self, action: Action, bumped: bool) {
        let (fwd, dyaw) = action.nominal();
        let fwd = if bumped { 0.0 } else { fwd };
        self.pose = self.pose.advanced(fwd, dyaw);
        self.walked_m += fwd;
    }
}

/// How a new node is decided once `dist ≥ th_dist`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NodeRule {
    /// Always open a node (φ ≡ 1).
    DistanceOnly,
}

/// Node-selection settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SelectionConfig {
    /// `th_dist`: a node opens only this far (dead-reckoned) from the last node, metres.
    pub th_dist_m: f64,
    /// The rule applied beyond `th_dist`.
    pub rule: NodeRule,
    /// Edge uncertainty: standard deviation per metre walked, metres.
    pub edge_sigma_per_m: f64,
}

impl Default for SelectionConfig {
    /// `th_dist` 1.5 m (six forward steps): a starting value, to be tuned on training houses
    /// against the paper's sparsity of about 0.1 nodes per action.
    fn default() -> Self {
        Self { th_dist_m: 1.5, rule: NodeRule::DistanceOnly, edge_sigma_per_m: 0.1 }
    }
}

/// What happens to observation `k` of a walk.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Assignment {
    /// It opens node `n` (its pose is the node's centre).
    Opens(usize),
    /// It is fused into node `n`'s map.
    FusedInto(usize),
    /// It is dropped (far from the last node, and the rule opened no node).
    Dropped,
}

/// An edge between consecutive nodes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Edge {
    /// Earlier node.
    pub from: usize,
    /// Later node.
    pub to: usize,
    /// Dead-reckoned pose of `to` in the frame of `from`.
    pub from_to: Se2,
    /// Standard deviation of the translation, metres (grows with the distance walked).
    pub sigma_m: f64,
}

/// The outcome of node selection over a walk: per observation its fate, the nodes' believed poses
/// (in the frame of the first pose) and the edges.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Selection {
    /// Per observation.
    pub assignments: Vec<Assignment>,
    /// Believed pose of each node.
    pub node_poses: Vec<Se2>,
    /// Index of the observation that opened each node.
    pub node_frames: Vec<usize>,
    /// Edges between consecutive nodes.
    pub edges: Vec<Edge>,
}

impl Selection {
    /// Nodes per observation (the paper's sparsity is nodes / outbound actions).
    pub fn nodes(&self) -> usize {
        self.node_poses.len()
    }
}

/// Runs Algorithm 1 over a walk given as its commanded actions (`actions[k]` follows observation
/// k; observation k+1 is taken after it) and bumper flags (`bumped[k+1]`: the action after
/// observation k was blocked). Only dead reckoning is used.
pub fn select_nodes(actions: &[Action], bumped: &[bool], config: &SelectionConfig) -> Selection {
    let n = actions.len();
    let mut dr = DeadReckoning::default();
    let mut poses = Vec::with_capacity(n);
    let mut walked = Vec::with_capacity(n);
    for (k, &action) in actions.iter().enumerate() {
        poses.push(dr.pose);
        walked.push(dr.walked_m);
        dr.step(action, bumped.get(k + 1).copied().unwrap_or(false));
    }
    let mut sel = Selection {
        assignments: Vec::with_capacity(n),
        node_poses: Vec::new(),
        node_frames: Vec::new(),
        edges: Vec::new(),
    };
    if n == 0 {
        return sel;
    }
    let open = |sel: &mut Selection, k: usize| {
        let id = sel.node_poses.len();
        if let (Some(&prev), Some(&pf)) = (sel.node_poses.last(), sel.node_frames.last()) {
            sel.edges.push(Edge {
                from: id - 1,
                to: id,
                from_to: prev.inverse().compose(&poses[k]),
                sigma_m: config.edge_sigma_per_m * (walked[k] - walked[pf]),
            });
        }
        sel.node_poses.push(poses[k]);
        sel.node_frames.push(k);
        sel.assignments.push(Assignment::Opens(id));
    };
    open(&mut sel, 0);
    for (k, pose) in poses.iter().enumerate().skip(1) {
        let last = sel.node_frames.len() - 1;
        let d = pose.distance_to(&sel.node_poses[last]);
        if d < config.th_dist_m {
            sel.assignments.push(Assignment::FusedInto(last));
        } else {
            match config.rule {
                NodeRule::DistanceOnly => open(&mut sel, k),
            }
        }
    }
    // The end must be a place the homing agent can start from: within th_dist of the last node.
    let end = n - 1;
    if sel.assignments[end] == Assignment::Dropped {
        sel.assignments.pop();
        open(&mut sel, end);
    }
    sel
}

#[cfg(test)]
mod tests {
    use super::*;
    use tlo2m_core::FORWARD_STEP_M;

    #[test]
    fn dead_reckoning_follows_the_nominal_actions() {
        let mut dr = DeadReckoning::default();
        for a in
            [Action::MoveForward, Action::MoveForward, Action::TurnLeft, Action::TurnLeft, Action::TurnLeft]
        {
            dr.step(a, false);
        }
        dr.step(Action::MoveForward, false);
        dr.step(Action::MoveForward, true);
        // Two steps along −Z, a 90° left turn, one step along −X; the bumped step does not count.
        assert!((dr.pose.z + 2.0 * FORWARD_STEP_M).abs() < 1e-12);
        assert!((dr.pose.x + FORWARD_STEP_M).abs() < 1e-12);
        assert!((dr.walked_m - 3.0 * FORWARD_STEP_M).abs() < 1e-12);
    }

    #[test]
    fn distance_rule_places_nodes_every_th_dist_and_the_start_and_end_are_nodes() {
        // 20 steps straight ahead (5 m), then stop.
        let mut actions = vec![Action::MoveForward; 20];
        actions.push(Action::Stop);
        let bumped = vec![false; actions.len()];
        let cfg = SelectionConfig::default();
        let s = select_nodes(&actions, &bumped, &cfg);
        assert_eq!(s.assignments[0], Assignment::Opens(0));
        assert_eq!(s.node_frames, vec![0, 6, 12, 18]);
        for e in &s.edges {
            assert!((e.from_to.distance_to(&Se2::IDENTITY) - 1.5).abs() < 1e-9);
            assert!((e.sigma_m - 0.15).abs() < 1e-9);
        }
        // Every observation is fused into the node it is near.
        assert_eq!(s.assignments[5], Assignment::FusedInto(0));
        assert_eq!(s.assignments[20], Assignment::FusedInto(3));
        assert!(s.assignments.iter().all(|a| *a != Assignment::Dropped));
        // Turning in place never opens a node.
        let spin = vec![Action::TurnLeft; 24];
        let s = select_nodes(&spin, &[false; 24], &cfg);
        assert_eq!(s.nodes(), 1);
        assert!(select_nodes(&[], &[], &cfg).assignments.is_empty());
    }
}
