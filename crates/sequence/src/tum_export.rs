//! Writing TUM RGB-D layout folders: [`TumWriter`] frame by frame, and [`export_tum`], which cuts
//! pinhole views out of a native panoramic sequence.
//!
//! ```text
//! DIR/rgb/T.png, DIR/depth/T.png, DIR/masks/T.png   T = timestamp with 6 decimals
//! DIR/rgb.txt, DIR/depth.txt                        `timestamp filename` lists
//! DIR/associations.txt                              `t_rgb rgb/T.png t_depth depth/T.png`
//! DIR/camera.json                                   intrinsics, mount, depth factor, masks folder
//! DIR/odometry.txt                                  TUM trajectory of the agent's odometry
//! ```
//!
//! Depth PNGs hold `round(z-depth · factor)` (16 bit, saturating; 0 = no return). The odometry is
//! written in TUM's convention ([`PoseConvention::default`]: world +Z up, optical camera axes), the
//! camera at its height above the floor at z = 0, so [`crate::TumSequence`] with default options
//! reads it back as the same floor poses. It is never named `groundtruth.txt`: it is what the
//! agent believed, not where it was. Every file is written atomically and the lists last
//! (`rgb.txt` very last), so a folder without `rgb.txt` is incomplete.

use crate::error::{Result, SequenceError};
use crate::io::{write_atomically, write_png_gray8, write_png_rgb8, write_png_u16};
use crate::observation::Observation;
use crate::pinhole::{PinholeCameraInfo, PinholeObservation, pinhole_from_panorama};
use crate::sequence::SequenceReader;
use crate::tum::{
    CAMERA_FILE, CAMERA_FILE_FORMAT, PoseConvention, TUM_DEPTH_FACTOR, TumCameraFile, TumPreset,
    tum_trajectory_text,
};
use std::path::{Path, PathBuf};
use tlo2m_core::{DQuat, Pinhole, Se2, Se3, TURN_STEP_RAD};

/// z-depth in metres to a depth PNG value at `units_per_m` (rounded, saturating at 65535;
/// non-finite and non-positive depths become 0, "no return").
pub fn depth_units_from_m(d: f32, units_per_m: f64) -> u16 {
    if d.is_finite() && d > 0.0 { (d as f64 * units_per_m).round().min(u16::MAX as f64) as u16 } else { 0 }
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> SequenceError + '_ {
    move |source| SequenceError::Io { path: path.to_path_buf(), source }
}

/// The list and camera files of a TUM folder; removed when a new one is written over it.
const LIST_FILES: [&str; 5] = ["rgb.txt", "depth.txt", "associations.txt", "odometry.txt", CAMERA_FILE];

/// Whether a file name is one [`TumWriter`] gives images (`digits.6digits.png`).
fn is_frame_name(name: &str) -> bool {
    let Some(stem) = name.strip_suffix(".png") else { return false };
    let Some((a, b)) = stem.split_once('.') else { return false };
    !a.is_empty()
        && a.bytes().all(|c| c.is_ascii_digit())
        && b.len() == 6
        && b.bytes().all(|c| c.is_ascii_digit())
}

/// Writes a TUM layout folder frame by frame; [`TumWriter::finish`] writes the lists.
pub struct TumWriter {
    dir: PathBuf,
    camera: PinholeCameraInfo,
    with_masks: bool,
    names: Vec<(f64, String)>,
    odometry: Vec<(f64, Se2)>,
}

impl TumWriter {
    /// Creates `dir` and its image folders (`masks/` too when `with_masks`). Images named like
    /// this writer's and the list files of an earlier folder there are removed; nothing else is.
    pub fn create(dir: &Path, camera: PinholeCameraInfo, with_masks: bool) -> Result<Self> {
        let p = camera.pinhole;
        let valid = p.width > 0
            && p.height > 0
            && [p.fx, p.fy, p.cx, p.cy, camera.height_m, camera.pitch_rad].iter().all(|v| v.is_finite())
            && camera.depth_units_per_m.is_finite()
            && camera.depth_units_per_m > 0.0;
        if !valid {
            return Err(SequenceError::Format {
                path: dir.to_path_buf(),
                message: format!(
                    "camera {camera:?}: expected a positive size and depth factor, finite values"
                ),
            });
        }
        for name in LIST_FILES {
            let f = dir.join(name);
            if f.exists() {
                std::fs::remove_file(&f).map_err(io_err(&f))?;
            }
        }
        let subs: &[&str] = if with_masks { &["rgb", "depth", "masks"] } else { &["rgb", "depth"] };
        for sub in subs {
            let d = dir.join(sub);
            std::fs::create_dir_all(&d).map_err(io_err(&d))?;
            for entry in std::fs::read_dir(&d).map_err(io_err(&d))? {
                let path = entry.map_err(io_err(&d))?.path();
                if path.file_name().and_then(|n| n.to_str()).is_some_and(is_frame_name) {
                    std::fs::remove_file(&path).map_err(io_err(&path))?;
                }
            }
        }
        Ok(Self { dir: dir.to_path_buf(), camera, with_masks, names: Vec::new(), odometry: Vec::new() })
    }

