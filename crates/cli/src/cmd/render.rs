//! `tlo2m render`: one panorama of a scene.

use crate::args::DetectorArg;
use crate::util::{create_dir, scene_pose, write_json};
use anyhow::{Context, Result, bail};
use std::path::PathBuf;
use tlo2m_core::{Equirect, ObjectClass};
use tlo2m_sequence::{depth_mm_from_m, write_png_gray8, write_png_rgb8, write_png_u16};
use tlo2m_sim::{Observer, RenderConfig, World};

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
    #[arg(long, allow_hyphen_values = true, conflicts_with = "random", required_unless_present = "random")]
    pose: Option<String>,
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
    if a.width < 8 || a.height < 2 || a.width * a.height > 16_000_000 {
        bail!("--width {} --height {}: expected at least 8 × 2 and at most 16 Mpixel", a.width, a.height);
    }
    if !(a.vfov_deg > 0.0 && a.vfov_deg < 180.0) {
        bail!("--vfov-deg {}: expected a value in (0, 180)", a.vfov_deg);
    }
    if !(a.depth_noise.is_finite() && (0.0..0.5).contains(&a.depth_noise)) {
        bail!("--depth-noise {}: expected a value in [0, 0.5)", a.depth_noise);
    }
    let detector: tlo2m_sim::Detector = a.detector.into();
    let world = World::load(&a.scene)?;
    let pose = scene_pose(&world, a.pose.as_deref(), a.random)?;
    let render = RenderConfig {
        camera: Equirect::new(a.width, a.height, (a.vfov_deg / 2.0).to_radians()),
        depth_noise_rel: a.depth_noise,
        ..Default::default()
    };
    let observer = Observer::new(&world, render, detector.clone());
    let (obs, frame) = observer.observe(&pose, a.seed);
    create_dir(&a.out)?;
    let (w, h) = (obs.width, obs.height);
    let out = |name: &str| a.out.join(name);
    write_png_rgb8(&out("rgb.png"), w, h, &obs.rgb)?;
    let mm: Vec<u16> = obs.depth_m.iter().map(|&d| depth_mm_from_m(d)).collect();
    write_png_u16(&out("depth.png"), w, h, &mm)?;
    write_png_gray8(&out("semantic.png"), w, h, &obs.semantic)?;
    write_png_rgb8(&out("semantic_color.png"), w, h, &colorize(&obs.semantic, &obs.rgb))?;
    let max_depth = observer.render_config().max_depth_m;
    write_png_gray8(&out("depth_preview.png"), w, h, &depth_preview(&obs.depth_m, max_depth))?;
    let classes: Vec<&str> =
        ObjectClass::ALL.iter().filter(|c| obs.semantic.contains(&c.id())).map(|c| c.name()).collect();
    let gt_classes: Vec<&str> =
        ObjectClass::ALL.iter().filter(|c| frame.class_id.contains(&c.id())).map(|c| c.name()).collect();
    let meta = serde_json::json!({
        "scene": world.scene.name,
        "pose": { "x_m": pose.x, "z_m": pose.z, "yaw_deg": pose.yaw.to_degrees() },
        "camera": observer.camera_info(),
        "detector": detector,
        "seed": a.seed,
        "depth_png": "16-bit, millimetres along each pixel's ray, 0 = no return",
        "semantic_png": "8-bit class id: 0 none, 1..14 = chair, couch, potted_plant, bed, dining_table, toilet, tv, laptop, microwave, oven, sink, refrigerator, clock, vase",
        "classes_seen": classes,
        "classes_in_ground_truth": gt_classes,
    });
    write_json(&out("meta.json"), &meta).context("writing meta.json")?;
    println!("{}", a.out.display());
    Ok(())
}

/// Class colours over a dimmed grey version of the RGB image.
pub fn colorize(semantic: &[u8], rgb: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(rgb.len());
    for (i, &c) in semantic.iter().enumerate() {
        match ObjectClass::from_id(c) {
            Some(class) => out.extend_from_slice(&class.color()),
            None => {
                let g = (rgb[3 * i] as u32 + rgb[3 * i + 1] as u32 + rgb[3 * i + 2] as u32) / 3;
                let v = (60 + g / 3) as u8;
                out.extend_from_slice(&[v, v, v]);
            }
        }
    }
    out
}

/// Depth as an 8-bit picture: near bright, far dark, no return black.
pub fn depth_preview(depth_m: &[f32], max_depth_m: f32) -> Vec<u8> {
    depth_m
        .iter()
        .map(|&d| {
            if d > 0.0 {
                (255.0 * (1.0 - (d / max_depth_m).clamp(0.0, 1.0)).powf(1.5)).max(16.0) as u8
            } else {
                0
            }
        })
        .collect()
}
