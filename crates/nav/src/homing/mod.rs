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
//! bumper fired; when that gives no path, on the target's and the previous node's maps together
//! — and queues the first few actions of the plan. What the printed method leaves to
//! a real robot is decided here:
//! - a **bump** drops the queued actions, marks the cell ahead as an obstacle, and re-plans;
//! - a **match that is not confident** or falls outside the gate is not used (the belief walks on
//!   by dead reckoning), and the node last reached is tried instead;
//! - **matches that agree**: a match no confidence tier accepts is still taken when two others,
//!   made from places at least 0.2 m away in the last 24 actions and carried to now by
//!   odometry, give the same pose within 0.1 m and 5° (and it lies within 0.75 m of the
//!   belief): the consensus that finds an agent again in a big, sparse room, where every single
//!   match is weak (frames from different places are independent evidence: an ambiguous map's
//!   wrong peak moves about as the robot moves, its right one stays put);
//! - **relocalisation**: a match of confidence 0.1 or more that the gates refuse, however far
//!   from the belief in position and heading, is taken when two others like it, made at least
//!   0.2 m away in the last 24 actions and carried to now by odometry, give the same pose within
//!   0.1 m and 5°: the belief is wrong outright (the robot was carried off, or slipped), and
//!   every confident match then disagrees with it the same way — unless four or more matches
//!   accepted over those 24 actions confirm the belief (a repeated room's peak that stays put
//!   does not outweigh them);
//! - a **node that is not found** — its centre reached by belief without a single accepted match
//!   since it became the target, while the agent does not track (no match taken in its last 10
//!   actions) — is searched for around its expected position (a ring of sub-goals), then given
//!   up: the agent moves on to the next node by dead reckoning; the start is searched for
//!   whenever it was not matched;
//! - the **budget**: the agent ends the run on its last allowed action (giving up: `lost`, or
//!   `budget` while still tracking), and gives up a node after `max_cycles_per_node` plan cycles;
//! - **safety**: every forward step is checked, before it is taken, against what the robot saw
//!   over its last actions and the target's map near the belief ([`Clearance`], the safety
//!   module's docs), and a step that fails is not taken;
//! - the **state** it reports each step ([`Localization`]): tracking, uncertain, or lost, after
//!   which it takes only confident matches and will not claim to be home by dead reckoning.
//!
//! The agent sees only its memory, its new observations, its bumper and the actions it commanded.

mod node;
mod replay;
mod safety;

pub use node::NodeHoming;
pub use replay::ReverseReplay;
pub use safety::{Clearance, SafetyConfig};

