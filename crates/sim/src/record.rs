//! Observing and recording: renders what the agent sees at a pose, passes the masks through the
//! detector model, and writes outbound episodes as sequences with their ground truth kept apart.

use crate::detector::{Detector, FrameGeometry, GroundTruthFrame, clutter_flags};
use crate::episode::{Episode, EpisodeConfig, generate_episode};
use crate::error::{Result, SimError};
use crate::groundtruth::write_groundtruth;
use crate::render::{Frame, PinholeMount, RenderConfig, Renderer};
use crate::world::World;
use serde::{Deserialize, Serialize};
use std::path::Path;
use tlo2m_core::{Rng, Se2};
use tlo2m_sequence::{CameraInfo, Observation, PinholeObservation, PinholeRig, SequenceWriter};

/// Stream tags that keep the random streams of rendering and detection apart.
const RENDER_STREAM: u64 = 0x5245_4E44;
const DETECT_STREAM: u64 = 0x4445_5445;
const RIG_STREAM: u64 = 0x5249_4743;

/// Renders and detects in one world.
pub struct Observer<'a> {
    renderer: Renderer<'a>,
    detector: Detector,
    clutter: Vec<bool>,
}

impl<'a> Observer<'a> {
    /// An observer of `world`.
    pub fn new(world: &'a World, render: RenderConfig, detector: Detector) -> Self {
        Self {
            renderer: Renderer::with_face_normals(
                &world.scene,
                &world.bvh,
                render,
                std::borrow::Cow::Borrowed(world.face_normals()),
            ),
            detector,
            clutter: clutter_flags(&world.scene),
        }
    }

    /// The renderer's settings.
    pub fn render_config(&self) -> &RenderConfig {
        self.renderer.config()
    }

    /// The camera description written into sequences.
    pub fn camera_info(&self) -> CameraInfo {
        self.renderer.config().camera_info()
    }

    /// What the agent observes at `pose` (its masks from the detector), and the ground-truth frame.
    /// `seed` fixes the depth noise and the detector's draws.
    pub fn observe(&self, pose: &Se2, seed: u64) -> (Observation, Frame) {
        let frame = self.renderer.render(pose, Rng::derived(seed, RENDER_STREAM).next_u64());
        let gt = GroundTruthFrame {
            camera: self.renderer.config().camera.into(),
            depth_m: &frame.depth_m,
            class_gt: &frame.class_id,
            instance_gt: &frame.instance,
            is_clutter: &self.clutter,
        };
        let semantic = self.detector.detect(&gt, &mut Rng::derived(seed, DETECT_STREAM));
        let obs = Observation {
            width: frame.width,
            height: frame.height,
            rgb: frame.rgb.clone(),
            depth_m: frame.depth_m.clone(),
            semantic,
        };
        (obs, frame)
    }

    /// What a pinhole camera mounted on the agent at `pose` sees (rendered through its own rays,
    /// its masks from the detector applied to that view), and the ground-truth frame (range
    /// along each ray). The observation's depth is z-depth along the optical axis, as RGB-D
    /// cameras report it; a pixel has a return where its range lies within the renderer's depth
    /// limits. `seed` fixes the depth noise and the detector's draws, as for a panorama.
    pub fn observe_pinhole(
        &self,
        pose: &Se2,
        seed: u64,
        mount: &PinholeMount,
    ) -> (PinholeObservation, Frame) {
        let frame = self.renderer.render_pinhole(pose, Rng::derived(seed, RENDER_STREAM).next_u64(), mount);
        let gt = GroundTruthFrame {
            camera: FrameGeometry::Pinhole(mount.camera),
            depth_m: &frame.depth_m,
            class_gt: &frame.class_id,
            instance_gt: &frame.instance,
            is_clutter: &self.clutter,
        };
        let semantic = self.detector.detect(&gt, &mut Rng::derived(seed, DETECT_STREAM));
        let c = &mount.camera;
        let depth_m = (0..c.height)
            .flat_map(|j| (0..c.width).map(move |i| (i, j)))
            .zip(&frame.depth_m)
            .map(|((i, j), &range)| range * -c.ray_at_pixel(i, j).z)
            .collect();
        let obs = PinholeObservation {
            width: frame.width,
            height: frame.height,
            rgb: frame.rgb.clone(),
            depth_m,
            semantic: Some(semantic),
        };
        (obs, frame)
    }

