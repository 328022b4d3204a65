//! Reading a TUM RGB-D folder: [`TumSequence`] opens it (lists checked and associated, intrinsics
//! resolved, poses matched to frames) and reads its frames one by one as pinhole RGB-D
//! observations with optional masks.

use super::association::{associate, nearest_within};
use super::camera_file::{CAMERA_FILE, read_camera_file};
use super::conventions::{DEFAULT_CAMERA_HEIGHT_M, TUM_DEPTH_FACTOR, TumIntrinsics, TumOptions, TumPreset};
use super::format::{TumEntry, line_err, read_tum_list, read_tum_trajectory};
use crate::error::{Result, SequenceError};
use crate::io::{read_png_gray8, read_png_rgb8, read_png_u16};
use crate::pinhole::{PinholeCameraInfo, PinholeObservation};
use std::path::{Path, PathBuf};
use tlo2m_core::{Pinhole, Se2, Se3};

/// One frame of a TUM sequence: an associated RGB–depth pair and its pose, if any.
#[derive(Clone, Debug, PartialEq)]
pub struct TumFrame {
    /// The RGB image's line.
    pub rgb: TumEntry,
    /// The depth image's line.
    pub depth: TumEntry,
    /// tlo2m's world from camera (world Y up; camera x right, y up, looking along −z), from the
    /// poses file; `None` without one or without a pose close enough in time.
    pub world_from_camera: Option<Se3>,
}

impl TumFrame {
    /// The frame's time: its RGB image's.
    pub fn timestamp_s(&self) -> f64 {
        self.rgb.timestamp_s
    }

    /// The camera's pose projected onto the floor (position (x, z), heading of the optical
    /// axis): the odometry of the agent carrying the camera.
    pub fn odometry(&self) -> Option<Se2> {
        self.world_from_camera.map(|p| p.to_se2())
    }
}

/// Whether `dir` looks like a TUM sequence: it has `rgb.txt` and `depth.txt`.
pub fn is_tum_dir(dir: &Path) -> bool {
    dir.join("rgb.txt").is_file() && dir.join("depth.txt").is_file()
}

