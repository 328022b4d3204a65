//! The native sequence folder: writer and reader.

use crate::error::{Result, SequenceError};
use crate::io::{
    read_png_gray8, read_png_rgb8, read_png_u16, write_atomically, write_png_gray8, write_png_rgb8,
    write_png_u16,
};
use crate::observation::{Observation, depth_m_from_mm, depth_mm_from_m};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use tlo2m_core::{Action, Equirect, Se2};

/// Name in the `format` field of `sequence.json`.
pub const FORMAT_NAME: &str = "tlo2m-sequence";
/// Version of the layout; readers refuse newer ones.
pub const FORMAT_VERSION: u32 = 1;

/// The sensor of a sequence.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CameraInfo {
    /// The panorama's geometry.
    pub equirect: Equirect,
    /// Camera height above the floor, metres.
    pub height_m: f32,
    /// Depth PNG units per metre (1000: millimetres).
    pub depth_units_per_m: f32,
    /// Nearest valid depth, metres.
    pub min_depth_m: f32,
    /// Farthest valid depth, metres.
    pub max_depth_m: f32,
}

/// Contents of `sequence.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SequenceInfo {
    /// Always [`FORMAT_NAME`].
    pub format: String,
    /// [`FORMAT_VERSION`] of the writer.
    pub version: u32,
    /// The camera.
    pub camera: CameraInfo,
    /// Number of frames.
    pub frames: usize,
    /// Seconds between frames (timestamps are `index · frame_interval_s`).
    pub frame_interval_s: f64,
    /// Free-form description of where the sequence came from (scene, seed, noise, detector…).
    pub source: serde_json::Value,
}

/// One line of `actions.txt`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct StepRecord {
    /// Frame index.
    pub index: usize,
    /// The action commanded after this frame's observation.
    pub action: Action,
    /// Whether the action that led to this frame was blocked (the bumper).
    pub bumped: bool,
}

fn frame_name(k: usize) -> String {
    format!("{k:06}.png")
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> SequenceError + '_ {
    move |source| SequenceError::Io { path: path.to_path_buf(), source }
}

/// Writes a sequence folder frame by frame; [`SequenceWriter::finish`] makes it readable.
pub struct SequenceWriter {
    dir: PathBuf,
    camera: CameraInfo,
    steps: Vec<StepRecord>,
}

/// Whether `path` names a frame image of a sequence (`NNNNNN.png`, six digits), which a new
/// recording in the same folder replaces; other files there are the user's.
pub fn is_frame_file(path: &Path) -> bool {
    path.extension().is_some_and(|e| e == "png")
        && path
            .file_stem()
            .and_then(|s| s.to_str())
            .is_some_and(|s| s.len() == 6 && s.bytes().all(|b| b.is_ascii_digit()))
}

impl SequenceWriter {
    /// Creates `dir` (and its sub-folders) for a new sequence.
    pub fn create(dir: &Path, camera: CameraInfo) -> Result<Self> {
        for sub in ["rgb", "depth", "semantic"] {
            let p = dir.join(sub);
            std::fs::create_dir_all(&p).map_err(io_err(&p))?;
            // Frames of an earlier, longer recording would outlive this one: remove them (only
            // files named like frames, nothing else of the user's).
            for entry in std::fs::read_dir(&p).map_err(io_err(&p))? {
                let path = entry.map_err(io_err(&p))?.path();
                if is_frame_file(&path) {
                    std::fs::remove_file(&path).map_err(io_err(&path))?;
                }
            }
        }
        // A stale sequence.json from an earlier recording would make a half-written folder look complete.
        let info = dir.join("sequence.json");
        if info.exists() {
            std::fs::remove_file(&info).map_err(io_err(&info))?;
        }
        Ok(Self { dir: dir.to_path_buf(), camera, steps: Vec::new() })
    }

    /// Appends the next frame.
    pub fn push(&mut self, obs: &Observation, action: Action, bumped: bool) -> Result<()> {
        let k = self.steps.len();
        let (w, h) = (obs.width, obs.height);
        if (w, h) != (self.camera.equirect.width, self.camera.equirect.height) {
            return Err(SequenceError::Format {
                path: self.dir.clone(),
                message: format!(
                    "frame {k} is {w} × {h}, the camera is {} × {}",
                    self.camera.equirect.width, self.camera.equirect.height
                ),
            });
        }
        let name = frame_name(k);
        write_png_rgb8(&self.dir.join("rgb").join(&name), w, h, &obs.rgb)?;
        let mm: Vec<u16> = obs.depth_m.iter().map(|&d| depth_mm_from_m(d)).collect();
        write_png_u16(&self.dir.join("depth").join(&name), w, h, &mm)?;
        write_png_gray8(&self.dir.join("semantic").join(&name), w, h, &obs.semantic)?;
        self.steps.push(StepRecord { index: k, action, bumped });
        Ok(())
    }

