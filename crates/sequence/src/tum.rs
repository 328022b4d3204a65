//! TUM RGB-D sequences: reading (see [`TumSequence`] for the layout and the conventions), the
//! list and trajectory formats, association, intrinsics presets and pose conventions.

use crate::error::{Result, SequenceError};
use crate::io::{read_png_gray8, read_png_rgb8, read_png_u16};
use crate::pinhole::{PinholeCameraInfo, PinholeObservation};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use tlo2m_core::{DQuat, DVec3, Pinhole, Se2, Se3};

/// TUM's depth factor: depth PNG units per metre.
pub const TUM_DEPTH_FACTOR: f64 = 5000.0;
/// The default largest time difference of an associated pair, seconds (`associate.py`'s default).
pub const TUM_MAX_DIFFERENCE_S: f64 = 0.02;
/// Camera height assumed when neither the options nor a `camera.json` give one: the protocol's
/// 0.88 m. TUM sequences are hand-held or on a robot, and their floor is not recorded.
pub const DEFAULT_CAMERA_HEIGHT_M: f32 = 0.88;
/// Name of the camera file [`crate::TumWriter`] writes and [`TumIntrinsics::Auto`] reads.
pub const CAMERA_FILE: &str = "camera.json";
/// `format` of [`TumCameraFile`].
pub const CAMERA_FILE_FORMAT: &str = "tlo2m-tum-camera";

/// One of TUM's published calibrations (see the module docs for the values and their source).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TumPreset {
    /// The ROS default, 525 / 525 / 319.5 / 239.5, which TUM recommends for every sequence.
    Ros,
    /// Freiburg 1 RGB camera.
    Fr1,
    /// Freiburg 2 RGB camera.
    Fr2,
    /// Freiburg 3 RGB camera (undistorted images).
    Fr3,
}

impl TumPreset {
    /// All presets.
    pub const ALL: [TumPreset; 4] = [TumPreset::Ros, TumPreset::Fr1, TumPreset::Fr2, TumPreset::Fr3];

    /// The intrinsics, 640 × 480.
    pub fn pinhole(self) -> Pinhole {
        let (fx, fy, cx, cy) = match self {
            TumPreset::Ros => (525.0, 525.0, 319.5, 239.5),
            TumPreset::Fr1 => (517.3, 516.5, 318.6, 255.3),
            TumPreset::Fr2 => (520.9, 521.0, 325.1, 249.7),
            TumPreset::Fr3 => (535.4, 539.2, 320.1, 247.6),
        };
        Pinhole { width: 640, height: 480, fx, fy, cx, cy }
    }

    /// Short name: `ros`, `fr1`, `fr2`, `fr3`.
    pub fn name(self) -> &'static str {
        match self {
            TumPreset::Ros => "ros",
            TumPreset::Fr1 => "fr1",
            TumPreset::Fr2 => "fr2",
            TumPreset::Fr3 => "fr3",
        }
    }

    /// Parses a short name, or `freiburg1`…`freiburg3` (any case).
    pub fn from_name(name: &str) -> Option<Self> {
        let n = name.trim().to_ascii_lowercase();
        let n = n.strip_prefix("freiburg").map(|k| format!("fr{k}")).unwrap_or(n);
        Self::ALL.into_iter().find(|p| p.name() == n)
    }

    /// The preset a TUM folder name implies (`rgbd_dataset_freiburg2_desk` → fr2), if any.
    pub fn from_dataset_name(name: &str) -> Option<Self> {
        let n = name.to_ascii_lowercase();
        [("freiburg1", TumPreset::Fr1), ("freiburg2", TumPreset::Fr2), ("freiburg3", TumPreset::Fr3)]
            .into_iter()
            .find(|(k, _)| n.contains(k))
            .map(|(_, p)| p)
    }
}

/// Where a TUM sequence's intrinsics come from.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum TumIntrinsics {
    /// `camera.json` in the folder if there is one, else the preset of the folder's name, else
    /// [`TumPreset::Ros`].
    #[default]
    Auto,
    /// A named preset.
    Preset(TumPreset),
    /// Given by the caller.
    Explicit(Pinhole),
}

/// A world axis of a poses file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[allow(missing_docs)]
pub enum Axis {
    PosX,
    NegX,
    PosY,
    NegY,
    #[default]
    PosZ,
    NegZ,
}

impl Axis {
    /// The unit vector.
    pub fn vector(self) -> DVec3 {
        match self {
            Axis::PosX => DVec3::X,
            Axis::NegX => DVec3::NEG_X,
            Axis::PosY => DVec3::Y,
            Axis::NegY => DVec3::NEG_Y,
            Axis::PosZ => DVec3::Z,
            Axis::NegZ => DVec3::NEG_Z,
        }
    }

