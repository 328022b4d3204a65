//! Homing by nodes ([`NodeHoming`], paper §III-D): the belief in the target node's frame, its
//! localisation against the target's map (or the node last reached), the reached, search and
//! give-up decisions, and A* plans on the target's map overlaid with the current view and the
//! bump marks (the homing module's docs describe each decision).

use super::{Clearance, Homer, HomingConfig, HomingEvent, Localization, Sensor, StopReason, View};
use crate::error::{NavError, Result};
use crate::memory::Memory;
use crate::memory::{integrate_rig, rig_map, rig_views};
use crate::planner::{CellState, PlannerConfig, plan};
use std::borrow::Cow;
use std::collections::VecDeque;
use std::sync::Arc;
use tlo2m_core::{Action, FORWARD_STEP_M, FloorPoint, LocalGrid, Se2, TURN_STEP_RAD, wrap_angle};
use tlo2m_mapping::{Channel, FeatureMode, MatchingFeatures, O2m, O2mBuilder, PanoramaView};
use tlo2m_matching::{MatchConfig, Matcher, PreparedMap};
use tlo2m_sequence::{PinholeObservation, PinholeRig};

/// Bumps in a row after which the agent turns away instead of following its plan.
const ESCAPE_AFTER_BUMPS: usize = 2;

/// Radius factors of the later planning attempts when the first finds no path: the agent
/// pressed against an obstacle after a bump starts inside the inflated obstacle, and a door can
/// be narrowed by noisy cells or bump marks; a plan through a gap too narrow ends in a bump that
/// marks it, which beats heading straight for the goal through a wall.
const TIGHT_RADIUS_FACTORS: [f64; 2] = [0.6, 0.3];

/// Turns away from a step that would touch something seen, in a row, before the agent takes
/// the step anyway and lets the bumper decide (a plan that keeps asking for it knows no other way).
const MAX_SAFETY_TURNS: usize = 2;

/// The path follower aims at the path's point this far ahead of the nearest one, metres.
const LOOKAHEAD_M: f64 = 0.5;

/// … and this close when that cuts a corner into something seen (the step failed the safety
/// check), metres.
const SHORT_LOOKAHEAD_M: f64 = 0.15;

/// A goal the agent cannot step towards safely counts as reached this many times its reach.
const BLOCKED_REACH_FACTOR: f64 = 1.5;

/// The long way round is taken only when its drifts pass this much farther from what the robot
/// saw than the short way's, metres.
const CLOSER_TURN_GAIN_M: f64 = 0.02;

/// The long way round a turn costs at most this many more turns than the short way.
const MAX_EXTRA_SAFETY_TURNS: usize = 6;

/// Bumps whose marks are kept (the oldest go first): marks are placed at the belief of their
/// time, and old ones, placed by an older and worse belief, can close a door.
const MAX_BUMP_MARKS: usize = 12;

/// Rig frames fused into the view the agent localises and plans with, for one camera: its last
/// frames, carried to now along their registered chain, so that a forward camera that has turned
/// round has seen round; a rig of several cameras fuses [`RIG_FUSED_IMAGES`] images. Chosen on
/// the training houses (`tlo2m bench --scenes train --episodes 3 --seed 11 --methods tlo2m
/// --camera pinhole|rig`, walks integrated at dead-reckoned poses): one forward camera homed
/// 0.283 / 0.417 / 0.383 with 12 / 24 / 36 frames; front and back 0.917 / 0.883 / 0.883 with
/// 12 / 24 / 36 images (6, 12, 18 frames), and on seed 12 0.933 with 12 images against 0.900 with
/// 24.
const SINGLE_CAMERA_FUSED_FRAMES: usize = 24;

/// Camera images a rig of several cameras fuses (see [`SINGLE_CAMERA_FUSED_FRAMES`]).
const RIG_FUSED_IMAGES: usize = 12;

/// The frames of a rig of `cameras` fused into the agent's view.
fn fused_frames(cameras: usize) -> usize {
    if cameras <= 1 { SINGLE_CAMERA_FUSED_FRAMES } else { RIG_FUSED_IMAGES.div_ceil(cameras) }
}

/// A rig frame is registered against the one before it (visual odometry) when the match is at
/// least this confident …
const STEP_MIN_CONFIDENCE: f32 = 0.05;

/// … and lies within this of the step's nominal motion, metres …
const STEP_GATE_M: f64 = 0.15;

/// … and within this of its nominal turn, radians (a turn's noise is at most ±20 % of 30°).
const STEP_YAW_GATE_RAD: f64 = 0.175;

/// Largest translation searched when registering a rig frame against the one before, metres.
const STEP_SEARCH_M: f64 = 0.6;