    /// Number of frames written.
    pub fn len(&self) -> usize {
        self.steps.len()
    }

    /// True before the first frame.
    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }

    /// Writes `actions.txt` and then `sequence.json`.
    pub fn finish(self, frame_interval_s: f64, source: serde_json::Value) -> Result<SequenceInfo> {
        let mut text = String::from("# frame action bumped\n");
        for s in &self.steps {
            text.push_str(&format!("{} {} {}\n", s.index, s.action.name(), u8::from(s.bumped)));
        }
        write_atomically(&self.dir.join("actions.txt"), text.as_bytes())?;
        let info = SequenceInfo {
            format: FORMAT_NAME.into(),
            version: FORMAT_VERSION,
            camera: self.camera,
            frames: self.steps.len(),
            frame_interval_s,
            source,
        };
        let path = self.dir.join("sequence.json");
        let json = serde_json::to_vec_pretty(&info)
            .map_err(|e| SequenceError::Format { path: path.clone(), message: e.to_string() })?;
        write_atomically(&path, &json)?;
        Ok(info)
    }
}

/// Reads a sequence folder.
#[derive(Clone, Debug)]
pub struct SequenceReader {
    dir: PathBuf,
    info: SequenceInfo,
    steps: Vec<StepRecord>,
}

impl SequenceReader {
    /// Opens a sequence written by [`SequenceWriter`], checking its format, version and frame list.
    pub fn open(dir: &Path) -> Result<Self> {
        let path = dir.join("sequence.json");
        if !dir.is_dir() {
            return Err(SequenceError::Format {
                path: dir.to_path_buf(),
                message: "no such sequence folder".into(),
            });
        }
        let bytes = crate::read_input(&path).map_err(|source| match source.kind() {
            std::io::ErrorKind::NotFound => SequenceError::Format {
                path: path.clone(),
                message: "missing: not a tlo2m sequence, or an incomplete recording".into(),
            },
            _ => SequenceError::Io { path: path.clone(), source },
        })?;
        let info: SequenceInfo = serde_json::from_slice(&bytes).map_err(|e| SequenceError::Format {
            path: path.clone(),
            message: format!("malformed: {}", crate::one_line(e)),
        })?;
        if info.format != FORMAT_NAME {
            return Err(SequenceError::Format {
                path,
                message: format!("format is {}, expected {FORMAT_NAME:?}", crate::excerpt(&info.format)),
            });
        }
        if info.version > FORMAT_VERSION {
            return Err(SequenceError::Format {
                path,
                message: format!(
                    "format version {} is newer than this reader's {FORMAT_VERSION}",
                    info.version
                ),
            });
        }
        let apath = dir.join("actions.txt");
        let text = crate::read_input_to_string(&apath).map_err(io_err(&apath))?;
        let steps = parse_actions(&apath, &text)?;
        if steps.len() != info.frames {
            return Err(SequenceError::Format {
                path: apath,
                message: format!("{} lines, but sequence.json says {} frames", steps.len(), info.frames),
            });
        }
        Ok(Self { dir: dir.to_path_buf(), info, steps })
    }

    /// The sequence folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The header.
    pub fn info(&self) -> &SequenceInfo {
        &self.info
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.steps.len()
    }

    /// True for a sequence without frames.
    pub fn is_empty(&self) -> bool {
        self.steps.is_empty()
    }

    /// Per-frame commanded actions and bumper flags.
    pub fn steps(&self) -> &[StepRecord] {
        &self.steps
    }

    /// The agent's odometry: its dead-reckoned pose at every frame, in the frame of the first
    /// (the identity), composed from the nominal motion of the commanded actions; a step whose
    /// bumper fired (recorded with the frame it led to) does not move. This is what the agent
    /// believes (the rule of `tlo2m_nav`'s dead reckoning), never the true pose.
    pub fn dead_reckoned_poses(&self) -> Vec<Se2> {
        let mut pose = Se2::IDENTITY;
        let mut out = Vec::with_capacity(self.steps.len());
        for (k, step) in self.steps.iter().enumerate() {
            out.push(pose);
            let (fwd, dyaw) = step.action.nominal();
            let blocked = self.steps.get(k + 1).is_some_and(|s| s.bumped);
            pose = pose.advanced(if blocked { 0.0 } else { fwd }, dyaw);
        }
        out
    }

