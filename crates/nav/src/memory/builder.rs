//! Algorithm 1 online: [`MemoryBuilder`] takes the walk's observations (panoramas, pinhole
//! frames or prebuilt frame maps) and its actions or odometry increments, selects the nodes,
//! fuses each observation into its node's map at its dead-reckoned pose, registers it against
//! the node being grown when asked, and gives the [`Memory`] at the end (the memory module's docs
//! say how frames other than panoramas are taken).

use super::{Memory, MemoryConfig, ModelsIdentity, Node, PlaceJudge, RegistrationConfig};
use crate::error::{NavError, Result};
use crate::graph::{Assignment, NodeRule, PoseSigma, Selector};
use crate::method::Method;
use crate::rule::Place;
use tlo2m_core::Equirect;
use tlo2m_core::{Action, Se2};
use tlo2m_mapping::{MatchingFeatures, O2m, O2mBuilder, O2mConfig, PanoramaView, PinholeView, QuantizedO2m};
use tlo2m_matching::{MatchConfig, Matcher};
use tlo2m_sequence::{CameraInfo, Observation, PinholeCameraInfo, PinholeObservation, PinholeRig};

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

/// The place a node rule judges: φ and ψ asked through the judge when the rule asks, ψ's
/// embedding kept for the node the place may open.
struct JudgedPlace<'a, 'j> {
    judge: &'a mut (dyn PlaceJudge + 'j),
    obs: &'a Observation,
    /// ψ's embedding of the last node.
    last_node: Option<&'a [f32]>,
    /// φ's verdict on this place, once asked.
    localizable: Option<bool>,
    /// ψ's embedding of this place, once asked.
    embedding: Option<Vec<f32>>,
}

impl Place for JudgedPlace<'_, '_> {
    fn localizable(&mut self) -> Result<bool> {
        if let Some(v) = self.localizable {
            return Ok(v);
        }
        let v = self.judge.localizable(self.obs)?;
        self.localizable = Some(v);
        Ok(v)
    }

    fn similarity_to_last_node(&mut self) -> Result<Option<f32>> {
        let embedding = match self.embedding.take() {
            Some(e) => e,
            None => self.judge.embed(self.obs)?,
        };
        let similarity = self.last_node.map(|last| self.judge.similarity(&embedding, last));
        self.embedding = Some(embedding);
        Ok(similarity)
    }
}

/// The previous observation, for registering the next one when the node map does not reach.
struct PreviousObservation {
    /// Its (registered) pose, walk frame.
    pose: Se2,
    /// Its uncertainty relative to the node then grown (metres, radians).
    uncertainty: PoseSigma,
    /// Its map's matching features (computed once, when it was the query).
    features: MatchingFeatures,
}