    /// Appends a frame taken at `timestamp_s` (finite, later than the last frame's by at least a
    /// microsecond: names keep six decimals) with the agent's odometry, if known.
    pub fn push(&mut self, timestamp_s: f64, obs: &PinholeObservation, odometry: Option<Se2>) -> Result<()> {
        let bad = |m: String| SequenceError::Format { path: self.dir.clone(), message: m };
        let name = format!("{timestamp_s:.6}.png");
        if !timestamp_s.is_finite() || timestamp_s < 0.0 {
            return Err(bad(format!("timestamp {timestamp_s}: expected a finite time ≥ 0")));
        }
        if let Some((t, last)) = self.names.last()
            && (timestamp_s <= *t || *last == name)
        {
            return Err(bad(format!("timestamp {timestamp_s:.6} does not follow {t:.6}")));
        }
        let p = self.camera.pinhole;
        let n = p.width * p.height;
        if (obs.width, obs.height) != (p.width, p.height) || obs.depth_m.len() != n || obs.rgb.len() != 3 * n
        {
            return Err(bad(format!(
                "frame at {timestamp_s:.6} is {} × {}, the camera is {} × {}",
                obs.width, obs.height, p.width, p.height
            )));
        }
        if let Some(o) = odometry.filter(|o| !o.is_finite()) {
            return Err(bad(format!("frame at {timestamp_s:.6}: odometry {o:?} is not finite")));
        }
        let semantic = match (&obs.semantic, self.with_masks) {
            (Some(s), true) if s.len() == n => Some(s),
            (_, true) => return Err(bad(format!("frame at {timestamp_s:.6} has no mask of its size"))),
            (_, false) => None,
        };
        write_png_rgb8(&self.dir.join("rgb").join(&name), p.width, p.height, &obs.rgb)?;
        let f = self.camera.depth_units_per_m as f64;
        let raw: Vec<u16> = obs.depth_m.iter().map(|&d| depth_units_from_m(d, f)).collect();
        write_png_u16(&self.dir.join("depth").join(&name), p.width, p.height, &raw)?;
        if let Some(s) = semantic {
            write_png_gray8(&self.dir.join("masks").join(&name), p.width, p.height, s)?;
        }
        if let Some(o) = odometry {
            self.odometry.push((timestamp_s, o));
        }
        self.names.push((timestamp_s, name));
        Ok(())
    }

    /// Number of frames written.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// True before the first frame.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Writes `camera.json` (with `source`, free-form), `odometry.txt` (when any frame had
    /// odometry), `associations.txt`, `depth.txt` and, last, `rgb.txt`. Returns the frame count.
    pub fn finish(self, source: serde_json::Value) -> Result<usize> {
        let file = TumCameraFile {
            format: CAMERA_FILE_FORMAT.into(),
            version: 1,
            camera: self.camera,
            masks: self.with_masks.then(|| "masks".to_string()),
            source,
        };
        let path = self.dir.join(CAMERA_FILE);
        let json = serde_json::to_vec_pretty(&file)
            .map_err(|e| SequenceError::Format { path: path.clone(), message: e.to_string() })?;
        write_atomically(&path, &json)?;
        if !self.odometry.is_empty() {
            let conv = PoseConvention::default();
            let tilt = Se3::new(DQuat::from_rotation_x(self.camera.pitch_rad as f64), Default::default());
            let poses: Vec<(f64, Se3)> = self
                .odometry
                .iter()
                .map(|(t, o)| (*t, conv.from_tlo2m(&o.to_se3(self.camera.height_m as f64).compose(&tilt))))
                .collect();
            let text = tum_trajectory_text(
                "odometry (dead reckoning, not ground truth): world +Z up, floor at z = 0, optical camera axes",
                &poses,
            );
            write_atomically(&self.dir.join("odometry.txt"), text.as_bytes())?;
        }
        let mut assoc = String::from("# t_rgb rgb t_depth depth\n");
        let mut depth = String::from("# depth maps\n# timestamp filename\n");
        let mut rgb = String::from("# color images\n# timestamp filename\n");
        for (t, name) in &self.names {
            assoc.push_str(&format!("{t:.6} rgb/{name} {t:.6} depth/{name}\n"));
            depth.push_str(&format!("{t:.6} depth/{name}\n"));
            rgb.push_str(&format!("{t:.6} rgb/{name}\n"));
        }
        write_atomically(&self.dir.join("associations.txt"), assoc.as_bytes())?;
        write_atomically(&self.dir.join("depth.txt"), depth.as_bytes())?;
        write_atomically(&self.dir.join("rgb.txt"), rgb.as_bytes())?;
        Ok(self.names.len())
    }
}

