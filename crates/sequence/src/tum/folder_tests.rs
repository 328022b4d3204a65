//! Tests of whole TUM folders, written by [`crate::TumWriter`] and then damaged: reading, association,
//! odometry, and errors that name the file and line.

use super::*;
use crate::io::{write_png_gray8, write_png_rgb8, write_png_u16};
use crate::pinhole::{PinholeCameraInfo, PinholeObservation};
use crate::{AnySequence, FrameImage, SequenceKind, TumWriter};
use std::path::{Path, PathBuf};
use tlo2m_core::{Pinhole, Se2};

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
    let e = open_err(&dir, &TumOptions { intrinsics: TumIntrinsics::Explicit(bad), ..Default::default() });
    assert!(e.contains("intrinsics"), "{e}");
    // Values that cannot be: a principal point 1e9 px away, a camera under the floor.
    let far = Pinhole { cx: 1e9, ..camera().pinhole };
    let e = open_err(&dir, &TumOptions { intrinsics: TumIntrinsics::Explicit(far), ..Default::default() });
    assert!(e.contains("principal point"), "{e}");
    let e = open_err(&dir, &TumOptions { camera_height_m: Some(-0.5), ..Default::default() });
    assert!(e.contains("camera height -0.5"), "{e}");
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
    let seq = AnySequence::open_with(&dir, &TumOptions { poses: Some(poses), ..Default::default() }).unwrap();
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
