//! `tlo2m render`: one panorama of a scene.

use crate::args::DetectorArg;
use crate::util::{create_dir, scene_pose, write_json};
use anyhow::{Context, Result};
use std::path::PathBuf;
use tlo2m_core::{Equirect, ObjectClass, Se2};
use tlo2m_sim::{Observer, RenderConfig};

/// Render one panorama: rgb.png, depth.png (16-bit, mm), semantic.png (class ids),
/// semantic_color.png, depth_preview.png (8-bit, near is bright) and meta.json.
///
/// Example: tlo2m render --scene house:test/0 --random 1 --out out/render
#[derive(clap::Args)]
pub struct Args {
    /// Scene name (house:train/N, house:test/N, house:seed/N) or an .obj/.gltf/.glb file.
    #[arg(long)]
    scene: String,
    /// Pose X,Z,YAW_DEG (metres, metres, degrees; yaw 0 faces −Z, positive turns left).
    #[arg(long, allow_hyphen_values = true, value_parser = crate::args::pose)]
    #[arg(conflicts_with = "random", required_unless_present = "random")]
    pose: Option<Se2>,
    /// Draw a random navigable pose from this seed.
    #[arg(long)]
    random: Option<u64>,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Object masks: the Mask R-CNN-like detector model, or ground truth.
    #[arg(long, value_enum, default_value_t = DetectorArg::Default)]
    detector: DetectorArg,
    /// Panorama width, pixels.
    #[arg(long, default_value_t = 256)]
    width: usize,
    /// Panorama height, pixels.
    #[arg(long, default_value_t = 64)]
    height: usize,
    /// Vertical field of view, degrees (symmetric about the horizon).
    #[arg(long, default_value_t = 90.0)]
    vfov_deg: f32,
    /// Multiplicative depth noise, standard deviation (0.01 = 1 %).
    #[arg(long, default_value_t = 0.0)]
    depth_noise: f32,
    /// Seed of the depth noise and the detector.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

pub fn run(a: Args) -> Result<()> {
    let render = RenderConfig {
        camera: Equirect::new(a.width, a.height, (a.vfov_deg / 2.0).to_radians()),
        depth_noise_rel: a.depth_noise,
        ..Default::default()
    };
    render.validate().context("--width, --height, --vfov-deg or --depth-noise")?;
    let detector: tlo2m_sim::Detector = a.detector.into();
    let world = crate::util::load_world(&a.scene)?;
    let pose = scene_pose(&world, a.pose, a.random)?;
    let observer = Observer::new(&world, render, detector.clone());
    let (obs, frame) = observer.observe(&pose, a.seed);
    create_dir(&a.out)?;
    obs.write_pngs(&a.out, observer.render_config().max_depth_m)?;
    let present = |ids: &[u8]| -> Vec<&str> {
        ObjectClass::ALL.iter().filter(|c| ids.contains(&c.id())).map(|c| c.name()).collect()
    };
    let meta = serde_json::json!({
        "scene": world.scene.name,
        "pose": { "x_m": pose.x, "z_m": pose.z, "yaw_deg": pose.yaw.to_degrees() },
        "camera": observer.camera_info(),
        "detector": detector,
        "seed": a.seed,
        "depth_png": "16-bit, millimetres along each pixel's ray, 0 = no return",
        "semantic_png": "8-bit class id: 0 none, 1..14 = chair, couch, potted_plant, bed, dining_table, toilet, tv, laptop, microwave, oven, sink, refrigerator, clock, vase",
        "classes_seen": present(&obs.semantic),
        "classes_in_ground_truth": present(&frame.class_id),
    });
    write_json(&a.out.join("meta.json"), &meta).context("writing meta.json")?;
    println!("{}", a.out.display());
    Ok(())
}
