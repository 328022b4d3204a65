//! `tlo2m dataset`: datasets for the learned networks.

use crate::args::{DatasetMasksArg, Scenes, positive};
use crate::util::{create_dir, progress};
use anyhow::Result;
use std::path::PathBuf;
use std::sync::Mutex;
use tlo2m_eval::Shard;
use tlo2m_eval::dataset::{DatasetConfig, DatasetPart, Phase, ScoringConfig, generate_dataset_part};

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
        #[arg(long, value_enum, default_value_t = DatasetMasksArg::Default)]
        detector: DatasetMasksArg,
        /// Softmax temperature of eq. 1 on the normalised scores.
        #[arg(long, default_value_t = ScoringConfig::default().temperature, value_parser = positive::<f32>)]
        temperature: f32,
        /// Make only the dataset shards `j` with `j mod N = I` (`I/N`), in the stage `--stage`
        /// names: an array job's task on a cluster (scripts/dataset-slurm.sh). A last run without
        /// --shard finds everything made and writes the labels.
        #[arg(long, requires = "stage")]
        shard: Option<Shard>,
        /// The stage of a sharded run: `panoramas` (every shard first), then `scores`.
        #[arg(long, value_enum, requires = "shard")]
        stage: Option<Stage>,
    },
}

/// The stages of a sharded dataset.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Stage {
    /// Render the panoramas of the shard.
    Panoramas,
    /// Score the shard's samples against their references (needs every panorama).
    Scores,
}

pub fn run(c: Command) -> Result<()> {
    let Command::Localizability {
        scenes,
        samples,
        refs,
        out,
        seed,
        shard_size,
        detector,
        temperature,
        shard,
        stage,
    } = c;
    let part = match (shard, stage) {
        (Some(s), Some(Stage::Panoramas)) => DatasetPart::Panoramas(s),
        (Some(s), Some(Stage::Scores)) => DatasetPart::Scores(s),
        _ => DatasetPart::Whole,
    };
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
    let report = generate_dataset_part(&out, &config, part, &|p, done, total| {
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
    match part {
        DatasetPart::Whole => crate::util::write_json(&out.join("generate-report.json"), &report),
        _ => Ok(()),
    }
}