/// A TUM RGB-D sequence folder (Sturm et al., IROS 2012), opened: its lists parsed and
/// associated, its poses (if any) matched to frames. Images are read frame by frame with
/// [`TumSequence::frame`], as pinhole RGB-D frames with optional object masks.
///
/// ```text
/// DIR/rgb.txt            `timestamp filename` lines (# comments): 8-bit RGB PNGs
/// DIR/depth.txt          the same for 16-bit depth PNGs (z-depth · depth factor, 0 = no return)
/// DIR/rgb/…, DIR/depth/… the images, at the paths the lists give (relative to DIR)
/// ```
///
/// - **Association** ([`associate`]): RGB and depth images are paired as TUM's `associate.py`
///   does: every pair closer than `max_difference_s` (default [`TUM_MAX_DIFFERENCE_S`], 0.02 s)
///   is a candidate, candidates are taken by increasing time difference, and each image is used
///   at most once. A frame is one pair, in RGB time order; its timestamp is the RGB image's.
/// - **Depth** is divided by the depth factor (default [`TUM_DEPTH_FACTOR`], 5000 per metre).
/// - **Intrinsics** ([`TumIntrinsics`]): explicit, a named preset ([`TumPreset`]), or `Auto`:
///   the `camera.json` that [`TumWriter`](crate::TumWriter) writes, else the preset the folder's name
///   implies (`…freiburg1…` → fr1), else TUM's recommended ROS default. The presets are the RGB
///   camera calibrations TUM publishes on the benchmark's "File Formats" page (section
///   "Intrinsic Camera Calibration of the Kinect"), 640 × 480:
///
///   | preset | fx | fy | cx | cy | note |
///   |---|---|---|---|---|---|
///   | `ros` | 525.0 | 525.0 | 319.5 | 239.5 | ROS default, TUM's recommendation for all sequences |
///   | `fr1` | 517.3 | 516.5 | 318.6 | 255.3 | distortion 0.2624 −0.9531 −0.0054 0.0026 1.1633, not undone |
///   | `fr2` | 520.9 | 521.0 | 325.1 | 249.7 | distortion 0.2312 −0.7849 −0.0033 −0.0001 0.9172, not undone |
///   | `fr3` | 535.4 | 539.2 | 320.1 | 247.6 | images undistorted |
///
///   In every TUM sequence the depth images are registered to the RGB camera by the driver, so
///   the RGB intrinsics are the depth image's too.
/// - **Odometry** only from a poses file the caller names ([`TumOptions::poses`]): this reader
///   never opens `groundtruth.txt` on its own (the agent must not read ground truth; a user may
///   still choose to pass it). The file is a TUM trajectory, `timestamp tx ty tz qx qy qz qw`
///   (the camera's pose in the file's world frame); each frame takes the pose nearest in time to
///   its RGB timestamp, if closer than [`TumOptions::pose_max_difference_s`]. Poses are turned
///   into tlo2m's frames by a [`PoseConvention`] (default: TUM's own, world +Z up, camera optical
///   axes x right, y down, z forward) and projected onto the floor as an [`Se2`]: the position's
///   (x, z) and the heading of the optical axis.
/// - **Masks** (optional, [`TumOptions::masks`]): a folder with one 8-bit PNG per RGB image,
///   named like the RGB file (`rgb/1305031102.175304.png` → `MASKS/1305031102.175304.png`),
///   pixel = class id as in native sequences (0 none, 1..14 in the paper's order).
///
/// Every error names the file, and the line of the list or trajectory involved.
///
/// [`TUM_MAX_DIFFERENCE_S`]: crate::TUM_MAX_DIFFERENCE_S
/// [`PoseConvention`]: crate::PoseConvention
#[derive(Clone, Debug)]
pub struct TumSequence {
    dir: PathBuf,
    camera: PinholeCameraInfo,
    intrinsics_source: String,
    masks: Option<PathBuf>,
    frames: Vec<TumFrame>,
    unmatched: (usize, usize),
}

impl TumSequence {
    /// Opens a TUM folder: parses and checks `rgb.txt` and `depth.txt` (format, order, every
    /// listed file present), associates them, resolves the intrinsics and reads the poses file if
    /// the options name one. Image contents are checked when a frame is read.
    pub fn open(dir: &Path, options: &TumOptions) -> Result<Self> {
        if !dir.is_dir() {
            return Err(SequenceError::Format {
                path: dir.to_path_buf(),
                message: "no such sequence folder".into(),
            });
        }
        let bad_option = |m: String| SequenceError::Format { path: dir.to_path_buf(), message: m };
        for (name, v) in [
            ("max_difference_s", options.max_difference_s),
            ("pose_max_difference_s", options.pose_max_difference_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad_option(format!("{name} {v}: expected a positive number of seconds")));
            }
        }
        let camera_file = read_camera_file(dir)?;
        let (pinhole, intrinsics_source) = match options.intrinsics {
            TumIntrinsics::Explicit(p) => (p, "explicit".to_string()),
            TumIntrinsics::Preset(p) => (p.pinhole(), format!("preset {}", p.name())),
            TumIntrinsics::Auto => match (&camera_file, dataset_preset(dir)) {
                (Some(f), _) => (f.camera.pinhole, CAMERA_FILE.to_string()),
                (None, Some(p)) => (p.pinhole(), format!("preset {} (folder name)", p.name())),
                (None, None) => (TumPreset::Ros.pinhole(), "preset ros (default)".to_string()),
            },
        };
        check_intrinsics(dir, &pinhole)?;
        let from_file = camera_file.as_ref().map(|f| f.camera);
        let depth_factor = options
            .depth_factor
            .or(from_file.map(|c| c.depth_units_per_m as f64))
            .unwrap_or(TUM_DEPTH_FACTOR);
        if !(depth_factor.is_finite() && depth_factor > 0.0) {
            return Err(bad_option(format!("depth factor {depth_factor}: expected a positive number")));
        }
        let height_m =
            options.camera_height_m.or(from_file.map(|c| c.height_m)).unwrap_or(DEFAULT_CAMERA_HEIGHT_M);
        let pitch_rad = options.pitch_rad.or(from_file.map(|c| c.pitch_rad)).unwrap_or(0.0);
        if !(height_m.is_finite() && height_m > 0.0 && height_m <= 10.0) {
            return Err(bad_option(format!(
                "camera height {height_m} m: expected a height above the floor, up to 10 m"
            )));
        }
        if !(pitch_rad.is_finite() && pitch_rad.abs() < std::f32::consts::FRAC_PI_2) {
            return Err(bad_option(format!("camera pitch {pitch_rad} rad: expected a pitch within ±90°")));
        }
        let camera =
            PinholeCameraInfo { pinhole, height_m, pitch_rad, depth_units_per_m: depth_factor as f32 };
        let masks = options
            .masks
            .clone()
            .or_else(|| camera_file.as_ref().and_then(|f| f.masks.as_ref()).map(|m| dir.join(m)));
        if let Some(m) = &masks
            && !m.is_dir()
        {
            return Err(SequenceError::Format { path: m.clone(), message: "no such masks folder".into() });
        }

