//! `tlo2m export-tum`: a recorded native sequence in TUM RGB-D layout.

use anyhow::{Result, bail};
use clap::builder::{PossibleValuesParser, TypedValueParser};
use std::path::PathBuf;
use tlo2m_sequence::{ExportViews, SequenceReader, TumExportOptions, TumPreset, export_tum_reporting};

/// Export a recorded panoramic sequence as a TUM RGB-D folder: pinhole views cut from each
/// panorama (rgb/, depth/ in TUM's units, masks/), rgb.txt, depth.txt, associations.txt,
/// camera.json and odometry.txt (the agent's dead reckoning, never ground truth), so the
/// real-data path (`map build --seq TUM_DIR --poses TUM_DIR/odometry.txt`) can be tried on it.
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
}

pub fn run(a: Args) -> Result<()> {
    let (views, preset) = (a.views, a.camera);
    let reader = SequenceReader::open(&a.seq)?;
    if reader.is_empty() {
        bail!("{}: the sequence has no frames", a.seq.display());
    }
    let options = TumExportOptions { camera: preset.pinhole(), views, ..TumExportOptions::default() };
    let pb = crate::util::progress(reader.len() as u64, "frames");
    let done = export_tum_reporting(&reader, &a.out, &options, &mut |d, _| pb.set_position(d as u64))?;
    pb.finish_and_clear();
    let p = done.camera.pinhole;
    println!(
        "{}: {} frames of {} × {} ({} intrinsics), camera {:.2} m high, odometry.txt from dead reckoning",
        a.out.display(),
        done.frames,
        p.width,
        p.height,
        preset.name(),
        done.camera.height_m
    );
    Ok(())
}
