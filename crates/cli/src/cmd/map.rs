//! `tlo2m map`: build a TLO2M from a recorded sequence, and draw one.

use crate::args::MethodArg;
use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use tlo2m_nav::{DepthCheck, Memory, MemoryConfig, Method, TumMapping};
use tlo2m_sequence::{
    AnySequence, PinholeObservation, SequenceKind, TUM_DEPTH_FACTOR, TumOptions, TumSequence, write_png_rgb8,
};

/// A segmenter's error, as the map builder carries it.
type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// How to read a TUM RGB-D folder (ignored flags are refused for native sequences).
#[derive(clap::Args, Clone, Debug, Default)]
pub struct TumArgs {
    /// TUM folders: intrinsics `fr1`, `fr2`, `fr3`, `ros`, or a JSON file (a `camera.json` as
    /// `export-tum` writes, or `{"width":…,"height":…,"fx":…,"fy":…,"cx":…,"cy":…}`). Default:
    /// the folder's camera.json, else the preset its name implies (freiburg1 → fr1), else ros.
    #[arg(long)]
    pub camera: Option<String>,
    /// TUM folders: depth PNG units per metre (default: camera.json's, else 5000).
    #[arg(long)]
    pub depth_factor: Option<f64>,
    /// TUM folders: a TUM trajectory (`timestamp tx ty tz qx qy qz qw`, z up) used as the
    /// odometry. Naming groundtruth.txt maps with the motion-capture poses (an oracle).
    #[arg(long)]
    pub poses: Option<PathBuf>,
    /// TUM folders: per-frame class masks (8-bit PNGs named like the RGB images, 0..=14).
    #[arg(long)]
    pub masks: Option<PathBuf>,
    /// TUM folders: camera height above the floor, metres (default: camera.json's, else 0.88).
    #[arg(long)]
    pub camera_height: Option<f32>,
}

impl TumArgs {
    fn given(&self) -> Option<&'static str> {
        [
            (self.camera.is_some(), "--camera"),
            (self.depth_factor.is_some(), "--depth-factor"),
            (self.poses.is_some(), "--poses"),
            (self.masks.is_some(), "--masks"),
            (self.camera_height.is_some(), "--camera-height"),
        ]
        .into_iter()
        .find_map(|(g, n)| g.then_some(n))
    }

    /// The reader's options.
    pub fn options(&self) -> Result<TumOptions> {
        let mut o = TumOptions {
            depth_factor: self.depth_factor,
            poses: self.poses.clone(),
            masks: self.masks.clone(),
            camera_height_m: self.camera_height,
            ..TumOptions::default()
        };
        if let Some(c) = &self.camera {
            o.set_camera(c).with_context(|| format!("--camera {c}"))?;
        }
        if let Some(f) = self.depth_factor
            && !(f.is_finite() && f > 0.0)
        {
            bail!("--depth-factor {f}: expected a positive number of units per metre");
        }
        if let Some(h) = self.camera_height
            && !(h.is_finite() && h > 0.0)
        {
            bail!("--camera-height {h}: expected a positive height in metres");
        }
        Ok(o)
    }

    /// Opens `dir` as either kind; TUM flags with a native folder are refused.
    pub fn open(&self, dir: &Path) -> Result<AnySequence> {
        if SequenceKind::detect(dir)? == SequenceKind::Native
            && let Some(flag) = self.given()
        {
            bail!("{flag}: applies to TUM RGB-D folders only; {} is a tlo2m sequence", dir.display());
        }
        Ok(AnySequence::open_with(dir, &self.options()?)?)
    }
}

