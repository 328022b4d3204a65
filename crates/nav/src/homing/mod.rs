//! Homing (paper §III-D): from node to node back to the start, planning with A* on the next
//! node's O2M and localising against it by matching.
//!
//! "The location of the center position of the neighboring node can be localized in the node by
//! using edge information. With the current O2M and the next subgoal position, we can plan a path
//! to the subgoal from the current position by using the A* algorithm. […] after executing the
//! obtained actions of the path plan, the agent localizes and updates its position on the O2M of
//! the next node. […] the agent repeatedly plans and runs the path to the true next node position
//! until the expected distance becomes less than a threshold."
//!
//! The agent keeps one belief: its pose in the frame of the node it is heading for (the target),
//! with a standard deviation that grows as it walks blind and shrinks on an accepted match. Each
//! cycle it (1) builds the O2M of its panorama, (2) matches it against the target's map and
//! accepts the match when it is confident and lies within a gate around the belief, else against
//! the node it last reached (through their edge), (3) moves the target to the next node when the
//! belief is within `reach_m` of the target's centre (`home_reach_m` for the start, where it calls
//! `Stop`), and (4) plans A* on the target's map — overlaid with what it sees now and where its
//! bumper fired — and queues the first few actions of the plan. What the printed method leaves to
//! a real robot is decided here:
//! - a **bump** drops the queued actions, marks the cell ahead as an obstacle, and re-plans;
//! - a **match that is not confident** or falls outside the gate is not used (the belief walks on
//!   by dead reckoning), and the node last reached is tried instead;
//! - a **node that is not found** — its centre reached by belief without a single accepted match
//!   since it became the target — is searched for around its expected position (a ring of
//!   sub-goals), then given up: the agent moves on to the next node by dead reckoning;
//! - the **budget**: the agent calls `Stop` on its last allowed action, and gives up a node after
//!   `max_cycles_per_node` plan cycles.
//!
//! The agent sees only its memory, its new observations, its bumper and the actions it commanded.

use crate::error::{NavError, Result};
use crate::memory::Memory;
use crate::planner::{CellState, PlannerConfig, plan};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use tlo2m_core::{Action, FORWARD_STEP_M, LocalGrid, Se2, TURN_STEP_RAD, wrap_angle};
use tlo2m_mapping::{Channel, FeatureMode, O2m, O2mBuilder, PanoramaView};
use tlo2m_matching::{MatchConfig, Matcher, PreparedMap};
use tlo2m_sequence::Observation;

/// Bumps in a row after which the agent turns away instead of following its plan.
const ESCAPE_AFTER_BUMPS: usize = 2;

/// Radius factors of the later planning attempts when the first finds no path: the agent
/// pressed against an obstacle after a bump starts inside the inflated obstacle, and a door can
/// be narrowed by noisy cells or bump marks; a plan through a gap too narrow ends in a bump that
/// marks it, which beats heading straight for the goal through a wall.
const TIGHT_RADIUS_FACTORS: [f64; 2] = [0.6, 0.3];

/// Bumps whose marks are kept (the oldest go first): marks are placed at the belief of their
/// time, and old ones, placed by an older and worse belief, can close a door.
const MAX_BUMP_MARKS: usize = 12;