    /// Parses `x`, `+x`, `-x`, … (any case).
    pub fn from_name(name: &str) -> Option<Self> {
        let n = name.trim().to_ascii_lowercase();
        Some(match n.as_str() {
            "x" | "+x" => Axis::PosX,
            "-x" => Axis::NegX,
            "y" | "+y" => Axis::PosY,
            "-y" => Axis::NegY,
            "z" | "+z" => Axis::PosZ,
            "-z" => Axis::NegZ,
            _ => return None,
        })
    }
}

/// The axes a poses file gives the camera.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum CameraAxes {
    /// TUM's (and OpenCV's) optical frame: x right, y down, z forward.
    #[default]
    Optical,
    /// tlo2m's camera frame: x right, y up, looking along −z (the simulator's `groundtruth.txt`).
    Tlo2m,
}

/// How to read a poses file's frames: which of its world axes is up, and its camera's axes.
/// The default is TUM's convention (world +Z up, as in the benchmark's motion-capture frame;
/// optical camera axes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct PoseConvention {
    /// The file's world axis that points up (against gravity).
    pub up: Axis,
    /// The camera axes of the file's poses.
    pub camera: CameraAxes,
}

impl PoseConvention {
    /// tlo2m's own convention (world +Y up, tlo2m camera axes): the simulator's trajectories.
    pub const TLO2M: PoseConvention = PoseConvention { up: Axis::PosY, camera: CameraAxes::Tlo2m };

    /// The rotation taking the file's world into tlo2m's (its up axis onto +Y; the least rotation
    /// that does, a half turn about X for −Y).
    fn world_rotation(&self) -> DQuat {
        match self.up {
            Axis::NegY => DQuat::from_rotation_x(std::f64::consts::PI),
            up => DQuat::from_rotation_arc(up.vector(), DVec3::Y),
        }
    }

    /// The rotation taking tlo2m camera axes into the file's camera axes.
    fn camera_rotation(&self) -> DQuat {
        match self.camera {
            // (x, y, z)_tlo2m = (x, −y, −z)_optical: a half turn about X.
            CameraAxes::Optical => DQuat::from_rotation_x(std::f64::consts::PI),
            CameraAxes::Tlo2m => DQuat::IDENTITY,
        }
    }

    /// A pose of the file (file world from file camera) as tlo2m's world from camera.
    pub fn to_tlo2m(&self, file_world_from_camera: &Se3) -> Se3 {
        let w = Se3::new(self.world_rotation(), DVec3::ZERO);
        let c = Se3::new(self.camera_rotation(), DVec3::ZERO);
        w.compose(file_world_from_camera).compose(&c)
    }

    /// The inverse of [`PoseConvention::to_tlo2m`].
    pub fn from_tlo2m(&self, world_from_camera: &Se3) -> Se3 {
        let w = Se3::new(self.world_rotation(), DVec3::ZERO);
        let c = Se3::new(self.camera_rotation(), DVec3::ZERO);
        w.inverse().compose(world_from_camera).compose(&c.inverse())
    }
}

/// Settings of [`TumSequence::open`]. `Default` is TUM's conventions without poses or masks.
#[derive(Clone, Debug, PartialEq)]
pub struct TumOptions {
    /// Intrinsics.
    pub intrinsics: TumIntrinsics,
    /// Depth PNG units per metre; `None`: `camera.json`'s, else [`TUM_DEPTH_FACTOR`].
    pub depth_factor: Option<f64>,
    /// Largest time difference of an RGB–depth pair, seconds.
    pub max_difference_s: f64,
    /// A TUM trajectory file giving the odometry; `None`: no odometry.
    pub poses: Option<PathBuf>,
    /// Largest time difference between a frame and its pose, seconds.
    pub pose_max_difference_s: f64,
    /// The frames of the poses file.
    pub pose_convention: PoseConvention,
    /// A folder of per-frame class masks; `None`: the masks folder `camera.json` names, if any.
    pub masks: Option<PathBuf>,
    /// Camera height above the floor, metres; `None`: `camera.json`'s, else
    /// [`DEFAULT_CAMERA_HEIGHT_M`].
    pub camera_height_m: Option<f32>,
    /// Camera pitch, radians (negative looks down); `None`: `camera.json`'s, else 0.
    pub pitch_rad: Option<f32>,
}

impl Default for TumOptions {
    fn default() -> Self {
        Self {
            intrinsics: TumIntrinsics::Auto,
            depth_factor: None,
            max_difference_s: TUM_MAX_DIFFERENCE_S,
            poses: None,
            pose_max_difference_s: TUM_MAX_DIFFERENCE_S,
            pose_convention: PoseConvention::default(),
            masks: None,
            camera_height_m: None,
            pitch_rad: None,
        }
    }
}

