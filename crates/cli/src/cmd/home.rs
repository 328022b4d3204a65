//! `tlo2m home`: one outbound walk and its homing, with the episode log and a plan view.

use crate::args::{EpisodeArgs, MemoryArgs};
use crate::util::{create_dir, write_json};
use anyhow::{Result, bail};
use std::path::PathBuf;
use tlo2m_eval::homing::{episode_plan, judge_for, outbound, run_method};
use tlo2m_nav::Method;
use tlo2m_sequence::write_png_rgb8;

/// Walk out and home in one scene: the noisy expert walks the outbound episode of a seed, the
/// method builds its memory from what the agent saw, then the agent homes from where the walk
/// ended. Writes `episode.json` (every action with the true and believed pose, the node events
/// and matches, the metrics), `map.tlo2m` (the memory) and `home.png` (the plan with the outbound
/// walk in grey, the true homing path in blue, the believed one in orange, node centres in cyan
/// where they truly are, the start in green).
///
/// Example: tlo2m home --scene house:test/0 --seed 1 --method tlo2m --out out/home
#[derive(clap::Args)]
pub struct Args {
    /// Scene name or file.
    #[arg(long)]
    scene: String,
    /// Episode seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Method.
    #[arg(long, default_value = "tlo2m", value_parser = crate::args::method())]
    method: Method,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    episode: EpisodeArgs,
    #[command(flatten)]
    memory: MemoryArgs,
}

pub fn run(a: Args) -> Result<()> {
    let method = a.method;
    let config = a.episode.run_config(&a.memory);
    let world = crate::util::load_world(&a.scene)?;
    let out = outbound(&world, &config, a.seed)?;
    let mut judge = judge_for(method, &config)?;
    let judge = judge.as_mut().map(|j| j as &mut dyn tlo2m_nav::PlaceJudge);
    let (result, memory) = run_method(&world, &out, method, &config, judge)?;
    create_dir(&a.out)?;
    memory.write_file(&a.out.join("map.tlo2m"))?;
    write_json(&a.out.join("episode.json"), &serde_json::json!({ "config": config, "result": result }))?;
    if result.outbound.is_empty() {
        bail!("{} seed {}: an empty episode", world.scene.name, a.seed);
    }
    let img = episode_plan(&world, &result, 0.02);
    write_png_rgb8(&a.out.join("home.png"), img.spec.width, img.spec.height, &img.rgb)?;
    println!("{result}");
    Ok(())
}