/// Settings of the homing agent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct HomingConfig {
    /// An intermediate node is reached when the belief is this close to its centre, metres.
    pub reach_m: f64,
    /// The start is reached (and `Stop` called) this close, metres (success counts at 0.36 m).
    pub home_reach_m: f64,
    /// Forward steps executed per plan before localising again.
    pub forward_steps_per_plan: usize,
    /// Lowest match confidence accepted.
    pub min_confidence: f32,
    /// A match of at least `min_confidence` is accepted within `gate_m + gate_sigmas · σ` of the
    /// belief, metres.
    pub gate_m: f64,
    /// See `gate_m`.
    pub gate_sigmas: f64,
    /// A match that agrees with the belief (within `weak_gate_m`) is accepted from this
    /// confidence: the belief already rules out the competing peaks that lower the confidence.
    pub weak_confidence: f32,
    /// See `weak_confidence`, metres.
    pub weak_gate_m: f64,
    /// A match this confident is accepted farther from the belief: within
    /// `strong_gate_m + gate_sigmas · σ` (how a lost agent finds itself again).
    pub strong_confidence: f32,
    /// See `strong_confidence`.
    pub strong_gate_m: f64,
    /// Standard deviation of the belief after an accepted match, metres.
    pub sigma_fix_m: f64,
    /// Growth of the standard deviation per forward step walked blind, metres.
    pub sigma_per_step_m: f64,
    /// A match is accepted only within `yaw_gate_rad + gate_sigmas · σ_yaw` of the believed
    /// heading (each tier above): dead reckoning's heading is good to a few degrees over a few
    /// actions, while a symmetric room or corridor matches just as well turned by 180°.
    pub yaw_gate_rad: f64,
    /// Standard deviation of the heading after an accepted match, radians.
    pub yaw_sigma_fix_rad: f64,
    /// Growth of the heading's standard deviation per action (forward or turn), radians; it
    /// adds in quadrature.
    pub yaw_sigma_per_action_rad: f64,
    /// Radius of the ring searched around a node that was not found, metres (0: no search).
    pub search_radius_m: f64,
    /// Plan cycles spent on one node before it is given up.
    pub max_cycles_per_node: usize,
    /// Actions allowed in all (the last one is `Stop`); 0 means 3 × the outbound actions
    /// (the budget of docs/protocol.md, "Episodes", which the agent knows: it counted its own
    /// actions).
    pub budget_actions: usize,
    /// A cell is an obstacle for the planner above this occupancy log-odds, free below its
    /// negative, unknown in between.
    pub occupied_log_odds: f32,
    /// The planner.
    pub planner: PlannerConfig,
    /// The matcher (its translation window is the map's, the gate does the rest).
    pub matcher: MatchConfig,
}

impl Default for HomingConfig {
    /// Chosen on training houses only. The match gate comes from the 4 300 matches of 60 train
    /// episodes (`tlo2m bench --scenes train --episodes 3 --seed 11`), scored against the truth:
    /// confidence ≥ 0.1 within 0.5 m of the belief accepts 2 559 of 3 432 good matches (< 0.3 m
    /// off) and 18 of 794 bad ones (≥ 0.5 m off); widening the gate to 1.5 m adds 17 good and 13
    /// bad, unless the confidence is ≥ 0.25 (then 5 bad in all). Within 0.25 m of the belief,
    /// confidence ≥ 0.03 accepts 3 043 good and 33 bad (and those bad ones are at most 0.25 m
    /// from an already-wrong belief); the start node's matches, often right at low confidence,
    /// needed it (seed 12's failures).
    fn default() -> Self {
        Self {
            reach_m: 0.3,
            home_reach_m: 0.15,
            forward_steps_per_plan: 2,
            min_confidence: 0.1,
            weak_confidence: 0.03,
            weak_gate_m: 0.25,
            gate_m: 0.3,
            gate_sigmas: 2.0,
            strong_confidence: 0.25,
            strong_gate_m: 1.5,
            sigma_fix_m: 0.1,
            sigma_per_step_m: 0.05,
            yaw_gate_rad: 10f64.to_radians(),
            yaw_sigma_fix_rad: 2f64.to_radians(),
            yaw_sigma_per_action_rad: 3f64.to_radians(),
            search_radius_m: 0.5,
            max_cycles_per_node: 12,
            budget_actions: 0,
            occupied_log_odds: 0.1,
            planner: PlannerConfig::default(),
            matcher: MatchConfig { max_translation_m: Some(3.0), ..MatchConfig::default() },
        }
    }
}

/// Something the agent did or concluded, for the episode log.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum HomingEvent {
    /// A match of the current O2M against a node.
    Match {
        /// Homing step.
        step: usize,
        /// Node matched against.
        node: usize,
        /// Whether it was against the node last reached (the fallback).
        fallback: bool,
        /// Score `M`.
        score: f32,
        /// Confidence.
        confidence: f32,
        /// The matched pose of the agent in that node's frame.
        pose: Se2,
        /// Distance from the belief, metres.
        innovation_m: f64,
        /// Whether the belief took it.
        accepted: bool,
    },
    /// A node's centre was reached (by belief).
    Reached {
        /// Homing step.
        step: usize,
        /// The node.
        node: usize,
        /// Whether a match was accepted while it was the target.
        localized: bool,
    },
    /// The bumper fired.
    Bump {
        /// Homing step.
        step: usize,
    },
    /// A plan was made.
    Plan {
        /// Homing step.
        step: usize,
        /// Target node.
        node: usize,
        /// Planned length, metres (0 when no path was found and the agent heads straight).
        length_m: f64,
        /// Actions queued.
        actions: usize,
    },
    /// A search around a node that was not found began.
    Search {
        /// Homing step.
        step: usize,
        /// The node.
        node: usize,
    },
    /// A node was given up (not found, or too many cycles).
    GaveUp {
        /// Homing step.
        step: usize,
        /// The node.
        node: usize,
    },
    /// `Stop` was called.
    Stop {
        /// Homing step.
        step: usize,
        /// `home` or `budget`.
        reason: String,
    },
}

