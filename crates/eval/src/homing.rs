//! Homing episodes: the outbound walk in the simulator, the memory each method builds from what
//! the agent saw, then homing — the simulator moving the agent with noise and rendering what it
//! sees, the agent deciding from its memory and observations only — and the metrics of
//! docs/protocol.md ("Episodes").
//!
//! All methods of one episode share the outbound walk and its observations (so they differ only
//! in what they remember and how they use it) and the homing actuation-noise seed.

use crate::faults::{CHANGE_STREAM, Faults, KIDNAP_STREAM};
use crate::homing_run::HomingRun;
use serde::{Deserialize, Serialize};
use std::time::Instant;
use tlo2m_core::{Action, Rng, Se2};
use tlo2m_nav::{
    HomingConfig, HomingEvent, LearnedJudge, Localization, Memory, MemoryBuilder, MemoryConfig, Method,
    PlaceJudge, StopReason, View, homer_for,
};
use tlo2m_sequence::{Observation, PinholeObservation, PinholeRig};
use tlo2m_sim::{Detector, EpisodeConfig, Observer, RenderConfig, World, generate_episode};

/// Stream tag of the homing views' detector seeds (the motion's is in [`HomingRun`]).
const HOMING_VIEW_STREAM: u64 = 0x4849_4557;

/// The detector seed of homing step `k`'s view in episode `episode_seed` (whether or not the
/// agent looks at it).
pub fn homing_view_seed(episode_seed: u64, k: usize) -> u64 {
    Rng::derived(episode_seed ^ HOMING_VIEW_STREAM, k as u64).next_u64()
}

/// A claim to be home farther than this from the start is a false stop, metres.
pub const FALSE_STOP_M: f64 = 1.0;

/// Settings of a homing episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HomingRunConfig {
    /// The outbound episode (its length and the actuation noise, used on the way back too).
    pub episode: EpisodeConfig,
    /// The masks' detector model.
    pub detector: Detector,
    /// The renderer.
    pub render: RenderConfig,
    /// The memory.
    pub memory: MemoryConfig,
    /// The homing agent.
    pub homing: HomingConfig,
    /// Success radius, metres (docs/protocol.md, "Episodes": 0.36).
    pub success_m: f64,
    /// Give the methods whose node rule asks φ or ψ the shipped networks (otherwise they fall
    /// back to the distance rule).
    pub use_models: bool,
    /// φ's probability at and above which a place counts as unique.
    pub phi_threshold: f32,
    /// The agent's sensor when it is a pinhole rig (one forward camera, front and back, …):
    /// rendered through its own cameras on the way out and home; `None`: the panorama of
    /// `render`. Left out of the resolved config when `None`, which is how configs read before
    /// the field existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rig: Option<PinholeRig>,
    /// What goes wrong on the episode ([`Faults`]; none by default, and then left out of the
    /// resolved config).
    #[serde(default, skip_serializing_if = "Faults::is_none")]
    pub faults: Faults,
}

impl Default for HomingRunConfig {
    fn default() -> Self {
        Self {
            episode: EpisodeConfig::default(),
            detector: Detector::default(),
            render: RenderConfig::default(),
            memory: MemoryConfig::default(),
            homing: HomingConfig::default(),
            success_m: 0.36,
            use_models: true,
            phi_threshold: tlo2m_nav::DEFAULT_PHI_THRESHOLD,
            rig: None,
            faults: Faults::default(),
        }
    }
}

impl HomingRunConfig {
    /// The defaults with the settings `tlo2m bench` and `home` take as flags (and the Python
    /// bindings as keywords): the actuation noise, the detector, and whether the methods get the
    /// shipped networks.
    pub fn with_settings(noise: tlo2m_sim::NoiseModel, detector: Detector, use_models: bool) -> Self {
        Self {
            episode: EpisodeConfig { noise, ..Default::default() },
            detector,
            use_models,
            ..Default::default()
        }
    }