use crate::error::Result;
use crate::memory::Memory;
use crate::planner::PlannerConfig;
use serde::{Deserialize, Serialize};
use tlo2m_core::{Action, Se2};
use tlo2m_matching::MatchConfig;
use tlo2m_sequence::{Observation, PinholeObservation};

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
    /// An agent that gave a node up without a single accepted match on it accepts only matches
    /// of `strong_confidence` until one comes: its belief is no prior to lean on, and the lower
    /// tiers let another place's map in.
    pub strict_when_lost: bool,
    /// A match that no tier above accepts is accepted when at least this many matches of
    /// earlier steps agree with it (0: never): each carried to now by the odometry since, within
    /// `consensus_m` and `consensus_yaw_rad` of it. Frames from different places that all point
    /// at one pose are evidence that single low-confidence matches are not (a wrong peak of an
    /// ambiguous map moves about; the right one stays where the robot is).
    pub consensus_matches: usize,
    /// Lowest confidence of a match that takes part in a consensus; it must also lie within
    /// the heading gate and within `consensus_gate_m` of the belief.
    pub consensus_confidence: f32,
    /// See `consensus_confidence`, metres.
    pub consensus_gate_m: f64,
    /// See `consensus_matches`, metres.
    pub consensus_m: f64,
    /// Only matches made at least this far away (by odometry) count towards a consensus,
    /// metres: frames from one spot share their wrong peaks.
    pub consensus_baseline_m: f64,
    /// See `consensus_matches`, radians.
    pub consensus_yaw_rad: f64,
    /// Matches older than this many actions take no part in a consensus.
    pub consensus_actions: usize,
    /// A confident match that the gates refuse — of at least `relocalise_confidence`, however far
    /// from the belief in position and heading — is accepted when at least this many such
    /// matches of earlier steps, made from places `consensus_baseline_m` apart and carried to now
    /// by odometry, agree with it within `consensus_m` and `consensus_yaw_rad` (0: never). The
    /// belief may be wrong outright (the robot was carried off, or slipped), and then every
    /// confident match disagrees with it the same way: relocalisation, not tracking.
    pub relocalise_matches: usize,
    /// See `relocalise_matches`.
    pub relocalise_confidence: f32,
    /// No relocalisation while at least this many matches accepted over the last
    /// `consensus_actions` actions (by a tier or a consensus) confirm the belief: three
    /// agreeing matches against it do not outweigh more for it (a repeated room's consistent
    /// wrong peak, seen from a belief that is right). 0: relocalise whatever confirms the belief.
    pub relocalise_unless_confirmed: usize,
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
    /// The agent is [`Localization::Tracking`] while its last accepted match is at most this many
    /// actions old, [`Localization::Uncertain`] after.
    pub tracking_actions: usize,
    /// The agent is [`Localization::Lost`] once the standard deviation of its position passes
    /// this, metres (or once it searched for a node and did not find it).
    pub lost_sigma_m: f64,
    /// The safety layer: every step checked against what the robot saw lately.
    pub safety: SafetyConfig,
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
    /// needed it (seed 12's failures). The consensus came from the lost runs of seed 100 (right
    /// matches on the start, 0.01–0.03 m off, refused one by one for want of confidence): over
    /// the 700 episodes of seeds 11 (×5), 12, 13 and 100 (×10) it took success from 0.990 to
    /// 0.994; its 0.75 m gate keeps out the consistent wrong matches of another house's maps
    /// (the test of an agent handed them) and of repeated rooms (a consensus 1.2 m off). The
    /// relocalisation came from robots carried 1 m and turned 45° before homing (`--kidnap 1,45
    /// --scenes train --episodes 3 --seed 11`): 0.667 success without it, 0.867 with two agreeing
    /// matches of confidence 0.1 (its right matches lie mostly between 0.1 and 0.25, the strong
    /// tier); without the kidnap it took no match on those 60 episodes (the same steps in every
    /// one). A belief that 4 or more matches accepted over the last 24 actions confirm is not
    /// relocalised: of 138 relocalisations over training runs (seeds 11 and 12 × 5 with the
    /// kidnap, three methods; fault-free seed 13; seeds 11 and 13 under twice the noise) the 10
    /// wrong ones came 4 from a belief that 8–15 such matches confirmed (every one a failed
    /// run), 6 from one that none did; of the 128 right ones 123 came from a belief with no
    /// accepted match over that window, 3 with one, 1 with three, 1 with seven (a belief already
    /// 0.19 m from the truth). With the rule the kidnapped seed 12 gained one run for `tlo2m`,
    /// two for `tlo2m_no_class`, seed 11 homed the same, and the fault-free seed 13 gained its
    /// one failure (0.990 → 1.000). The heading's growth, 6° an action (here and in the
    /// memory's registration, `SelectionConfig`), is twice the protocol's noise: under twice
    /// the actuation noise
    /// (`--noise-multiplier 2`, seeds 11 × 3, 12 × 5 and 13 × 5 episodes, 260 in all) the
    /// protocol's 3° lost 13 runs — gates that refuse the right matches once the heading has
    /// drifted 30° in a few turns — and 4°, 5°, 6°, 8° lost 5, 4, 2 and 3; at the protocol's
    /// noise 6° fails the very episodes 3° fails on seeds 11, 12 and 13 (2 of 260).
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
            strict_when_lost: true,
            consensus_matches: 2,
            consensus_confidence: 0.01,
            consensus_gate_m: 0.75,
            consensus_m: 0.1,
            consensus_baseline_m: 0.2,
            consensus_yaw_rad: 5f64.to_radians(),
            consensus_actions: 24,
            relocalise_matches: 2,
            relocalise_confidence: 0.1,
            relocalise_unless_confirmed: 4,
            sigma_fix_m: 0.1,
            sigma_per_step_m: 0.05,
            yaw_gate_rad: 10f64.to_radians(),
            yaw_sigma_fix_rad: 2f64.to_radians(),
            yaw_sigma_per_action_rad: 6f64.to_radians(),
            search_radius_m: 0.5,
            max_cycles_per_node: 12,
            budget_actions: 0,
            occupied_log_odds: 0.1,
            tracking_actions: 10,
            lost_sigma_m: 1.0,
            safety: SafetyConfig::default(),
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
        /// Accepted because earlier matches agree with it (`HomingConfig::consensus_matches`).
        #[serde(default)]
        consensus: bool,
        /// Accepted against the belief because earlier confident matches agree with it
        /// (`HomingConfig::relocalise_matches`): the belief was wrong.
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        relocalised: bool,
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
    /// A forward step failed the safety check (it would end too close to something seen
    /// lately) and was not taken.
    Unsafe {
        /// Homing step.
        step: usize,
        /// Whether the agent took a frame to re-plan (it had not looked on this step yet).
        looked: bool,
        /// Whether it turned away instead (the new plan, too, began with an unsafe step).
        turned: bool,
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
        /// Why.
        reason: StopReason,
    },
}

/// Why a homing run ended. The first three claim "I am home" (a claim more than 1 m from the
/// start is a false stop); the last two admit the agent did not get there.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// At the start's centre by a belief that a match on the start fixed.
    Home,
    /// At the start's centre by dead reckoning: the start's map gave no accepted match, but the
    /// agent was not lost (no node given up since its last fix).
    HomeByDeadReckoning,
    /// `reverse_replay`'s actions are all replayed.
    Replayed,
    /// Gave up: lost (the start, or a node since the last fix, was searched for and not found),
    /// or the budget ran out while not [`Localization::Tracking`].
    Lost,
    /// Gave up: the action budget ran out before the agent believed it was home, while it was
    /// still tracking (it knew where it stood but could not get home in time).
    Budget,
}