/// One frame as the builder maps it.
enum Frame<'a> {
    /// A panorama: mapped with the panorama path, judged by φ/ψ.
    Panorama { view: PanoramaView<'a>, obs: &'a Observation },
    /// A pinhole RGB-D frame: mapped with the pinhole path.
    Pinhole(PinholeView<'a>),
    /// One frame of a rig: each camera's image with its yaw, mapped with the pinhole path.
    Rig(Vec<(PinholeView<'a>, f32)>),
    /// A prebuilt local O2M of a frame: fused with [`O2m::integrate_map`].
    Map(O2m),
}

impl Frame<'_> {
    /// The frame's own map (its body frame).
    fn own_map(&self, builder: &mut O2mBuilder, config: O2mConfig) -> Result<O2m> {
        match self {
            Frame::Panorama { view, .. } => builder.from_panorama(config, view).map_err(NavError::mapping),
            Frame::Pinhole(view) => builder.from_pinhole(config, view).map_err(NavError::mapping),
            Frame::Rig(views) => rig_map(builder, config, views),
            Frame::Map(m) => Ok(m.clone()),
        }
    }

    /// Integrates the frame into `map` at `map_from_body`.
    fn integrate_into(&self, builder: &mut O2mBuilder, map: &mut O2m, map_from_body: Se2) -> Result<()> {
        match self {
            Frame::Panorama { view, .. } => builder.integrate_panorama(map, view, map_from_body),
            Frame::Pinhole(view) => builder.integrate_pinhole(map, view, map_from_body),
            Frame::Rig(views) => {
                return integrate_rig(builder, map, views, |yaw| map_from_body.compose(&yaw));
            }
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

/// The map of one rig frame in the body frame: each camera's image integrated at its yaw (the
/// cameras' centres lie on the body's axis), the first as a fresh map when it looks ahead.
pub(crate) fn rig_map(
    builder: &mut O2mBuilder,
    config: O2mConfig,
    views: &[(PinholeView<'_>, f32)],
) -> Result<O2m> {
    match views.split_first() {
        Some(((view, yaw), rest)) if *yaw == 0.0 => {
            let mut map = builder.from_pinhole(config, view).map_err(NavError::mapping)?;
            integrate_rig(builder, &mut map, rest, |yaw| yaw)?;
            Ok(map)
        }
        _ => {
            let mut map = O2m::new(config).map_err(NavError::mapping)?;
            integrate_rig(builder, &mut map, views, |yaw| yaw)?;
            Ok(map)
        }
    }
}

/// Integrates each camera's image of a rig frame into `map`, at `map_from_camera` of the
/// camera's yaw (as a pose turned by it about the body's axis).
pub(crate) fn integrate_rig(
    builder: &mut O2mBuilder,
    map: &mut O2m,
    views: &[(PinholeView<'_>, f32)],
    map_from_camera: impl Fn(Se2) -> Se2,
) -> Result<()> {
    for (view, yaw) in views {
        let pose = map_from_camera(Se2::new(0.0, 0.0, f64::from(*yaw)));
        builder.integrate_pinhole(map, view, pose).map_err(NavError::mapping)?;
    }
    Ok(())
}

/// The views of one rig frame against the rig: one image per camera, each of the camera's size.
pub(crate) fn rig_views<'a>(
    rig: &PinholeRig,
    frame: &'a [PinholeObservation],
) -> Result<Vec<(PinholeView<'a>, f32)>> {
    if frame.len() != rig.len() {
        return Err(NavError::Config(format!(
            "a frame of {} pinhole images for a rig of {} cameras",
            frame.len(),
            rig.len()
        )));
    }
    frame
        .iter()
        .zip(&rig.yaws_rad)
        .map(|(obs, &yaw)| {
            Ok((PinholeView::from_observation(obs, &rig.camera).map_err(NavError::mapping)?, yaw))
        })
        .collect()
}

/// Algorithm 1 online: feed it each observation ([`MemoryBuilder::observe`]) and the action
/// commanded after it ([`MemoryBuilder::moved`]); [`MemoryBuilder::finish`] gives the memory.
/// Frames of other cameras and odometry increments: see the module docs.
pub struct MemoryBuilder<'j> {
    method: Method,
    config: MemoryConfig,
    camera: CameraInfo,
    pinhole: Option<PinholeCameraInfo>,
    /// The rig's camera yaws, for a walk of rig frames ([`MemoryBuilder::for_rig`]).
    pinhole_yaws_rad: Vec<f32>,
    selector: Selector,
    judge: Option<Box<dyn PlaceJudge + 'j>>,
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
    last_step_sigma: Option<PoseSigma>,
    /// Poses without a frame since the last observation ([`MemoryBuilder::missing_frame`]): the
    /// step from the previous observation is that many actions longer.
    missed_since_previous: usize,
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
        Self::owning(method, config, camera, judge.map(|j| Box::new(j) as Box<dyn PlaceJudge + 'j>))
    }

    /// [`MemoryBuilder::new`] with a judge the builder owns, for a caller that cannot lend one
    /// for the builder's life (the Python bindings keep the builder in a Python object).
    pub fn owning(
        method: Method,
        config: MemoryConfig,
        camera: CameraInfo,
        judge: Option<Box<dyn PlaceJudge + 'j>>,
    ) -> Result<Self> {
        config.o2m.validate().map_err(|e| NavError::Config(e.to_string()))?;
        let mut selection = method.selection(&config.selection);
        if judge.is_none() && selection.rule != NodeRule::DISTANCE_ONLY {
            selection.rule = NodeRule::DISTANCE_ONLY;
        }
        let config = MemoryConfig { selection, ..config };
        Ok(Self {
            method,
            config,
            camera,
            pinhole: None,
            pinhole_yaws_rad: Vec::new(),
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
            missed_since_previous: 0,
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

    /// A builder for a walk of frames of a pinhole `rig` ([`MemoryBuilder::observe_rig`], one
    /// image per camera at each pose): as [`MemoryBuilder::for_pinhole`] with the rig's camera,
    /// the memory recording the rig's yaws ([`Memory::rig`]).
    pub fn for_rig(method: Method, config: MemoryConfig, rig: &PinholeRig) -> Result<Self> {
        rig.validate().map_err(NavError::Config)?;
        let mut b = Self::for_pinhole(method, config, rig.camera)?;
        b.pinhole_yaws_rad = rig.yaws_rad.clone();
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
        let PoseSigma { position_m: sigma, heading_rad: yaw_sigma } = self.selector.uncertainty();
        let in_node = node.pose.inverse().compose(&pose);
        let node_features = map.matching_channels(features);
        if let Some(found) = try_register(matcher, &node_features, &qs, in_node, (sigma, yaw_sigma), &cfg)? {
            self.selector
                .correct(node.pose.compose(&found), PoseSigma::new(cfg.sigma_fix_m, cfg.yaw_sigma_fix_rad));
            self.registered += 1;
            return Ok(q);
        }
        // Out of the node map's reach (another room, or behind the agent's own earlier view):
        // one step from the previous observation, whose map sees nearly the same.
        let Some(prev) = &self.previous else { return Ok(q) };
        let step = self.last_step_sigma.map_or(
            (
                self.config.selection.edge_sigma_per_m * tlo2m_core::FORWARD_STEP_M,
                self.config.selection.yaw_sigma_per_action_rad,
            ),
            |s| (s.position_m, s.heading_rad),
        );
        // Frames missed in between: as many steps more (positions add up, headings in quadrature).
        let steps = (1 + self.missed_since_previous) as f64;
        let step = (step.0 * steps, step.1 * steps.sqrt());
        let in_prev = prev.pose.inverse().compose(&pose);
        if let Some(found) = try_register(matcher, &prev.features, &qs, in_prev, step, &cfg)? {
            let PoseSigma { position_m: s0, heading_rad: y0 } = prev.uncertainty;
            let yaw = (y0 * y0 + cfg.step_yaw_sigma_rad.powi(2)).sqrt();
            self.selector.correct(prev.pose.compose(&found), PoseSigma::new(s0 + cfg.step_sigma_m, yaw));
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

    /// Takes one frame of the builder's rig made at the current pose (one image per camera, in
    /// the rig's order; see [`MemoryBuilder::for_rig`]) and decides its fate; each image is
    /// mapped with the pinhole path at its camera's yaw. φ and ψ are not asked.
    pub fn observe_rig(&mut self, frame: &[PinholeObservation]) -> Result<Assignment> {
        let Some(rig) = self.rig() else {
            return Err(NavError::Config(
                "a rig frame given to a memory without a pinhole camera (use MemoryBuilder::for_rig)".into(),
            ));
        };
        if !self.method.uses_maps() {
            return Ok(Assignment::Dropped);
        }
        self.without_judge()?;
        let views = rig_views(&rig, frame)?;
        self.observe_any(Frame::Rig(views))
    }

    /// The rig of the frames taken so far (a single camera ahead for [`MemoryBuilder::for_pinhole`]).
    fn rig(&self) -> Option<PinholeRig> {
        Some(PinholeRig::recorded(self.pinhole?, &self.pinhole_yaws_rad))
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
        if self.selector.config().rule == NodeRule::DISTANCE_ONLY {
            return Ok(());
        }
        if !self.selector.use_distance_rule() {
            return Err(NavError::Config(
                "φ and ψ judge panoramas only: a walk whose node rule is learned takes no other frames"
                    .into(),
            ));
        }
        self.config.selection.rule = NodeRule::DISTANCE_ONLY;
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
            let (Some(judge), Some(obs)) = (judge.as_deref_mut(), judge_input) else { return true };
            let mut place = JudgedPlace {
                judge,
                obs,
                last_node: last_emb.as_deref(),
                localizable: None,
                embedding: None,
            };
            let opens = rule.rule().opens(&mut place, th_sim);
            embedding = place.embedding;
            opens.unwrap_or_else(|e| {
                judge_error = Some(e);
                false
            })
        });
        if let Some(e) = judge_error {
            return Err(e);
        }
        let pose = self.selector.pose();
        self.last_dropped = None;
        self.missed_since_previous = 0;
        if let Some(features) = own_features {
            self.previous = Some(PreviousObservation { pose, uncertainty: PoseSigma::default(), features });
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
            // The selector gives this only for `missing_frame`, never for an observation.
            Assignment::Missing => {}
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

    /// No frame arrived at the current pose (the camera dropped it, or it came too late): the
    /// walk goes on by dead reckoning (call [`MemoryBuilder::moved`] as after any pose). The pose
    /// keeps its index, so that nodes still name the frame of the walk they opened at; a walk
    /// whose first frame is missing has its start node where the first frame arrived.
    pub fn missing_frame(&mut self) {
        if self.method.uses_maps() {
            self.selector.missing();
            self.missed_since_previous += 1;
        }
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
    pub fn moved_by(&mut self, delta: Se2, sigma: PoseSigma) -> Result<()> {
        let (s, y) = (sigma.position_m, sigma.heading_rad);
        if !(delta.is_finite() && s.is_finite() && y.is_finite() && s >= 0.0 && y >= 0.0) {
            return Err(NavError::Config(format!(
                "odometry increment {delta:?} ± ({s}, {y}): expected finite values and deviations ≥ 0"
            )));
        }
        self.selector.moved_by(delta, sigma);
        self.odometry_moves += 1;
        self.last_step_sigma = Some(sigma);
        Ok(())
    }

    /// The deviations the actions' noise model gives an odometry increment (see
    /// [`Selector::odometry_sigma`]).
    pub fn odometry_sigma(&self, delta: &Se2) -> PoseSigma {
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
            pinhole_yaws_rad: self.pinhole_yaws_rad,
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
