//! `tlo2m scene`: inspect a scene.

use anyhow::{Result, bail};
use std::path::PathBuf;
use tlo2m_sequence::write_png_rgb8;
use tlo2m_sim::{EpisodeConfig, TopDown, generate_episode};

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
        /// Tint the navigability grid: blocked cells dark red, the navigable region green, other
        /// free regions (unreachable pockets) in colours of their own; their areas are printed.
        #[arg(long)]
        nav: bool,
    },
}

pub fn run(c: Command) -> Result<()> {
    match c {
        Command::Info { scene } => {
            let world = crate::util::load_world(&scene)?;
            println!("{}", serde_json::to_string_pretty(&world.info())?);
        }
        Command::Topdown { scene, out, m_per_px, episode, nav } => {
            if !(0.002..=1.0).contains(&m_per_px) {
                bail!("--m-per-px {m_per_px}: expected a value in [0.002, 1]");
            }
            let world = crate::util::load_world(&scene)?;
            let mut img = TopDown::render(&world, m_per_px);
            if nav {
                img.draw_nav(&world.nav);
                let areas = world.nav.component_areas_m2();
                let main = world.nav.main_component();
                let list: Vec<String> = areas
                    .iter()
                    .enumerate()
                    .map(|(k, a)| format!("{a:.2}{}", if k == main { " (navigable)" } else { "" }))
                    .collect();
                eprintln!("free regions, m²: {}", list.join(", "));
            }
            if let Some(seed) = episode {
                let ep = generate_episode(&world.nav, &world.scene.name, &EpisodeConfig::default(), seed)?;
                img.draw_path(&ep.poses, [20, 60, 230]);
            }
            crate::util::create_parent(&out)?;
            write_png_rgb8(&out, img.spec.width, img.spec.height, &img.rgb)?;
            println!("{}", out.display());
        }
    }
    Ok(())
}