    /// These settings with `rig` as the agent's sensor; the memory then registers the walk's
    /// frames with [`tlo2m_nav::RegistrationConfig::for_partial_views`], and an agent with one
    /// camera does not relocalise (`HomingConfig::relocalise_matches` 0): a forward camera's
    /// partial views give wrong peaks that agree, and on training houses (`--scenes train
    /// --episodes 3 --seed 11 --camera pinhole`) relocalising took success from 0.417 to 0.367
    /// and false stops from 1 to 3 of 60; front and back cameras homed the same either way.
    pub fn with_rig(mut self, rig: Option<PinholeRig>) -> Self {
        if let Some(r) = &rig {
            self.memory.registration = tlo2m_nav::RegistrationConfig::for_partial_views();
            if r.len() == 1 {
                self.homing.relocalise_matches = 0;
            }
        }
        self.rig = rig;
        self
    }

    /// The sensor's name for tables and reports: `panorama WxH`, `pinhole WxH HFOV°×VFOV°`, or
    /// `rig of N pinhole WxH HFOV°×VFOV° at Y°, …`.
    pub fn sensor_name(&self) -> String {
        match &self.rig {
            None => format!("panorama {}x{}", self.render.camera.width, self.render.camera.height),
            Some(rig) => {
                let p = &rig.camera.pinhole;
                let camera = format!(
                    "pinhole {}x{} {:.0}°x{:.0}°",
                    p.width,
                    p.height,
                    rig.hfov_rad().to_degrees(),
                    rig.vfov_rad().to_degrees()
                );
                if rig.yaws_rad == [0.0] {
                    camera
                } else {
                    let yaws: Vec<String> =
                        rig.yaws_rad.iter().map(|y| format!("{:.0}°", y.to_degrees())).collect();
                    format!("rig of {} {camera} at {}", rig.len(), yaws.join(", "))
                }
            }
        }
    }

    /// The homing budget of a walk of `outbound_actions`: `homing.budget_actions`, or 3 × the
    /// walk's actions where that is 0 (docs/protocol.md, "Episodes").
    pub fn budget(&self, outbound_actions: usize) -> usize {
        match self.homing.budget_actions {
            0 => 3 * outbound_actions.max(1),
            b => b,
        }
    }
}

/// One homing step, as the evaluation saw it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepLog {
    /// The action commanded.
    pub action: Action,
    /// True pose before the action (world frame).
    pub true_pose: Se2,
    /// The agent's belief before the action, mapped into the world through the true pose of the
    /// node it heads for (it believes in that node's frame), or through the true start for
    /// `reverse_replay`: its distance to `true_pose` is the error the agent acts on.
    pub believed_pose: Se2,
    /// Whether the action was blocked (whether or not the agent's bumper said so).
    pub bumped: bool,
    /// How sure the agent was of where it stood when it chose the action.
    pub localization: Localization,
}

