//! `tlo2m train`: trains the learned networks on a localizability dataset.

use crate::progress::clock;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use tlo2m_learn::{EpochLog, SplitConfig, TrainConfig, TrainingSet, train_phi_on, train_psi_on};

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
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    epochs: u64,
    /// Examples per step.
    #[arg(long, default_value_t = 32, value_parser = clap::value_parser!(u64).range(1..=4096))]
    batch: u64,
    /// AdamW learning rate, > 0 (default: 2e-3 for φ, 1e-3 for ψ).
    #[arg(long, value_parser = crate::args::positive::<f64>)]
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

/// The per-epoch line on stderr, a progress line too: `epoch  2/6: loss …; 1 min 20 s elapsed,
/// about 2 min 40 s left`.
fn epoch_printer(epochs: usize) -> impl FnMut(&EpochLog) {
    let start = std::time::Instant::now();
    move |l: &EpochLog| {
        let elapsed = start.elapsed();
        let mut line = format!("epoch {:>2}/{epochs}: {l}; {} elapsed", l.epoch, clock(elapsed));
        if l.epoch > 0 && epochs > l.epoch {
            let left = elapsed.as_secs_f64() * (epochs - l.epoch) as f64 / l.epoch as f64;
            line += &format!(", about {} left", clock(std::time::Duration::from_secs_f64(left)));
        }
        eprintln!("{line}");
    }
}

fn write_model(out: &Path, bytes: &[u8], seconds: f64) -> Result<()> {
    crate::util::create_parent(out)?;
    tlo2m_sequence::write_atomically(out, bytes)
        .with_context(|| format!("cannot write {}", out.display()))?;
    println!("wrote {} after {seconds:.0} s of training", out.display());
    Ok(())
}

pub fn run(c: Command) -> Result<()> {
    match c {
        Command::Localizability { data, out, common } => {
            let config = common.config(TrainConfig::phi());
            let on_set = &mut |s: &TrainingSet| eprintln!("φ: {s}");
            let t = train_phi_on(&data, &config, common.split(), on_set, &mut epoch_printer(config.epochs))?;
            write_model(&out, &t.net.to_bytes(&t.notes)?, t.seconds)?;
        }
        Command::Similarity { data, out, common } => {
            let config = common.config(TrainConfig::psi());
            let on_set = &mut |s: &TrainingSet| eprintln!("ψ: {s}");
            let t = train_psi_on(&data, &config, common.split(), on_set, &mut epoch_printer(config.epochs))?;
            write_model(&out, &t.net.to_bytes(&t.notes)?, t.seconds)?;
        }
    }
    Ok(())
}

impl Common {
    /// The training settings: `base` (φ's or ψ's) with the flags.
    fn config(&self, base: TrainConfig) -> TrainConfig {
        TrainConfig {
            epochs: self.epochs as usize,
            batch: self.batch as usize,
            lr: self.lr.unwrap_or(base.lr),
            seed: self.seed,
            max_steps: self.max_steps,
            ..base
        }
    }

    fn split(&self) -> SplitConfig {
        SplitConfig { val_scenes: self.val_scenes, limit: self.limit }
    }
}
