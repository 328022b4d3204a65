//! `tlo2m train`: trains the learned networks on a localizability dataset.

use crate::progress::clock;
use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use tlo2m_learn::dataset::{Manifest, read_label_summary, read_samples, read_scores};
use tlo2m_learn::{EpochLog, NetConfig, TrainConfig, input_planes, localizability, train_phi, train_psi};

/// Training.
#[derive(clap::Subcommand)]
pub enum Command {
    /// φ: the localizability classifier, on the thresholded eq. 1 labels of `--data`. The last
    /// `--val-scenes` scenes of the dataset are held out for validation (model selection).
    ///
    /// Example: tlo2m train localizability --data data/loc-train --out models/phi.safetensors
    Localizability {
        /// A dataset made by `tlo2m dataset localizability`.
        #[arg(long)]
        data: PathBuf,
        /// Weights file to write.
        #[arg(long, default_value = tlo2m_learn::DEFAULT_PHI_PATH)]
        out: PathBuf,
        #[command(flatten)]
        common: Common,
    },
    /// ψ: the SimSiam similarity encoder, on the panoramas of `--data`.
    ///
    /// Example: tlo2m train similarity --data data/loc-train --out models/psi.safetensors
    Similarity {
        /// A dataset made by `tlo2m dataset localizability` (only its panoramas are used).
        #[arg(long)]
        data: PathBuf,
        /// Weights file to write.
        #[arg(long, default_value = tlo2m_learn::DEFAULT_PSI_PATH)]
        out: PathBuf,
        #[command(flatten)]
        common: Common,
    },
}

/// Settings shared by both.
#[derive(clap::Args)]
pub struct Common {
    /// Passes over the training set.
    #[arg(long, default_value_t = 8)]
    epochs: usize,
    /// Examples per step.
    #[arg(long, default_value_t = 32)]
    batch: usize,
    /// AdamW learning rate (default: 2e-3 for φ, 1e-3 for ψ).
    #[arg(long)]
    lr: Option<f64>,
    /// Seed of the initialisation, shuffles and augmentations.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Scenes at the end of the dataset's scene list held out for validation.
    #[arg(long, default_value_t = 2)]
    val_scenes: usize,
    /// Use at most this many training samples (0: all).
    #[arg(long, default_value_t = 0)]
    limit: usize,
    /// Stop after this many steps (0: no limit), for smoke runs.
    #[arg(long, default_value_t = 0)]
    max_steps: usize,
}

/// The per-epoch line on stderr, a progress line too: `epoch 2/6: loss …, 1 min 20 s elapsed,
/// about 2 min 40 s left`.
fn epoch_printer(epochs: usize) -> impl FnMut(&EpochLog) {
    let start = std::time::Instant::now();
    move |l: &EpochLog| {
        let mut line = format!("epoch {:>2}/{epochs}: loss {:.4} ({:.0} s)", l.epoch, l.loss, l.seconds);
        if let Some(m) = &l.validation {
            line += &format!(
                ", validation acc {:.3} bal {:.3} auc {:.3} (n={})",
                m.accuracy, m.balanced_accuracy, m.roc_auc, m.n
            );
        }
        if let Some(s) = l.embedding_std {
            line += &format!(", embedding std {s:.4}");
        }
        let elapsed = start.elapsed();
        line += &format!("; {} elapsed", clock(elapsed));
        if l.epoch > 0 && epochs > l.epoch {
            let left = elapsed.as_secs_f64() * (epochs - l.epoch) as f64 / l.epoch as f64;
            line += &format!(", about {} left", clock(std::time::Duration::from_secs_f64(left)));
        }
        eprintln!("{line}");
    }
}

/// Samples' planes with their scene index, split into training and validation by scene.
struct Split {
    train: Vec<(Vec<f32>, usize)>,
    val: Vec<(Vec<f32>, usize)>,
    val_scenes: Vec<String>,
}

