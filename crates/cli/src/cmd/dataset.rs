//! `tlo2m dataset`: datasets for the learned networks.

use crate::progress::Progress;
use crate::util::{create_dir, parse_scenes};
use anyhow::{Result, bail};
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
        #[arg(long, default_value = "train")]
        scenes: String,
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
        /// Masks: `default` (the detector model) or `oracle`.
        #[arg(long, default_value = "default")]
        detector: String,
        /// Softmax temperature of eq. 1 on the normalised scores.
        #[arg(long, default_value_t = ScoringConfig::default().temperature)]
        temperature: f32,
    },
}

pub fn run(c: Command) -> Result<()> {
    match c {
        Command::Localizability { scenes, samples, refs, out, seed, shard_size, detector, temperature } => {
            if !(temperature.is_finite() && temperature > 0.0) {
                bail!("--temperature {temperature}: expected a positive number");
            }
            let scenes = parse_scenes(&scenes)?;
            create_dir(&out)?;
            let config = DatasetConfig {
                scenes,
                samples,
                refs,
                seed,
                shard_size,
                detector,
                scoring: ScoringConfig { temperature, ..ScoringConfig::default() },
            };
            let bar: Mutex<Option<(Phase, Progress)>> = Mutex::new(None);
            let report = generate_dataset(&out, &config, &|phase, done, total| {
                let Ok(mut b) = bar.lock() else { return };
                if b.as_ref().is_none_or(|(p, _)| *p != phase) {
                    if let Some((_, old)) = b.take() {
                        old.finish_and_clear();
                    }
                    let what = match phase {
                        Phase::Panoramas => "panoramas",
                        Phase::Spectra => "spectra",
                        Phase::Scores => "scores",
                    };
                    *b = Some((phase, crate::util::progress(total as u64, what)));
                }
                if let Some((_, pb)) = b.as_ref() {
                    pb.set_position(done as u64);
                }
            })?;
            if let Ok(mut b) = bar.lock()
                && let Some((_, pb)) = b.take()
            {
                pb.finish_and_clear();
            }
            let l = &report.labels;
            println!(
                "{} samples × {} refs in {}: panoramas {:.1} s ({} shards made), spectra {:.1} s, \
                 scores {:.1} s ({} shards made, {:.0} pairs/s on {} threads)",
                report.samples,
                report.refs,
                out.display(),
                report.panorama_seconds,
                report.panorama_shards_made,
                report.spectra_seconds,
                report.score_seconds,
                report.score_shards_made,
                report.pairs_per_second,
                report.threads
            );
            if report.pairs_per_second > 0.0 {
                let paper = 13566.0 * 1024.0 / report.pairs_per_second;
                let per_pano = report.panorama_seconds / report.panorama_shards_made.max(1) as f64
                    * (13566.0 / config.shard_size as f64);
                println!(
                    "paper scale (13,566 × 1,024) at this rate: scores {:.0} s, panoramas about {:.0} s",
                    paper, per_pano
                );
            }
            println!(
                "L at T = {}: median {:.4}, threshold {:.4} ({} positive), quantiles {:?}",
                l.temperature,
                l.quantiles.iter().find(|q| q[0] == 0.5).map(|q| q[1]).unwrap_or(f64::NAN),
                l.threshold,
                l.positive_share,
                l.quantiles.iter().map(|q| format!("{:.2}:{:.4}", q[0], q[1])).collect::<Vec<_>>()
            );
            println!("histogram of L (20 bins over [0, 1]): {:?}", l.histogram);
            crate::util::write_json(&out.join("generate-report.json"), &report)?;
        }
    }
    Ok(())
}
