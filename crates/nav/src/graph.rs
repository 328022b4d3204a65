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
//! The learned rules (φ: localizability, ψ: similarity) enter through [`NodeRule`] (the rules in
//! `rule.rs`); [`NodeRule::DISTANCE_ONLY`] opens a node whenever `dist ≥ th_dist` (the
//! `distance_only` variant).

pub use crate::rule::NodeRule;
use serde::{Deserialize, Serialize};
use tlo2m_core::{Action, Se2};

/// Standard deviations of a pose or of a motion: of the position, metres, and of the heading,
/// radians.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseSigma {
    /// Of the position, metres.
    pub position_m: f64,
    /// Of the heading, radians.
    pub heading_rad: f64,
}

impl PoseSigma {
    /// Deviations of `position_m` metres and `heading_rad` radians.
    pub const fn new(position_m: f64, heading_rad: f64) -> Self {
        Self { position_m, heading_rad }
    }
}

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

/// Node-selection settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SelectionConfig {
    /// `th_dist`: a node opens only this far (dead-reckoned) from the last node, metres.
    pub th_dist_m: f64,
    /// The rule applied beyond `th_dist`.
    pub rule: NodeRule,
    /// `th_sim`: with ψ, a place whose similarity to the last node is below this opens a node.
    pub th_sim: f32,
    /// With a learned rule, a node opens anyway this far from the last node, metres (not in the
    /// paper: it bounds the gap a homing agent must cross between nodes, whose maps span ±3.2 m).
    pub max_gap_m: f64,
    /// Edge uncertainty: standard deviation per metre walked, metres.
    pub edge_sigma_per_m: f64,
    /// Heading uncertainty of dead reckoning: standard deviation per action commanded, radians
    /// (the edge's grows with the square root of its actions).
    pub yaw_sigma_per_action_rad: f64,
}

impl Default for SelectionConfig {
    /// `th_dist` 1.5 m (six forward steps): `distance_only` then keeps 0.110 nodes per action on
    /// training houses (seed 12), near the paper's sparsity of 0.105. `th_sim` 0.85: the shipped ψ gives places under
    /// 1 m apart S ≈ 0.97 and places over 3 m apart S ≈ 0.53 on average (docs/models.md), so ½
    /// would almost never fire; 0.85 lies between the two. On training houses (`tlo2m bench
    /// --scenes train --episodes 3 --seed 12`, 60 episodes) `psi_only` went 0.917 → 0.933 → 0.950
    /// for th_sim 0.5 → 0.85 → 0.92 at sparsity 0.080 → 0.090 → 0.094, and `tlo2m` 0.983 → 0.983
    /// → 0.967 at 0.102 → 0.104 → 0.105: differences of one to two episodes, so the choice rests
    /// on the separation, not on these rates.
    fn default() -> Self {
        Self {
            th_dist_m: 1.5,
            rule: NodeRule::DISTANCE_ONLY,
            th_sim: 0.85,
            max_gap_m: 3.0,
            edge_sigma_per_m: 0.1,
            // Twice the `rpf` noise of docs/protocol.md (3° per forward step and per turn): an
            // odometry model that covers a robot whose wheels slip twice as much as calibrated.
            // Chosen with the homing agent's on training houses (HomingConfig's default).
            yaw_sigma_per_action_rad: 6f64.to_radians(),
        }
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
    /// No frame arrived at this pose (the camera dropped it): the walk went on by dead
    /// reckoning, and the index still counts the walk's poses.
    Missing,
}

/// An edge between consecutive nodes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Edge {
    /// Earlier node.
    pub from: usize,
    /// Later node.
    pub to: usize,
    /// Dead-reckoned pose of `to` in the frame of `from` (with the registration's corrections,
    /// see [`Selector::correct`]).
    pub from_to: Se2,
    /// Standard deviation of the translation, metres (grows with the distance walked).
    pub sigma_m: f64,
    /// Standard deviation of the heading, radians (grows with the actions commanded).
    #[serde(default)]
    pub yaw_sigma_rad: f64,
    /// Actions commanded between the two nodes' opening observations.
    #[serde(default)]
    pub actions: usize,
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

/// Algorithm 1 run online, one observation at a time, as the agent walks: call
/// [`Selector::observe`] for each observation (taken at the current dead-reckoned pose), then
/// [`Selector::moved`] with the action commanded after it, and [`Selector::finish`] at the end.
#[derive(Clone, Debug)]
pub struct Selector {
    config: SelectionConfig,
    dr: DeadReckoning,
    /// Uncertainty of the pose relative to the last node's centre: the standard deviation of
    /// the position (metres) and the variance of the heading (radians²).
    since_node: (f64, f64),
    sel: Selection,
    /// Dead reckoning and uncertainty at the last observation.
    last: (DeadReckoning, (f64, f64)),
}

impl Selector {
    /// A selector before the first observation.
    pub fn new(config: SelectionConfig) -> Self {
        Self {
            config,
            dr: DeadReckoning::default(),
            since_node: (0.0, 0.0),
            sel: Selection {
                assignments: Vec::new(),
                node_poses: Vec::new(),
                node_frames: Vec::new(),
                edges: Vec::new(),
            },
            last: (DeadReckoning::default(), (0.0, 0.0)),
        }
    }

