//! `tlo2m home`: one outbound walk and its homing, with the episode log and a plan view.

use crate::args::{CameraArg, CameraArgs, EpisodeArgs, FaultArgs, MemoryArgs};
use crate::util::{create_dir, write_json};
use anyhow::{Result, bail};
use std::path::PathBuf;
use tlo2m_eval::homing::{episode_plan, home_recorded, in_homing_world, judge_for, outbound, run_method};
use tlo2m_nav::Method;
use tlo2m_sequence::write_png_rgb8;

/// Walk out and home in one scene: the noisy expert walks the outbound episode of a seed, the
/// method builds its memory from what the agent saw, then the agent homes from where the walk
/// ended. Writes `episode.json` (every action with the true and believed pose, the node events
/// and matches, the metrics), `map.tlo2m` (the memory, unless it came from `--map`) and `home.png` (the plan with the outbound
/// walk in grey, the true homing path in blue, the believed one in orange, node centres in cyan
/// where they truly are, the start in green).
///
/// Teach once, home later: with `--map FILE --recording DIR` the agent homes with a saved map
/// instead (`tlo2m map build --seq DIR`), the simulator placing the robot where the walk recorded
/// in DIR (`tlo2m record`) ended; the agent reads only the map, and homes with the camera the
/// map was built from (a map of a TUM folder: that folder's pinhole camera).
///
/// The fault flags of `bench` (`--moved`, `--removed`, `--added`, `--dropped`, `--kidnap`,
/// `--bumper off`, `--detector off|degraded`) apply here too, drawn from the episode's seed as
/// the benchmark draws them; `episode.json` says what changed and where the robot was put.
///
/// Examples:
///   tlo2m home --scene house:test/0 --seed 1 --method tlo2m --out out/home
///   tlo2m home --scene house:test/0 --seed 1 --camera pinhole --out out/home-pinhole
///   tlo2m home --map out/seq.tlo2m --recording out/seq --out out/home-later
///   tlo2m home --scene house:test/0 --seed 1 --moved 3 --kidnap 1,45 --out out/home-changed
#[derive(clap::Args)]
pub struct Args {
    /// Scene name or file.
    #[arg(long, required_unless_present = "map", conflicts_with = "map")]
    scene: Option<String>,
    /// Episode seed.
    #[arg(long, default_value_t = 0, conflicts_with = "map")]
    seed: u64,
    /// Method.
    #[arg(long, default_value = "tlo2m", value_parser = crate::args::method(), conflicts_with = "map")]
    method: Method,
    /// Home with this map file (`tlo2m map build`) instead of walking out first.
    #[arg(long, requires = "recording")]
    map: Option<PathBuf>,
    /// The recording the map was built from (`tlo2m record`'s folder): where the robot starts
    /// homing and where home is.
    #[arg(long, requires = "map")]
    recording: Option<PathBuf>,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    #[command(flatten)]
    episode: EpisodeArgs,
    #[command(flatten)]
    camera: CameraArgs,
    #[command(flatten)]
    memory: MemoryArgs,
    #[command(flatten)]
    faults: FaultArgs,
}

pub fn run(a: Args) -> Result<()> {
    let mut config = a.camera.apply(a.episode.run_config(&a.memory));
    config.faults = a.faults.faults();
    config.faults.validate().map_err(anyhow::Error::msg)?;
    let (world, result, memory, config) = match (&a.map, &a.recording, &a.scene) {
        (Some(map), Some(recording), _) => {
            if a.camera.camera != CameraArg::Panorama {
                bail!("--camera with --map: the agent homes with the camera its map was built from");
            }
            let memory = tlo2m_nav::Memory::read_file(map)?;
            let (world, result, config) = home_recorded(recording, &memory, &config)?;
            (world, result, memory, config)
        }
        (_, _, Some(scene)) => {
            let world = crate::util::load_world(scene)?;
            let out = outbound(&world, &config, a.seed)?;
            let mut judge = judge_for(a.method, &config)?;
            let judge = judge.as_mut().map(|j| j as &mut dyn tlo2m_nav::PlaceJudge);
            // Home in the changed world (the memory is built from the walk's frames, taken in
            // the world as it was); the plan view shows the world the robot came back to.
            let (result, memory, changed) =
                in_homing_world(&world, &out, &config, |w| run_method(w, &out, a.method, &config, judge))?;
            (changed.unwrap_or(world), result, memory, config)
        }
        _ => bail!("give --scene, or --map with --recording"),
    };
    create_dir(&a.out)?;
    if a.map.is_none() {
        memory.write_file(&a.out.join("map.tlo2m"))?;
    }
    write_json(&a.out.join("episode.json"), &serde_json::json!({ "config": config, "result": result }))?;
    if result.outbound.is_empty() {
        bail!("{} seed {}: an empty episode", world.scene.name, result.seed);
    }
    let img = episode_plan(&world, &result, 0.02);
    write_png_rgb8(&a.out.join("home.png"), img.spec.width, img.spec.height, &img.rgb)?;
    println!("{result}");
    Ok(())
}
