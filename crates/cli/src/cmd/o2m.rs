//! `tlo2m o2m`: the object occupancy map of one panorama, drawn like the paper's Fig. 1 (right).

use crate::args::DetectorArg;
use crate::util::scene_pose;
use anyhow::{Context, Result, bail};
use std::path::PathBuf;
use tlo2m_mapping::{O2m, O2mConfig, PanoramaView, o2m_image};
use tlo2m_sequence::write_png_rgb8;
use tlo2m_sim::{Observer, RenderConfig};

/// Build the O2M of one panorama and draw it: occupancy grey, free white, unknown pale, cells
/// coloured by their most likely class, the agent at the centre, a legend of the classes present.
/// The panorama comes from a scene (`--scene` with `--pose` or `--random`) or a recorded sequence
/// (`--seq DIR --frame K`, native or TUM RGB-D).
///
/// Example: tlo2m o2m --scene house:test/0 --random 15 --out o2m.png
#[derive(clap::Args)]
pub struct Args {
    /// Scene name or file to render the panorama in.
    #[arg(long, conflicts_with = "seq", required_unless_present = "seq")]
    scene: Option<String>,
    /// Pose X,Z,YAW_DEG in the scene.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "random", value_parser = crate::args::pose)]
    pose: Option<tlo2m_core::Se2>,
    /// Draw a random navigable pose from this seed.
    #[arg(long)]
    random: Option<u64>,
    /// A recorded sequence folder (native, or TUM RGB-D: a pinhole frame's map).
    #[arg(long)]
    seq: Option<PathBuf>,
    /// How to read a TUM folder.
    #[command(flatten)]
    tum: crate::cmd::map::TumArgs,
    /// Frame of the sequence.
    #[arg(long, default_value_t = 0)]
    frame: usize,
    /// Output PNG.
    #[arg(long)]
    out: PathBuf,
    /// Object masks when rendering.
    #[arg(long, value_enum, default_value_t = DetectorArg::Default)]
    detector: DetectorArg,
    /// Pixels per map cell, 1 to 32.
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u64).range(1..=32))]
    px_per_cell: u64,
}

pub fn run(a: Args) -> Result<()> {
    if let Some(seq) = &a.seq {
        crate::util::refuse_input_as_output(&a.out, &[seq])?;
    }
    let config = O2mConfig::default();
    let map = match (&a.scene, &a.seq) {
        (Some(scene), _) => {
            let world = crate::util::load_world(scene)?;
            let pose = scene_pose(&world, a.pose, a.random)?;
            let observer = Observer::new(&world, RenderConfig::default(), a.detector.into());
            let (obs, _) = observer.observe(&pose, 0);
            let view = PanoramaView::from_observation(&obs, &observer.camera_info())?;
            O2m::from_panorama(config, &view)?
        }
        (None, Some(dir)) => {
            let frame = a.tum.open(dir)?.frame(a.frame)?;
            O2m::from_frame(config, &frame.image)
                .with_context(|| format!("{}: frame {}", dir.display(), a.frame))?
        }
        (None, None) => bail!("give --scene or --seq"),
    };
    let img = o2m_image(&map, a.px_per_cell as usize);
    crate::util::create_parent(&a.out)?;
    write_png_rgb8(&a.out, img.width, img.height, &img.rgb)?;
    println!(
        "{}: {} × {} cells of {} m, {} known, {} occupied",
        a.out.display(),
        map.grid().width,
        map.grid().height,
        map.grid().cell_m(),
        map.known_cells(),
        map.occupied_cells()
    );
    Ok(())
}