/// Where a homing agent's observations come from. The agent asks for one only on the steps it
/// looks (a localise–plan cycle; while it follows a plan, or replays actions, it does not), at
/// most once a step, so a robot's camera need grab a frame only then and a simulator render
/// only then. What the agent decides is the same as if it were handed every frame.
pub trait Sensor {
    /// This step's observation.
    fn observe(&mut self) -> Result<&Observation>;
}

/// A frame captured already.
impl Sensor for &Observation {
    fn observe(&mut self) -> Result<&Observation> {
        Ok(*self)
    }
}

/// A homing agent: each step it is told whether the last action bumped, may look through its
/// sensor, and answers with the next action.
pub trait Homer {
    /// The next action (`Stop` ends the episode), asking `sensor` for this step's observation
    /// only if it needs it.
    fn act_with(&mut self, sensor: &mut dyn Sensor, bumped: bool) -> Result<Action>;
    /// The next action given this step's observation, captured already.
    fn act(&mut self, mut obs: &Observation, bumped: bool) -> Result<Action> {
        self.act_with(&mut obs, bumped)
    }
    /// Where the agent believes it is, in the frame of the outbound walk's first pose.
    fn believed_pose(&self) -> Se2;
    /// The node it is heading for and its believed pose in that node's frame, when it homes by
    /// nodes (the belief it acts on; [`Homer::believed_pose`] adds the drift of the walk).
    fn believed_in_node(&self) -> Option<(usize, Se2)> {
        None
    }
    /// What it did so far.
    fn events(&self) -> &[HomingEvent];
}

/// The homing agent for a memory: [`ReverseReplay`] for a memory without nodes built by
/// `reverse_replay`, [`NodeHoming`] otherwise.
pub fn homer_for<'m>(memory: &'m Memory, config: &HomingConfig) -> Result<Box<dyn Homer + 'm>> {
    if memory.method.uses_maps() {
        Ok(Box::new(NodeHoming::new(memory, config.clone())?))
    } else {
        Ok(Box::new(ReverseReplay::new(memory)))
    }
}

/// `reverse_replay`: turn round (six 30° turns), replay the outbound actions backwards with the
/// turns swapped (forward steps the bumper stopped are left out: they did not move the agent),
/// then `Stop`. Blind: it never asks its sensor.
pub struct ReverseReplay {
    queue: VecDeque<Action>,
    pose: Se2,
    last: Option<Action>,
    steps: usize,
    events: Vec<HomingEvent>,
}

impl ReverseReplay {
    /// The replay of `memory`'s actions.
    pub fn new(memory: &Memory) -> Self {
        let half_turn = (std::f64::consts::PI / TURN_STEP_RAD).round() as usize;
        let mut queue: VecDeque<Action> = std::iter::repeat_n(Action::TurnLeft, half_turn).collect();
        // bumped[k] is the bumper of actions[k] (MemoryBuilder::moved records them together).
        for (k, &a) in memory.actions.iter().enumerate().rev() {
            let blocked = memory.bumped.get(k).copied().unwrap_or(false);
            match a {
                Action::MoveForward if !blocked => queue.push_back(Action::MoveForward),
                Action::TurnLeft => queue.push_back(Action::TurnRight),
                Action::TurnRight => queue.push_back(Action::TurnLeft),
                _ => {}
            }
        }
        queue.push_back(Action::Stop);
        Self { queue, pose: memory.end_pose, last: None, steps: 0, events: Vec::new() }
    }
}