/// The outcome of one method on one episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeResult {
    /// Scene name.
    pub scene: String,
    /// The scene's index in the benchmark's list (0 outside a benchmark).
    #[serde(default)]
    pub scene_index: usize,
    /// The episode's index in its scene (0 outside a benchmark).
    #[serde(default)]
    pub episode: usize,
    /// Episode seed.
    pub seed: u64,
    /// Method name.
    pub method: String,
    /// Outbound actions (`Stop` excluded).
    pub outbound_actions: usize,
    /// Nodes of the memory.
    pub nodes: usize,
    /// Nodes / outbound actions.
    pub sparsity: f64,
    /// Bytes of the memory's map file.
    pub map_bytes: usize,
    /// Homing actions, `Stop` included.
    pub homing_actions: usize,
    /// Homing actions the bumper stopped (turns included).
    pub collisions: usize,
    /// Outbound actions the bumper stopped: the expert's, not the homing agent's.
    #[serde(default)]
    pub outbound_collisions: usize,
    /// Homing steps on which the agent looked (asked its sensor for the view); the simulator
    /// rendered only those.
    #[serde(default)]
    pub frames: usize,
    /// Whether the agent called `Stop` claiming to be home (rather than giving up: lost, or out
    /// of budget).
    pub stopped: bool,
    /// Why the run ended (`None`: the budget ran out without the agent's `Stop`).
    #[serde(default)]
    pub stop_reason: Option<StopReason>,
    /// The agent claimed to be home more than 1 m from the start.
    #[serde(default)]
    pub false_stop: bool,
    /// Claimed home within the success radius of the start.
    pub success: bool,
    /// … within 0.2 m.
    pub success_0_2m: bool,
    /// … within 1.0 m.
    pub success_1_0m: bool,
    /// Distance from the final position to the start, metres.
    pub final_distance_m: f64,
    /// Geodesic distance from where homing began to the start, metres.
    pub geodesic_m: f64,
    /// Length actually travelled while homing, metres.
    pub path_length_m: f64,
    /// SPL = success · d / max(d, p).
    pub spl: f64,
    /// Agent compute per homing step (everything the agent did, not the simulator), ms.
    pub ms_per_step: f64,
    /// Agent compute to build the memory on the way out, ms per outbound observation.
    pub build_ms_per_step: f64,
    /// True outbound poses.
    pub outbound: Vec<Se2>,
    /// True poses of the observations that opened the nodes.
    pub node_true_poses: Vec<Se2>,
    /// Node centres as the agent believes them, mapped into the world through the true start.
    pub node_believed_poses: Vec<Se2>,
    /// The memory's edges.
    #[serde(default)]
    pub edges: Vec<tlo2m_nav::Edge>,
    /// Outbound observations whose dead-reckoned pose registration corrected.
    #[serde(default)]
    pub registered: usize,
    /// Every homing step.
    pub steps: Vec<StepLog>,
    /// Final true pose.
    pub final_pose: Se2,
    /// The agent's events.
    pub events: Vec<HomingEvent>,
    /// What changed in the scene between the walk and the return (fault `moved`, `removed`,
    /// `added`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub changes: Vec<tlo2m_sim::Change>,
    /// Where the robot was carried at the start of homing (fault `kidnap`), world frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kidnapped_to: Option<Se2>,
    /// Frames of the walk the camera lost (fault `dropped`).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub outbound_frames_dropped: usize,
    /// Homing steps on which the agent asked for a frame and got none (fault `dropped`).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub homing_frames_dropped: usize,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

impl std::fmt::Display for EpisodeResult {
    /// One line: `house:test/0 tlo2m seed 1: SUCCESS (stopped: home) — final distance 0.12 m, 57 homing actions
    /// (2 collisions), 9 nodes for 61 outbound actions (sparsity 0.148), map 81234 bytes, agent
    /// 4.1 ms/step`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} {} seed {}: {} ({}) — final distance {:.2} m, {} homing actions ({} collisions), {} nodes for {} \
             outbound actions (sparsity {:.3}), map {} bytes, agent {:.1} ms/step",
            self.scene,
            self.method,
            self.seed,
            if self.success { "SUCCESS" } else { "failure" },
            match self.stop_reason {
                Some(r) if self.false_stop => format!("false stop: {r}"),
                Some(r) if r.claims_home() => format!("stopped: {r}"),
                Some(r) => format!("gave up: {r}"),
                None => "out of budget".to_string(),
            },
            self.final_distance_m,
            self.homing_actions,
            self.collisions,
            self.nodes,
            self.outbound_actions,
            self.sparsity,
            self.map_bytes,
            self.ms_per_step,
        )
    }
}

/// Errors of a homing run, naming the scene and episode.
#[derive(Debug, thiserror::Error)]
#[error("{scene}, episode {seed}: {failure}")]
pub struct HomingError {
    /// Scene.
    pub scene: String,
    /// Episode seed.
    pub seed: u64,
    /// What failed.
    #[source]
    pub failure: HomingFailure,
}