fn load(data: &Path, net: &NetConfig, common: &Common) -> Result<(Manifest, Split)> {
    let manifest = Manifest::read(data)?;
    if common.val_scenes >= manifest.scenes.len() {
        bail!("--val-scenes {} leaves no training scene of {}", common.val_scenes, manifest.scenes.len());
    }
    let first_val = manifest.scenes.len() - common.val_scenes;
    let mut train = Vec::new();
    let mut val = Vec::new();
    let planes = read_samples(data, &manifest, |i, s| {
        input_planes(&s.observation, net.pool).map(|p| (i, s.scene as usize, p))
    })?;
    for r in planes {
        let (i, scene, p) = r?;
        if scene >= first_val { val.push((p, i)) } else { train.push((p, i)) }
    }
    if common.limit > 0 {
        train.truncate(common.limit);
    }
    let val_scenes = manifest.scenes[first_val..].to_vec();
    Ok((manifest, Split { train, val, val_scenes }))
}

fn write_model(out: &Path, bytes: &[u8]) -> Result<()> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        crate::util::create_dir(dir)?;
    }
    tlo2m_sequence::write_atomically(out, bytes).with_context(|| format!("cannot write {}", out.display()))
}

pub fn run(c: Command) -> Result<()> {
    match c {
        Command::Localizability { data, out, common } => {
            let config = TrainConfig {
                epochs: common.epochs,
                batch: common.batch,
                lr: common.lr.unwrap_or(TrainConfig::phi().lr),
                seed: common.seed,
                max_steps: common.max_steps,
                ..TrainConfig::phi()
            };
            let (manifest, split) = load(&data, &config.net, &common)?;
            let summary = read_label_summary(&data)?;
            let scores = read_scores(&data, &manifest)?;
            let label = |i: usize| {
                localizability(&scores[i], 0, summary.temperature).is_some_and(|l| l >= summary.threshold)
            };
            let train: Vec<(Vec<f32>, bool)> = split.train.into_iter().map(|(p, i)| (p, label(i))).collect();
            let val: Vec<(Vec<f32>, bool)> = split.val.into_iter().map(|(p, i)| (p, label(i))).collect();
            let pos = train.iter().filter(|e| e.1).count();
            eprintln!(
                "φ: {} training samples ({pos} positive), {} validation ({:?}); L ≥ {:.4} at T = {}",
                train.len(),
                val.len(),
                split.val_scenes,
                summary.threshold,
                summary.temperature
            );
            let t0 = std::time::Instant::now();
            let (phi, logs) = train_phi(&train, &val, &config, &mut epoch_printer(config.epochs))?;
            let seconds = t0.elapsed().as_secs_f64();
            let notes = serde_json::json!({
                "data": data.display().to_string(),
                "scenes": manifest.scenes,
                "samples": manifest.samples,
                "refs": manifest.refs,
                "dataset_seed": manifest.seed,
                "temperature": summary.temperature,
                "threshold": summary.threshold,
                "val_scenes": split.val_scenes,
                "train": config,
                "training_seconds": seconds,
                "threads": rayon::current_num_threads(),
                "epochs": logs,
            });
            write_model(&out, &phi.to_bytes(&notes)?)?;
            println!("wrote {} after {:.0} s of training", out.display(), seconds);
        }
        Command::Similarity { data, out, common } => {
            let config = TrainConfig {
                epochs: common.epochs,
                batch: common.batch,
                lr: common.lr.unwrap_or(TrainConfig::psi().lr),
                seed: common.seed,
                max_steps: common.max_steps,
                ..TrainConfig::psi()
            };
            let (manifest, split) = load(&data, &config.net, &common)?;
            let train: Vec<Vec<f32>> = split.train.into_iter().map(|(p, _)| p).collect();
            let probe: Vec<Vec<f32>> = split.val.into_iter().take(256).map(|(p, _)| p).collect();
            eprintln!(
                "ψ: {} training panoramas, spread probed on {} validation ones",
                train.len(),
                probe.len()
            );
            let t0 = std::time::Instant::now();
            let (psi, logs) = train_psi(&train, &probe, &config, &mut epoch_printer(config.epochs))?;
            let seconds = t0.elapsed().as_secs_f64();
            let notes = serde_json::json!({
                "data": data.display().to_string(),
                "scenes": manifest.scenes,
                "samples": manifest.samples,
                "dataset_seed": manifest.seed,
                "val_scenes": split.val_scenes,
                "train": config,
                "training_seconds": seconds,
                "threads": rayon::current_num_threads(),
                "epochs": logs,
            });
            write_model(&out, &psi.to_bytes(&notes)?)?;
            println!("wrote {} after {:.0} s of training", out.display(), seconds);
        }
    }
    Ok(())
}
