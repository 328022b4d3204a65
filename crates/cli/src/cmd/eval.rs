//! `tlo2m eval`: evaluations against the simulator's ground truth.

use crate::args::Scenes;
use crate::util::{progress, write_json};
use anyhow::Result;
use std::path::PathBuf;
use tlo2m_eval::dataset::{DatasetConfig, generate_dataset};
use tlo2m_eval::learned::{SimilarityConfig, evaluate_similarity};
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
        #[arg(long, default_value = "test", value_parser = crate::args::scenes)]
        scenes: Scenes,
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
    /// φ against eq. 1 labels on held-out houses: accuracy, balanced accuracy and ROC-AUC. The
    /// labelled panoramas are made (resumably) in `--data` with `tlo2m dataset localizability`'s
    /// machinery and thresholded at φ's training threshold.
    ///
    /// Example: tlo2m eval localizability --scenes test --json phi-eval.json
    Localizability {
        /// `test`, `train`, or a comma-separated list of scene names or files.
        #[arg(long, default_value = "test", value_parser = crate::args::scenes)]
        scenes: Scenes,
        /// The weights of φ.
        #[arg(long, default_value = tlo2m_learn::DEFAULT_PHI_PATH)]
        model: PathBuf,
        /// Folder of the labelled evaluation panoramas (made when missing, reused when present).
        #[arg(long, default_value = "out/dataset-eval-localizability")]
        data: PathBuf,
        /// Panoramas over all scenes.
        #[arg(long, default_value_t = 1200)]
        samples: usize,
        /// References per panorama for eq. 1, itself included.
        #[arg(long, default_value_t = 1024)]
        refs: usize,
        /// Seed of the evaluation panoramas.
        #[arg(long, default_value_t = 1000)]
        seed: u64,
        /// Write the report to this JSON file.
        #[arg(long)]
        json: Option<PathBuf>,
    },
    /// ψ: ROC-AUC of S = (cos + 1)/2 separating pairs under 1 m apart from pairs over 3 m apart in
    /// one house, and the same place with another heading from the far pairs.
    ///
    /// Example: tlo2m eval similarity --scenes test --json psi-eval.json
    Similarity {
        /// `test`, `train`, or a comma-separated list of scene names or files.
        #[arg(long, default_value = "test", value_parser = crate::args::scenes)]
        scenes: Scenes,
        /// The weights of ψ.
        #[arg(long, default_value = tlo2m_learn::DEFAULT_PSI_PATH)]
        model: PathBuf,
        /// Anchor poses per scene (each gives one near, one same-place and one far pair).
        #[arg(long, default_value_t = 100)]
        anchors: usize,
        /// Seed of the poses.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Write the report to this JSON file.
        #[arg(long)]
        json: Option<PathBuf>,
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
            let report = evaluate_localization(&scenes.0, &config, &|d, _| pb.set_position(d as u64))?;
            pb.finish_and_clear();
            print!("{}", report.table());
            json.map_or(Ok(()), |path| write_json(&path, &report))
        }
        Command::Localizability { scenes, model, data, samples, refs, seed, json } => {
            let phi = tlo2m_learn::Phi::load(&model)?;
            let threshold = phi.label_threshold();
            let config = DatasetConfig { scenes: scenes.0, samples, refs, seed, ..DatasetConfig::default() };
            let pb = progress(samples as u64, "labels");
            generate_dataset(&data, &config, &|_, d, _| pb.set_position(d as u64))?;
            pb.finish_and_clear();
            let report = tlo2m_eval::learned::evaluate_phi(&phi, &data, threshold)?;
            println!("{report}");
            json.map_or(Ok(()), |path| write_json(&path, &report))
        }
        Command::Similarity { scenes, model, anchors, seed, json } => {
            let psi = tlo2m_learn::Psi::load(&model)?;
            let config = SimilarityConfig { anchors_per_scene: anchors, seed, ..Default::default() };
            let pb = progress((anchors * scenes.0.len()) as u64, "anchors");
            let report = evaluate_similarity(&psi, &scenes.0, &config, &|d, _| pb.set_position(d as u64))?;
            pb.finish_and_clear();
            println!("{report}");
            json.map_or(Ok(()), |path| write_json(&path, &report))
        }
    }
}