/// Contents of `camera.json` (written by [`crate::TumWriter`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TumCameraFile {
    /// Always [`CAMERA_FILE_FORMAT`].
    pub format: String,
    /// Version of the layout (1).
    pub version: u32,
    /// The camera.
    pub camera: PinholeCameraInfo,
    /// The masks folder, relative to the sequence folder, if the sequence has masks.
    #[serde(default)]
    pub masks: Option<String>,
    /// Free-form description of where the sequence came from.
    #[serde(default)]
    pub source: serde_json::Value,
}

/// One line of `rgb.txt` or `depth.txt`.
#[derive(Clone, Debug, PartialEq)]
pub struct TumEntry {
    /// Seconds.
    pub timestamp_s: f64,
    /// The file as listed, relative to the sequence folder.
    pub file: PathBuf,
    /// Line of the list, from 1.
    pub line: usize,
}

/// One pose of a TUM trajectory file, as written there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TumPose {
    /// Seconds.
    pub timestamp_s: f64,
    /// The file's world from the file's camera (quaternion normalised).
    pub world_from_camera: Se3,
    /// Line of the file, from 1.
    pub line: usize,
}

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

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> SequenceError + '_ {
    move |source| SequenceError::Io { path: path.to_path_buf(), source }
}

fn line_err(path: &Path, line: usize, message: impl Into<String>) -> SequenceError {
    SequenceError::Line { path: path.to_path_buf(), line, message: message.into() }
}

/// Parses a timestamp field: a finite number of seconds.
fn parse_timestamp(path: &Path, line: usize, field: &str) -> Result<f64> {
    match field.parse::<f64>() {
        Ok(t) if t.is_finite() => Ok(t),
        _ => Err(line_err(path, line, format!("bad timestamp {field:?}"))),
    }
}

/// Checks that timestamps increase strictly: `prev` is the last one and its line.
fn check_order(path: &Path, line: usize, t: f64, prev: Option<(f64, usize)>) -> Result<()> {
    match prev {
        Some((p, pl)) if t == p => {
            Err(line_err(path, line, format!("duplicate timestamp {t} (also on line {pl})")))
        }
        Some((p, pl)) if t < p => {
            Err(line_err(path, line, format!("timestamps are not sorted: {t} comes after {p} (line {pl})")))
        }
        _ => Ok(()),
    }
}

/// The content lines of a TUM text file: (line number from 1, trimmed text), skipping blank lines
/// and `#` comments.
fn content_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(n, l)| (n + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'))
}

fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(io_err(path))
}

/// Parses the text of `rgb.txt` or `depth.txt` (`path` only names it in errors): `timestamp
/// filename` lines, strictly increasing timestamps.
pub fn parse_tum_list(path: &Path, text: &str) -> Result<Vec<TumEntry>> {
    let mut out: Vec<TumEntry> = Vec::new();
    for (line, l) in content_lines(text) {
        let fields: Vec<&str> = l.split_whitespace().collect();
        let [t, file] = fields[..] else {
            return Err(line_err(path, line, format!("expected `timestamp filename`, found {l:?}")));
        };
        let t = parse_timestamp(path, line, t)?;
        check_order(path, line, t, out.last().map(|e| (e.timestamp_s, e.line)))?;
        out.push(TumEntry { timestamp_s: t, file: PathBuf::from(file), line });
    }
    Ok(out)
}

/// Reads `rgb.txt` or `depth.txt` (see [`parse_tum_list`]).
pub fn read_tum_list(path: &Path) -> Result<Vec<TumEntry>> {
    parse_tum_list(path, &read_text(path)?)
}

/// Parses a TUM trajectory (`timestamp tx ty tz qx qy qz qw` lines, strictly increasing
/// timestamps; `path` only names it in errors). Quaternions must have unit length to within 1 %
/// (files keep four decimals) and are normalised.
pub fn parse_tum_trajectory(path: &Path, text: &str) -> Result<Vec<TumPose>> {
    let mut out: Vec<TumPose> = Vec::new();
    for (line, l) in content_lines(text) {
        let fields: Vec<&str> = l.split_whitespace().collect();
        if fields.len() != 8 {
            return Err(line_err(
                path,
                line,
                format!("expected `timestamp tx ty tz qx qy qz qw`, found {} fields", fields.len()),
            ));
        }
        let t = parse_timestamp(path, line, fields[0])?;
        let mut v = [0f64; 7];
        for (x, f) in v.iter_mut().zip(&fields[1..]) {
            *x = match f.parse::<f64>() {
                Ok(x) if x.is_finite() => x,
                _ => return Err(line_err(path, line, format!("bad number {f:?}"))),
            };
        }
        let q = DQuat::from_xyzw(v[3], v[4], v[5], v[6]);
        if (q.length() - 1.0).abs() > 0.01 {
            return Err(line_err(
                path,
                line,
                format!("quaternion of length {} is not a rotation", q.length()),
            ));
        }
        check_order(path, line, t, out.last().map(|p| (p.timestamp_s, p.line)))?;
        let world_from_camera = Se3::new(q, DVec3::new(v[0], v[1], v[2]));
        out.push(TumPose { timestamp_s: t, world_from_camera, line });
    }
    Ok(out)
}

