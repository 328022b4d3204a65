//! `tlo2m export-tum`: a recorded native sequence in TUM RGB-D layout.

use anyhow::{Result, bail};
use clap::builder::{PossibleValuesParser, TypedValueParser};
use std::path::PathBuf;
use tlo2m_sequence::{ExportViews, SequenceReader, TumExportOptions, TumPreset, export_tum_reporting};

/// Export a recorded panoramic sequence as a TUM RGB-D folder: pinhole views (rgb/, depth/ in
/// TUM's units, masks/), rgb.txt, depth.txt, associations.txt, camera.json and odometry.txt (the
/// agent's dead reckoning, never ground truth), so the real-data path (`map build --seq TUM_DIR
/// --poses TUM_DIR/odometry.txt`) and other tools can be tried on it. A recording of `tlo2m
/// record` (with its episode.json) has its views rendered from its scene at each frame's true
/// pose, at the camera's own resolution; any other sequence, or `--cut-out`, has them cut out
/// of the panorama (exactly what the panoramic agent saw, blown up to the camera's size).
///
/// Example: tlo2m export-tum --seq out/seq --out out/seq-tum --views ring
#[derive(clap::Args)]
pub struct Args {
    /// Native sequence folder (as written by `tlo2m record`).
    #[arg(long)]
    seq: PathBuf,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// `front`: one view per panorama; `ring`: twelve views at 30° steps.
    #[arg(long, default_value = "front", value_parser = PossibleValuesParser::new(["front", "ring"])
        .map(|v| if v == "ring" { ExportViews::Ring } else { ExportViews::Front }))]
    views: ExportViews,
    /// Intrinsics of the views (640 × 480).
    #[arg(long, default_value = "ros", value_parser = PossibleValuesParser::new(TumPreset::ALL.map(TumPreset::name))
        .try_map(|p| TumPreset::from_name(&p).ok_or("no such preset")))]
    camera: TumPreset,
    /// Cut the views out of the panoramas even where the scene could render them.
    #[arg(long)]
    cut_out: bool,
}

pub fn run(a: Args) -> Result<()> {
    let (views, preset) = (a.views, a.camera);
    let reader = SequenceReader::open(&a.seq)?;
    if reader.is_empty() {
        bail!("{}: the sequence has no frames", a.seq.display());
    }
    let options = TumExportOptions { camera: preset.pinhole(), views, ..TumExportOptions::default() };
    let rendered = !a.cut_out && tlo2m_sim::has_episode(&a.seq);
    let pb = crate::util::progress(reader.len() as u64, "frames");
    let mut progress = |d: usize, _: usize| pb.set_position(d as u64);
    let done = if rendered {
        tlo2m_sim::export_tum_rendered(&a.seq, &a.out, &options, &mut progress)?
    } else {
        export_tum_reporting(&reader, &a.out, &options, &mut progress)?
    };
    pb.finish_and_clear();
    let p = done.camera.pinhole;
    println!(
        "{}: {} frames of {} × {} ({} intrinsics, {}), camera {:.2} m high, odometry.txt from dead reckoning",
        a.out.display(),
        done.frames,
        p.width,
        p.height,
        preset.name(),
        if rendered { "rendered from the scene" } else { "cut from the panoramas" },
        done.camera.height_m
    );
    Ok(())
}
