//! Helpers shared by the subcommands: argument parsing, progress, output files.

use crate::progress::Progress;
use anyhow::{Context, Result, bail};
use std::path::Path;
use tlo2m_core::Se2;

/// Parses `X,Z,YAW_DEG` into a pose.
pub fn parse_pose(s: &str) -> Result<Se2> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .with_context(|| format!("--pose {s:?}: expected X,Z,YAW_DEG (metres, metres, degrees)"))?;
    if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
        bail!("--pose {s:?}: expected three finite numbers X,Z,YAW_DEG");
    }
    Ok(Se2::new(v[0], v[1], tlo2m_core::wrap_angle(v[2].to_radians())))
}

/// Progress on stderr: a bar with ETA on a terminal, plain lines elsewhere ([`Progress`]).
pub fn progress(len: u64, what: &str) -> Progress {
    Progress::new(len, what)
}

/// Creates a folder (and its parents), naming it in the error.
pub fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create folder {}", dir.display()))
}

/// Writes JSON atomically ([`tlo2m_eval::bench::write_json`]).
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    Ok(tlo2m_eval::bench::write_json(path, value)?)
}

/// Scene lists: `test` (the 12 held-out houses), `train` (the 20 training houses), `sh3d` (Sweet
/// Home 3D's nine example homes), a folder of scene files (sorted by name), or a comma-separated
/// list of names and files.
pub fn parse_scenes(s: &str) -> Result<Vec<String>> {
    let names: Vec<String> = match s {
        "test" => tlo2m_sim::Split::Test.scene_names(),
        "train" => tlo2m_sim::Split::Train.scene_names(),
        "sh3d" => tlo2m_sim::sh3d_scene_names(),
        _ if Path::new(s).is_dir() => {
            let entries =
                std::fs::read_dir(s).with_context(|| format!("--scenes {s}: cannot list the folder"))?;
            let mut files: Vec<String> = entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    let ext = p.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
                    matches!(ext.as_deref(), Some("obj" | "gltf" | "glb" | "sh3d"))
                })
                .map(|p| p.display().to_string())
                .collect();
            files.sort();
            if files.is_empty() {
                bail!("--scenes {s}: the folder holds no scene files (.obj, .gltf, .glb, .sh3d)");
            }
            files
        }
        _ => s.split(',').map(|p| p.trim().to_string()).filter(|p| !p.is_empty()).collect(),
    };
    if names.is_empty() {
        bail!("--scenes {s:?}: no scenes named");
    }
    Ok(names)
}

/// The pose of `--pose X,Z,YAW_DEG` or, with `--random SEED`, a seeded random navigable pose of
/// `world`; checked to be navigable.
pub fn scene_pose(world: &tlo2m_sim::World, pose: Option<&str>, random: Option<u64>) -> Result<Se2> {
    let pose = match (pose, random) {
        (Some(p), _) => parse_pose(p)?,
        (None, Some(seed)) => {
            let mut rng = tlo2m_core::Rng::new(seed);
            let (x, z) = world.nav.random_navigable_point(&mut rng);
            Se2::new(x, z, rng.uniform(-std::f64::consts::PI, std::f64::consts::PI))
        }
        (None, None) => bail!("give --pose X,Z,YAW_DEG or --random SEED"),
    };
    world.nav.check_pose(&pose)?;
    Ok(pose)
}