/// Reads a TUM trajectory file (see [`parse_tum_trajectory`]).
pub fn read_tum_trajectory(path: &Path) -> Result<Vec<TumPose>> {
    parse_tum_trajectory(path, &read_text(path)?)
}

/// The text of a TUM trajectory: one `timestamp tx ty tz qx qy qz qw` line per pose (the file's
/// world from its camera), after a `#` header line.
pub fn tum_trajectory_text(header: &str, poses: &[(f64, Se3)]) -> String {
    let mut s = format!("# {header}\n# timestamp tx ty tz qx qy qz qw\n");
    for (t, p) in poses {
        let (q, x) = (p.rotation, p.translation);
        s.push_str(&format!(
            "{t:.6} {:.9} {:.9} {:.9} {:.9} {:.9} {:.9} {:.9}\n",
            x.x, x.y, x.z, q.x, q.y, q.z, q.w
        ));
    }
    s
}

/// Pairs two sorted timestamp lists as TUM's `associate.py` does: all pairs with
/// `|a − b| < max_difference_s` are candidates, taken by increasing difference (ties by index),
/// each element at most once. Returns index pairs sorted by the first list's index.
pub fn associate(first: &[f64], second: &[f64], max_difference_s: f64) -> Vec<(usize, usize)> {
    let mut candidates: Vec<(f64, usize, usize)> = Vec::new();
    let mut start = 0;
    for (i, &a) in first.iter().enumerate() {
        // `second` is sorted: skip what is too early for this and every later `a`.
        while start < second.len() && second[start] <= a - max_difference_s {
            start += 1;
        }
        for (j, &b) in second.iter().enumerate().skip(start) {
            if b >= a + max_difference_s {
                break;
            }
            let d = (a - b).abs();
            if d < max_difference_s {
                candidates.push((d, i, j));
            }
        }
    }
    candidates.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
    let (mut used_a, mut used_b) = (vec![false; first.len()], vec![false; second.len()]);
    let mut pairs = Vec::new();
    for (_, i, j) in candidates {
        if !used_a[i] && !used_b[j] {
            used_a[i] = true;
            used_b[j] = true;
            pairs.push((i, j));
        }
    }
    pairs.sort_unstable();
    pairs
}

