//! Recordings and frames: TUM RGB-D lists and trajectories, whole TUM folders (lists, camera
//! file, odometry, frames), tlo2m's own sequence folders (`sequence.json`, `actions.txt`, the
//! PNG frames), and the PNG readers themselves. A folder that opens is read frame by frame and
//! mapped as `tlo2m map build` maps it (depth check off, as with `--no-depth-check`, so that
//! the frames reach the mapping).

use crate::bundle::Scratch;
use crate::checked;
use std::path::Path;
use tlo2m_nav::{DepthCheck, MemoryConfig, Method, TumMapping, map_sequence, map_tum};
use tlo2m_sequence::{
    SequenceReader, TumOptions, TumSequence, parse_tum_list, parse_tum_trajectory, read_png_gray8,
    read_png_rgb8, read_png_u16,
};

/// Frames a target reads at most (a bundle holds one of each image; a list may name it often).
const MAX_FRAMES: usize = 8;

/// `tum_text`: the same text as a list and as a trajectory.
pub(crate) fn tum_text(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let path = Path::new("fuzz.txt");
    if let Some(entries) = checked(parse_tum_list(path, &text)) {
        assert!(entries.iter().all(|e| e.timestamp_s.is_finite()), "a list time that cannot be");
    }
    if let Some(poses) = checked(parse_tum_trajectory(path, &text)) {
        assert!(poses.iter().all(|p| p.timestamp_s.is_finite()), "a pose time that cannot be");
    }
}

/// `tum_folder`.
pub(crate) fn tum_folder(data: &[u8]) {
    let s = Scratch::new("tum_folder");
    s.write_bundle(data, &["rgb.txt", "depth.txt", "camera.json", "poses.txt", "rgb/0.png", "depth/0.png"]);
    let options = TumOptions { poses: Some(s.dir().join("poses.txt")), ..TumOptions::default() };
    let Some(seq) = checked(TumSequence::open(s.dir(), &options)) else { return };
    for k in 0..seq.len().min(MAX_FRAMES) {
        checked(seq.frame(k));
    }
    if seq.len() <= MAX_FRAMES {
        let mapping = TumMapping {
            stride: 1,
            method: Method::Tlo2m,
            config: MemoryConfig::default(),
            depth_check: DepthCheck::Skip,
        };
        checked(map_tum(&seq, mapping, None));
    }
}

/// `recording`: a tlo2m sequence folder of one frame (or of many naming the same files).
pub(crate) fn recording(data: &[u8]) {
    let s = Scratch::new("recording");
    let names = ["sequence.json", "actions.txt", "rgb/000000.png", "depth/000000.png", "semantic/000000.png"];
    s.write_bundle(data, &names);
    let Some(reader) = checked(SequenceReader::open(s.dir())) else { return };
    for k in 0..reader.len().min(MAX_FRAMES) {
        checked(reader.frame(k));
    }
    if reader.len() <= MAX_FRAMES {
        let config = MemoryConfig::default();
        checked(map_sequence(&reader, Method::DistanceOnly, config, None, DepthCheck::Skip));
    }
}

/// `png`.
pub(crate) fn png(data: &[u8]) {
    let s = Scratch::new("png");
    let path = s.write("frame.png", data);
    let check = |w: usize, h: usize, len: usize, per_pixel: usize| {
        assert_eq!(w.checked_mul(h).and_then(|n| n.checked_mul(per_pixel)), Some(len), "{w} × {h}");
    };
    if let Some((w, h, v)) = checked(read_png_rgb8(&path)) {
        check(w, h, v.len(), 3);
    }
    if let Some((w, h, v)) = checked(read_png_gray8(&path)) {
        check(w, h, v.len(), 1);
    }
    if let Some((w, h, v)) = checked(read_png_u16(&path)) {
        check(w, h, v.len(), 1);
    }
}