    /// Reads frame `k`.
    pub fn frame(&self, k: usize) -> Result<Observation> {
        if k >= self.len() {
            return Err(SequenceError::Format {
                path: self.dir.clone(),
                message: format!("frame {k} requested, the sequence has {}", self.len()),
            });
        }
        let name = frame_name(k);
        let (w, h) = (self.info.camera.equirect.width, self.info.camera.equirect.height);
        let check = |path: PathBuf, fw: usize, fh: usize| {
            if (fw, fh) == (w, h) {
                Ok(())
            } else {
                Err(SequenceError::Image {
                    path,
                    message: format!("is {fw} × {fh}, the camera is {w} × {h}"),
                })
            }
        };
        let p = self.dir.join("rgb").join(&name);
        let (fw, fh, rgb) = read_png_rgb8(&p)?;
        check(p, fw, fh)?;
        let p = self.dir.join("depth").join(&name);
        let (fw, fh, mm) = read_png_u16(&p)?;
        check(p, fw, fh)?;
        let scale = self.info.camera.depth_units_per_m / 1000.0;
        let depth_m = mm.iter().map(|&v| depth_m_from_mm(v) / scale).collect();
        let p = self.dir.join("semantic").join(&name);
        let (fw, fh, semantic) = read_png_gray8(&p)?;
        check(p.clone(), fw, fh)?;
        if let Some(bad) = semantic.iter().find(|&&c| c as usize > tlo2m_core::NUM_CLASSES) {
            return Err(SequenceError::Image {
                path: p,
                message: format!("class id {bad} is not in 0..=14"),
            });
        }
        Ok(Observation { width: w, height: h, rgb, depth_m, semantic })
    }
}

