//! `tlo2m scene`: inspect a scene.

use anyhow::{Result, bail};
use std::path::PathBuf;
use tlo2m_sequence::write_png_rgb8;
use tlo2m_sim::{EpisodeConfig, TopDown, World, generate_episode};

/// Scene inspection.
#[derive(clap::Subcommand)]
pub enum Command {
    /// Print a JSON summary: bounds, triangles, objects per class, navigable area.
    ///
    /// Example: tlo2m scene info house:test/0
    Info {
        /// Scene name or file.
        scene: String,
    },
    /// Draw a plan view: walls black, clutter grey, objects in class colours.
    ///
    /// Example: tlo2m scene topdown house:test/0 --out plan.png --episode 1
    Topdown {
        /// Scene name or file.
        scene: String,
        /// Output PNG.
        #[arg(long)]
        out: PathBuf,
        /// Metres per pixel.
        #[arg(long, default_value_t = 0.02)]
        m_per_px: f64,
        /// Also draw the outbound episode of this seed (start green, end red).
        #[arg(long)]
        episode: Option<u64>,
    },
}

pub fn run(c: Command) -> Result<()> {
    match c {
        Command::Info { scene } => {
            let world = World::load(&scene)?;
            println!("{}", serde_json::to_string_pretty(&world.info())?);
        }
        Command::Topdown { scene, out, m_per_px, episode } => {
            if !(0.002..=1.0).contains(&m_per_px) {
                bail!("--m-per-px {m_per_px}: expected a value in [0.002, 1]");
            }
            let world = World::load(&scene)?;
            let mut img = TopDown::render(&world, m_per_px);
            if let Some(seed) = episode {
                let ep = generate_episode(&world.nav, &world.scene.name, &EpisodeConfig::default(), seed)?;
                img.draw_path(&ep.poses, [20, 60, 230]);
            }
            write_png_rgb8(&out, img.spec.width, img.spec.height, &img.rgb)?;
            println!("{}", out.display());
        }
    }
    Ok(())
}