impl Homer for ReverseReplay {
    fn act_with(&mut self, _sensor: &mut dyn Sensor, bumped: bool) -> Result<Action> {
        if let Some(a) = self.last {
            let (fwd, dyaw) = a.nominal();
            self.pose = self.pose.advanced(if bumped { 0.0 } else { fwd }, dyaw);
        }
        let a = self.queue.pop_front().unwrap_or(Action::Stop);
        if a == Action::Stop {
            self.events.push(HomingEvent::Stop { step: self.steps, reason: "replayed".into() });
        }
        self.last = Some(a);
        self.steps += 1;
        Ok(a)
    }

    fn believed_pose(&self) -> Se2 {
        self.pose
    }

    fn events(&self) -> &[HomingEvent] {
        &self.events
    }
}

/// The target node's map, decoded, with what the planner and matcher need of it.
struct TargetMap {
    node: usize,
    map: O2m,
    prepared: PreparedMap,
}

/// Homing through the nodes of a TLO2M (see the module docs).
pub struct NodeHoming<'m> {
    memory: &'m Memory,
    config: HomingConfig,
    features: FeatureMode,
    budget: usize,
    matcher: Matcher,
    builder: O2mBuilder,
    grid: LocalGrid,
    /// The node heading for, and the one reached last (the fallback for matching).
    target: TargetMap,
    previous: Option<TargetMap>,
    /// Pose of the agent in the target's frame, the standard deviation of its position (metres)
    /// and the variance of its heading (radians²).
    belief: Se2,
    sigma_m: f64,
    yaw_var: f64,
    localized_on_target: bool,
    cycles_on_target: usize,
    /// The start was searched for and not found: the agent stops at its believed centre.
    searched_home: bool,
    /// Sub-goals of a search around the target (target frame), when searching.
    search: Option<VecDeque<(f64, f64)>>,
    /// Where the bumper fired, target frame.
    bumps: Vec<(f64, f64)>,
    queue: VecDeque<Action>,
    last: Option<Action>,
    /// Bumps in a row (reset by a forward step that moved).
    bumps_in_row: usize,
    escapes: usize,
    /// Heading of the last forward step that moved (target frame).
    last_free_yaw: f64,
    steps: usize,
    events: Vec<HomingEvent>,
}

fn occupancy_planes(map: &O2m, mode: FeatureMode) -> (Vec<Vec<f32>>, Vec<f32>) {
    let f = map.matching_channels(mode);
    (f.channels, f.weights)
}

impl<'m> NodeHoming<'m> {
    /// An agent standing where `memory`'s walk ended.
    pub fn new(memory: &'m Memory, config: HomingConfig) -> Result<Self> {
        let last = memory
            .nodes
            .len()
            .checked_sub(1)
            .ok_or_else(|| NavError::Config("the memory has no nodes: nothing to home with".into()))?;
        let grid = memory.config.o2m.grid;
        let mut matcher = Matcher::new(grid, config.matcher.clone()).map_err(NavError::mapping)?;
        let features = memory.method.features();
        let target = Self::load_target(memory, last, features, &mut matcher)?;
        let belief = memory.nodes[last].pose.inverse().compose(&memory.end_pose);
        let budget = if config.budget_actions > 0 {
            config.budget_actions
        } else {
            3 * memory.outbound_actions().max(1)
        };
        Ok(Self {
            memory,
            features,
            budget,
            matcher,
            builder: O2mBuilder::new(),
            grid,
            target,
            previous: None,
            belief,
            sigma_m: config.sigma_fix_m,
            yaw_var: config.yaw_sigma_fix_rad.powi(2),
            localized_on_target: false,
            cycles_on_target: 0,
            searched_home: false,
            search: None,
            bumps: Vec::new(),
            queue: VecDeque::new(),
            last: None,
            bumps_in_row: 0,
            escapes: 0,
            last_free_yaw: belief.yaw,
            steps: 0,
            events: Vec::new(),
            config,
        })
    }

    fn load_target(
        memory: &Memory,
        node: usize,
        features: FeatureMode,
        matcher: &mut Matcher,
    ) -> Result<TargetMap> {
        let map = memory.nodes[node].map.to_o2m().map_err(NavError::mapping)?;
        let (planes, weights) = occupancy_planes(&map, features);
        let slices: Vec<&[f32]> = planes.iter().map(Vec::as_slice).collect();
        let prepared = matcher.prepare(&slices, &weights).map_err(NavError::mapping)?;
        Ok(TargetMap { node, map, prepared })
    }