/// What failed in a homing run.
#[derive(Debug, thiserror::Error)]
pub enum HomingFailure {
    /// The simulator: the episode could not be drawn, or the agent not placed.
    #[error(transparent)]
    Sim(#[from] tlo2m_sim::SimError),
    /// The agent: its memory, its networks or its homing.
    #[error(transparent)]
    Nav(#[from] tlo2m_nav::NavError),
    /// The memory could not be encoded as a map file.
    #[error(transparent)]
    MapFormat(#[from] tlo2m_nav::MapFormatError),
    /// The outbound episode has no poses.
    #[error("empty outbound episode")]
    EmptyEpisode,
}

/// The outbound walk with what the agent saw, shared by the methods of one episode.
pub struct Outbound {
    /// The episode (true poses, actions, bumper flags).
    pub episode: tlo2m_sim::Episode,
    /// One panorama per pose (none when the sensor is a rig).
    pub observations: Vec<Observation>,
    /// The sensor's rig, when it is one ([`HomingRunConfig::rig`]).
    pub rig: Option<PinholeRig>,
    /// One rig frame per pose (none for panoramas).
    pub rig_frames: Vec<Vec<PinholeObservation>>,
    /// Per pose, whether its frame was lost ([`Faults::dropped`]; empty: none was); a lost
    /// frame is rendered all the same but never reaches the memory.
    pub dropped: Vec<bool>,
    /// The bumper never fired ([`Faults::bumper_off`]): the memory is told no action was blocked.
    pub bumper_off: bool,
}

impl Outbound {
    /// Frames of the walk, whichever the sensor.
    pub fn frames(&self) -> usize {
        self.observations.len().max(self.rig_frames.len())
    }
}

/// Draws episode `seed` in `world` and renders its observations (as `tlo2m record` does), with
/// the sensor of `config`.
pub fn outbound(world: &World, config: &HomingRunConfig, seed: u64) -> Result<Outbound, HomingError> {
    let fail = |failure: HomingFailure| HomingError { scene: world.scene.name.clone(), seed, failure };
    let episode =
        generate_episode(&world.nav, &world.scene.name, &config.episode, seed).map_err(|e| fail(e.into()))?;
    let observer = Observer::new(world, config.render, config.detector.clone());
    let frame_seed = |k: usize| Rng::derived(seed, k as u64).next_u64();
    let (mut observations, mut rig_frames) = (Vec::new(), Vec::new());
    match &config.rig {
        None => {
            observations = episode
                .poses
                .iter()
                .enumerate()
                .map(|(k, pose)| observer.observe(pose, frame_seed(k)).0)
                .collect();
        }
        Some(rig) => {
            rig.validate().map_err(|e| fail(HomingFailure::Nav(tlo2m_nav::NavError::Config(e))))?;
            rig_frames = episode
                .poses
                .iter()
                .enumerate()
                .map(|(k, pose)| observer.observe_rig(pose, frame_seed(k), rig))
                .collect();
        }
    }
    let faults = &config.faults;
    let dropped = if faults.dropped > 0.0 {
        (0..episode.poses.len()).map(|k| faults.outbound_frame_dropped(seed, k)).collect()
    } else {
        Vec::new()
    };
    Ok(Outbound {
        episode,
        observations,
        rig: config.rig.clone(),
        rig_frames,
        dropped,
        bumper_off: faults.bumper_off,
    })
}

/// The world the robot homes in: `world` itself, or with the scene changes of
/// `config.faults` drawn for this episode (`None`: no change), and what changed.
pub fn homing_world(
    world: &World,
    out: &Outbound,
    config: &HomingRunConfig,
) -> Result<Option<(World, Vec<tlo2m_sim::Change>)>, HomingError> {
    let ep = &out.episode;
    let changes = &config.faults.changes;
    if changes.is_none() {
        return Ok(None);
    }
    let fail =
        |failure: HomingFailure| HomingError { scene: world.scene.name.clone(), seed: ep.seed, failure };
    let end = *ep.poses.last().ok_or_else(|| fail(HomingFailure::EmptyEpisode))?;
    let seed = Rng::derived(ep.seed, CHANGE_STREAM).next_u64();
    tlo2m_sim::change_world(world, changes, &ep.poses, ep.start, end, seed)
        .map(Some)
        .map_err(|e| fail(e.into()))
}

/// Homes (`run`) in the world the robot comes back to — `world`, or `world` with the scene
/// changes of `config.faults` ([`homing_world`]) — and names the changes in the result. Returns
/// what `run` gave, and the changed world when anything changed.
pub fn in_homing_world<T>(
    world: &World,
    out: &Outbound,
    config: &HomingRunConfig,
    run: impl FnOnce(&World) -> Result<(EpisodeResult, T), HomingError>,
) -> Result<(EpisodeResult, T, Option<World>), HomingError> {
    let changed = homing_world(world, out, config)?;
    let (mut result, extra) = run(changed.as_ref().map_or(world, |(w, _)| w))?;
    Ok(match changed {
        Some((changed, changes)) => {
            result.changes = changes;
            (result, extra, Some(changed))
        }
        None => (result, extra, None),
    })
}

/// The simulated camera of one homing step: renders the agent's view when the agent asks for it,
/// with the step's own detector seed (so which steps render does not change any frame), or
/// gives nothing on a step whose frame is lost.
struct SimSensor<'a> {
    observer: &'a Observer<'a>,
    rig: Option<&'a PinholeRig>,
    pose: Se2,
    seed: u64,
    dropped: bool,
    asked: bool,
    panorama: Option<Observation>,
    rig_frame: Option<Vec<PinholeObservation>>,
    /// Time spent rendering, which is the simulator's, not the agent's.
    render_s: f64,
}

impl<'a> SimSensor<'a> {
    fn new(
        observer: &'a Observer<'a>,
        rig: Option<&'a PinholeRig>,
        pose: Se2,
        seed: u64,
        dropped: bool,
    ) -> Self {
        Self {
            observer,
            rig,
            pose,
            seed,
            dropped,
            asked: false,
            panorama: None,
            rig_frame: None,
            render_s: 0.0,
        }
    }

    /// Whether the agent looked.
    fn looked(&self) -> bool {
        self.panorama.is_some() || self.rig_frame.is_some()
    }
}

impl tlo2m_nav::Sensor for SimSensor<'_> {
    fn observe(&mut self) -> tlo2m_nav::Result<View<'_>> {
        self.asked = true;
        if self.dropped {
            return Ok(View::Dropped);
        }
        let (observer, pose, seed, render_s) = (self.observer, self.pose, self.seed, &mut self.render_s);
        let t = Instant::now();
        let view = match self.rig {
            None => View::Panorama(self.panorama.get_or_insert_with(|| observer.observe(&pose, seed).0)),
            Some(rig) => {
                View::Pinhole(self.rig_frame.get_or_insert_with(|| observer.observe_rig(&pose, seed, rig)))
            }
        };
        *render_s += t.elapsed().as_secs_f64();
        Ok(view)
    }
}