/// The index of the element of sorted `times` nearest to `t`, if closer than `max_difference_s`
/// (the earlier one on a tie).
pub fn nearest_within(times: &[f64], t: f64, max_difference_s: f64) -> Option<usize> {
    let k = times.partition_point(|&x| x < t);
    let before = k.checked_sub(1).map(|i| (i, t - times[i]));
    let after = times.get(k).map(|&x| (k, x - t));
    let best = match (before, after) {
        (Some(b), Some(a)) => {
            if a.1 < b.1 {
                a
            } else {
                b
            }
        }
        (Some(b), None) => b,
        (None, Some(a)) => a,
        (None, None) => return None,
    };
    (best.1 < max_difference_s).then_some(best.0)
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
        if !(height_m.is_finite() && pitch_rad.is_finite()) {
            return Err(bad_option("the camera height and pitch must be finite".into()));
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

fn check_intrinsics(dir: &Path, p: &Pinhole) -> Result<()> {
    let ok = p.width > 0
        && p.height > 0
        && [p.fx, p.fy, p.cx, p.cy].iter().all(|v| v.is_finite())
        && p.fx > 0.0
        && p.fy > 0.0;
    if ok {
        Ok(())
    } else {
        Err(SequenceError::Format {
            path: dir.to_path_buf(),
            message: format!("intrinsics {p:?}: expected a positive size and focal lengths, finite values"),
        })
    }
}

/// Reads `DIR/camera.json` if there is one.
pub fn read_camera_file(dir: &Path) -> Result<Option<TumCameraFile>> {
    let path = dir.join(CAMERA_FILE);
    let bytes = match std::fs::read(&path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => return Err(SequenceError::Io { path, source }),
    };
    let file: TumCameraFile = serde_json::from_slice(&bytes)
        .map_err(|e| SequenceError::Format { path: path.clone(), message: format!("malformed: {e}") })?;
    if file.format != CAMERA_FILE_FORMAT || file.version > 1 {
        return Err(SequenceError::Format {
            path,
            message: format!(
                "format {:?} version {}, expected {CAMERA_FILE_FORMAT:?} version 1",
                file.format, file.version
            ),
        });
    }
    Ok(Some(file))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Se3, b: &Se3) -> bool {
        (a.translation - b.translation).length() < 1e-9 && a.rotation.dot(b.rotation).abs() > 1.0 - 1e-12
    }

    #[test]
    fn lists_parse_with_comments_and_refuse_bad_lines() {
        let p = Path::new("rgb.txt");
        let ok = "# color images\n# timestamp filename\n\n1.5 rgb/1.5.png\n  2.25\trgb/2.25.png  \n";
        let e = parse_tum_list(p, ok).unwrap();
        assert_eq!(e.len(), 2);
        assert_eq!((e[1].timestamp_s, e[1].line), (2.25, 5));
        assert_eq!(e[1].file, PathBuf::from("rgb/2.25.png"));
        let cases = [
            ("1.0 a.png\n1.0 b.png\n", "rgb.txt:2: duplicate timestamp"),
            ("2.0 a.png\n# c\n1.0 b.png\n", "rgb.txt:3: timestamps are not sorted"),
            ("1.0\n", "rgb.txt:1: expected `timestamp filename`"),
            ("1.0 a.png extra\n", "rgb.txt:1: expected"),
            ("x a.png\n", "rgb.txt:1: bad timestamp"),
            ("nan a.png\n", "rgb.txt:1: bad timestamp"),
        ];
        for (text, want) in cases {
            let err = parse_tum_list(p, text).unwrap_err().to_string();
            assert!(err.starts_with(want), "{text:?}: {err}");
        }
    }

    #[test]
    fn trajectories_parse_and_refuse_bad_lines() {
        let p = Path::new("poses.txt");
        let t = parse_tum_trajectory(p, "# x\n1.0 1 2 3 0 0 0 1\n2.0 0 0 0 0 0 0.7071 0.7071\n").unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t[1].line, 3);
        assert!((t[1].world_from_camera.rotation.length() - 1.0).abs() < 1e-12);
        for (text, want) in [
            ("1.0 1 2 3 0 0 0\n", "poses.txt:1: expected `timestamp"),
            ("1.0 1 2 3 0 0 0 2\n", "poses.txt:1: quaternion"),
            ("1.0 1 2 inf 0 0 0 1\n", "poses.txt:1: bad number"),
            ("1.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 1\n", "poses.txt:2: duplicate"),
            ("2.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 1\n", "poses.txt:2: timestamps are not sorted"),
        ] {
            let err = parse_tum_trajectory(p, text).unwrap_err().to_string();
            assert!(err.starts_with(want), "{text:?}: {err}");
        }
    }

    #[test]
    fn association_is_greedy_by_difference_and_one_to_one() {
        // Depth skewed by +5 ms, one depth frame missing, one extra far away.
        let rgb = [0.0, 0.033, 0.066, 0.1, 0.133];
        let depth = [0.005, 0.038, 0.105, 0.138, 0.5];
        assert_eq!(associate(&rgb, &depth, 0.02), vec![(0, 0), (1, 1), (3, 2), (4, 3)]);
        // Two RGB frames compete for one depth frame: the closer wins, the other stays single.
        assert_eq!(associate(&[1.0, 1.012], &[1.008], 0.02), vec![(1, 0)]);
        // The closest pair overall goes first, even when that leaves its neighbours single
        // (differences: (1, 0) 9 ms, (1, 1) 10 ms, (0, 0) 11 ms).
        assert_eq!(associate(&[1.0, 1.02], &[1.011, 1.03], 0.02), vec![(1, 0)]);
        // The difference must be below the tolerance.
        assert_eq!(associate(&[1.0], &[1.02], 0.02), vec![]);
        assert_eq!(associate(&[1.0], &[1.0199], 0.02), vec![(0, 0)]);
        assert_eq!(associate(&[], &[1.0], 0.02), vec![]);
        // Large skew with a matching tolerance.
        let skewed: Vec<f64> = rgb.iter().map(|t| t + 0.015).collect();
        assert_eq!(associate(&rgb, &skewed, 0.02).len(), 5);
        assert_eq!(associate(&rgb, &skewed, 0.01).len(), 0);
    }

    #[test]
    fn nearest_pose_within_tolerance() {
        let t = [0.0, 0.01, 0.02, 0.05];
        assert_eq!(nearest_within(&t, 0.012, 0.02), Some(1));
        assert_eq!(nearest_within(&t, 0.016, 0.02), Some(2));
        assert_eq!(nearest_within(&[0.0, 0.25, 0.5, 1.0], 0.75, 0.3), Some(2)); // tie: the earlier
        assert_eq!(nearest_within(&t, 0.2, 0.02), None);
        assert_eq!(nearest_within(&t, -0.019, 0.02), Some(0));
        assert_eq!(nearest_within(&[], 0.0, 0.02), None);
    }

    #[test]
    fn tum_poses_become_tlo2m_frames() {
        let conv = PoseConvention::default();
        // A TUM camera at height 1.5 (z up) looking along +x (optical z = world x, optical
        // x = world −y, optical y = world −z).
        use std::f64::consts::FRAC_PI_2;
        let q = DQuat::from_rotation_z(-FRAC_PI_2) * DQuat::from_rotation_x(-FRAC_PI_2);
        assert!((q * DVec3::X - DVec3::NEG_Y).length() < 1e-12);
        assert!((q * DVec3::Y - DVec3::NEG_Z).length() < 1e-12);
        assert!((q * DVec3::Z - DVec3::X).length() < 1e-12);
        let tum = Se3::new(q, DVec3::new(2.0, 3.0, 1.5));
        let ours = conv.to_tlo2m(&tum);
        // World: tum (x, y, z) → ours (x, z, −y): height 1.5 is our y.
        assert!((ours.translation - DVec3::new(2.0, 1.5, -3.0)).length() < 1e-12);
        // The camera looks along ours −Z (tlo2m camera axes) = world +x: yaw −90° (a right turn
        // from facing −Z faces +X).
        let look = ours.transform_vector(DVec3::NEG_Z);
        assert!((look - DVec3::X).length() < 1e-12, "{look}");
        let up = ours.transform_vector(DVec3::Y);
        assert!((up - DVec3::Y).length() < 1e-12, "{up}");
        let odo = ours.to_se2();
        assert!((odo.yaw + std::f64::consts::FRAC_PI_2).abs() < 1e-12 && (odo.x - 2.0).abs() < 1e-12);
        assert!(close(&conv.from_tlo2m(&ours), &tum));
        // tlo2m's own convention is the identity.
        let p = Se3::new(DQuat::from_rotation_y(0.3), DVec3::new(1.0, 0.88, 2.0));
        assert!(close(&PoseConvention::TLO2M.to_tlo2m(&p), &p));
        // Every up axis maps onto +Y.
        for up in [Axis::PosX, Axis::NegX, Axis::PosY, Axis::NegY, Axis::PosZ, Axis::NegZ] {
            let c = PoseConvention { up, camera: CameraAxes::Tlo2m };
            let t = Se3::new(DQuat::IDENTITY, up.vector() * 2.0);
            assert!((c.to_tlo2m(&t).translation - DVec3::new(0.0, 2.0, 0.0)).length() < 1e-12, "{up:?}");
        }
    }

    #[test]
    fn presets_and_names() {
        assert_eq!(TumPreset::from_name("FR3"), Some(TumPreset::Fr3));
        assert_eq!(TumPreset::from_name("freiburg2"), Some(TumPreset::Fr2));
        assert_eq!(TumPreset::from_name("ros"), Some(TumPreset::Ros));
        assert_eq!(TumPreset::from_name("fr4"), None);
        assert_eq!(TumPreset::from_dataset_name("rgbd_dataset_freiburg1_xyz"), Some(TumPreset::Fr1));
        assert_eq!(TumPreset::from_dataset_name("my_walk"), None);
        assert_eq!(TumPreset::Fr1.pinhole().fx, 517.3);
        assert_eq!(Axis::from_name("-y"), Some(Axis::NegY));
        assert_eq!(Axis::from_name("up"), None);
    }
}