    /// The node the agent is heading for.
    pub fn target_node(&self) -> usize {
        self.target.node
    }

    /// The belief: pose in the target node's frame.
    pub fn belief_in_target(&self) -> Se2 {
        self.belief
    }

    /// `from` → `to` where `to = from − 1`: the pose of `from`'s centre in `to`'s frame.
    fn edge_to_prev(&self, from: usize) -> Se2 {
        let nodes = &self.memory.nodes;
        self.memory
            .edges
            .iter()
            .find(|e| e.from + 1 == from && e.to == from)
            .map(|e| e.from_to)
            .unwrap_or_else(|| nodes[from - 1].pose.inverse().compose(&nodes[from].pose))
    }

    /// The standard deviations (translation, heading) of the edge into `from`.
    fn edge_sigma(&self, from: usize) -> (f64, f64) {
        self.memory.edges.iter().find(|e| e.to == from).map_or((0.0, 0.0), |e| (e.sigma_m, e.yaw_sigma_rad))
    }

    fn stop(&mut self, reason: &str) -> Action {
        self.events.push(HomingEvent::Stop { step: self.steps, reason: reason.into() });
        self.last = Some(Action::Stop);
        self.steps += 1;
        Action::Stop
    }

    /// Matches `query` against `target` (or the fallback), returning the agent's pose in the
    /// *target's* frame when accepted.
    fn localize(&mut self, query: &[Vec<f32>], fallback: bool) -> Result<Option<Se2>> {
        let (map, to_target) = match (fallback, &self.previous) {
            (false, _) => (&self.target, Se2::IDENTITY),
            (true, Some(prev)) => (prev, self.edge_to_prev(prev.node)),
            (true, None) => return Ok(None),
        };
        let slices: Vec<&[f32]> = query.iter().map(Vec::as_slice).collect();
        let m = self.matcher.match_prepared(&slices, &map.prepared).map_err(NavError::mapping)?;
        let pose_in_target = to_target.compose(&m.reference_from_query);
        let innovation = pose_in_target.distance_to(&self.belief);
        let yaw_innovation = wrap_angle(pose_in_target.yaw - self.belief.yaw).abs();
        let gate = self.config.gate_m + self.config.gate_sigmas * self.sigma_m;
        let strong_gate = self.config.strong_gate_m + self.config.gate_sigmas * self.sigma_m;
        let yaw_gate = self.config.yaw_gate_rad + self.config.gate_sigmas * self.yaw_var.sqrt();
        let accepted = m.score > 0.0
            && yaw_innovation <= yaw_gate
            && ((m.confidence >= self.config.weak_confidence && innovation <= self.config.weak_gate_m)
                || (m.confidence >= self.config.min_confidence && innovation <= gate)
                || (m.confidence >= self.config.strong_confidence && innovation <= strong_gate));
        self.events.push(HomingEvent::Match {
            step: self.steps,
            node: map.node,
            fallback,
            score: m.score,
            confidence: m.confidence,
            pose: m.reference_from_query,
            innovation_m: innovation,
            accepted,
        });
        Ok(accepted.then_some(pose_in_target))
    }

    fn localize_any(&mut self, query: &[Vec<f32>]) -> Result<bool> {
        let (sigma_fix, yaw_var_fix) = (self.config.sigma_fix_m, self.config.yaw_sigma_fix_rad.powi(2));
        if let Some(p) = self.localize(query, false)? {
            self.localized_on_target = true;
            self.belief = p;
            self.sigma_m = sigma_fix;
            self.yaw_var = yaw_var_fix;
            return Ok(true);
        }
        let Some(p) = self.localize(query, true)? else { return Ok(false) };
        // A fix on the node last reached reaches the target through their edge, and keeps its
        // uncertainty (the heading's swinging the belief about that node's centre).
        let (edge_sigma, edge_yaw_sigma) =
            self.previous.as_ref().map_or((0.0, 0.0), |prev| self.edge_sigma(prev.node));
        let in_previous = self
            .previous
            .as_ref()
            .map_or(Se2::IDENTITY, |prev| self.edge_to_prev(prev.node).inverse().compose(&p));
        self.belief = p;
        self.sigma_m = sigma_fix + edge_sigma + in_previous.x.hypot(in_previous.z) * edge_yaw_sigma;
        self.yaw_var = yaw_var_fix + edge_yaw_sigma.powi(2);
        Ok(true)
    }

