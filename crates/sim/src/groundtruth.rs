//! Ground-truth trajectories in the TUM RGB-D format (`timestamp tx ty tz qx qy qz qw`, the camera's
//! pose in the world), kept apart from what the agent reads. Only the simulator and the evaluation
//! use these.

use crate::error::{Result, SimError};
use std::path::Path;
use tlo2m_core::{DQuat, DVec3, Se2, Se3};

/// One ground-truth pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StampedPose {
    /// Seconds.
    pub timestamp_s: f64,
    /// World from camera.
    pub world_from_camera: Se3,
}

/// The TUM text of camera poses at `camera_height_m` above the floor poses, one per frame.
pub fn tum_from_poses(poses: &[Se2], frame_interval_s: f64, camera_height_m: f64) -> String {
    let mut s = String::from(
        "# ground truth: timestamp tx ty tz qx qy qz qw (world from camera; world Y up, camera looks along -Z)\n",
    );
    for (k, p) in poses.iter().enumerate() {
        let t = p.to_se3(camera_height_m);
        let (q, x) = (t.rotation, t.translation);
        s.push_str(&format!(
            "{:.6} {:.6} {:.6} {:.6} {:.9} {:.9} {:.9} {:.9}\n",
            k as f64 * frame_interval_s,
            x.x,
            x.y,
            x.z,
            q.x,
            q.y,
            q.z,
            q.w
        ));
    }
    s
}

/// Writes `groundtruth.txt` atomically.
pub fn write_groundtruth(
    path: &Path,
    poses: &[Se2],
    frame_interval_s: f64,
    camera_height_m: f64,
) -> Result<()> {
    tlo2m_sequence::write_atomically(
        path,
        tum_from_poses(poses, frame_interval_s, camera_height_m).as_bytes(),
    )
    .map_err(|e| match e {
        tlo2m_sequence::SequenceError::Io { path, source } => SimError::Io { path, source },
        e => SimError::Parse { path: path.to_path_buf(), message: e.to_string() },
    })
}

/// Reads a TUM trajectory file (comments and blank lines skipped).
pub fn read_groundtruth(path: &Path) -> Result<Vec<StampedPose>> {
    let text = tlo2m_sequence::read_input_to_string(path)
        .map_err(|source| SimError::Io { path: path.to_path_buf(), source })?;
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let v: Vec<f64> =
            line.split_whitespace().map(str::parse).collect::<std::result::Result<_, _>>().map_err(|_| {
                SimError::Parse {
                    path: path.to_path_buf(),
                    message: format!(
                        "line {}: expected 8 numbers, found {}",
                        n + 1,
                        tlo2m_sequence::excerpt(line)
                    ),
                }
            })?;
        if v.len() != 8 || v.iter().any(|x| !x.is_finite()) {
            return Err(SimError::Parse {
                path: path.to_path_buf(),
                message: format!("line {}: expected 8 finite numbers", n + 1),
            });
        }
        let q = DQuat::from_xyzw(v[4], v[5], v[6], v[7]);
        if (q.length() - 1.0).abs() > 1e-3 {
            return Err(SimError::Parse {
                path: path.to_path_buf(),
                message: format!("line {}: quaternion is not unit", n + 1),
            });
        }
        out.push(StampedPose {
            timestamp_s: v[0],
            world_from_camera: Se3::new(q, DVec3::new(v[1], v[2], v[3])),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tum_round_trip() {
        let poses = [Se2::new(1.0, 2.0, 0.3), Se2::new(-1.5, 0.25, -2.9)];
        let path = std::env::temp_dir().join(format!("tlo2m-gt-{}.txt", std::process::id()));
        write_groundtruth(&path, &poses, 1.0, 0.88).unwrap();
        let back = read_groundtruth(&path).unwrap();
        assert_eq!(back.len(), 2);
        for (a, b) in poses.iter().zip(&back) {
            let p = b.world_from_camera.to_se2();
            assert!((a.x - p.x).abs() < 1e-5 && (a.z - p.z).abs() < 1e-5);
            assert!(tlo2m_core::wrap_angle(a.yaw - p.yaw).abs() < 1e-6);
            assert!((b.world_from_camera.translation.y - 0.88).abs() < 1e-9);
        }
        std::fs::write(&path, "0 1 2\n").unwrap();
        assert!(read_groundtruth(&path).unwrap_err().to_string().contains("line 1"));
        std::fs::remove_file(&path).unwrap();
    }
}