#[cfg(test)]
mod folder_tests {
    use super::*;
    use crate::io::{write_png_gray8, write_png_rgb8, write_png_u16};
    use crate::{AnySequence, FrameImage, SequenceKind, TumWriter};

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("tlo2m-tum-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    fn camera() -> PinholeCameraInfo {
        PinholeCameraInfo {
            pinhole: Pinhole::from_hfov(4, 3, 1.0),
            height_m: 0.88,
            pitch_rad: 0.0,
            depth_units_per_m: 5000.0,
        }
    }

    /// A TUM folder of three frames at 0, 1 and 2 s, with masks.
    fn folder(name: &str) -> PathBuf {
        let dir = tmp(name);
        let mut w = TumWriter::create(&dir, camera(), true).unwrap();
        for k in 0..3 {
            let mut o = PinholeObservation::blank(4, 3);
            o.depth_m.iter_mut().for_each(|d| *d = 1.0 + k as f32);
            o.semantic = Some(vec![k as u8; 12]);
            w.push(k as f64, &o, Some(Se2::new(k as f64, 0.0, 0.0))).unwrap();
        }
        w.finish(serde_json::Value::Null).unwrap();
        dir
    }

    fn open_err(dir: &Path, options: &TumOptions) -> String {
        TumSequence::open(dir, options).unwrap_err().to_string()
    }

    fn frame_err(dir: &Path, k: usize) -> String {
        TumSequence::open(dir, &TumOptions::default()).unwrap().frame(k).unwrap_err().to_string()
    }

