//! `tlo2m export-tum` with honest views: a recording of `tlo2m record` exported in TUM RGB-D
//! layout with each pinhole view rendered from the recorded scene at its frame's true pose,
//! through the camera's own rays at its own resolution ([`Observer::observe_pinhole`]), instead
//! of cut out of the 64 × 256 panorama (where a 640 × 480 view holds about 45 × 35 panorama
//! pixels blown up into blocks, and a feature tracker finds mostly the blocks' edges). The
//! odometry written beside the views stays the agent's dead reckoning, never ground truth.

use crate::Detector;
use crate::episode::Episode;
use crate::error::{Result, SimError};
use crate::record::Observer;
use crate::render::{PinholeMount, RenderConfig};
use crate::world::World;
use std::path::Path;
use tlo2m_core::Rng;
use tlo2m_sequence::{SequenceReader, TumExport, TumExportOptions, ViewSource, export_tum_with};

/// The file of a recording that names its scene and holds its true poses.
pub const EPISODE_FILE: &str = "episode.json";

/// Whether `seq_dir` is a recording whose scene can be rendered again (it has an `episode.json`).
pub fn has_episode(seq_dir: &Path) -> bool {
    seq_dir.join(EPISODE_FILE).is_file()
}

/// The episode of a recording of `tlo2m record` (its `episode.json`: the scene, the seed, the
/// true poses, the actions): the simulator's and the evaluation's, never the agent's.
pub fn read_recorded_episode(dir: &Path) -> Result<Episode> {
    let path = dir.join(EPISODE_FILE);
    let text = tlo2m_sequence::read_input_to_string(&path)
        .map_err(|source| SimError::Io { path: path.clone(), source })?;
    let episode: Episode = serde_json::from_str(&text)
        .map_err(|e| SimError::Parse { path: path.clone(), message: e.to_string() })?;
    let n = episode.poses.len();
    if n == 0 || episode.actions.len() != n || episode.collided.len() != n {
        return Err(SimError::Parse {
            path,
            message: format!(
                "{n} poses, {} actions, {} bump flags: expected as many of each, at least one",
                episode.actions.len(),
                episode.collided.len()
            ),
        });
    }
    Ok(episode)
}

/// Exports the recording in `seq_dir` into `out` as [`tlo2m_sequence::export_tum`] does, with
/// every view rendered (see the module docs) and its masks from the detector the recording
/// names (the default model where it names none); `progress(done, total)` after each frame.
/// The scene is loaded from the name in `episode.json`.
pub fn export_tum_rendered(
    seq_dir: &Path,
    out: &Path,
    options: &TumExportOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<TumExport> {
    let seq_err = |path: &Path, e: tlo2m_sequence::SequenceError| SimError::Parse {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let ep_path = seq_dir.join(EPISODE_FILE);
    let episode = read_recorded_episode(seq_dir)?;
    let seq = SequenceReader::open(seq_dir).map_err(|e| seq_err(seq_dir, e))?;
    if seq.len() != episode.poses.len() {
        return Err(SimError::Parse {
            path: ep_path,
            message: format!("{} poses for a sequence of {} frames", episode.poses.len(), seq.len()),
        });
    }
    let world = World::load(&episode.scene)?;
    let camera = seq.info().camera;
    let render = RenderConfig {
        camera_height_m: camera.height_m,
        min_depth_m: camera.min_depth_m,
        max_depth_m: camera.max_depth_m,
        ..RenderConfig::default()
    };
    let detector: Detector = seq
        .info()
        .source
        .get("detector")
        .and_then(|d| serde_json::from_value(d.clone()).ok())
        .unwrap_or_default();
    let observer = Observer::new(&world, render, detector);
    let mut view =
        |k: usize, _: &tlo2m_sequence::Observation, camera: &tlo2m_sequence::PinholeCameraInfo, yaw: f64| {
            let mount = PinholeMount {
                camera: camera.pinhole,
                height_m: camera.height_m,
                yaw_rad: yaw as f32,
                pitch_rad: camera.pitch_rad,
            };
            // Frame k's stream, as `tlo2m record` draws its panorama, then one per view.
            let seed =
                Rng::derived(Rng::derived(episode.seed, k as u64).next_u64(), yaw.to_bits()).next_u64();
            Ok(observer.observe_pinhole(&episode.poses[k], seed, &mount).0)
        };
    let name = format!("rendered from {}", episode.scene);
    export_tum_with(&seq, out, options, ViewSource { name: &name, view: &mut view }, progress)
        .map_err(|e| seq_err(out, e))
}