    /// Replaces the believed pose by one registered against the last node's map (the
    /// registration's corrections of dead reckoning), with the standard deviations of that fix
    /// (metres, radians); the edge to the next node then carries them.
    pub fn correct(&mut self, pose: Se2, sigma: PoseSigma) {
        self.dr.pose = pose;
        self.since_node = (sigma.position_m, sigma.heading_rad * sigma.heading_rad);
    }

    /// The standard deviations (position, metres; heading, radians) of the believed pose
    /// relative to the last node's centre.
    pub fn uncertainty(&self) -> PoseSigma {
        PoseSigma::new(self.since_node.0, self.since_node.1.sqrt())
    }

    /// The settings.
    pub fn config(&self) -> &SelectionConfig {
        &self.config
    }

    /// The believed pose now (frame of the first observation).
    pub fn pose(&self) -> Se2 {
        self.dr.pose
    }

    /// The selection so far.
    pub fn selection(&self) -> &Selection {
        &self.sel
    }

    /// The distance from the current pose to the last node's centre, or `None` before the first
    /// observation: what `dist(t_k, LastNode)` compares with `th_dist`.
    pub fn distance_to_last_node(&self) -> Option<f64> {
        self.sel.node_poses.last().map(|p| p.distance_to(&self.dr.pose))
    }

    fn open(&mut self) -> Assignment {
        let id = self.sel.node_poses.len();
        let k = self.sel.assignments.len();
        if let (Some(&prev), Some(&frame)) = (self.sel.node_poses.last(), self.sel.node_frames.last()) {
            // Observation k follows k actions; the previous node opened at observation `frame`.
            let actions = k - frame;
            self.sel.edges.push(Edge {
                from: id - 1,
                to: id,
                from_to: prev.inverse().compose(&self.dr.pose),
                sigma_m: self.since_node.0,
                yaw_sigma_rad: self.since_node.1.sqrt(),
                actions,
            });
        }
        self.sel.node_poses.push(self.dr.pose);
        self.sel.node_frames.push(k);
        // The new node's frame is the current pose, exactly.
        self.since_node = (0.0, 0.0);
        Assignment::Opens(id)
    }

    /// Decides the observation taken at the current pose. `rule_opens` is asked only beyond
    /// `th_dist` and only for the learned rules (it evaluates φ and/or ψ).
    pub fn observe(&mut self, rule_opens: impl FnOnce() -> bool) -> Assignment {
        self.last = (self.dr, self.since_node);
        // Paper: `o_c ← o(t_1); N ← N ∪ o(t_1); LastNode ← t_1`.
        let a = match self.distance_to_last_node() {
            None => self.open(),
            // Paper: `if dist(t_k, LastNode) < th_dist then o_c ← Integrate(o_c, o(t_k))`.
            Some(d) if d < self.config.th_dist_m => Assignment::FusedInto(self.sel.node_poses.len() - 1),
            // Paper: `else if L̂(I(t_k)) == 1 or S(t_k, LastNode) < th_sim then N ← N ∪ o_c,
            // LastNode ← t_k`.
            Some(d) => {
                if self.config.rule == NodeRule::DISTANCE_ONLY || d >= self.config.max_gap_m || rule_opens() {
                    self.open()
                } else {
                    Assignment::Dropped
                }
            }
        };
        self.sel.assignments.push(a);
        a
    }

    /// Advances dead reckoning by the action commanded after the last observation; `bumped`
    /// (the bumper fired) drops its translation.
    pub fn moved(&mut self, action: Action, bumped: bool) {
        let walked = self.dr.walked_m;
        self.dr.step(action, bumped);
        self.since_node.0 += self.config.edge_sigma_per_m * (self.dr.walked_m - walked);
        if action != Action::Stop {
            self.since_node.1 += self.config.yaw_sigma_per_action_rad.powi(2);
        }
    }

    /// Advances dead reckoning by an odometry increment `delta` (the new pose in the frame of the
    /// previous one) instead of a commanded action, with the standard deviations it adds: of the
    /// position (metres, added like the actions' per-metre deviation) and of the heading (radians,
    /// added in quadrature). See [`Selector::odometry_sigma`] for the deviations the actions'
    /// model gives.
    pub fn moved_by(&mut self, delta: Se2, sigma: PoseSigma) {
        self.dr.pose = self.dr.pose.compose(&delta);
        self.dr.walked_m += delta.x.hypot(delta.z);
        self.since_node.0 += sigma.position_m;
        self.since_node.1 += sigma.heading_rad * sigma.heading_rad;
    }