    /// Moves the target to the next node towards the start.
    fn advance_target(&mut self) -> Result<()> {
        let from = self.target.node;
        let to = from - 1;
        let t_from = self.edge_to_prev(from);
        let next = Self::load_target(self.memory, to, self.features, &mut self.matcher)?;
        // The edge's heading error swings the belief about the node just reached.
        let (edge_sigma, edge_yaw_sigma) = self.edge_sigma(from);
        self.sigma_m += edge_sigma + self.belief.x.hypot(self.belief.z) * edge_yaw_sigma;
        self.yaw_var += edge_yaw_sigma.powi(2);
        self.belief = t_from.compose(&self.belief);
        self.last_free_yaw = wrap_angle(self.last_free_yaw + t_from.yaw);
        self.bumps = self
            .bumps
            .iter()
            .map(|&(x, z)| {
                let p = t_from.transform_point([x, z]);
                (p[0], p[1])
            })
            .collect();
        self.previous = Some(std::mem::replace(&mut self.target, next));
        self.localized_on_target = false;
        self.cycles_on_target = 0;
        self.search = None;
        Ok(())
    }

    /// The planning grid: the target's map, overlaid with the current map at the belief and the
    /// bump marks.
    fn planning_cells(&self, current: &O2m) -> Vec<CellState> {
        let thr = self.config.occupied_log_odds;
        let state = |l: f32| {
            if l > thr {
                CellState::Occupied
            } else if l < -thr {
                CellState::Free
            } else {
                CellState::Unknown
            }
        };
        let g = self.grid;
        let occ = self.target.map.plane(Channel::Occupancy);
        let mut cells: Vec<CellState> = occ.iter().map(|&l| state(l)).collect();
        // What the agent sees now is fresher than the node's memory.
        let cur = current.plane(Channel::Occupancy);
        let cg = *current.grid();
        for r in 0..cg.height {
            for c in 0..cg.width {
                let s = state(cur[r * cg.width + c]);
                if s == CellState::Unknown {
                    continue;
                }
                let (x, z) = cg.center(c, r);
                let p = self.belief.transform_point([x, z]);
                if let Some((tc, tr)) = g.cell_of(p[0], p[1]) {
                    let i = tr * g.width + tc;
                    if s == CellState::Occupied || cells[i] == CellState::Unknown {
                        cells[i] = s;
                    }
                }
            }
        }
        for &(x, z) in &self.bumps {
            if let Some((c, r)) = g.cell_of(x, z) {
                cells[r * g.width + c] = CellState::Occupied;
            }
        }
        cells
    }

    /// Turns a path (target frame) into actions from the belief: face a point `LOOKAHEAD_M`
    /// along the path within 15°, else turn towards it; stop after `forward_steps_per_plan`
    /// forward steps or at the goal.
    fn actions_along(&self, waypoints: &[(f64, f64)], goal: (f64, f64)) -> Vec<Action> {
        const LOOKAHEAD_M: f64 = 0.5;
        let mut pose = self.belief;
        let mut out = Vec::new();
        let mut forwards = 0;
        let reach = self.reach_now() * 0.5;
        while forwards < self.config.forward_steps_per_plan && out.len() < 16 {
            let here = (pose.x, pose.z);
            let d_goal = (goal.0 - here.0).hypot(goal.1 - here.1);
            if d_goal < reach.max(0.5 * FORWARD_STEP_M) {
                break;
            }
            // The nearest waypoint, then the first one LOOKAHEAD_M beyond it (or the goal).
            let nearest = waypoints
                .iter()
                .enumerate()
                .min_by(|a, b| {
                    let da = (a.1.0 - here.0).hypot(a.1.1 - here.1);
                    let db = (b.1.0 - here.0).hypot(b.1.1 - here.1);
                    da.total_cmp(&db)
                })
                .map_or(0, |(i, _)| i);
            let aim = waypoints[nearest..]
                .iter()
                .find(|p| (p.0 - here.0).hypot(p.1 - here.1) >= LOOKAHEAD_M.min(d_goal))
                .copied()
                .unwrap_or(goal);
            let want = (-(aim.0 - here.0)).atan2(-(aim.1 - here.1));
            let diff = wrap_angle(want - pose.yaw);
            let action = if diff.abs() <= TURN_STEP_RAD / 2.0 {
                forwards += 1;
                Action::MoveForward
            } else if diff > 0.0 {
                Action::TurnLeft
            } else {
                Action::TurnRight
            };
            let (fwd, dyaw) = action.nominal();
            pose = pose.advanced(fwd, dyaw);
            out.push(action);
        }
        out
    }

