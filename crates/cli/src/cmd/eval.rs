//! `tlo2m eval`: evaluations against the simulator's ground truth.

use crate::util::{parse_scenes, progress, write_json};
use anyhow::Result;
use std::path::PathBuf;
use tlo2m_eval::localization::{LocalizationConfig, evaluate_localization};

/// Evaluations.
#[derive(clap::Subcommand)]
pub enum Command {
    /// O2M matching between poses 0–1.5 m apart: translation and heading errors and the success
    /// rate (under 0.25 m and 10°), with and without object classes, oracle and detector masks,
    /// binned by distance.
    ///
    /// Example: tlo2m eval localization --scenes test --pairs 240 --json loc.json
    Localization {
        /// `test`, `train`, or a comma-separated list of scene names or files.
        #[arg(long, default_value = "test")]
        scenes: String,
        /// Pose pairs over all scenes.
        #[arg(long, default_value_t = 240)]
        pairs: usize,
        /// Seed of the poses and the detector.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Write the report (summary and every pair) to this JSON file.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Coarse rotations of the matcher.
        #[arg(long, default_value_t = tlo2m_matching::DEFAULT_ROTATIONS)]
        rotations: usize,
        /// Rotation refinement levels of the matcher.
        #[arg(long, default_value_t = tlo2m_matching::DEFAULT_REFINE_LEVELS)]
        refine_levels: u32,
        /// Search translations up to this far, metres (default: every translation of the map).
        #[arg(long)]
        max_translation_m: Option<f64>,
        /// Zero padding of the matcher's FFTs, cells (exact correlation for shifts up to it).
        #[arg(long, default_value_t = 0)]
        pad_cells: usize,
    },
}

pub fn run(c: Command) -> Result<()> {
    match c {
        Command::Localization {
            scenes,
            pairs,
            seed,
            json,
            rotations,
            refine_levels,
            max_translation_m,
            pad_cells,
        } => {
            let scenes = parse_scenes(&scenes)?;
            let matcher = tlo2m_matching::MatchConfig {
                rotations,
                refine_levels,
                max_translation_m,
                pad_cells,
                ..Default::default()
            };
            matcher.validate()?;
            let config = LocalizationConfig { pairs, seed, matcher, ..Default::default() };
            let pb = progress(pairs as u64, "pairs");
            let report = evaluate_localization(&scenes, &config, &|d, _| pb.set_position(d as u64))?;
            pb.finish_and_clear();
            println!(
                "{:<8} {:<15} {:>6} {:>9} {:>10} {:>10} {:>10} {:>10} {:>10}",
                "masks",
                "features",
                "pairs",
                "success",
                "succ<=1m",
                "t_med_m",
                "t_p90_m",
                "h_med_deg",
                "h_p90_deg"
            );
            for c in &report.conditions {
                println!(
                    "{:<8} {:<15} {:>6} {:>9.3} {:>10.3} {:>10.3} {:>10.3} {:>10.2} {:>10.2}",
                    c.detector,
                    c.features,
                    c.pairs,
                    c.success_rate,
                    c.success_rate_within_1m,
                    c.translation_error_m.median,
                    c.translation_error_m.p90,
                    c.heading_error_deg.median,
                    c.heading_error_deg.p90
                );
            }
            println!("by distance (success rate per bin):");
            for c in &report.conditions {
                let bins: Vec<String> = c
                    .bins
                    .iter()
                    .map(|b| {
                        format!("{:.1}-{:.1} m: {:.3} (n={})", b.from_m, b.to_m, b.success_rate, b.pairs)
                    })
                    .collect();
                println!("  {:<8} {:<15} {}", c.detector, c.features, bins.join("  "));
            }
            if let Some(path) = json {
                write_json(&path, &report)?;
            }
        }
    }
    Ok(())
}