/// A rig frame kept for fusing: its images (depth and masks; colour is not mapped), its pose
/// along the frames' registered chain (odometry frame), the nominal odometry when it was taken,
/// and the step.
struct RecentView {
    pose: Se2,
    nominal: Se2,
    step: usize,
    frame: Vec<PinholeObservation>,
}

/// The target node's map, decoded, with what the planner and matcher need of it.
struct TargetMap {
    node: usize,
    map: O2m,
    prepared: PreparedMap,
}

/// A match no tier accepted, kept for a consensus: the pose it gave (target frame) and the
/// odometry when it was made.
struct RecentMatch {
    pose: Se2,
    odometry: Se2,
    step: usize,
}

/// Homing through the nodes of a TLO2M (see the module docs).
pub struct NodeHoming<'m> {
    /// Borrowed by the CLI and the benchmark; owned where no one can lend it (the Python
    /// bindings).
    memory: Cow<'m, Memory>,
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
    /// The step of the last accepted match.
    last_fix_step: Option<usize>,
    /// A node was searched for and not found since the last accepted match.
    lost: bool,
    cycles_on_target: usize,
    /// The start was searched for and not found: the agent stops at its believed centre.
    searched_home: bool,
    /// Sub-goals of a search around the target (target frame), when searching.
    search: Option<VecDeque<(f64, f64)>>,
    /// Where the bumper fired, target frame.
    bumps: Vec<(f64, f64)>,
    /// Matches no tier accepted, for a consensus.
    recent: VecDeque<RecentMatch>,
    /// Confident matches the gates refused, for a relocalisation.
    confident: VecDeque<RecentMatch>,
    /// Steps of the matches accepted by a tier or a consensus over the last `consensus_actions`
    /// actions: how well the belief is confirmed, against a relocalisation.
    confirmations: VecDeque<usize>,
    /// What the robot saw lately, and the safety checks against it.
    clearance: Clearance,
    /// Turns away from an unsafe step since the last forward step.
    safety_turns: usize,
    /// The memory's pinhole rig, when its frames were pinhole images (the agent then takes a
    /// frame every step and fuses the last ones, see [`fused_frames`]).
    rig: Option<PinholeRig>,
    /// The step of the last frame taken and its own O2M.
    seen: Option<(usize, Arc<O2m>)>,
    /// The last rig frames, newest last.
    recent_views: VecDeque<RecentView>,
    /// The matching features (occupancy) of the last rig frame, and the matcher that registers
    /// the next frame against them.
    step_features: Option<MatchingFeatures>,
    step_matcher: Option<Matcher>,
    /// The step of the last frame and the O2M the agent localises and plans with (the frame's
    /// own, or for a rig its recent frames fused; shared, not copied: a map is 1 MB).
    looked: Option<(usize, Arc<O2m>)>,
    /// The last plan's waypoints and goal (target frame).
    path: Option<(Vec<FloorPoint>, FloorPoint)>,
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

/// How many of `matches`, made `consensus_baseline_m` or more from where the odometry is now and
/// carried to now by it, give `pose` within `consensus_m` and `consensus_yaw_rad`.
fn agreeing(matches: &VecDeque<RecentMatch>, pose: Se2, odometry: Se2, config: &HomingConfig) -> usize {
    matches
        .iter()
        .filter(|c| c.odometry.distance_to(&odometry) >= config.consensus_baseline_m)
        .filter(|c| {
            let carried = c.pose.compose(&c.odometry.inverse().compose(&odometry));
            carried.distance_to(&pose) <= config.consensus_m
                && wrap_angle(carried.yaw - pose.yaw).abs() <= config.consensus_yaw_rad
        })
        .count()
}

/// Forgets the `matches` older than `consensus_actions`, counts those that agree with `pose`
/// ([`agreeing`]), and keeps `pose` among them; returns the count.
fn remember_agreeing(
    matches: &mut VecDeque<RecentMatch>,
    pose: Se2,
    odometry: Se2,
    step: usize,
    config: &HomingConfig,
) -> usize {
    let oldest = step.saturating_sub(config.consensus_actions);
    matches.retain(|c| c.step >= oldest);
    let agree = agreeing(matches, pose, odometry, config);
    matches.push_back(RecentMatch { pose, odometry, step });
    agree
}

fn occupancy_planes(map: &O2m, mode: FeatureMode) -> (Vec<Vec<f32>>, Vec<f32>) {
    let f = map.matching_channels(mode);
    (f.channels, f.weights)
}