        let rgb_list = dir.join("rgb.txt");
        let depth_list = dir.join("depth.txt");
        let rgb = read_tum_list(&rgb_list)?;
        let depth = read_tum_list(&depth_list)?;
        for (list, entries) in [(&rgb_list, &rgb), (&depth_list, &depth)] {
            for e in entries {
                let p = dir.join(&e.file);
                if !p.is_file() {
                    return Err(line_err(list, e.line, format!("{}: listed file is missing", p.display())));
                }
            }
        }
        let times = |v: &[TumEntry]| v.iter().map(|e| e.timestamp_s).collect::<Vec<_>>();
        let pairs = associate(&times(&rgb), &times(&depth), options.max_difference_s);
        let unmatched = (rgb.len() - pairs.len(), depth.len() - pairs.len());
        let poses = match &options.poses {
            Some(p) => Some(read_tum_trajectory(p)?),
            None => None,
        };
        let pose_times = poses.as_deref().map(|p| p.iter().map(|q| q.timestamp_s).collect::<Vec<_>>());
        let frames = pairs
            .into_iter()
            .map(|(i, j)| {
                let world_from_camera = match (&poses, &pose_times) {
                    (Some(poses), Some(times)) => {
                        nearest_within(times, rgb[i].timestamp_s, options.pose_max_difference_s)
                            .map(|k| options.pose_convention.to_tlo2m(&poses[k].world_from_camera))
                    }
                    _ => None,
                };
                TumFrame { rgb: rgb[i].clone(), depth: depth[j].clone(), world_from_camera }
            })
            .collect();
        Ok(Self { dir: dir.to_path_buf(), camera, intrinsics_source, masks, frames, unmatched })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The camera: intrinsics, mount, depth factor.
    pub fn camera(&self) -> &PinholeCameraInfo {
        &self.camera
    }

    /// Where the intrinsics came from (`explicit`, `preset fr1`, `camera.json`, …), to report.
    pub fn intrinsics_source(&self) -> &str {
        &self.intrinsics_source
    }

    /// The masks folder, if the sequence has masks.
    pub fn masks_dir(&self) -> Option<&Path> {
        self.masks.as_deref()
    }

    /// Number of frames (associated pairs).
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// True without frames.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// The frames, in RGB time order.
    pub fn frames(&self) -> &[TumFrame] {
        &self.frames
    }

    /// How many RGB and depth images found no partner.
    pub fn unmatched(&self) -> (usize, usize) {
        self.unmatched
    }