    /// One frame of `rig` on the agent at `pose`: each camera's view as
    /// [`Observer::observe_pinhole`] gives it, in the rig's order, each with its own seed drawn
    /// from `seed` (so a camera's image does not depend on how many others the rig has).
    pub fn observe_rig(&self, pose: &Se2, seed: u64, rig: &PinholeRig) -> Vec<PinholeObservation> {
        let c = &rig.camera;
        rig.yaws_rad
            .iter()
            .enumerate()
            .map(|(k, &yaw_rad)| {
                let mount =
                    PinholeMount { camera: c.pinhole, height_m: c.height_m, yaw_rad, pitch_rad: c.pitch_rad };
                let seed = Rng::derived(seed ^ RIG_STREAM, k as u64).next_u64();
                self.observe_pinhole(pose, seed, &mount).0
            })
            .collect()
    }
}

/// Settings of `tlo2m record`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(default)]
pub struct RecordConfig {
    /// The renderer.
    pub render: RenderConfig,
    /// The outbound episode.
    pub episode: EpisodeConfig,
    /// The detector model.
    pub detector: Detector,
}

/// Seconds between frames of recorded sequences (a low-frequency camera: one frame per action).
pub const FRAME_INTERVAL_S: f64 = 1.0;

/// Draws the outbound episode of `seed` in `world` and records it in `out_dir`: the sequence the
/// agent reads, and `groundtruth.txt` plus `episode.json` for evaluation. `progress(done, total)`
/// is called after each frame.
pub fn record_episode(
    world: &World,
    config: &RecordConfig,
    seed: u64,
    out_dir: &Path,
    mut progress: impl FnMut(usize, usize),
) -> Result<Episode> {
    let episode = generate_episode(&world.nav, &world.scene.name, &config.episode, seed)?;
    let observer = Observer::new(world, config.render, config.detector.clone());
    // Written beside an old recording and swapped in when complete: a failure leaves it whole.
    let keep = |rel: &Path| !tlo2m_sequence::is_frame_file(rel);
    tlo2m_sequence::replace_folder_when_done(out_dir, keep, |staging| {
        write_recording(world, config, seed, &episode, &observer, staging, &mut progress)
    })?;
    Ok(episode)
}

/// The frames of `episode` and its ground truth, into `out_dir`.
fn write_recording(
    world: &World,
    config: &RecordConfig,
    seed: u64,
    episode: &Episode,
    observer: &Observer,
    out_dir: &Path,
    progress: &mut impl FnMut(usize, usize),
) -> Result<()> {
    let seq_err = |e: tlo2m_sequence::SequenceError| SimError::Parse {
        path: out_dir.to_path_buf(),
        message: e.to_string(),
    };
    let mut writer = SequenceWriter::create(out_dir, observer.camera_info()).map_err(seq_err)?;
    let n = episode.poses.len();
    for (k, pose) in episode.poses.iter().enumerate() {
        let (obs, _) = observer.observe(pose, Rng::derived(seed, k as u64).next_u64());
        writer.push(&obs, episode.actions[k], episode.collided[k]).map_err(seq_err)?;
        progress(k + 1, n);
    }
    write_groundtruth(
        &out_dir.join("groundtruth.txt"),
        &episode.poses,
        FRAME_INTERVAL_S,
        config.render.camera_height_m as f64,
    )?;
    let ep_path = out_dir.join("episode.json");
    let json = serde_json::to_vec_pretty(episode)
        .map_err(|e| SimError::Parse { path: ep_path.clone(), message: e.to_string() })?;
    tlo2m_sequence::write_atomically(&ep_path, &json).map_err(seq_err)?;
    let source = serde_json::json!({
        "generator": "tlo2m record",
        "scene": world.scene.name,
        "seed": seed,
        "noise": config.episode.noise,
        "detector": config.detector,
        "ground_truth": "groundtruth.txt and episode.json (evaluation only)",
    });
    writer.finish(FRAME_INTERVAL_S, source).map_err(seq_err)?;
    Ok(())
}
