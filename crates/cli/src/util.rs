//! Helpers shared by the subcommands: poses, progress, output files.

use crate::progress::Progress;
use anyhow::{Context, Result, bail};
use std::path::Path;
use tlo2m_core::Se2;

/// Progress on stderr: a bar with ETA on a terminal, plain lines elsewhere ([`Progress`]).
pub fn progress(len: u64, what: &str) -> Progress {
    Progress::new(len, what)
}

/// Creates a folder (and its parents), naming it in the error.
pub fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create folder {}", dir.display()))
}

/// Refuses an output path that is one of the command's inputs (after resolving links and `..`),
/// so that `map show a.tlo2m --out a.tlo2m` does not replace the map with a picture.
pub fn refuse_input_as_output(out: &Path, inputs: &[&Path]) -> Result<()> {
    let resolve = |p: &Path| {
        std::fs::canonicalize(p).ok().or_else(|| {
            let parent = p.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
            Some(std::fs::canonicalize(parent).ok()?.join(p.file_name()?))
        })
    };
    let Some(target) = resolve(out) else { return Ok(()) };
    for input in inputs {
        if resolve(input).is_some_and(|i| i == target) {
            bail!(
                "--out {}: is the command's input {}; refusing to overwrite it",
                out.display(),
                input.display()
            );
        }
    }
    Ok(())
}

/// Creates the folder an output file goes into when it is missing: every command does, for every
/// file it writes (`--out`, `--json`).
pub fn create_parent(path: &Path) -> Result<()> {
    match path.parent().filter(|d| !d.as_os_str().is_empty()) {
        Some(dir) if !dir.is_dir() => create_dir(dir),
        _ => Ok(()),
    }
}

/// Writes JSON atomically ([`tlo2m_eval::bench::write_json`]), creating its folder.
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<()> {
    create_parent(path)?;
    Ok(tlo2m_eval::bench::write_json(path, value)?)
}

/// Loads a scene by name or path ([`tlo2m_sim::World::load`]) and says on stderr what its
/// importer skipped (a furniture model that is missing, …), one warning a line.
pub fn load_world(name: &str) -> Result<tlo2m_sim::World> {
    let world = tlo2m_sim::World::load(name)?;
    for w in &world.scene.warnings {
        eprintln!("warning: {name}: {w}");
    }
    Ok(world)
}

/// The pose of `--pose X,Z,YAW_DEG` or, with `--random SEED`, a seeded random navigable pose of
/// `world`; checked to be navigable.
pub fn scene_pose(world: &tlo2m_sim::World, pose: Option<Se2>, random: Option<u64>) -> Result<Se2> {
    let pose = match (pose, random) {
        (Some(p), _) => p,
        (None, Some(seed)) => world.nav.random_navigable_pose(&mut tlo2m_core::Rng::new(seed)),
        (None, None) => bail!("give --pose X,Z,YAW_DEG or --random SEED"),
    };
    world.nav.check_pose(&pose)?;
    Ok(pose)
}