/// Map files.
#[derive(clap::Subcommand)]
pub enum Command {
    /// Build the memory of a recorded walk (Algorithm 1 over its frames, actions and bumper)
    /// and write it as a `.tlo2m` map file.
    ///
    /// Example: tlo2m map build --seq out/seq --method tlo2m --out out/seq.tlo2m
    Build {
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
        #[arg(long, value_enum, default_value_t = MethodArg(Method::Tlo2m))]
        method: MethodArg,
        /// `th_dist`: least dead-reckoned distance between nodes, metres.
        #[arg(long, value_parser = crate::args::non_negative)]
        th_dist: Option<f64>,
        /// Output map file.
        #[arg(long)]
        out: PathBuf,
        /// Do not use the shipped φ and ψ: methods that ask for them select nodes by distance.
        #[arg(long)]
        no_models: bool,
        /// Integrate frames at their dead-reckoned poses (the paper) instead of registering
        /// each against the node being grown first.
        #[arg(long)]
        no_registration: bool,
        /// TUM folders: register each frame against the node being grown (off by default:
        /// narrow views are biased to "no motion", see docs/real-data.md).
        #[arg(long)]
        register: bool,
        /// Build the map even when the frames' median depth is not that of rooms (under 0.3 m
        /// or over 8 m), which otherwise stops the build as a wrong depth scale.
        #[arg(long)]
        no_depth_check: bool,
    },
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
        /// Pixels per map cell.
        #[arg(long, default_value_t = 2)]
        px_per_cell: usize,
    },
}

pub fn run(c: Command) -> Result<()> {
    match c {
        Command::Build {
            seq,
            tum,
            segmenter,
            stride,
            method,
            th_dist,
            out,
            no_models,
            no_registration,
            register,
            no_depth_check,
        } => {
            let method = method.0;
            // The model first: a binary without the `onnx` feature, or a model without the
            // layout, stops before any frame is read.
            let segmenter = segmenter.as_deref().map(open_segmenter).transpose()?;
            let any = tum.open(&seq)?;
            if any.is_empty() {
                bail!("{}: the sequence has no frames", seq.display());
            }
            let mut config = MemoryConfig::default();
            if let Some(t) = th_dist {
                config.selection.th_dist_m = t;
            }
            config.registration.enabled = !no_registration;
            if let Some(t) = any.as_tum() {
                config.registration.enabled = register && !no_registration;
                return build_tum(t, &tum, segmenter.as_ref(), stride, method, config, !no_depth_check, &out);
            }
            if stride != 1 || register || segmenter.is_some() {
                bail!("--stride, --register and --segmenter: apply to TUM RGB-D folders only");
            }
            let Some(reader) = any.as_native() else { bail!("{}: not a tlo2m sequence", seq.display()) };
            let mut judge = if no_models || !method.rule().uses_networks() {
                None
            } else {
                Some(tlo2m_nav::LearnedJudge::shipped(tlo2m_nav::DEFAULT_PHI_THRESHOLD)?)
            };
            let judge = judge.as_mut().map(|j| j as &mut dyn tlo2m_nav::PlaceJudge);
            let depth_check = if no_depth_check {
                DepthCheck::Skip
            } else {
                DepthCheck::Check {
                    hint: "(a tlo2m sequence stores millimetres in 16-bit depth PNGs; --no-depth-check builds anyway)",
                }
            };
            let memory = tlo2m_nav::map_sequence(reader, method, config, judge, depth_check)?;
            write_and_report(&memory, &out, "actions")?;
        }
        Command::Show { map, out, px_per_cell } => {
            let memory = Memory::read_file(&map)?;
            let Some(img) = memory.image(px_per_cell)? else {
                bail!(
                    "{}: the memory has no nodes (method {}): nothing to draw",
                    map.display(),
                    memory.method
                );
            };
            write_png_rgb8(&out, img.width, img.height, &img.rgb)?;
            println!("{}: {} nodes, {} edges", out.display(), memory.nodes.len(), memory.edges.len());
        }
    }
    Ok(())
}

/// Writes the map file and prints its summary line (`unit`: what the sparsity divides by).
fn write_and_report(memory: &Memory, out: &Path, unit: &str) -> Result<()> {
    memory.write_file(out)?;
    let bytes = std::fs::metadata(out).map(|m| m.len()).unwrap_or(0);
    println!(
        "{}: {} ({} rule), {} nodes for {} {unit} (sparsity {:.3}), {} of {} frames registered, {} bytes",
        out.display(),
        memory.method,
        memory.config.selection.rule,
        memory.nodes.len(),
        memory.outbound_actions(),
        memory.nodes.len() as f64 / memory.outbound_actions().max(1) as f64,
        memory.registered,
        memory.assignments.len(),
        bytes
    );
    Ok(())
}

