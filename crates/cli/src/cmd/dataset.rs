//! `tlo2m dataset`: datasets for the learned networks.

use crate::args::{DetectorArg, Scenes, positive};
use crate::util::{create_dir, progress};
use anyhow::Result;
use std::path::PathBuf;
use std::sync::Mutex;
use tlo2m_eval::dataset::{DatasetConfig, Phase, ScoringConfig, generate_dataset};

/// Datasets.
#[derive(clap::Subcommand)]
pub enum Command {
    /// The localizability dataset of the paper's eq. 1: panoramas at random navigable poses with
    /// random headings, their O2Ms, and L(o_k) against a seeded random subset of `--refs` samples
    /// (itself included). Resumable: rerun the same command to complete an interrupted run.
    ///
    /// Example: tlo2m dataset localizability --scenes train --samples 13566 --refs 1024 --out data/loc-train
    Localizability {
        /// `train`, `test`, or a comma-separated list of scene names or files.
        #[arg(long, default_value = "train", value_parser = crate::args::scenes)]
        scenes: Scenes,
        /// Panoramas over all scenes (split evenly).
        #[arg(long, default_value_t = 13566)]
        samples: usize,
        /// References per sample, itself included.
        #[arg(long, default_value_t = 1024)]
        refs: usize,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
        /// Seed of poses, detector draws and reference subsets.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Samples per shard.
        #[arg(long, default_value_t = 128)]
        shard_size: usize,
        /// Object masks.
        #[arg(long, value_enum, default_value_t = DetectorArg::Default)]
        detector: DetectorArg,
        /// Softmax temperature of eq. 1 on the normalised scores.
        #[arg(long, default_value_t = ScoringConfig::default().temperature, value_parser = positive::<f32>)]
        temperature: f32,
    },
}

pub fn run(c: Command) -> Result<()> {
    let Command::Localizability { scenes, samples, refs, out, seed, shard_size, detector, temperature } = c;
    create_dir(&out)?;
    let config = DatasetConfig {
        scenes: scenes.0,
        samples,
        refs,
        seed,
        shard_size,
        detector: detector.into(),
        scoring: ScoringConfig { temperature, ..ScoringConfig::default() },
    };
    let pb = progress(0, "panoramas");
    let phase: Mutex<Option<Phase>> = Mutex::new(None);
    let report = generate_dataset(&out, &config, &|p, done, total| {
        if let Ok(mut current) = phase.lock()
            && *current != Some(p)
        {
            *current = Some(p);
            pb.phase(total as u64, p.name());
        }
        pb.set_position(done as u64);
    })?;
    pb.finish_and_clear();
    println!("{}: {report}", out.display());
    crate::util::write_json(&out.join("generate-report.json"), &report)
}