impl StopReason {
    /// Whether the agent claims to be home.
    pub fn claims_home(self) -> bool {
        matches!(self, Self::Home | Self::HomeByDeadReckoning | Self::Replayed)
    }

    /// The name in the episode log (`home`, `lost`, …).
    pub fn name(self) -> &'static str {
        match self {
            Self::Home => "home",
            Self::HomeByDeadReckoning => "home_by_dead_reckoning",
            Self::Replayed => "replayed",
            Self::Lost => "lost",
            Self::Budget => "budget",
        }
    }
}

impl std::fmt::Display for StopReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How sure the agent is of where it stands, as a visual SLAM system reports its tracking state:
/// what a robot's supervisor reads before it trusts the agent's `Stop`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "state", rename_all = "snake_case")]
pub enum Localization {
    /// A match was accepted within the last [`HomingConfig::tracking_actions`] actions.
    Tracking {
        /// Standard deviation of the believed position, metres.
        sigma_m: f64,
    },
    /// Dead reckoning since the last accepted match.
    Uncertain {
        /// Standard deviation of the believed position, metres (it grows with every step).
        sigma_m: f64,
    },
    /// A node was searched for and not found, or the position's σ passed
    /// [`HomingConfig::lost_sigma_m`], and no match has been accepted since: the agent walks on
    /// by dead reckoning and will not claim to be home by it.
    Lost {
        /// Standard deviation of the believed position, metres.
        sigma_m: f64,
    },
}

impl Localization {
    /// The state's name: `tracking`, `uncertain` or `lost`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Tracking { .. } => "tracking",
            Self::Uncertain { .. } => "uncertain",
            Self::Lost { .. } => "lost",
        }
    }

    /// Standard deviation of the believed position, metres.
    pub fn sigma_m(self) -> f64 {
        match self {
            Self::Tracking { sigma_m } | Self::Uncertain { sigma_m } | Self::Lost { sigma_m } => sigma_m,
        }
    }
}

/// Where a homing agent's observations come from. The agent asks for one only on the steps it
/// looks (a localise–plan cycle; while it follows a plan, or replays actions, it does not), at
/// most once a step, so a robot's camera need grab a frame only then and a simulator render
/// only then. What the agent decides is the same as if it were handed every frame.
pub trait Sensor {
    /// This step's observation.
    fn observe(&mut self) -> Result<View<'_>>;
}

/// What a sensor gives the agent on a step it looks: a panorama, for a memory of panoramas, or
/// one frame of the memory's pinhole rig ([`crate::Memory::rig`]: one image per camera, in the
/// rig's order).
#[derive(Clone, Copy, Debug)]
pub enum View<'a> {
    /// A panorama.
    Panorama(&'a Observation),
    /// One image per camera of the rig.
    Pinhole(&'a [PinholeObservation]),
    /// No frame this step (the camera dropped it, or it came too late): the agent acts on what
    /// it remembers — dead reckoning, its node maps, the frames it saw lately.
    Dropped,
}

/// A panorama captured already.
impl Sensor for &Observation {
    fn observe(&mut self) -> Result<View<'_>> {
        Ok(View::Panorama(self))
    }
}

/// A camera that gave nothing this step ([`View::Dropped`]): `homer.act_with(&mut NoFrame,
/// bumped)` when a frame is lost.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoFrame;

impl Sensor for NoFrame {
    fn observe(&mut self) -> Result<View<'_>> {
        Ok(View::Dropped)
    }
}

/// A rig frame captured already.
impl Sensor for &[PinholeObservation] {
    fn observe(&mut self) -> Result<View<'_>> {
        Ok(View::Pinhole(self))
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
    /// How sure it is of where it stands, after its last action.
    fn localization(&self) -> Localization;
    /// Why it stopped, once it has.
    fn stop_reason(&self) -> Option<StopReason> {
        self.events().iter().rev().find_map(|e| match e {
            HomingEvent::Stop { reason, .. } => Some(*reason),
            _ => None,
        })
    }
}

/// [`homer_for`] owning its memory: an agent that can be kept apart from where the memory came
/// from, and handed to another thread (the Python bindings release the interpreter while it
/// decides).
pub fn homer_owning(memory: Memory, config: &HomingConfig) -> Result<Box<dyn Homer + Send>> {
    if memory.method.uses_maps() {
        let config = memory.method.homing(config);
        Ok(Box::new(NodeHoming::owning(memory, config)?))
    } else {
        Ok(Box::new(ReverseReplay::new(&memory)))
    }
}

/// The homing agent for a memory: [`ReverseReplay`] for a memory without nodes built by
/// `reverse_replay`, [`NodeHoming`] otherwise, with the settings its method asks of `config`
/// ([`crate::Method::homing`]).
pub fn homer_for<'m>(memory: &'m Memory, config: &HomingConfig) -> Result<Box<dyn Homer + 'm>> {
    if memory.method.uses_maps() {
        Ok(Box::new(NodeHoming::new(memory, memory.method.homing(config))?))
    } else {
        Ok(Box::new(ReverseReplay::new(memory)))
    }
}