    /// Reads frame `k`: RGB, depth in metres (z-depth), and its mask if the sequence has masks.
    /// Refuses images that are not 8-bit RGB / 16-bit grey / 8-bit grey, whose size differs from
    /// the intrinsics', and mask values above 14; the error names the file and its list line.
    pub fn frame(&self, k: usize) -> Result<PinholeObservation> {
        let Some(f) = self.frames.get(k) else {
            return Err(SequenceError::Format {
                path: self.dir.clone(),
                message: format!("frame {k} requested, the sequence has {}", self.len()),
            });
        };
        let (w, h) = (self.camera.pinhole.width, self.camera.pinhole.height);
        let rgb_list = self.dir.join("rgb.txt");
        let listed = |list: &Path, line: usize| {
            let list = list.to_path_buf();
            move |e: SequenceError| SequenceError::Listed { list, line, source: Box::new(e) }
        };
        let check = |path: &Path, fw: usize, fh: usize| {
            if (fw, fh) == (w, h) {
                Ok(())
            } else {
                Err(SequenceError::Image {
                    path: path.to_path_buf(),
                    message: format!("is {fw} × {fh}, the intrinsics are for {w} × {h}"),
                })
            }
        };
        let p = self.dir.join(&f.rgb.file);
        let rgb = read_png_rgb8(&p)
            .and_then(|(fw, fh, rgb)| check(&p, fw, fh).map(|()| rgb))
            .map_err(listed(&rgb_list, f.rgb.line))?;
        let p = self.dir.join(&f.depth.file);
        let scale = 1.0 / self.camera.depth_units_per_m;
        let depth_m = read_png_u16(&p)
            .and_then(|(fw, fh, raw)| check(&p, fw, fh).map(|()| raw))
            .map_err(listed(&self.dir.join("depth.txt"), f.depth.line))?
            .into_iter()
            .map(|v| v as f32 * scale)
            .collect();
        let semantic = match &self.masks {
            None => None,
            Some(m) => {
                let name = f.rgb.file.file_name().unwrap_or(f.rgb.file.as_os_str());
                let p = m.join(name);
                let mask = read_png_gray8(&p)
                    .and_then(|(fw, fh, v)| check(&p, fw, fh).map(|()| v))
                    .and_then(|v| match v.iter().find(|&&c| c as usize > tlo2m_core::NUM_CLASSES) {
                        Some(bad) => Err(SequenceError::Image {
                            path: p.clone(),
                            message: format!("class id {bad} is not in 0..=14"),
                        }),
                        None => Ok(v),
                    })
                    .map_err(listed(&rgb_list, f.rgb.line))?;
                Some(mask)
            }
        };
        Ok(PinholeObservation { width: w, height: h, rgb, depth_m, semantic })
    }
}

fn dataset_preset(dir: &Path) -> Option<TumPreset> {
    let name = dir.canonicalize().ok().and_then(|d| d.file_name().map(|n| n.to_string_lossy().into_owned()));
    name.or_else(|| dir.file_name().map(|n| n.to_string_lossy().into_owned()))
        .and_then(|n| TumPreset::from_dataset_name(&n))
}

/// The largest image side a TUM folder's intrinsics may state, pixels.
const MAX_IMAGE_SIDE: usize = 16384;

fn check_intrinsics(dir: &Path, p: &Pinhole) -> Result<()> {
    let (w, h) = (p.width as f32, p.height as f32);
    let ok = (1..=MAX_IMAGE_SIDE).contains(&p.width)
        && (1..=MAX_IMAGE_SIDE).contains(&p.height)
        && [p.fx, p.fy, p.cx, p.cy].iter().all(|v| v.is_finite())
        && p.fx > 0.0
        && p.fy > 0.0
        // The principal point near the image: within one image size of it on either side.
        && (-w..=2.0 * w).contains(&p.cx)
        && (-h..=2.0 * h).contains(&p.cy);
    if ok {
        Ok(())
    } else {
        Err(SequenceError::Format {
            path: dir.to_path_buf(),
            message: format!(
                "intrinsics {p:?}: expected a size of 1 to {MAX_IMAGE_SIDE} pixels a side, positive focal \
                 lengths and a principal point within one image size of the image, all finite"
            ),
        })
    }
}
