//! TUM's text formats: the image lists `rgb.txt` and `depth.txt` (`timestamp filename` lines) and
//! trajectories (`timestamp tx ty tz qx qy qz qw` lines), parsed with every error naming the file
//! and line, and trajectories written back as text.

use crate::error::{Result, SequenceError};
use std::path::{Path, PathBuf};
use tlo2m_core::{DQuat, DVec3, Se3};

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

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> SequenceError + '_ {
    move |source| SequenceError::Io { path: path.to_path_buf(), source }
}

pub(super) fn line_err(path: &Path, line: usize, message: impl Into<String>) -> SequenceError {
    SequenceError::Line { path: path.to_path_buf(), line, message: message.into() }
}

/// Parses a timestamp field: a finite number of seconds.
fn parse_timestamp(path: &Path, line: usize, field: &str) -> Result<f64> {
    match field.parse::<f64>() {
        Ok(t) if t.is_finite() => Ok(t),
        _ => Err(line_err(path, line, format!("bad timestamp {}", crate::excerpt(field)))),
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
    crate::read_input_to_string(path).map_err(io_err(path))
}

/// Parses the text of `rgb.txt` or `depth.txt` (`path` only names it in errors): `timestamp
/// filename` lines, strictly increasing timestamps.
pub fn parse_tum_list(path: &Path, text: &str) -> Result<Vec<TumEntry>> {
    let mut out: Vec<TumEntry> = Vec::new();
    for (line, l) in content_lines(text) {
        let fields: Vec<&str> = l.split_whitespace().collect();
        let [t, file] = fields[..] else {
            return Err(line_err(
                path,
                line,
                format!("expected `timestamp filename`, found {}", crate::excerpt(l)),
            ));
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
                _ => return Err(line_err(path, line, format!("bad number {}", crate::excerpt(f)))),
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