/// Builds `method`'s memory from an outbound walk, as the agent would while walking: each
/// observation, then the action commanded after it and its bumper.
pub fn build_memory(
    out: &Outbound,
    method: Method,
    config: &MemoryConfig,
    camera: tlo2m_sequence::CameraInfo,
    judge: Option<&mut dyn PlaceJudge>,
) -> tlo2m_nav::Result<Memory> {
    let ep = &out.episode;
    let bumped = |k: usize| !out.bumper_off && ep.collided.get(k + 1).copied().unwrap_or(false);
    let lost = |k: usize| out.dropped.get(k).copied().unwrap_or(false);
    let mut builder = match &out.rig {
        None => MemoryBuilder::new(method, *config, camera, judge)?,
        Some(rig) => MemoryBuilder::for_rig(method, *config, rig)?,
    };
    for (k, obs) in out.observations.iter().enumerate() {
        if lost(k) {
            builder.missing_frame();
        } else {
            builder.observe(obs)?;
        }
        builder.moved(ep.actions[k], bumped(k));
    }
    for (k, frame) in out.rig_frames.iter().enumerate() {
        if lost(k) {
            builder.missing_frame();
        } else {
            builder.observe_rig(frame)?;
        }
        builder.moved(ep.actions[k], bumped(k));
    }
    builder.finish()
}

/// The judge `method` gets under `config`: the shipped networks when its rule asks for them and
/// `use_models` is set, else none (the distance rule).
pub fn judge_for(method: Method, config: &HomingRunConfig) -> tlo2m_nav::Result<Option<LearnedJudge>> {
    if config.use_models && method.rule().uses_networks() {
        LearnedJudge::shipped(config.phi_threshold).map(Some)
    } else {
        Ok(None)
    }
}

/// Runs `method` on an outbound walk: builds its memory, homes, and scores it.
pub fn run_method(
    world: &World,
    out: &Outbound,
    method: Method,
    config: &HomingRunConfig,
    judge: Option<&mut dyn PlaceJudge>,
) -> Result<(EpisodeResult, Memory), HomingError> {
    let ep = &out.episode;
    let fail =
        |failure: HomingFailure| HomingError { scene: world.scene.name.clone(), seed: ep.seed, failure };
    let observer = Observer::new(world, config.render, config.detector.clone());
    let camera = observer.camera_info();
    let t0 = Instant::now();
    let memory = build_memory(out, method, &config.memory, camera, judge).map_err(|e| fail(e.into()))?;
    let build_ms = t0.elapsed().as_secs_f64() * 1e3;
    let result = home(world, out, &memory, config, build_ms)?;
    Ok((result, memory))
}