    /// Marks what the bumper hit: an arc of cells ahead (±40°) just beyond the agent's radius,
    /// in the target's frame, kept while the target is.
    fn mark_bump(&mut self) {
        const PER_BUMP: usize = 9;
        if self.bumps.len() >= MAX_BUMP_MARKS * PER_BUMP {
            self.bumps.drain(..PER_BUMP);
        }
        let r = self.config.planner.agent_radius_m + 0.05;
        for k in -4..=4 {
            let a = self.belief.yaw + (k as f64) * 10f64.to_radians();
            let p = Se2::new(self.belief.x, self.belief.z, a).advanced(r, 0.0);
            self.bumps.push((p.x, p.z));
        }
    }

    fn reach_now(&self) -> f64 {
        if self.target.node == 0 { self.config.home_reach_m } else { self.config.reach_m }
    }

    /// One localise–decide–plan cycle; returns the first action of the new plan.
    fn cycle(&mut self, obs: &Observation) -> Result<Action> {
        let view = PanoramaView::from_observation(obs, &self.memory.camera).map_err(NavError::mapping)?;
        let current = self.builder.from_panorama(self.memory.config.o2m, &view).map_err(NavError::mapping)?;
        let (query, _) = occupancy_planes(&current, self.features);
        self.localize_any(&query)?;
        // Reached nodes (several at once with dense nodes), the start last.
        loop {
            let goal = self.current_goal();
            let d = (self.belief.x - goal.0).hypot(self.belief.z - goal.1);
            if self.search.is_some() {
                if d >= self.config.reach_m {
                    break;
                }
                // A search sub-goal reached without a fix: the next one.
                if let Some(s) = self.search.as_mut() {
                    s.pop_front();
                }
                if self.search.as_ref().is_some_and(VecDeque::is_empty) {
                    self.end_search(&query)?;
                }
                continue;
            }
            if d >= self.reach_now() {
                break;
            }
            let searched = self.target.node == 0 && self.searched_home;
            if !self.localized_on_target && !searched && self.config.search_radius_m > 0.0 {
                let r = self.config.search_radius_m;
                let ring: VecDeque<(f64, f64)> = (0..4)
                    .map(|k| {
                        let a = std::f64::consts::FRAC_PI_2 * k as f64;
                        (r * a.cos(), r * a.sin())
                    })
                    .collect();
                self.events.push(HomingEvent::Search { step: self.steps, node: self.target.node });
                self.search = Some(ring);
                continue;
            }
            self.events.push(HomingEvent::Reached {
                step: self.steps,
                node: self.target.node,
                localized: self.localized_on_target,
            });
            if self.target.node == 0 {
                return Ok(self.stop(if self.localized_on_target {
                    "home"
                } else {
                    "home_by_dead_reckoning"
                }));
            }
            self.advance_target()?;
            self.localize_any(&query)?;
        }
        self.cycles_on_target += 1;
        if self.cycles_on_target > self.config.max_cycles_per_node {
            if self.target.node == 0 && self.searched_home {
                // The start, searched for already: keep trying from a clean slate until the
                // budget says stop (stopping here would fail just the same).
                self.cycles_on_target = 0;
                self.bumps.clear();
            }
            self.events.push(HomingEvent::GaveUp { step: self.steps, node: self.target.node });
            self.search = None;
            self.give_up_target()?;
        }
        let goal = self.current_goal();
        let cells = self.planning_cells(&current);
        let start = (self.belief.x, self.belief.z);
        // No path with the agent's radius (pressed against an obstacle after a bump, or a door
        // narrowed by noisy cells): try again with a smaller disc before heading straight.
        let path = plan(&self.grid, &cells, start, goal, &self.config.planner).or_else(|| {
            TIGHT_RADIUS_FACTORS.iter().find_map(|f| {
                let tight = PlannerConfig {
                    agent_radius_m: self.config.planner.agent_radius_m * f,
                    ..self.config.planner
                };
                plan(&self.grid, &cells, start, goal, &tight)
            })
        });
        let actions = if self.bumps_in_row >= ESCAPE_AFTER_BUMPS {
            // Stuck against something the map does not explain (the belief is off by a few cm
            // at a door frame, or the obstacle is too low to see up close): face back the way
            // the last free step came (then 90° either side of it on later tries), step twice,
            // and look again.
            self.escapes += 1;
            self.bumps_in_row = 0;
            let offsets = [0.0, 90f64.to_radians(), -90f64.to_radians()];
            let want =
                self.last_free_yaw + std::f64::consts::PI + offsets[(self.escapes - 1) % offsets.len()];
            let k = (wrap_angle(want - self.belief.yaw) / TURN_STEP_RAD).round() as i64;
            let turn = if k > 0 { Action::TurnLeft } else { Action::TurnRight };
            std::iter::repeat_n(turn, k.unsigned_abs() as usize)
                .chain([Action::MoveForward, Action::MoveForward])
                .collect()
        } else {
            match &path {
                Some(p) => self.actions_along(&p.waypoints, goal),
                None => self.actions_along(&[goal], goal),
            }
        };
        let length_m = path.as_ref().map_or(0.0, |p| p.length_m);
        self.events.push(HomingEvent::Plan {
            step: self.steps,
            node: self.target.node,
            length_m,
            actions: actions.len(),
        });
        self.queue = actions.into();
        Ok(self.queue.pop_front().unwrap_or(Action::TurnLeft))
    }

