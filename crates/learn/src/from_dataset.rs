//! φ and ψ trained on a localizability dataset folder (`tlo2m dataset localizability`): its
//! panoramas as input planes, split by scene (the last scenes of its list validate), φ's labels
//! from the thresholded eq. 1 scores, and the notes a weights file keeps of its training.

use crate::dataset::{Manifest, read_label_summary, read_samples, read_scores};
use crate::error::{LearnError, Result};
use crate::{EpochLog, NetConfig, Phi, Psi, TrainConfig, input_planes, localizability, train_phi, train_psi};
use std::path::Path;
use std::time::Instant;

/// Which samples of a dataset train and which validate.
#[derive(Clone, Copy, Debug)]
pub struct SplitConfig {
    /// Scenes at the end of the dataset's scene list held out for validation.
    pub val_scenes: usize,
    /// Use at most this many training samples (0: all).
    pub limit: usize,
}

/// A dataset's panoramas as input planes with their sample index, split by scene.
struct Split {
    manifest: Manifest,
    train: Vec<(Vec<f32>, usize)>,
    val: Vec<(Vec<f32>, usize)>,
    val_scenes: Vec<String>,
}

fn split(data: &Path, net: &NetConfig, config: SplitConfig) -> Result<Split> {
    let manifest = Manifest::read(data)?;
    if config.val_scenes >= manifest.scenes.len() {
        return Err(LearnError::Input(format!(
            "--val-scenes {} leaves no training scene of {}",
            config.val_scenes,
            manifest.scenes.len()
        )));
    }
    let first_val = manifest.scenes.len() - config.val_scenes;
    let mut train = Vec::new();
    let mut val = Vec::new();
    let planes = read_samples(data, &manifest, |i, s| {
        input_planes(&s.observation, net.pool).map(|p| (i, s.scene as usize, p))
    })?;
    for r in planes {
        let (i, scene, p) = r?;
        if scene >= first_val { val.push((p, i)) } else { train.push((p, i)) }
    }
    if config.limit > 0 {
        train.truncate(config.limit);
    }
    let val_scenes = manifest.scenes[first_val..].to_vec();
    Ok(Split { manifest, train, val, val_scenes })
}

/// What a training ran on, for its report.
#[derive(Clone, Debug)]
pub struct TrainingSet {
    /// Training examples.
    pub train: usize,
    /// Positive training examples (φ; 0 for ψ).
    pub positives: usize,
    /// Validation examples (φ), or panoramas probed for the embedding's spread (ψ).
    pub validation: usize,
    /// The held-out scenes.
    pub val_scenes: Vec<String>,
    /// φ's label: `L ≥ threshold` at `temperature` (φ only).
    pub label: Option<(f32, f32)>,
}

impl std::fmt::Display for TrainingSet {
    /// φ: `N training samples (P positive), V validation ([scenes]); L ≥ t at T = …`; ψ: `N
    /// training panoramas, spread probed on V validation ones`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.label {
            Some((threshold, temperature)) => write!(
                f,
                "{} training samples ({} positive), {} validation ({:?}); L ≥ {threshold:.4} at T = {temperature}",
                self.train, self.positives, self.validation, self.val_scenes
            ),
            None => write!(
                f,
                "{} training panoramas, spread probed on {} validation ones",
                self.train, self.validation
            ),
        }
    }
}

/// A trained network, its weights file's notes (dataset, settings, time, the epochs' logs) and
/// what it trained on.
#[derive(Debug)]
pub struct Trained<N> {
    /// The network.
    pub net: N,
    /// The notes for [`Phi::to_bytes`] / [`Psi::to_bytes`].
    pub notes: serde_json::Value,
    /// The training time, seconds.
    pub seconds: f64,
}

/// φ on the thresholded eq. 1 labels of `data`; `on_set` hears what it trains on before the
/// first epoch, `log` after each.
pub fn train_phi_on(
    data: &Path,
    config: &TrainConfig,
    split_config: SplitConfig,
    on_set: &mut dyn FnMut(&TrainingSet),
    log: &mut dyn FnMut(&EpochLog),
) -> Result<Trained<Phi>> {
    let s = split(data, &config.net, split_config)?;
    let summary = read_label_summary(data)?;
    let scores = read_scores(data, &s.manifest)?;
    let label =
        |i: usize| localizability(&scores[i], 0, summary.temperature).is_some_and(|l| l >= summary.threshold);
    let train: Vec<(Vec<f32>, bool)> = s.train.into_iter().map(|(p, i)| (p, label(i))).collect();
    let val: Vec<(Vec<f32>, bool)> = s.val.into_iter().map(|(p, i)| (p, label(i))).collect();
    on_set(&TrainingSet {
        train: train.len(),
        positives: train.iter().filter(|e| e.1).count(),
        validation: val.len(),
        val_scenes: s.val_scenes.clone(),
        label: Some((summary.threshold, summary.temperature)),
    });
    let t0 = Instant::now();
    let (phi, logs) = train_phi(&train, &val, config, log)?;
    let seconds = t0.elapsed().as_secs_f64();
    let mut notes = notes(data, &s.manifest, &s.val_scenes, config, seconds, &logs);
    notes["refs"] = serde_json::json!(s.manifest.refs);
    notes["temperature"] = serde_json::json!(summary.temperature);
    notes["threshold"] = serde_json::json!(summary.threshold);
    Ok(Trained { net: phi, notes, seconds })
}

/// Panoramas of the held-out scenes on which ψ's embedding spread is probed.
const PROBE_PANORAMAS: usize = 256;

/// ψ (SimSiam) on the panoramas of `data`; `on_set` hears what it trains on before the first
/// epoch, `log` after each.
pub fn train_psi_on(
    data: &Path,
    config: &TrainConfig,
    split_config: SplitConfig,
    on_set: &mut dyn FnMut(&TrainingSet),
    log: &mut dyn FnMut(&EpochLog),
) -> Result<Trained<Psi>> {
    let s = split(data, &config.net, split_config)?;
    let train: Vec<Vec<f32>> = s.train.into_iter().map(|(p, _)| p).collect();
    let probe: Vec<Vec<f32>> = s.val.into_iter().take(PROBE_PANORAMAS).map(|(p, _)| p).collect();
    on_set(&TrainingSet {
        train: train.len(),
        positives: 0,
        validation: probe.len(),
        val_scenes: s.val_scenes.clone(),
        label: None,
    });
    let t0 = Instant::now();
    let (psi, logs) = train_psi(&train, &probe, config, log)?;
    let seconds = t0.elapsed().as_secs_f64();
    let notes = notes(data, &s.manifest, &s.val_scenes, config, seconds, &logs);
    Ok(Trained { net: psi, notes, seconds })
}

/// The notes both networks' weights keep of their training: the dataset, the held-out scenes,
/// the settings, the time and threads, every epoch's log.
fn notes(
    data: &Path,
    m: &Manifest,
    val_scenes: &[String],
    config: &TrainConfig,
    seconds: f64,
    logs: &[EpochLog],
) -> serde_json::Value {
    serde_json::json!({
        "data": data.display().to_string(),
        "scenes": m.scenes,
        "samples": m.samples,
        "dataset_seed": m.seed,
        "val_scenes": val_scenes,
        "train": config,
        "training_seconds": seconds,
        "threads": rayon::current_num_threads(),
        "epochs": logs,
    })
}