/// `map build` of a TUM folder: pinhole frames, the poses file as odometry, the distance rule
/// ([`tlo2m_nav::map_tum`]); with `check_depth`, the frames' depth scale is checked.
#[allow(clippy::too_many_arguments)]
fn build_tum(
    seq: &TumSequence,
    tum: &TumArgs,
    segmenter: Option<&Segmenter>,
    stride: usize,
    method: Method,
    config: MemoryConfig,
    check_depth: bool,
    out: &Path,
) -> Result<()> {
    let dir = seq.dir();
    let Some(poses) = &tum.poses else {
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
    let factor = seq.camera().depth_units_per_m;
    let source = if tum.depth_factor.is_some() {
        "--depth-factor".to_string()
    } else {
        format!("camera.json's or TUM's {TUM_DEPTH_FACTOR}; --depth-factor sets it")
    };
    let hint = format!(
        "(its depth PNGs were read at {factor} units per metre: {source}; --no-depth-check builds anyway)"
    );
    let depth_check = if check_depth { DepthCheck::Check { hint: &hint } } else { DepthCheck::Skip };
    let mut segment = segmenter.map(|s| move |obs: &PinholeObservation| segment_frame(s, obs));
    let (memory, used) = tlo2m_nav::map_tum(
        seq,
        TumMapping { stride, method, config, depth_check },
        segment.as_mut().map(|f| f as &mut tlo2m_nav::Segment),
    )?;
    println!(
        "{}: {} frames ({}{}), intrinsics {}{}",
        dir.display(),
        used.frames,
        if stride > 1 { format!("every {stride}-th, ") } else { String::new() },
        match used.taken - used.frames {
            0 => "all with a pose".to_string(),
            n => format!("{n} without a pose skipped"),
        },
        seq.intrinsics_source(),
        match (segmenter, seq.masks_dir()) {
            (Some(s), _) =>
                format!(", masks from {} ({} instances of our classes)", segmenter_name(s), used.instances),
            (None, Some(_)) => ", with masks".to_string(),
            (None, None) => ", no masks (occupancy only)".to_string(),
        },
    );
    write_and_report(&memory, out, "odometry steps")
}

/// The model of `--segmenter`, opened: a binary built with the `onnx` feature runs it with tract.
#[cfg(feature = "onnx")]
type Segmenter = tlo2m_segment::Segmenter;

#[cfg(feature = "onnx")]
fn open_segmenter(model: &Path) -> Result<Segmenter> {
    Ok(Segmenter::open(model, tlo2m_segment::SegmentConfig::default())?)
}

/// One frame's class mask from the model, and the instances of our classes in it.
#[cfg(feature = "onnx")]
fn segment_frame(s: &Segmenter, obs: &PinholeObservation) -> Result<(Vec<u8>, usize), BoxError> {
    let seg = s.segment(obs.width, obs.height, &obs.rgb)?;
    Ok((seg.class_ids, seg.instances.len()))
}

#[cfg(feature = "onnx")]
fn segmenter_name(s: &Segmenter) -> String {
    s.model().display().to_string()
}

/// Without the `onnx` feature no segmenter can be opened: the type has no values.
#[cfg(not(feature = "onnx"))]
enum Segmenter {}

#[cfg(not(feature = "onnx"))]
fn open_segmenter(model: &Path) -> Result<Segmenter> {
    bail!(
        "--segmenter {}: this tlo2m was built without ONNX support; rebuild it with `cargo build --release -p \
         tlo2m-cli --features onnx`, or run the model elsewhere and pass its PNG masks with --masks DIR",
        model.display()
    )
}

#[cfg(not(feature = "onnx"))]
fn segment_frame(s: &Segmenter, _: &PinholeObservation) -> Result<(Vec<u8>, usize), BoxError> {
    match *s {}
}

#[cfg(not(feature = "onnx"))]
fn segmenter_name(s: &Segmenter) -> String {
    match *s {}
}
