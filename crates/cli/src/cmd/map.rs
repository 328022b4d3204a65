//! `tlo2m map`: build a TLO2M from a recorded sequence, and draw one.

use crate::args::{MemoryArgs, positive};
use anyhow::{Result, bail};
use std::path::{Path, PathBuf};
use tlo2m_nav::{DepthCheck, LearnedJudge, Memory, MemoryConfig, Method, PlaceJudge, TumMapping};
use tlo2m_segment::{SegmentConfig, Segmenter};
use tlo2m_sequence::{AnySequence, SequenceKind, TUM_DEPTH_FACTOR, TumOptions, TumSequence, write_png_rgb8};

/// How to read a TUM RGB-D folder (ignored flags are refused for native sequences).
#[derive(clap::Args, Clone, Debug, Default)]
pub struct TumArgs {
    /// TUM folders: intrinsics `fr1`, `fr2`, `fr3`, `ros`, or a JSON file (a `camera.json` as
    /// `export-tum` writes, or `{"width":…,"height":…,"fx":…,"fy":…,"cx":…,"cy":…}`). Default:
    /// the folder's camera.json, else the preset its name implies (freiburg1 → fr1), else ros.
    #[arg(long)]
    pub camera: Option<String>,
    /// TUM folders: depth PNG units per metre (default: camera.json's, else 5000).
    #[arg(long, value_parser = positive::<f64>)]
    pub depth_factor: Option<f64>,
    /// TUM folders: a TUM trajectory (`timestamp tx ty tz qx qy qz qw`, z up) used as the
    /// odometry. Naming groundtruth.txt maps with the motion-capture poses (an oracle).
    #[arg(long)]
    pub poses: Option<PathBuf>,
    /// TUM folders: per-frame class masks (8-bit PNGs named like the RGB images, 0..=14).
    #[arg(long)]
    pub masks: Option<PathBuf>,
    /// TUM folders: camera height above the floor, metres (default: camera.json's, else 0.88).
    #[arg(long, value_parser = positive::<f32>)]
    pub camera_height: Option<f32>,
}

impl TumArgs {
    /// Opens `dir` as either kind; TUM flags with a native folder are refused.
    pub fn open(&self, dir: &Path) -> Result<AnySequence> {
        let given = [
            (self.camera.is_some(), "--camera"),
            (self.depth_factor.is_some(), "--depth-factor"),
            (self.poses.is_some(), "--poses"),
            (self.masks.is_some(), "--masks"),
            (self.camera_height.is_some(), "--camera-height"),
        ];
        if SequenceKind::detect(dir)? == SequenceKind::Native
            && let Some((_, flag)) = given.iter().find(|(g, _)| *g)
        {
            bail!("{flag}: applies to TUM RGB-D folders only; {} is a tlo2m sequence", dir.display());
        }
        let mut options = TumOptions {
            depth_factor: self.depth_factor,
            poses: self.poses.clone(),
            masks: self.masks.clone(),
            camera_height_m: self.camera_height,
            ..TumOptions::default()
        };
        if let Some(c) = &self.camera {
            options.set_camera(c).map_err(|e| anyhow::anyhow!("--camera {c}: {e}"))?;
        }
        Ok(AnySequence::open_with(dir, &options)?)
    }
}

/// Map files.
#[derive(clap::Subcommand)]
pub enum Command {
    /// Build the memory of a recorded walk (Algorithm 1 over its frames, actions and bumper)
    /// and write it as a `.tlo2m` map file.
    ///
    /// Example: tlo2m map build --seq out/seq --method tlo2m --out out/seq.tlo2m
    Build(BuildArgs),
    /// Draw a map file like the paper's Fig. 1: the fused O2M of the path coloured by the most
    /// likely class, the nodes (cyan), the edges (blue) and the start (dark blue).
    ///
    /// Example: tlo2m map show out/seq.tlo2m --out out/seq-map.png
    Show {
        /// The map file.
        map: PathBuf,
        /// Output PNG.
        #[arg(long)]
        out: PathBuf,
        /// Pixels per map cell, 1 to 32.
        #[arg(long, default_value_t = 2, value_parser = clap::value_parser!(u64).range(1..=32))]
        px_per_cell: u64,
    },
}

