//! `tlo2m home`: one outbound walk and its homing, with the episode log and a plan view.

use crate::args::{EpisodeArgs, MethodArg};
use crate::util::{create_dir, write_json};
use anyhow::Result;
use std::path::PathBuf;
use tlo2m_eval::homing::{HomingRunConfig, episode_plan, judge_for, outbound, run_method};
use tlo2m_nav::Method;
use tlo2m_sequence::write_png_rgb8;
use tlo2m_sim::{EpisodeConfig, World};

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
    #[arg(long, value_enum, default_value_t = MethodArg(Method::Tlo2m))]
    method: MethodArg,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    episode: EpisodeArgs,
    /// Do not use the shipped φ and ψ: methods that ask for them select nodes by distance.
    #[arg(long)]
    no_models: bool,
}

pub fn run(a: Args) -> Result<()> {
    let method = a.method.0;
    let config = HomingRunConfig {
        episode: EpisodeConfig { noise: a.episode.noise(), ..Default::default() },
        detector: a.episode.detector(),
        use_models: !a.no_models,
        ..Default::default()
    };
    let world = World::load(&a.scene)?;
    let out = outbound(&world, &config, a.seed)?;
    let mut judge = judge_for(method, &config)?;
    let judge = judge.as_mut().map(|j| j as &mut dyn tlo2m_nav::PlaceJudge);
    let (result, memory) = run_method(&world, &out, method, &config, judge)?;
    create_dir(&a.out)?;
    memory.write_file(&a.out.join("map.tlo2m"))?;
    write_json(&a.out.join("episode.json"), &serde_json::json!({ "config": config, "result": result }))?;
    if result.outbound.is_empty() {
        anyhow::bail!("{} seed {}: an empty episode", world.scene.name, a.seed);
    }
    let img = episode_plan(&world, &result, 0.02);
    write_png_rgb8(&a.out.join("home.png"), img.spec.width, img.spec.height, &img.rgb)?;
    println!(
        "{} {} seed {}: {} — final distance {:.2} m, {} homing actions ({} collisions), {} nodes for {} \
         outbound actions (sparsity {:.3}), map {} bytes, agent {:.1} ms/step",
        world.scene.name,
        method,
        a.seed,
        if result.success { "SUCCESS" } else { "failure" },
        result.final_distance_m,
        result.homing_actions,
        result.collisions,
        result.nodes,
        result.outbound_actions,
        result.sparsity,
        result.map_bytes,
        result.ms_per_step,
    );
    Ok(())
}