/// Homes with `memory` from the end of an outbound walk in `world` and scores the run; the
/// memory need not be the walk's own (a test makes the agent lost by handing it another
/// house's maps). `build_ms` is the memory's build time, for the result's timing.
pub fn home(
    world: &World,
    out: &Outbound,
    memory: &Memory,
    config: &HomingRunConfig,
    build_ms: f64,
) -> Result<EpisodeResult, HomingError> {
    let ep = &out.episode;
    let fail =
        |failure: HomingFailure| HomingError { scene: world.scene.name.clone(), seed: ep.seed, failure };
    let observer = Observer::new(world, config.render, config.detector.clone());
    let method = memory.method;
    let map_bytes = memory.to_bytes().map_err(|e| fail(e.into()))?.len();
    let start = ep.start;
    let world_from_walk = |p: Se2| start.compose(&p);

    let budget = config.budget(memory.outbound_actions());
    let mut run = HomingRun::new(world, out, config.episode.noise, budget)?;
    let faults = &config.faults;
    let kidnapped_to = match faults.kidnap {
        None => None,
        Some(kidnap) => {
            let mut rng = Rng::derived(ep.seed, KIDNAP_STREAM);
            let to = kidnap.place(&world.nav, run.pose(), &mut rng).ok_or_else(|| {
                fail(HomingFailure::Sim(tlo2m_sim::SimError::InvalidScene {
                    scene: world.scene.name.clone(),
                    message: format!("no spot to carry the robot {} m to", kidnap.distance_m),
                }))
            })?;
            run.carry_to(world, to).map_err(|e| fail(e.into()))?;
            Some(to)
        }
    };
    let mut homing_frames_dropped = 0;
    let mut homer = homer_for(memory, &config.homing).map_err(|e| fail(e.into()))?;
    let mut steps = Vec::new();
    let mut bumped = false;
    let mut agent_s = 0.0;
    let mut frames = 0;
    while !run.done() {
        let pose = run.pose();
        let lost = faults.homing_frame_dropped(ep.seed, run.steps());
        let mut sensor = SimSensor::new(&observer, config.rig.as_ref(), pose, run.view_seed(), lost);
        let t = Instant::now();
        let action = homer.act_with(&mut sensor, faults.bumper(bumped)).map_err(|e| fail(e.into()))?;
        agent_s += t.elapsed().as_secs_f64() - sensor.render_s;
        frames += usize::from(sensor.looked());
        homing_frames_dropped += usize::from(lost && sensor.asked);
        let believed = match homer.believed_in_node() {
            Some((node, p)) => ep.poses[memory.nodes[node].frame].compose(&p),
            None => world_from_walk(homer.believed_pose()),
        };
        let localization = homer.localization();
        bumped = run.step(world, action).is_some_and(|o| o.collided);
        steps.push(StepLog { action, true_pose: pose, believed_pose: believed, bumped, localization });
    }
    let stop_reason = homer.stop_reason();
    let stopped = stop_reason.is_some_and(StopReason::claims_home);
    let final_pose = run.pose();
    let final_distance_m = run.distance_to_start_m();
    let geodesic_m = run.geodesic_m(world);
    let (success, spl) = run.score(world, stopped, config.success_m);
    let path_length_m = run.path_length_m();
    let outbound_actions = ep.num_actions();
    let result = EpisodeResult {
        scene: world.scene.name.clone(),
        scene_index: 0,
        episode: 0,
        seed: ep.seed,
        method: method.name().to_string(),
        outbound_actions,
        nodes: memory.nodes.len(),
        sparsity: memory.nodes.len() as f64 / outbound_actions.max(1) as f64,
        map_bytes,
        homing_actions: steps.len(),
        collisions: run.collisions(),
        outbound_collisions: ep.collided.iter().filter(|&&c| c).count(),
        frames,
        stopped,
        stop_reason,
        false_stop: stopped && final_distance_m > FALSE_STOP_M,
        success,
        success_0_2m: stopped && final_distance_m <= 0.2,
        success_1_0m: stopped && final_distance_m <= 1.0,
        final_distance_m,
        geodesic_m,
        path_length_m,
        spl,
        ms_per_step: agent_s * 1e3 / steps.len().max(1) as f64,
        build_ms_per_step: build_ms / out.frames().max(1) as f64,
        outbound: ep.poses.clone(),
        node_true_poses: memory.nodes.iter().map(|n| ep.poses[n.frame]).collect(),
        node_believed_poses: memory.nodes.iter().map(|n| world_from_walk(n.pose)).collect(),
        edges: memory.edges.clone(),
        registered: memory.registered,
        steps,
        final_pose,
        events: homer.events().to_vec(),
        changes: Vec::new(),
        kidnapped_to,
        outbound_frames_dropped: out.dropped.iter().filter(|&&d| d).count(),
        homing_frames_dropped,
    };
    Ok(result)
}