/// `map build`'s flags.
#[derive(clap::Args)]
pub struct BuildArgs {
    /// Sequence folder: as written by `tlo2m record`, or a TUM RGB-D folder (rgb.txt,
    /// depth.txt; needs --poses).
    #[arg(long)]
    seq: PathBuf,
    /// How to read a TUM folder.
    #[command(flatten)]
    tum: TumArgs,
    /// TUM folders: class masks from a YOLOv8-seg ONNX instance-segmentation model run on
    /// each RGB image (COCO classes mapped to the 14 of docs/protocol.md, "Sensor"; needs a tlo2m built
    /// with `--features onnx`). Replaces the folder's masks.
    #[arg(long, value_name = "MODEL.onnx", conflicts_with = "masks")]
    segmenter: Option<PathBuf>,
    /// TUM folders: use every N-th frame (1: all).
    #[arg(long, default_value_t = 1)]
    stride: usize,
    /// Method.
    #[arg(long, default_value = "tlo2m", value_parser = crate::args::method())]
    method: Method,
    #[command(flatten)]
    memory: MemoryArgs,
    /// Output map file.
    #[arg(long)]
    out: PathBuf,
    /// TUM folders: register each frame against the node being grown (off by default:
    /// narrow views are biased to "no motion", see docs/real-data.md).
    #[arg(long)]
    register: bool,
    /// Build the map even when the frames' median depth is not that of rooms (under 0.3 m
    /// or over 8 m), which otherwise stops the build as a wrong depth scale.
    #[arg(long)]
    no_depth_check: bool,
}

pub fn run(c: Command) -> Result<()> {
    match c {
        Command::Build(a) => build(a),
        Command::Show { map, out, px_per_cell } => {
            crate::util::refuse_input_as_output(&out, &[&map])?;
            let memory = Memory::read_file(&map)?;
            let Some(img) = memory.image(px_per_cell as usize)? else {
                bail!(
                    "{}: the memory has no nodes (method {}): nothing to draw",
                    map.display(),
                    memory.method
                );
            };
            crate::util::create_parent(&out)?;
            write_png_rgb8(&out, img.width, img.height, &img.rgb)?;
            println!("{}: {} nodes, {} edges", out.display(), memory.nodes.len(), memory.edges.len());
            Ok(())
        }
    }
}

fn build(a: BuildArgs) -> Result<()> {
    let method = a.method;
    let inputs: Vec<&Path> =
        [Some(a.seq.as_path()), a.tum.poses.as_deref(), a.tum.masks.as_deref(), a.segmenter.as_deref()]
            .into_iter()
            .flatten()
            .collect();
    crate::util::refuse_input_as_output(&a.out, &inputs)?;
    // The model first: a binary without the `onnx` feature, or a model without the layout,
    // stops before any frame is read.
    let segmenter = a.segmenter.as_deref().map(|m| Segmenter::open(m, SegmentConfig::default())).transpose();
    let segmenter = segmenter.map_err(|e| match &a.segmenter {
        Some(m) => anyhow::anyhow!("--segmenter {}: {e}", m.display()),
        None => e.into(),
    })?;
    let any = a.tum.open(&a.seq)?;
    if any.is_empty() {
        bail!("{}: the sequence has no frames", a.seq.display());
    }
    let mut config = a.memory.config();
    if let Some(t) = any.as_tum() {
        config.registration.enabled = a.register && !a.memory.no_registration;
        return build_tum(t, &a, segmenter.as_ref(), config);
    }
    if a.stride != 1 || a.register || segmenter.is_some() {
        bail!("--stride, --register and --segmenter: apply to TUM RGB-D folders only");
    }
    let Some(reader) = any.as_native() else { bail!("{}: not a tlo2m sequence", a.seq.display()) };
    let networks = !a.memory.no_models && method.rule().uses_networks();
    let mut judge = networks.then(|| LearnedJudge::shipped(tlo2m_nav::DEFAULT_PHI_THRESHOLD)).transpose()?;
    let hint = "(a tlo2m sequence stores millimetres in 16-bit depth PNGs; --no-depth-check builds anyway)";
    let depth_check = if a.no_depth_check { DepthCheck::Skip } else { DepthCheck::Check { hint } };
    let judge = judge.as_mut().map(|j| j as &mut dyn PlaceJudge);
    let memory = tlo2m_nav::map_sequence(reader, method, config, judge, depth_check)?;
    write_and_report(&memory, &a.out, "actions")
}

