//! `tlo2m perf`: times the kernels on a fixed seeded workload, so that runs and machines compare
//! ([`tlo2m_eval::perf`]).

use anyhow::Result;
use std::path::PathBuf;
use tlo2m_eval::perf::{PerfConfig, run_perf};

/// Time the kernels: BVH build, one 64 × 256 panorama render on one thread and rays per second
/// (also through the binary BVH traversal it replaced, interleaved pose by pose, with the ratio,
/// and for another scene `house:test/0`'s render in the same loop, with the ratio),
/// the navigability grid, the O2M of one panorama (kept, and built into recycled memory), one
/// full map match (prepared and from scratch) with matches per second and over the floor of its
/// FFTs, φ and ψ per panorama and one eq. 1 pair score, and the homing agent's compute per step
/// with the map file's bytes per node (one `tlo2m` episode); medians over repeated runs on
/// `house:test/0`.
///
/// Example: tlo2m perf --json perf.json
#[derive(clap::Args)]
pub struct Args {
    /// Also write the JSON report (always printed on stdout) to this file.
    #[arg(long, value_name = "FILE", num_args = 0..=1, default_missing_value = "-")]
    json: Option<PathBuf>,
    /// Scene of the workload.
    #[arg(long, default_value = "house:test/0")]
    scene: String,
    /// Panoramas rendered (at seeded navigable poses), at least 2: the matches pair
    /// consecutive ones.
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u64).range(2..=100_000))]
    renders: u64,
    /// φ's weights (its inference is timed when the file exists).
    #[arg(long, default_value = tlo2m_learn::DEFAULT_PHI_PATH)]
    phi: PathBuf,
    /// ψ's weights (its inference is timed when the file exists).
    #[arg(long, default_value = tlo2m_learn::DEFAULT_PSI_PATH)]
    psi: PathBuf,
}

pub fn run(a: Args) -> Result<()> {
    let config = PerfConfig { scene: a.scene, renders: a.renders as usize, phi: a.phi, psi: a.psi };
    let report = run_perf(&config)?;
    let text = serde_json::to_string_pretty(&report)?;
    println!("{text}");
    if let Some(path) = a.json.as_ref().filter(|p| p.as_os_str() != "-") {
        crate::util::create_parent(path)?;
        tlo2m_sequence::write_atomically(path, text.as_bytes())?;
    }
    Ok(())
}