/// Which pinhole views [`export_tum`] cuts from each panorama.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ExportViews {
    /// The front view only: one frame per panorama.
    #[default]
    Front,
    /// Twelve views at 30° steps to the left (0°, 30°, …, 330°), each a frame of its own at the
    /// panorama's position, `frame_interval / 12` apart in time; the odometry turns with them.
    Ring,
}

impl ExportViews {
    /// The yaws of the views, radians to the left of the panorama's ahead.
    pub fn yaws(self) -> Vec<f64> {
        match self {
            ExportViews::Front => vec![0.0],
            ExportViews::Ring => (0..12).map(|j| j as f64 * TURN_STEP_RAD).collect(),
        }
    }
}

/// Settings of [`export_tum`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TumExportOptions {
    /// The pinhole camera of the views (level, at the panorama's height). Default: TUM's ROS
    /// default intrinsics, 640 × 480.
    pub camera: Pinhole,
    /// Which views.
    pub views: ExportViews,
    /// Depth PNG units per metre. Default [`TUM_DEPTH_FACTOR`].
    pub depth_factor: f64,
}

impl Default for TumExportOptions {
    fn default() -> Self {
        Self { camera: TumPreset::Ros.pinhole(), views: ExportViews::Front, depth_factor: TUM_DEPTH_FACTOR }
    }
}

/// What [`export_tum`] wrote.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TumExport {
    /// Frames written.
    pub frames: usize,
    /// The camera (also in `camera.json`).
    pub camera: PinholeCameraInfo,
}

/// Exports a native panoramic sequence in TUM layout into `out`: for every panorama the pinhole
/// views of `options` ([`pinhole_from_panorama`]), with masks, and as odometry the agent's dead
/// reckoning ([`SequenceReader::dead_reckoned_poses`], never ground truth), turned by each view's
/// yaw. Frame `k`'s views are stamped `k · frame_interval_s` (plus `j · frame_interval_s / 12`
/// for ring view `j`).
pub fn export_tum(seq: &SequenceReader, out: &Path, options: &TumExportOptions) -> Result<TumExport> {
    export_tum_reporting(seq, out, options, &mut |_, _| {})
}

/// [`export_tum`], calling `progress(done, total)` after each panorama's views are written.
pub fn export_tum_reporting(
    seq: &SequenceReader,
    out: &Path,
    options: &TumExportOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<TumExport> {
    let equirect = seq.info().camera.equirect;
    let mut cut = |_: usize, obs: &Observation, camera: &PinholeCameraInfo, yaw: f64| {
        Ok(pinhole_from_panorama(obs, &equirect, &camera.pinhole, yaw as f32))
    };
    export_tum_with(seq, out, options, ViewSource { name: "cut from the panorama", view: &mut cut }, progress)
}

/// Where an export's pinhole views come from: `view(k, panorama, camera, yaw)` gives frame `k`'s
/// view `yaw` radians to the left of ahead (the cut-out of [`export_tum`], or a render of the
/// scene the sequence was recorded in, `tlo2m_sim`'s).
pub struct ViewSource<'v> {
    /// What the views are, for the export's `camera.json` (`"cut from the panorama"`, …).
    pub name: &'v str,
    /// The view of frame `k` (its panorama given) at a yaw.
    #[allow(clippy::type_complexity)]
    pub view: &'v mut dyn FnMut(usize, &Observation, &PinholeCameraInfo, f64) -> Result<PinholeObservation>,
}

/// [`export_tum_reporting`] with the views from `source`.
pub fn export_tum_with(
    seq: &SequenceReader,
    out: &Path,
    options: &TumExportOptions,
    source: ViewSource<'_>,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<TumExport> {
    let info = seq.info();
    let interval = info.frame_interval_s;
    if !(interval.is_finite() && interval >= 1e-4) {
        return Err(SequenceError::Format {
            path: out.to_path_buf(),
            message: format!("frame interval {interval} s: too short to stamp the views apart"),
        });
    }
    let camera = PinholeCameraInfo {
        pinhole: options.camera,
        height_m: info.camera.height_m,
        pitch_rad: 0.0,
        depth_units_per_m: options.depth_factor as f32,
    };
    // Written beside an old export and swapped in when complete: a failure leaves it whole.
    let keep = |rel: &Path| !rel.file_name().and_then(|n| n.to_str()).is_some_and(is_frame_name);
    crate::staged::replace_folder_when_done(out, keep, |staging| {
        export_into(seq, staging, options, camera, source, progress)
    })
}