    /// A search ended without a fix: the node is given up.
    fn end_search(&mut self, query: &[Vec<f32>]) -> Result<()> {
        self.search = None;
        self.events.push(HomingEvent::GaveUp { step: self.steps, node: self.target.node });
        self.give_up_target()?;
        if self.target.node != 0 || !self.searched_home {
            self.localize_any(query)?;
        }
        Ok(())
    }

    /// Gives the target up: moves on to the next node by dead reckoning; at the start, which has
    /// no next node, the agent heads for its believed centre and stops there unlocalised.
    fn give_up_target(&mut self) -> Result<()> {
        if self.target.node == 0 {
            self.searched_home = true;
            self.cycles_on_target = 0;
            return Ok(());
        }
        self.advance_target()
    }

    fn current_goal(&self) -> (f64, f64) {
        self.search.as_ref().and_then(|s| s.front().copied()).unwrap_or((0.0, 0.0))
    }
}

impl Homer for NodeHoming<'_> {
    fn act_with(&mut self, sensor: &mut dyn Sensor, bumped: bool) -> Result<Action> {
        if let Some(a) = self.last {
            let (fwd, dyaw) = a.nominal();
            let moved = if bumped { 0.0 } else { fwd };
            self.belief = self.belief.advanced(moved, dyaw);
            self.yaw_var += self.config.yaw_sigma_per_action_rad.powi(2);
            if moved > 0.0 {
                self.sigma_m += self.config.sigma_per_step_m;
                self.bumps_in_row = 0;
                self.last_free_yaw = self.belief.yaw;
            }
            // A turn's drift may touch what the agent stands against; the turn itself happened,
            // so only a blocked forward step counts as hitting something.
            if bumped && a == Action::MoveForward {
                self.events.push(HomingEvent::Bump { step: self.steps });
                self.queue.clear();
                self.bumps_in_row += 1;
                self.mark_bump();
            }
        }
        if self.steps + 1 >= self.budget {
            return Ok(self.stop("budget"));
        }
        let action = match self.queue.pop_front() {
            Some(a) => a,
            None => self.cycle(sensor.observe()?)?,
        };
        if action != Action::Stop {
            self.last = Some(action);
            self.steps += 1;
        }
        Ok(action)
    }

    fn believed_pose(&self) -> Se2 {
        self.memory.nodes[self.target.node].pose.compose(&self.belief)
    }

    fn believed_in_node(&self) -> Option<(usize, Se2)> {
        Some((self.target.node, self.belief))
    }

    fn events(&self) -> &[HomingEvent] {
        &self.events
    }
}
