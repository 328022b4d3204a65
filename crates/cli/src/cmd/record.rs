//! `tlo2m record`: an outbound episode as a sequence.

use crate::args::EpisodeArgs;
use crate::util::progress;
use anyhow::Result;
use std::path::PathBuf;
use tlo2m_sim::{RecordConfig, record_episode};

/// Record the outbound episode of a seed: the noisy expert walks 30–80 actions and the panorama
/// after each is written as a sequence (rgb/, depth/, semantic/, actions.txt, sequence.json), with
/// groundtruth.txt (TUM) and episode.json for evaluation.
///
/// Example: tlo2m record --scene house:test/0 --seed 1 --out out/seq
#[derive(clap::Args)]
pub struct Args {
    /// Scene name or file.
    #[arg(long)]
    scene: String,
    /// Episode seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    episode: EpisodeArgs,
}

pub fn run(a: Args) -> Result<()> {
    let config =
        RecordConfig { episode: a.episode.episode(), detector: a.episode.detector(), ..Default::default() };
    let world = crate::util::load_world(&a.scene)?;
    let pb = progress(0, "recording");
    let ep = record_episode(&world, &config, a.seed, &a.out, |done, total| {
        pb.set_length(total as u64);
        pb.set_position(done as u64);
    })?;
    pb.finish_and_clear();
    crate::util::write_json(&a.out.join("record_config.json"), &config)?;
    println!(
        "{}: {} frames, {} actions, geodesic {:.2} m, {} collisions",
        a.out.display(),
        ep.poses.len(),
        ep.num_actions(),
        ep.geodesic_m,
        ep.collided.iter().filter(|c| **c).count()
    );
    Ok(())
}