fn export_into(
    seq: &SequenceReader,
    out: &Path,
    options: &TumExportOptions,
    camera: PinholeCameraInfo,
    source: ViewSource<'_>,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<TumExport> {
    let info = seq.info();
    let interval = info.frame_interval_s;
    let mut writer = TumWriter::create(out, camera, true)?;
    let yaws = options.views.yaws();
    let poses = seq.dead_reckoned_poses();
    for (k, pose) in poses.iter().enumerate() {
        let obs = seq.frame(k)?;
        for (j, &yaw) in yaws.iter().enumerate() {
            let view = (source.view)(k, &obs, &camera, yaw)?;
            let t = k as f64 * interval + j as f64 * interval / 12.0;
            writer.push(t, &view, Some(pose.compose(&Se2::new(0.0, 0.0, yaw))))?;
        }
        progress(k + 1, poses.len());
    }
    let source = serde_json::json!({
        "exported_from": "tlo2m native sequence",
        "views": match options.views { ExportViews::Front => "front", ExportViews::Ring => "ring" },
        "views_from": source.name,
        "source": info.source,
    });
    let frames = writer.finish(source)?;
    Ok(TumExport { frames, camera })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tum::{TumOptions, TumSequence};

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("tlo2m-tumw-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    fn camera() -> PinholeCameraInfo {
        PinholeCameraInfo {
            pinhole: Pinhole::from_hfov(6, 4, 1.0),
            height_m: 1.1,
            pitch_rad: -0.2,
            depth_units_per_m: 5000.0,
        }
    }

    fn frame(k: usize) -> PinholeObservation {
        let mut o = PinholeObservation::blank(6, 4);
        for (i, d) in o.depth_m.iter_mut().enumerate() {
            *d = if i == 3 { 0.0 } else { 0.5 + 0.1 * i as f32 + k as f32 };
        }
        o.rgb.iter_mut().enumerate().for_each(|(i, c)| *c = (i * (k + 1)) as u8);
        o.semantic = Some((0..24).map(|i| (i % 15) as u8).collect());
        o
    }

    #[test]
    fn writer_round_trips_through_the_reader() {
        let dir = tmp("rt");
        let mut w = TumWriter::create(&dir, camera(), true).unwrap();
        let poses = [Se2::new(0.0, 0.0, 0.0), Se2::new(0.3, -0.2, 0.5), Se2::new(-1.0, 2.0, -2.9)];
        for (k, p) in poses.iter().enumerate() {
            w.push(0.25 * k as f64 + 100.0, &frame(k), Some(*p)).unwrap();
        }
        assert!(w.push(100.5, &frame(0), None).is_err(), "not after the last");
        assert_eq!(w.finish(serde_json::Value::Null).unwrap(), 3);
        let odo = dir.join("odometry.txt");
        let seq = TumSequence::open(&dir, &TumOptions { poses: Some(odo), ..Default::default() }).unwrap();
        assert_eq!(seq.len(), 3);
        assert_eq!(seq.intrinsics_source(), CAMERA_FILE);
        assert_eq!(*seq.camera(), camera());
        for (k, p) in poses.iter().enumerate() {
            let f = &seq.frames()[k];
            let o = f.odometry().unwrap();
            assert!(
                o.distance_to(p) < 1e-6 && tlo2m_core::wrap_angle(o.yaw - p.yaw).abs() < 1e-6,
                "{o:?} {p:?}"
            );
            // The camera sits at its height, tilted by its pitch.
            let c = f.world_from_camera.unwrap();
            assert!((c.translation.y - 1.1).abs() < 1e-6);
            let look = c.transform_vector(tlo2m_core::DVec3::NEG_Z);
            assert!((look.y - (-0.2f64).sin()).abs() < 1e-6, "{look}");
            let got = seq.frame(k).unwrap();
            let want = frame(k);
            assert_eq!(got.rgb, want.rgb);
            assert_eq!(got.semantic, want.semantic);
            for (a, b) in got.depth_m.iter().zip(&want.depth_m) {
                assert!((a - b).abs() <= 0.5 / 5000.0 + 1e-6, "{a} {b}");
            }
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn depth_units_saturate_and_refuse_bad_values() {
        assert_eq!(depth_units_from_m(1.0, 5000.0), 5000);
        assert_eq!(depth_units_from_m(20.0, 5000.0), u16::MAX);
        assert_eq!(depth_units_from_m(f32::NAN, 5000.0), 0);
        assert_eq!(depth_units_from_m(-1.0, 5000.0), 0);
        assert!(is_frame_name("12.500000.png") && !is_frame_name("12.5.png") && !is_frame_name("x.png"));
    }
}