fn parse_actions(path: &Path, text: &str) -> Result<Vec<StepRecord>> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = |why: &str| SequenceError::Format {
            path: path.to_path_buf(),
            message: format!("line {}: {why}: {}", n + 1, crate::excerpt(line)),
        };
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() != 3 {
            return Err(bad("expected `index action bumped`"));
        }
        let index: usize = f[0].parse().map_err(|_| bad("bad frame index"))?;
        if index != out.len() {
            return Err(bad("frame indices must count up from 0"));
        }
        let action = Action::from_name(f[1]).ok_or_else(|| bad("unknown action"))?;
        let bumped = match f[2] {
            "0" => false,
            "1" => true,
            _ => return Err(bad("bumped must be 0 or 1")),
        };
        out.push(StepRecord { index, action, bumped });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("tlo2m-seq-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    fn camera() -> CameraInfo {
        CameraInfo {
            equirect: Equirect::new(8, 4, 0.7),
            height_m: 0.88,
            depth_units_per_m: 1000.0,
            min_depth_m: 0.1,
            max_depth_m: 10.0,
        }
    }

    fn obs(k: u8) -> Observation {
        let mut o = Observation::blank(8, 4);
        for (i, d) in o.depth_m.iter_mut().enumerate() {
            *d = 0.5 + i as f32 * 0.25 + k as f32 * 0.001;
        }
        o.rgb.iter_mut().enumerate().for_each(|(i, c)| *c = (i as u8).wrapping_mul(k + 1));
        o.semantic.iter_mut().enumerate().for_each(|(i, c)| *c = (i % 15) as u8);
        o
    }

    #[test]
    fn round_trip() {
        let dir = tmp("rt");
        let mut w = SequenceWriter::create(&dir, camera()).unwrap();
        for k in 0..3 {
            w.push(&obs(k), if k == 2 { Action::Stop } else { Action::TurnLeft }, k == 1).unwrap();
        }
        w.finish(1.0, serde_json::json!({"scene": "test"})).unwrap();
        let r = SequenceReader::open(&dir).unwrap();
        assert_eq!(r.len(), 3);
        assert_eq!(r.steps()[1], StepRecord { index: 1, action: Action::TurnLeft, bumped: true });
        for k in 0..3 {
            let a = obs(k as u8);
            let b = r.frame(k).unwrap();
            assert_eq!(a.rgb, b.rgb);
            assert_eq!(a.semantic, b.semantic);
            for (x, y) in a.depth_m.iter().zip(&b.depth_m) {
                assert!((x - y).abs() <= 0.0005 + 1e-6, "mm quantisation: {x} {y}");
            }
        }
        assert!(r.frame(3).is_err());
        // Turn left, turn left (blocked: a turn has no translation to drop), stop.
        let poses = r.dead_reckoned_poses();
        assert_eq!(poses.len(), 3);
        assert_eq!(poses[0], Se2::IDENTITY);
        assert!((poses[2].yaw - 2.0 * tlo2m_core::TURN_STEP_RAD).abs() < 1e-12);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn bad_folders_are_refused_with_the_file_named() {
        let dir = tmp("bad");
        let missing = SequenceReader::open(&dir).unwrap_err().to_string();
        assert!(missing.contains("no such sequence folder"), "{missing}");
        let mut w = SequenceWriter::create(&dir, camera()).unwrap();
        w.push(&obs(0), Action::Stop, false).unwrap();
        // Not finished: no sequence.json.
        let e = SequenceReader::open(&dir).unwrap_err().to_string();
        assert!(e.contains("sequence.json") && e.contains("incomplete"), "{e}");
        w.finish(1.0, serde_json::Value::Null).unwrap();
        // An 8-bit depth image: wrong depth scale, refused.
        write_png_gray8(&dir.join("depth").join("000000.png"), 8, 4, &[0; 32]).unwrap();
        let e = SequenceReader::open(&dir).unwrap().frame(0).unwrap_err().to_string();
        assert!(e.contains("000000.png") && e.contains("16-bit"), "{e}");
        // A truncated PNG.
        std::fs::write(dir.join("rgb").join("000000.png"), b"\x89PNG\r\n").unwrap();
        let e = SequenceReader::open(&dir).unwrap().frame(0).unwrap_err().to_string();
        assert!(e.contains("rgb") && e.contains("PNG"), "{e}");
        // Corrupt header.
        std::fs::write(dir.join("sequence.json"), b"{ not json").unwrap();
        let e = SequenceReader::open(&dir).unwrap_err().to_string();
        assert!(e.contains("malformed"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn rewriting_a_folder_drops_the_old_frames() {
        let dir = tmp("rewrite");
        let mut w = SequenceWriter::create(&dir, camera()).unwrap();
        for k in 0..3 {
            w.push(&obs(k), Action::TurnLeft, false).unwrap();
        }
        w.finish(1.0, serde_json::Value::Null).unwrap();
        std::fs::write(dir.join("rgb").join("notes.txt"), "mine").unwrap();
        let mut w = SequenceWriter::create(&dir, camera()).unwrap();
        w.push(&obs(0), Action::Stop, false).unwrap();
        w.finish(1.0, serde_json::Value::Null).unwrap();
        assert_eq!(SequenceReader::open(&dir).unwrap().len(), 1);
        assert!(!dir.join("rgb").join("000002.png").exists());
        assert!(dir.join("rgb").join("notes.txt").exists(), "other files are left alone");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn dead_reckoning_drops_blocked_steps() {
        let dir = tmp("dr");
        let mut w = SequenceWriter::create(&dir, camera()).unwrap();
        // Forward; forward, blocked (the bumper is recorded with frame 2); left; forward; stop.
        let plan = [
            (Action::MoveForward, false),
            (Action::MoveForward, false),
            (Action::TurnLeft, true),
            (Action::MoveForward, false),
            (Action::Stop, false),
        ];
        for (k, (a, b)) in plan.iter().enumerate() {
            w.push(&obs(k as u8), *a, *b).unwrap();
        }
        w.finish(1.0, serde_json::Value::Null).unwrap();
        let p = SequenceReader::open(&dir).unwrap().dead_reckoned_poses();
        let want = [(0.0, 0.0, 0.0), (0.0, -0.25, 0.0), (0.0, -0.25, 0.0), (0.0, -0.25, 30.0)];
        for (got, (x, z, yaw)) in p.iter().zip(want) {
            assert!((got.x - x).abs() < 1e-12 && (got.z - z).abs() < 1e-12, "{got:?}");
            assert!((got.yaw - f64::to_radians(yaw)).abs() < 1e-12, "{got:?}");
        }
        assert!((p[4].x + 0.125).abs() < 1e-12 && (p[4].z + 0.25 + 0.25 * 0.75f64.sqrt()).abs() < 1e-12);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn bad_action_lines_are_refused() {
        let p = Path::new("actions.txt");
        assert!(parse_actions(p, "0 fly 0\n").unwrap_err().to_string().contains("unknown action"));
        assert!(parse_actions(p, "1 stop 0\n").unwrap_err().to_string().contains("count up"));
        assert!(parse_actions(p, "0 stop 2\n").is_err());
        assert_eq!(parse_actions(p, "# c\n0 stop 1\n").unwrap().len(), 1);
    }
}