/// Writes the map file and prints its summary line (`unit`: what the sparsity divides by).
fn write_and_report(memory: &Memory, out: &Path, unit: &str) -> Result<()> {
    crate::util::create_parent(out)?;
    memory.write_file(out)?;
    let bytes = std::fs::metadata(out).map(|m| m.len()).unwrap_or(0);
    println!("{}: {}, {bytes} bytes", out.display(), memory.summary(unit));
    Ok(())
}

/// `map build` of a TUM folder: pinhole frames, the poses file as odometry, the distance rule
/// ([`tlo2m_nav::map_tum`]), the frames' depth scale checked unless `--no-depth-check`.
fn build_tum(
    seq: &TumSequence,
    a: &BuildArgs,
    segmenter: Option<&Segmenter>,
    config: MemoryConfig,
) -> Result<()> {
    let (dir, method) = (seq.dir(), a.method);
    let Some(poses) = &a.tum.poses else {
        bail!(
            "{}: a TUM folder needs --poses FILE (the robot's odometry as a TUM trajectory): the \
             registration alone does not carry the pose through narrow views",
            dir.display()
        );
    };
    if poses.file_name().is_some_and(|n| n == "groundtruth.txt") {
        eprintln!(
            "warning: {}: mapping with the motion-capture ground truth as odometry (an oracle: a robot \
             would not have it)",
            poses.display()
        );
    }
    if method.uses_maps() && method.rule().uses_networks() {
        eprintln!("note: φ and ψ judge 64 × 256 panoramas only: {method} selects nodes by distance here");
    }
    if let (Some(_), Some(masks)) = (&segmenter, seq.masks_dir()) {
        eprintln!("note: --segmenter replaces the masks of {}", masks.display());
    }
    let source = match a.tum.depth_factor {
        Some(_) => "--depth-factor".to_string(),
        None => format!("camera.json's or TUM's {TUM_DEPTH_FACTOR}; --depth-factor sets it"),
    };
    let factor = seq.camera().depth_units_per_m;
    let hint = format!(
        "(its depth PNGs were read at {factor} units per metre: {source}; --no-depth-check builds anyway)"
    );
    let depth_check = if a.no_depth_check { DepthCheck::Skip } else { DepthCheck::Check { hint: &hint } };
    let mut segment = segmenter.map(|s| {
        move |obs: &tlo2m_sequence::PinholeObservation| {
            let seg = s.segment(obs.width, obs.height, &obs.rgb)?;
            Ok((seg.class_ids, seg.instances.len()))
        }
    });
    let mapping = TumMapping { stride: a.stride, method, config, depth_check };
    let segment = segment.as_mut().map(|f| f as &mut tlo2m_nav::Segment);
    let (memory, used) = tlo2m_nav::map_tum(seq, mapping, segment)?;
    let masks = match (segmenter, seq.masks_dir()) {
        (Some(s), _) => {
            format!(", masks from {} ({} instances of our classes)", s.model().display(), used.instances)
        }
        (None, Some(_)) => ", with masks".to_string(),
        (None, None) => ", no masks (occupancy only)".to_string(),
    };
    println!("{}: {}, intrinsics {}{masks}", dir.display(), used, seq.intrinsics_source());
    write_and_report(&memory, &a.out, "odometry steps")
}