    /// The standard deviations (position, metres; heading, radians) the actions' noise model
    /// assigns to an odometry increment: `edge_sigma_per_m` per metre, and the heading variance of
    /// one action per forward step's length or turn step's angle moved (so that an increment equal
    /// to an action's nominal motion gets that action's deviation, and many small increments add
    /// up to the same as the actions they make up).
    pub fn odometry_sigma(&self, delta: &Se2) -> PoseSigma {
        let d = delta.x.hypot(delta.z);
        let steps = d / tlo2m_core::FORWARD_STEP_M
            + tlo2m_core::wrap_angle(delta.yaw).abs() / tlo2m_core::TURN_STEP_RAD;
        PoseSigma::new(self.config.edge_sigma_per_m * d, self.config.yaw_sigma_per_action_rad * steps.sqrt())
    }

    /// Switches to the distance rule before the first observation (for frames the learned rules
    /// cannot judge); returns `false`, changing nothing, once an observation has been made.
    pub fn use_distance_rule(&mut self) -> bool {
        if !self.sel.assignments.is_empty() {
            return false;
        }
        self.config.rule = NodeRule::DISTANCE_ONLY;
        true
    }

    /// Ends the walk. The end must be a place the homing agent can start from (within `th_dist`
    /// of the last node): a last observation that was dropped opens a node. Returns the selection
    /// and whether that happened.
    pub fn finish(mut self) -> (Selection, bool) {
        // The last observation that arrived decides; the poses without a frame after it stay so.
        let missing = self.sel.assignments.iter().rev().take_while(|&&a| a == Assignment::Missing).count();
        let last = self.sel.assignments.len() - missing;
        if last > 0 && self.sel.assignments[last - 1] == Assignment::Dropped {
            let tail = self.sel.assignments.split_off(last - 1);
            (self.dr, self.since_node) = self.last;
            let a = self.open();
            self.sel.assignments.push(a);
            self.sel.assignments.extend_from_slice(&tail[1..]);
            return (self.sel, true);
        }
        (self.sel, false)
    }

    /// No observation at the current pose (the camera gave no frame): the pose is counted, so
    /// that later observations keep their index in the walk, and nothing is decided.
    pub fn missing(&mut self) {
        self.sel.assignments.push(Assignment::Missing);
    }
}

/// Runs Algorithm 1 with the distance rule over a walk given as its commanded actions
/// (`actions[k]` follows observation k; observation k+1 is taken after it) and bumper flags
/// (`bumped[k+1]`: the action after observation k was blocked). Only dead reckoning is used.
/// With a learned rule configured, `rule_opens(k)` answers for observation k.
pub fn select_nodes_with(
    actions: &[Action],
    bumped: &[bool],
    config: &SelectionConfig,
    mut rule_opens: impl FnMut(usize) -> bool,
) -> Selection {
    let mut s = Selector::new(*config);
    for (k, &action) in actions.iter().enumerate() {
        s.observe(|| rule_opens(k));
        s.moved(action, bumped.get(k + 1).copied().unwrap_or(false));
    }
    s.finish().0
}

/// [`select_nodes_with`] for the distance rule (any learned rule in `config` is answered "no").
pub fn select_nodes(actions: &[Action], bumped: &[bool], config: &SelectionConfig) -> Selection {
    select_nodes_with(actions, bumped, config, |_| false)
}

#[cfg(test)]
mod tests {
    use super::*;
    use tlo2m_core::FORWARD_STEP_M;