impl NodeHoming<'static> {
    /// [`NodeHoming::new`] owning its memory.
    pub fn owning(memory: Memory, config: HomingConfig) -> Result<Self> {
        Self::with(Cow::Owned(memory), config)
    }
}

impl<'m> NodeHoming<'m> {
    /// An agent standing where `memory`'s walk ended.
    pub fn new(memory: &'m Memory, config: HomingConfig) -> Result<Self> {
        Self::with(Cow::Borrowed(memory), config)
    }

    fn with(memory: Cow<'m, Memory>, config: HomingConfig) -> Result<Self> {
        let last = memory
            .nodes
            .len()
            .checked_sub(1)
            .ok_or_else(|| NavError::Config("the memory has no nodes: nothing to home with".into()))?;
        let grid = memory.config.o2m.grid;
        let mut matcher = Matcher::new(grid, config.matcher.clone()).map_err(NavError::mapping)?;
        let features = memory.method.features();
        let target = Self::load_target(&memory, last, features, &mut matcher)?;
        let belief = memory.nodes[last].pose.inverse().compose(&memory.end_pose);
        let rig = memory.rig();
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
            last_fix_step: None,
            lost: false,
            cycles_on_target: 0,
            searched_home: false,
            search: None,
            bumps: Vec::new(),
            recent: VecDeque::new(),
            confident: VecDeque::new(),
            confirmations: VecDeque::new(),
            clearance: Clearance::new(config.safety, config.planner.agent_radius_m),
            safety_turns: 0,
            rig,
            seen: None,
            recent_views: VecDeque::new(),
            step_features: None,
            step_matcher: None,
            looked: None,
            path: None,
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
        let mut map = memory.nodes[node].map.to_o2m().map_err(NavError::mapping)?;
        if memory.pinhole.is_some() {
            // A camera that looks one way saw, near a node, what lies ahead of it on the walk;
            // walking back it looks at what the walk saw from the node before. The neighbours'
            // maps, placed through the nodes' poses, fill the target's in.
            let nodes = &memory.nodes;
            for nb in [node.checked_sub(1), Some(node + 1).filter(|&n| n < nodes.len())].into_iter().flatten()
            {
                let other = nodes[nb].map.to_o2m().map_err(NavError::mapping)?;
                let pose = nodes[node].pose.inverse().compose(&nodes[nb].pose);
                map.integrate_map(&other, pose).map_err(NavError::mapping)?;
            }
        }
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

    fn stop(&mut self, reason: StopReason) -> Action {
        self.events.push(HomingEvent::Stop { step: self.steps, reason });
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
        let node = map.node;
        let pose_in_target = to_target.compose(&m.reference_from_query);
        let innovation = pose_in_target.distance_to(&self.belief);
        let yaw_innovation = wrap_angle(pose_in_target.yaw - self.belief.yaw).abs();
        let gate = self.config.gate_m + self.config.gate_sigmas * self.sigma_m;
        let strong_gate = self.config.strong_gate_m + self.config.gate_sigmas * self.sigma_m;
        let yaw_gate = self.config.yaw_gate_rad + self.config.gate_sigmas * self.yaw_var.sqrt();
        // A lost agent's belief is no prior to lean on: only a confident match finds it again.
        let lost = self.config.strict_when_lost && self.lost;
        let accepted = m.score > 0.0
            && yaw_innovation <= yaw_gate
            && ((!lost
                && m.confidence >= self.config.weak_confidence
                && innovation <= self.config.weak_gate_m)
                || (!lost && m.confidence >= self.config.min_confidence && innovation <= gate)
                || (m.confidence >= self.config.strong_confidence && innovation <= strong_gate));
        let consensus = !accepted
            && m.score > 0.0
            && yaw_innovation <= yaw_gate
            && m.confidence >= self.config.consensus_confidence
            && innovation <= self.config.consensus_gate_m
            && self.agrees_with_recent(pose_in_target);
        let relocalised = !accepted
            && !consensus
            && m.score > 0.0
            && self.config.relocalise_matches > 0
            && m.confidence >= self.config.relocalise_confidence
            && self.agrees_with_confident(pose_in_target)
            && !self.confirmed();
        if accepted || consensus {
            self.confirmations.push_back(self.steps);
        }
        let accepted = accepted || consensus || relocalised;
        self.events.push(HomingEvent::Match {
            step: self.steps,
            node,
            fallback,
            score: m.score,
            confidence: m.confidence,
            pose: m.reference_from_query,
            innovation_m: innovation,
            accepted,
            consensus,
            relocalised,
        });
        Ok(accepted.then_some(pose_in_target))
    }

    /// Whether at least `relocalise_matches` confident matches the gates refused, made
    /// `consensus_baseline_m` or more away and carried to now by the odometry, agree with
    /// `pose` (target frame); `pose` joins them.
    fn agrees_with_confident(&mut self, pose: Se2) -> bool {
        let (odometry, step) = (self.clearance.odometry(), self.steps);
        remember_agreeing(&mut self.confident, pose, odometry, step, &self.config)
            >= self.config.relocalise_matches
    }

    /// Whether `relocalise_unless_confirmed` or more matches a tier or a consensus accepted
    /// over the last `consensus_actions` actions confirm the belief (forgetting older ones).
    fn confirmed(&mut self) -> bool {
        let oldest = self.steps.saturating_sub(self.config.consensus_actions);
        while self.confirmations.front().is_some_and(|&s| s < oldest) {
            self.confirmations.pop_front();
        }
        let n = self.config.relocalise_unless_confirmed;
        n > 0 && self.confirmations.len() >= n
    }

    /// Whether at least `consensus_matches` matches made `consensus_baseline_m` or more away,
    /// carried to now by the odometry, agree with `pose` (target frame); `pose` joins them.
    fn agrees_with_recent(&mut self, pose: Se2) -> bool {
        if self.config.consensus_matches == 0 {
            return false;
        }
        let (odometry, step) = (self.clearance.odometry(), self.steps);
        remember_agreeing(&mut self.recent, pose, odometry, step, &self.config)
            >= self.config.consensus_matches
    }

    /// Searched for a node and did not find it, or too uncertain, since the last fix.
    fn is_lost(&self) -> bool {
        self.lost || self.sigma_m > self.config.lost_sigma_m
    }

    /// A match was accepted: the agent tracks again.
    fn fixed(&mut self) {
        self.last_fix_step = Some(self.steps);
        self.lost = false;
    }

    /// Localises against the target, else the node last reached; `None`: no frame to match.
    fn localize_any(&mut self, query: Option<&[Vec<f32>]>) -> Result<bool> {
        let Some(query) = query else { return Ok(false) };
        let (sigma_fix, yaw_var_fix) = (self.config.sigma_fix_m, self.config.yaw_sigma_fix_rad.powi(2));
        if let Some(p) = self.localize(query, false)? {
            self.localized_on_target = true;
            self.fixed();
            self.belief = p;
            self.sigma_m = sigma_fix;
            self.yaw_var = yaw_var_fix;
            return Ok(true);
        }
        let Some(p) = self.localize(query, true)? else { return Ok(false) };
        self.fixed();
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
        let next = Self::load_target(&self.memory, to, self.features, &mut self.matcher)?;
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
        for m in self.recent.iter_mut().chain(self.confident.iter_mut()) {
            m.pose = t_from.compose(&m.pose);
        }
        self.previous = Some(std::mem::replace(&mut self.target, next));
        self.localized_on_target = false;
        self.cycles_on_target = 0;
        self.search = None;
        Ok(())
    }

    /// The planning grid on `g` (target frame, centred on the target's centre): the target's
    /// map — on any grid but its own, over the previous node's map placed through their edge —
    /// overlaid with the current map at the belief (if any), what the robot saw lately and the
    /// bump marks.
    fn planning_cells(&self, g: &LocalGrid, current: Option<&O2m>) -> Vec<CellState> {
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
        let own_grid = *g == self.grid;
        let mut cells: Vec<CellState> = if own_grid {
            // The plan of every cycle: the target's cells as they are.
            self.target.map.plane(Channel::Occupancy).iter().map(|&l| state(l)).collect()
        } else {
            vec![CellState::Unknown; g.len()]
        };
        // A map's known cells, placed by `pose` (its frame in the target's); `over` decides
        // whether a known cell replaces what is there.
        let mut paint = |map: &O2m, pose: &Se2, over: &dyn Fn(CellState, CellState) -> bool| {
            let occ = map.plane(Channel::Occupancy);
            let mg = *map.grid();
            for r in 0..mg.height {
                for c in 0..mg.width {
                    let s = state(occ[r * mg.width + c]);
                    if s == CellState::Unknown {
                        continue;
                    }
                    let (x, z) = mg.center(c, r);
                    let p = pose.transform_point([x, z]);
                    if let Some((tc, tr)) = g.cell_of(p[0], p[1]) {
                        let i = tr * g.width + tc;
                        if over(s, cells[i]) {
                            cells[i] = s;
                        }
                    }
                }
            }
        };
        if !own_grid {
            if let Some(prev) = &self.previous {
                paint(&prev.map, &self.edge_to_prev(prev.node), &|_, _| true);
            }
            // The target's map is the one the belief is in; the previous one only fills its gaps.
            paint(&self.target.map, &Se2::IDENTITY, &|_, _| true);
        }
        // What the agent sees now is fresher than the node's memory.
        if let Some(current) = current {
            paint(current, &self.belief, &|s, was| s == CellState::Occupied || was == CellState::Unknown);
        }
        // What it saw lately, where it saw it.
        let seen = self.clearance.obstacles_in(&self.belief);
        for [x, z] in seen.chain(self.bumps.iter().map(|&(x, z)| [x, z])) {
            if let Some((c, r)) = g.cell_of(x, z) {
                cells[r * g.width + c] = CellState::Occupied;
            }
        }
        cells
    }

    /// Turns a path (target frame) into actions from the belief: face a point `lookahead_m`
    /// along the path within 15°, else turn towards it; stop after `forward_steps_per_plan`
    /// forward steps or at the goal.
    fn actions_along(&self, waypoints: &[FloorPoint], goal: FloorPoint, lookahead_m: f64) -> Vec<Action> {
        let mut pose = self.belief;
        let mut out = Vec::new();
        let mut forwards = 0;
        let reach = self.reach_now() * 0.5;
        while forwards < self.config.forward_steps_per_plan && out.len() < 16 {
            let here = FloorPoint::new(pose.x, pose.z);
            let d_goal = here.distance(goal);
            if d_goal < reach.max(0.5 * FORWARD_STEP_M) {
                break;
            }
            // The nearest waypoint, then the first one lookahead_m beyond it (or the goal).
            let nearest = waypoints
                .iter()
                .enumerate()
                .min_by(|a, b| here.distance(*a.1).total_cmp(&here.distance(*b.1)))
                .map_or(0, |(i, _)| i);
            let aim = waypoints[nearest..]
                .iter()
                .find(|p| here.distance(**p) >= lookahead_m.min(d_goal))
                .copied()
                .unwrap_or(goal);
            let want = (-(aim.x - here.x)).atan2(-(aim.z - here.z));
            let diff = wrap_angle(want - pose.yaw);
            if out.is_empty()
                && diff.abs() > TURN_STEP_RAD / 2.0
                && let Some((turn, n)) = self.turn_round_the_other_way(diff)
            {
                // The short way round drifts into something: the long way, then look again.
                out.extend(std::iter::repeat_n(turn, n));
                break;
            }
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

    /// Takes this step's frame (once a step): its own O2M, its obstacles remembered, and for a
    /// rig the frame kept for fusing; `None` when the step has no frame ([`View::Dropped`]).
    fn see(&mut self, view: View<'_>) -> Result<Option<Arc<O2m>>> {
        if let Some((step, map)) = &self.seen
            && *step == self.steps
        {
            return Ok(Some(Arc::clone(map)));
        }
        let config = self.memory.config.o2m;
        let own = match (view, &self.rig) {
            (View::Dropped, _) => return Ok(None),
            (View::Panorama(obs), None) => {
                let view =
                    PanoramaView::from_observation(obs, &self.memory.camera).map_err(NavError::mapping)?;
                self.builder.from_panorama(config, &view).map_err(NavError::mapping)?
            }
            (View::Pinhole(frame), Some(rig)) => {
                let own = rig_map(&mut self.builder, config, &rig_views(rig, frame)?)?;
                let kept =
                    frame.iter().map(|o| PinholeObservation { rgb: Vec::new(), ..o.clone() }).collect();
                let keep = fused_frames(rig.len());
                let pose = self.register_step(&own)?;
                if self.recent_views.len() >= keep {
                    self.recent_views.pop_front();
                }
                let nominal = self.clearance.odometry();
                self.recent_views.push_back(RecentView { pose, nominal, step: self.steps, frame: kept });
                own
            }
            (View::Panorama(_), Some(_)) => {
                return Err(NavError::Config(
                    "a panorama given to an agent whose map was built from pinhole frames".into(),
                ));
            }
            (View::Pinhole(_), None) => {
                return Err(NavError::Config(
                    "pinhole images given to an agent whose map was built from panoramas".into(),
                ));
            }
        };
        self.clearance.observed(&own, self.config.occupied_log_odds);
        let own = Arc::new(own);
        self.seen = Some((self.steps, Arc::clone(&own)));
        Ok(Some(own))
    }

    /// Registers the map of this step's rig frame against the last frame's (visual odometry)
    /// and returns the frame's pose along the chain of registered frames. When the last frame
    /// was taken the step before and the match is accepted (confident, and within the gates of
    /// the step's nominal motion), the belief takes the measured motion instead of the nominal
    /// one: a turn's noise (up to ±6° a turn) is what smears the fused frames and drifts the
    /// belief most.
    fn register_step(&mut self, own: &O2m) -> Result<Se2> {
        let features = own.matching_channels(FeatureMode::OccupancyOnly);
        let nominal = self.clearance.odometry();
        let (Some(prev), Some(prev_features)) = (self.recent_views.back(), self.step_features.take()) else {
            self.step_features = Some(features);
            return Ok(nominal);
        };
        let nominal_step = prev.nominal.inverse().compose(&nominal);
        let (prev_pose, consecutive) = (prev.pose, prev.step + 1 == self.steps);
        let matcher = match &mut self.step_matcher {
            Some(m) => m,
            None => {
                let config =
                    MatchConfig { max_translation_m: Some(STEP_SEARCH_M), ..self.config.matcher.clone() };
                self.step_matcher.insert(Matcher::new(self.grid, config).map_err(NavError::mapping)?)
            }
        };
        let m = matcher
            .match_maps(&prev_features.channel_slices(), &features.channel_slices(), &prev_features.weights)
            .map_err(NavError::mapping)?;
        let found = m.reference_from_query;
        let accepted = m.score > 0.0
            && m.confidence >= STEP_MIN_CONFIDENCE
            && found.distance_to(&nominal_step) <= STEP_GATE_M
            && wrap_angle(found.yaw - nominal_step.yaw).abs() <= STEP_YAW_GATE_RAD;
        self.step_features = Some(features);
        if !accepted {
            return Ok(prev_pose.compose(&nominal_step));
        }
        if consecutive {
            self.belief = self.belief.compose(&nominal_step.inverse()).compose(&found);
        }
        Ok(prev_pose.compose(&found))
    }

    /// The O2M the agent localises and plans with at this step (built once a step): the frame's
    /// own, or for a rig its last frames ([`fused_frames`]) fused along their registered chain;
    /// `None` when the step has no frame.
    fn look(&mut self, view: View<'_>) -> Result<Option<Arc<O2m>>> {
        if let Some((step, map)) = &self.looked
            && *step == self.steps
        {
            return Ok(Some(Arc::clone(map)));
        }
        let Some(own) = self.see(view)? else { return Ok(None) };
        let current = match &self.rig {
            None => own,
            Some(rig) => {
                let mut fused = Arc::unwrap_or_clone(own);
                let now = self.recent_views.back().map_or(Se2::IDENTITY, |v| v.pose);
                let now_from_chain = now.inverse();
                let older = self.recent_views.len().saturating_sub(1);
                for recent in self.recent_views.iter().take(older) {
                    let now_from_then = now_from_chain.compose(&recent.pose);
                    let views = rig_views(rig, &recent.frame)?;
                    integrate_rig(&mut self.builder, &mut fused, &views, |yaw| now_from_then.compose(&yaw))?;
                }
                Arc::new(fused)
            }
        };
        self.looked = Some((self.steps, Arc::clone(&current)));
        Ok(Some(current))
    }

    /// One localise–decide–plan cycle; returns the first action of the new plan. Without a
    /// frame it decides and plans on dead reckoning and its maps alone.
    fn cycle(&mut self, view: View<'_>) -> Result<Action> {
        let current = self.look(view)?;
        let query = current.as_deref().map(|c| occupancy_planes(c, self.features).0);
        let query = query.as_deref();
        self.localize_any(query)?;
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
                    self.end_search(query)?;
                }
                continue;
            }
            if d >= self.reach_now() {
                break;
            }
            let searched = self.target.node == 0 && self.searched_home;
            // A node reached while the agent tracks (a match taken lately, on it or the node
            // before) needs no search: the belief is good, the node merely gave no match of its
            // own (no frame came, or dense nodes pass by faster than frames are matched). The
            // start, where the agent stops, is always looked for.
            let tracking =
                self.target.node != 0 && matches!(self.localization(), Localization::Tracking { .. });
            if !self.localized_on_target && !searched && !tracking && self.config.search_radius_m > 0.0 {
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
                    StopReason::Home
                } else if self.is_lost() {
                    StopReason::Lost
                } else {
                    StopReason::HomeByDeadReckoning
                }));
            }
            self.advance_target()?;
            self.localize_any(query)?;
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
        self.replan(current.as_deref())
    }

    /// Plans from the belief to the current goal on the target's map overlaid with `current`
    /// (when the step has a frame), what was seen lately and the bump marks; queues the plan's
    /// first actions and returns the first.
    fn replan(&mut self, current: Option<&O2m>) -> Result<Action> {
        if self.clearance.config().enabled {
            self.map_obstacles_near();
        }
        let goal = FloorPoint::from(self.current_goal());
        let cells = self.planning_cells(&self.grid, current);
        let start = FloorPoint::new(self.belief.x, self.belief.z);
        // No path with the agent's radius (pressed against an obstacle after a bump, or a door
        // narrowed by noisy cells): try again with a smaller disc before heading straight.
        // With the safety layer, first with a margin beyond the radius.
        let radius = self.config.planner.agent_radius_m;
        let margin =
            if self.clearance.config().enabled { self.clearance.config().plan_margin_m } else { 0.0 };
        let wide = (margin > 0.0).then_some(radius + margin);
        let radii = || wide.into_iter().chain([radius]).chain(TIGHT_RADIUS_FACTORS.map(|f| radius * f));
        let attempt = |grid: &LocalGrid, cells: &[CellState]| {
            radii().find_map(|agent_radius_m| {
                plan(grid, cells, start, goal, &PlannerConfig { agent_radius_m, ..self.config.planner })
            })
        };
        let mut path = attempt(&self.grid, &cells);
        if path.is_none() && self.previous.is_some() {
            // The belief may lie beyond the target's map (a long edge) or the way out of it in
            // the previous node's: plan on both, on a grid twice the size.
            let both = LocalGrid::new(2 * self.grid.width, 2 * self.grid.height, self.grid.cell_m());
            path = attempt(&both, &self.planning_cells(&both, current));
        }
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
                Some(p) => self.actions_along(&p.waypoints, goal, LOOKAHEAD_M),
                None => self.actions_along(&[goal], goal, LOOKAHEAD_M),
            }
        };
        self.path = path.as_ref().map(|p| (p.waypoints.clone(), goal));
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

    /// A turn drifts forward a few centimetres along the heading it starts from: when turning by
    /// `diff` the short way round starts a turn from a heading whose drift may touch something
    /// the robot saw, and the long way round passes farther from it (and costs at most
    /// `MAX_EXTRA_SAFETY_TURNS` more turns), the long way's turn and count.
    fn turn_round_the_other_way(&self, diff: f64) -> Option<(Action, usize)> {
        if !self.clearance.config().enabled {
            return None;
        }
        let full = (std::f64::consts::TAU / TURN_STEP_RAD).round() as usize;
        let short = ((diff.abs() / TURN_STEP_RAD).round() as usize).clamp(1, full - 1);
        let long = full - short;
        if long > short + MAX_EXTRA_SAFETY_TURNS {
            return None;
        }
        let sign = diff.signum();
        // The first turn starts from the current heading either way; of the others, the way whose
        // drifts pass nearest to something is the one to avoid.
        let least = |dir: f64, n: usize| {
            (1..n)
                .map(|j| self.clearance.turn_clearance(dir * TURN_STEP_RAD * j as f64))
                .fold(f64::INFINITY, f64::min)
        };
        let keep = self.config.planner.agent_radius_m + self.clearance.config().contact_margin_m;
        let (short_least, long_least) = (least(sign, short), least(-sign, long));
        if short_least >= keep || long_least <= short_least + CLOSER_TURN_GAIN_M {
            return None;
        }
        let turn = if sign > 0.0 { Action::TurnRight } else { Action::TurnLeft };
        Some((turn, long))
    }

    /// Hands the safety layer the target map's obstacles (and the bump marks) within reach of a
    /// forward step of the belief.
    fn map_obstacles_near(&mut self) {
        let g = self.grid;
        let thr = self.config.occupied_log_odds;
        let occ = self.target.map.plane(Channel::Occupancy);
        let safety = self.clearance.config();
        let reach = self.config.planner.agent_radius_m + safety.margin_m + safety.max_step_m;
        let (bx, bz) = (self.belief.x, self.belief.z);
        let mut near = Vec::new();
        let lo = g.cell_of(bx - reach, bz - reach);
        let hi = g.cell_of(bx + reach, bz + reach);
        if let (Some((c0, r0)), Some((c1, r1))) = (lo, hi) {
            for r in r0.min(r1)..=r0.max(r1) {
                for c in c0.min(c1)..=c0.max(c1) {
                    if occ[r * g.width + c] > thr {
                        let (x, z) = g.center(c, r);
                        near.push([x, z]);
                    }
                }
            }
        }
        near.extend(self.bumps.iter().map(|&(x, z)| [x, z]));
        self.clearance.set_mapped(&self.belief, near);
    }

    /// The plan's step failed the safety check twice: near the goal, the goal counts as reached
    /// (a step would overshoot it into what lies beyond), unless the goal is the start and the
    /// step touches nothing (the agent stops after it: no turn needs the margin); elsewhere the path is followed more
    /// tightly, which turns the corner the step cut. Returns the action to check instead.
    fn closer_look(&mut self) -> Result<Action> {
        let here = FloorPoint::new(self.belief.x, self.belief.z);
        let goal = FloorPoint::from(self.current_goal());
        if self.search.is_none() && here.distance(goal) < BLOCKED_REACH_FACTOR * self.reach_now() {
            self.queue.clear();
            if self.target.node == 0 && self.clearance.forward_is_clear() {
                // The last step home: no turn follows it, so it needs no margin for one.
                return Ok(Action::MoveForward);
            }
            self.events.push(HomingEvent::Reached {
                step: self.steps,
                node: self.target.node,
                localized: self.localized_on_target,
            });
            if self.target.node == 0 {
                let reason = if self.localized_on_target { StopReason::Home } else { StopReason::Lost };
                return Ok(self.stop(reason));
            }
            self.advance_target()?;
            let current = self.looked.as_ref().map(|(_, m)| Arc::clone(m));
            if let Some(current) = current {
                let (query, _) = occupancy_planes(&current, self.features);
                self.localize_any(Some(&query))?;
                return self.replan(Some(&current));
            }
            return Ok(Action::MoveForward);
        }
        let Some((waypoints, goal)) = self.path.clone() else { return Ok(Action::MoveForward) };
        let actions = self.actions_along(&waypoints, goal, SHORT_LOOKAHEAD_M);
        self.queue = actions.into();
        Ok(self.queue.pop_front().unwrap_or(Action::MoveForward))
    }

    /// A search ended without a fix: the node is given up.
    fn end_search(&mut self, query: Option<&[Vec<f32>]>) -> Result<()> {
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
        if !self.localized_on_target {
            self.lost = true;
        }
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
            self.clearance.moved(moved, dyaw);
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
            // Out of actions: lost unless a match said recently where it stands.
            let tracking = matches!(self.localization(), Localization::Tracking { .. });
            let reason = if tracking { StopReason::Budget } else { StopReason::Lost };
            return Ok(self.stop(reason));
        }
        if self.rig.is_some() {
            // A partial view sees little of what is round the robot: every step's frame is kept.
            self.see(sensor.observe()?)?;
        }
        let mut looked = false;
        let mut action = match self.queue.pop_front() {
            Some(a) => a,
            None => {
                looked = true;
                self.cycle(sensor.observe()?)?
            }
        };
        let safety = *self.clearance.config();
        let stale = self.looked.as_ref().is_none_or(|(s, _)| self.steps - s > safety.max_frame_age_actions);
        if action == Action::MoveForward && safety.enabled && stale {
            // What the robot remembers is too old to step on: a fresh frame for the check.
            self.look(sensor.observe()?)?;
        }
        if action == Action::MoveForward && safety.enabled && !looked {
            // The plan came from the queue: the belief has moved since its cycle placed these.
            self.map_obstacles_near();
        }
        if action == Action::MoveForward && safety.enabled && !self.clearance.forward_is_safe() {
            // A step into something seen lately: look again (unless this step looked already)
            // and re-plan with what the robot sees; if the new plan too starts with such a
            // step, turn towards the freer side instead.
            self.queue.clear();
            let look = !looked && self.looked.as_ref().is_none_or(|(s, _)| *s != self.steps);
            if look {
                // A second look on the way, not a new attempt at the node.
                let cycles = self.cycles_on_target;
                action = self.cycle(sensor.observe()?)?;
                self.cycles_on_target = self.cycles_on_target.min(cycles.max(1));
            }
            if action == Action::MoveForward && !self.clearance.forward_is_safe() {
                action = self.closer_look()?;
            }
            let turn = action == Action::MoveForward
                && !self.clearance.forward_is_safe()
                && !self.clearance.forward_is_clear()
                && self.safety_turns < MAX_SAFETY_TURNS;
            if turn {
                self.queue.clear();
                self.safety_turns += 1;
                action =
                    if self.clearance.freer_side_is_left() { Action::TurnLeft } else { Action::TurnRight };
            }
            self.events.push(HomingEvent::Unsafe { step: self.steps, looked: look, turned: turn });
        }
        if action == Action::MoveForward {
            self.safety_turns = 0;
        }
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

    fn localization(&self) -> Localization {
        let sigma_m = self.sigma_m;
        let recent = self.last_fix_step.is_some_and(|s| self.steps - s <= self.config.tracking_actions);
        if self.is_lost() {
            Localization::Lost { sigma_m }
        } else if recent {
            Localization::Tracking { sigma_m }
        } else {
            Localization::Uncertain { sigma_m }
        }
    }
}