/// Teach once, home later: homes with a saved `memory` from where the walk recorded in
/// `recording` (a folder of `tlo2m record`, its `episode.json` read here, by the simulator) ended,
/// and scores the run against that walk's start. The agent reads the memory only; the memory must
/// be of that walk (`tlo2m map build --seq RECORDING`), which its actions and its node frames
/// are checked against. The agent homes with the camera its map was built from: the panorama,
/// or the map's pinhole camera or rig ([`Memory::rig`]: a map built from a TUM folder homes
/// with that folder's camera, rendered at its own resolution). The faults of `config` apply to
/// the return (scene changes drawn from the recording's seed, kidnap, lost frames, bumper).
/// Returns the world homed in (the changed one, when anything changed), the run and the
/// settings it ran with (`config` with the map's sensor).
pub fn home_recorded(
    recording: &std::path::Path,
    memory: &Memory,
    config: &HomingRunConfig,
) -> Result<(World, EpisodeResult, HomingRunConfig), crate::EvalError> {
    let episode = tlo2m_sim::read_recorded_episode(recording)?;
    let fail =
        |message: String| crate::EvalError::Format { path: recording.join(tlo2m_sim::EPISODE_FILE), message };
    let (ours, theirs) = (episode.num_actions(), memory.outbound_actions());
    if ours != theirs {
        return Err(fail(format!(
            "a walk of {ours} actions, the map's of {theirs}: the map is of another walk"
        )));
    }
    if let Some(n) = memory.nodes.iter().find(|n| n.frame >= episode.poses.len()) {
        return Err(fail(format!(
            "the map's node at frame {} is past the walk's {} frames: the map is of another walk",
            n.frame,
            episode.poses.len()
        )));
    }
    let world = World::load(&episode.scene)?;
    let config = config.clone().with_rig(memory.rig());
    let out = Outbound {
        episode,
        observations: Vec::new(),
        rig: config.rig.clone(),
        rig_frames: Vec::new(),
        dropped: Vec::new(),
        bumper_off: false,
    };
    let (result, (), changed) =
        in_homing_world(&world, &out, &config, |w| Ok((home(w, &out, memory, &config, 0.0)?, ())))?;
    Ok((changed.unwrap_or(world), result, config))
}

/// An episode's plan view, `m_per_px` metres a pixel: the outbound walk in grey, the true homing
/// path in blue, the believed one in orange, the node centres in cyan where they truly are, the
/// start in green (`tlo2m home`'s `home.png`).
pub fn episode_plan(world: &World, result: &EpisodeResult, m_per_px: f64) -> tlo2m_sim::TopDown {
    let mut img = tlo2m_sim::TopDown::render(world, m_per_px);
    img.draw_path(&result.outbound, [150, 150, 150]);
    let believed: Vec<_> = result.steps.iter().map(|s| s.believed_pose).collect();
    img.draw_path(&believed, [240, 140, 20]);
    let mut truth: Vec<_> = result.steps.iter().map(|s| s.true_pose).collect();
    truth.push(result.final_pose);
    img.draw_path(&truth, [20, 60, 230]);
    for p in &result.node_true_poses {
        img.dot(p.x, p.z, 3, [0, 200, 220]);
    }
    if let Some(start) = result.outbound.first() {
        img.dot(start.x, start.z, 5, [0, 160, 0]);
    }
    img
}