    #[test]
    fn a_registration_fix_replaces_the_pose_and_the_uncertainty_of_the_next_edge() {
        let cfg = SelectionConfig::default();
        let mut s = Selector::new(cfg);
        s.observe(|| true);
        for _ in 0..4 {
            s.moved(Action::MoveForward, false);
            s.observe(|| true);
        }
        let PoseSigma { position_m: sigma, heading_rad: yaw } = s.uncertainty();
        assert!((sigma - 4.0 * cfg.edge_sigma_per_m * FORWARD_STEP_M).abs() < 1e-9);
        assert!((yaw - 2.0 * cfg.yaw_sigma_per_action_rad).abs() < 1e-9);
        // The matcher says the agent is 0.9 m ahead and turned by 0.1 rad.
        let fixed = Se2::new(0.0, -0.9, 0.1);
        s.correct(fixed, PoseSigma::new(0.05, 0.02));
        assert_eq!(s.pose(), fixed);
        // Three more steps: 1.15 and 1.4 m from node 0 are fused, 1.65 m opens node 1.
        for _ in 0..3 {
            s.moved(Action::MoveForward, false);
            s.observe(|| true);
        }
        s.moved(Action::Stop, false);
        let (sel, _) = s.finish();
        assert_eq!(sel.node_frames, vec![0, 7]);
        let e = sel.edges[0];
        assert!(e.from_to.distance_to(&fixed.advanced(0.75, 0.0)) < 1e-9, "{:?}", e.from_to);
        assert!((e.sigma_m - (0.05 + 3.0 * cfg.edge_sigma_per_m * FORWARD_STEP_M)).abs() < 1e-9);
        let yaw_var = 0.02f64.powi(2) + 3.0 * cfg.yaw_sigma_per_action_rad.powi(2);
        assert!((e.yaw_sigma_rad - yaw_var.sqrt()).abs() < 1e-9);
        assert_eq!(e.actions, 7);
    }

    #[test]
    fn poses_without_a_frame_keep_their_index_and_the_last_frame_that_came_closes_the_walk() {
        // A learned rule that always says "not unique": beyond th_dist (1.5 m) frames are dropped.
        let cfg = SelectionConfig { rule: NodeRule::LOCALIZABILITY, ..SelectionConfig::default() };
        let mut s = Selector::new(cfg);
        // 0.25 m steps; frames arrive at 0, 0.5, 1.75 and 2 m, the poses between and after lose theirs.
        for k in 0..12 {
            if [0, 2, 7, 8].contains(&k) {
                s.observe(|| false);
            } else {
                s.missing();
            }
            s.moved(Action::MoveForward, false);
        }
        let (sel, reopened) = s.finish();
        assert_eq!(sel.assignments.len(), 12, "every pose keeps its index");
        let expect = |k: usize| match k {
            0 => Assignment::Opens(0),
            2 => Assignment::FusedInto(0),
            7 => Assignment::Dropped,
            8 => Assignment::Opens(1),
            _ => Assignment::Missing,
        };
        assert!(reopened, "the last frame that came (2 m, dropped) becomes the walk's last node");
        assert_eq!(sel.assignments, (0..12).map(expect).collect::<Vec<_>>());
        assert_eq!(sel.node_frames, vec![0, 8]);
        assert_eq!(sel.edges[0].actions, 8);
        assert!((sel.node_poses[1].z + 2.0).abs() < 1e-9, "{:?}", sel.node_poses);
    }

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

    #[test]
    fn learned_rule_drops_far_places_it_rejects_and_the_end_becomes_a_node() {
        let mut actions = vec![Action::MoveForward; 20];
        actions.push(Action::Stop);
        let bumped = vec![false; actions.len()];
        let cfg = SelectionConfig { rule: NodeRule::LOCALIZABILITY, ..Default::default() };
        // φ says yes only at observation 9: observations 6..=8 are dropped (far, not unique),
        // 9 opens node 1, 10..=14 are fused into it, 15.. are dropped, and the end (20), dropped
        // too, becomes node 2 so that homing can start from a node.
        let s = select_nodes_with(&actions, &bumped, &cfg, |k| k == 9);
        assert_eq!(s.node_frames, vec![0, 9, 20]);
        assert_eq!(s.assignments[7], Assignment::Dropped);
        assert_eq!(s.assignments[12], Assignment::FusedInto(1));
        assert_eq!(s.assignments[17], Assignment::Dropped);
        assert_eq!(s.assignments[20], Assignment::Opens(2));
        assert_eq!(s.assignments.len(), 21);
        // Edge 1→2 spans 11 steps: its sigma grows with the distance walked.
        assert!((s.edges[1].sigma_m - 0.1 * 11.0 * FORWARD_STEP_M).abs() < 1e-9);
        assert!((s.edges[1].from_to.z + 11.0 * FORWARD_STEP_M).abs() < 1e-9);
        // … and its heading's with the square root of the actions.
        assert_eq!(s.edges[1].actions, 11);
        let per_action = SelectionConfig::default().yaw_sigma_per_action_rad;
        assert!((s.edges[1].yaw_sigma_rad - per_action * 11f64.sqrt()).abs() < 1e-9);
        // A rule that never fires still leaves a node every max_gap (3 m = 12 steps).
        let never = select_nodes_with(&actions, &bumped, &cfg, |_| false);
        assert_eq!(never.node_frames, vec![0, 12, 20]);
        // The rule is asked only beyond th_dist.
        let mut asked = Vec::new();
        let _ = select_nodes_with(&actions, &bumped, &cfg, |k| {
            asked.push(k);
            false
        });
        assert_eq!(asked.first(), Some(&6));
    }
}