    #[test]
    fn a_good_folder_reads_with_masks_and_without_odometry_by_default() {
        let dir = folder("good");
        let seq = TumSequence::open(&dir, &TumOptions::default()).unwrap();
        assert_eq!((seq.len(), seq.unmatched()), (3, (0, 0)));
        assert!(seq.frames().iter().all(|f| f.odometry().is_none()), "no poses file named: no odometry");
        let f = seq.frame(2).unwrap();
        assert_eq!(f.semantic, Some(vec![2; 12]));
        assert!(f.depth_m.iter().all(|&d| (d - 3.0).abs() < 1e-6));
        assert!(seq.frame(3).is_err());
        // Masks switched off by naming none and having no camera.json.
        std::fs::remove_file(dir.join(CAMERA_FILE)).unwrap();
        let opts = TumOptions { intrinsics: TumIntrinsics::Explicit(camera().pinhole), ..Default::default() };
        let seq = TumSequence::open(&dir, &opts).unwrap();
        assert_eq!(seq.frame(0).unwrap().semantic, None);
        assert_eq!(seq.camera().depth_units_per_m, 5000.0);
        // Without camera.json the default intrinsics are TUM's 640 × 480: every frame is refused.
        let e = frame_err(&dir, 0);
        assert!(e.contains("rgb.txt:3") && e.contains("is 4 × 3, the intrinsics are for 640 × 480"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn skewed_and_missing_frames_associate() {
        let dir = folder("skew");
        // Depth 7 ms late, the second depth image gone, an RGB frame without partner added.
        let depth = "# depth\n0.007 depth/0.000000.png\n2.007 depth/2.000000.png\n";
        std::fs::write(dir.join("depth.txt"), depth).unwrap();
        let rgb = std::fs::read_to_string(dir.join("rgb.txt")).unwrap() + "5.0 rgb/0.000000.png\n";
        std::fs::write(dir.join("rgb.txt"), rgb).unwrap();
        let seq = TumSequence::open(&dir, &TumOptions::default()).unwrap();
        assert_eq!(seq.len(), 2);
        assert_eq!(seq.unmatched(), (2, 0));
        assert_eq!(seq.frames()[1].rgb.timestamp_s, 2.0);
        assert_eq!(seq.frames()[1].depth.timestamp_s, 2.007);
        // A tolerance below the skew pairs nothing.
        let tight = TumOptions { max_difference_s: 0.005, ..Default::default() };
        assert!(TumSequence::open(&dir, &tight).unwrap().is_empty());
        // Poses 15 ms off are taken, 30 ms off are not (tolerance 20 ms).
        let poses = dir.join("poses.txt");
        std::fs::write(&poses, "0.015 1 0 0 0 0 0 1\n2.03 2 0 0 0 0 0 1\n").unwrap();
        let opts = TumOptions { poses: Some(poses), ..Default::default() };
        let seq = TumSequence::open(&dir, &opts).unwrap();
        assert!(seq.frames()[0].odometry().is_some());
        assert!(seq.frames()[1].odometry().is_none());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn bad_folders_name_the_file_and_line() {
        let dir = folder("bad");
        let opts = TumOptions::default();
        // Listed files that are missing.
        std::fs::rename(dir.join("rgb/2.000000.png"), dir.join("moved.png")).unwrap();
        let e = open_err(&dir, &opts);
        assert!(e.contains("rgb.txt:5") && e.contains("2.000000.png: listed file is missing"), "{e}");
        std::fs::rename(dir.join("moved.png"), dir.join("rgb/2.000000.png")).unwrap();
        std::fs::remove_file(dir.join("depth/1.000000.png")).unwrap();
        let e = open_err(&dir, &opts);
        assert!(e.contains("depth.txt:4") && e.contains("1.000000.png: listed file is missing"), "{e}");
        // A depth image of the wrong bit depth.
        write_png_gray8(&dir.join("depth/1.000000.png"), 4, 3, &[0; 12]).unwrap();
        let e = frame_err(&dir, 1);
        assert!(e.contains("depth.txt:4") && e.contains("1.000000.png") && e.contains("16-bit"), "{e}");
        // A depth image of the wrong size.
        write_png_u16(&dir.join("depth/1.000000.png"), 5, 3, &[0; 15]).unwrap();
        let e = frame_err(&dir, 1);
        assert!(e.contains("depth.txt:4") && e.contains("is 5 × 3, the intrinsics are for 4 × 3"), "{e}");
        write_png_u16(&dir.join("depth/1.000000.png"), 4, 3, &[0; 12]).unwrap();
        // An RGB image of the wrong size, then one that is not a PNG.
        write_png_rgb8(&dir.join("rgb/2.000000.png"), 4, 4, &[0; 48]).unwrap();
        let e = frame_err(&dir, 2);
        assert!(e.contains("rgb.txt:5") && e.contains("is 4 × 4"), "{e}");
        std::fs::write(dir.join("rgb/2.000000.png"), b"not a png").unwrap();
        let e = frame_err(&dir, 2);
        assert!(e.contains("rgb.txt:5") && e.contains("not a readable PNG"), "{e}");
        // A mask with an id above 14, and a missing mask.
        write_png_gray8(&dir.join("masks/0.000000.png"), 4, 3, &[15; 12]).unwrap();
        let e = frame_err(&dir, 0);
        assert!(e.contains("rgb.txt:3") && e.contains("masks") && e.contains("class id 15"), "{e}");
        std::fs::remove_file(dir.join("masks/0.000000.png")).unwrap();
        let e = frame_err(&dir, 0);
        assert!(e.contains("rgb.txt:3") && e.contains("0.000000.png"), "{e}");
        // Unsorted and duplicate timestamps, a malformed line.
        let rgb = dir.join("rgb.txt");
        std::fs::write(&rgb, "1.0 rgb/1.000000.png\n0.0 rgb/0.000000.png\n").unwrap();
        assert!(open_err(&dir, &opts).contains("rgb.txt:2: timestamps are not sorted"));
        std::fs::write(&rgb, "1.0 rgb/1.000000.png\n1.0 rgb/0.000000.png\n").unwrap();
        assert!(open_err(&dir, &opts).contains("rgb.txt:2: duplicate timestamp 1 (also on line 1)"));
        std::fs::write(&rgb, "# ok\n1.0rgb/1.000000.png\n").unwrap();
        assert!(open_err(&dir, &opts).contains("rgb.txt:2: expected `timestamp filename`"));
        // A bad poses file.
        std::fs::write(&rgb, "1.0 rgb/1.000000.png\n").unwrap();
        let poses = dir.join("poses.txt");
        std::fs::write(&poses, "1.0 0 0 0 0 0 0 1\n1.5 0 0\n").unwrap();
        let e = open_err(&dir, &TumOptions { poses: Some(poses.clone()), ..Default::default() });
        assert!(e.contains("poses.txt:2: expected `timestamp tx ty tz qx qy qz qw`"), "{e}");
        let e = open_err(&dir, &TumOptions { poses: Some(dir.join("nope.txt")), ..Default::default() });
        assert!(e.contains("nope.txt"), "{e}");
        // Bad options.
        let e = open_err(&dir, &TumOptions { max_difference_s: f64::NAN, ..Default::default() });
        assert!(e.contains("max_difference_s"), "{e}");
        let e = open_err(&dir, &TumOptions { depth_factor: Some(0.0), ..Default::default() });
        assert!(e.contains("depth factor"), "{e}");
        let bad = Pinhole { fx: 0.0, ..camera().pinhole };
        let e =
            open_err(&dir, &TumOptions { intrinsics: TumIntrinsics::Explicit(bad), ..Default::default() });
        assert!(e.contains("intrinsics"), "{e}");
        let e = open_err(&dir, &TumOptions { masks: Some(dir.join("nomasks")), ..Default::default() });
        assert!(e.contains("no such masks folder"), "{e}");
        // A corrupt camera.json.
        std::fs::write(dir.join(CAMERA_FILE), "{").unwrap();
        assert!(open_err(&dir, &opts).contains("camera.json: malformed"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn either_kind_opens_from_its_folder() {
        let dir = folder("any");
        assert_eq!(SequenceKind::detect(&dir).unwrap(), SequenceKind::Tum);
        let seq = AnySequence::open(&dir).unwrap();
        assert_eq!((seq.kind(), seq.len()), (SequenceKind::Tum, 3));
        assert!(seq.steps().is_none() && seq.as_tum().is_some());
        let f = seq.frame(1).unwrap();
        assert_eq!(f.timestamp_s, 1.0);
        assert!(matches!(f.image, FrameImage::Pinhole { ref camera, .. } if camera.pinhole.width == 4));
        let poses = dir.join("odometry.txt");
        let seq =
            AnySequence::open_with(&dir, &TumOptions { poses: Some(poses), ..Default::default() }).unwrap();
        let odo = seq.odometry();
        assert!((odo[2].unwrap().x - 2.0).abs() < 1e-6, "{odo:?}");
        std::fs::remove_file(dir.join("depth.txt")).unwrap();
        let e = AnySequence::open(&dir).unwrap_err().to_string();
        assert!(e.contains("no depth.txt"), "{e}");
        std::fs::remove_file(dir.join("rgb.txt")).unwrap();
        let e = AnySequence::open(&dir).unwrap_err().to_string();
        assert!(e.contains("neither a tlo2m sequence"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
