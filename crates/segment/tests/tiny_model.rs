//! End to end: a tiny model of the YOLOv8-seg layout, written by `scripts/make-tiny-yolov8seg.py`
//! (the `onnx` Python package) into a temporary folder, runs through tract, the decoding, the
//! class mask and a pinhole O2M. Without python3 or its `onnx` package the tests say so
//! (`SKIPPED …` on standard error) and pass, or fail where `TLO2M_REQUIRE_ALL` is set (CI sets it,
//! having installed the package).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // tests fail loudly

use std::path::{Path, PathBuf};
use std::process::Command;
use tlo2m_core::skip::skip_test;
use tlo2m_core::{ObjectClass, Pinhole};
use tlo2m_mapping::{O2m, O2mConfig, PinholeMount, PinholeView};
use tlo2m_segment::{SegmentConfig, SegmentError, Segmenter};

/// The set-up script, from the workspace root.
const SCRIPT: &str = "scripts/make-tiny-yolov8seg.py";

/// Writes the tiny model of `variant` into a fresh temporary folder; `None` (after saying why)
/// when python3 or its `onnx` package is missing.
fn tiny_model(test: &str, variant: &str) -> Option<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = std::env::temp_dir().join(format!("tlo2m-segment-{variant}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("tiny-yolov8seg.onnx");
    let run = Command::new("python3").arg(root.join(SCRIPT)).arg(&out).args(["--variant", variant]).output();
    let why = match run {
        Err(e) => format!("python3 could not be run ({e})"),
        Ok(o) if o.status.success() => return Some(out),
        Ok(o) => format!("{SCRIPT} failed: {}", String::from_utf8_lossy(&o.stderr).trim()),
    };
    skip_test(test, &why, "`python3 -m pip install onnx`");
    None
}

/// A TUM-shaped 64 × 48 frame: black, with a pure red square at x 16..32, y 8..24.
const W: usize = 64;
const H: usize = 48;
fn frame(red: bool) -> Vec<u8> {
    let mut rgb = vec![0u8; 3 * W * H];
    if red {
        for y in 8..24 {
            for x in 16..32 {
                rgb[3 * (y * W + x)] = 255;
            }
        }
    }
    rgb
}

#[test]
fn the_tiny_model_runs_through_decoding_to_masks_to_o2m_channels() {
    let Some(model) = tiny_model("the_tiny_model_runs_through_decoding_to_masks_to_o2m_channels", "good")
    else {
        return;
    };
    let seg = Segmenter::open(&model, SegmentConfig::default()).unwrap();
    assert_eq!(seg.input_size(), (64, 64));

    // The letterbox puts the 64 × 48 frame at rows 8..56 of the input: the red square fills
    // prototype cells 4..8 × 4..8, anchor 0 (a chair) scores 0.993 and suppresses anchor 1; the
    // person (anchor 2) is not one of ours.
    let out = seg.segment(W, H, &frame(true)).unwrap();
    assert_eq!((out.width, out.height), (W, H));
    assert_eq!(out.instances.len(), 1, "{:?}", out.instances);
    let chair = &out.instances[0];
    assert_eq!((chair.class_id, chair.model_class, chair.anchor), (ObjectClass::Chair.id(), 56, 0));
    assert!((chair.score - 0.9933).abs() < 1e-3, "{}", chair.score);
    // The red square, less its four corner pixels (bilinear sampling rounds the corners of a step).
    let corner = |x: usize, y: usize| (x == 16 || x == 31) && (y == 8 || y == 23);
    for y in 0..H {
        for x in 0..W {
            let inside = (16..32).contains(&x) && (8..24).contains(&y) && !corner(x, y);
            assert_eq!(out.class_ids[y * W + x], if inside { 1 } else { 0 }, "pixel {x}, {y}");
        }
    }
    assert_eq!(chair.pixels, 252);

    // Without red the chair of anchor 0 scores 0.007; anchor 1's (0.5, a mask of its whole box,
    // input 13..37 × 12..36, image rows 4..28) is the one left.
    let plain = seg.segment(W, H, &frame(false)).unwrap();
    let got: Vec<(u8, usize)> = plain.instances.iter().map(|i| (i.class_id, i.anchor)).collect();
    assert_eq!(got, vec![(1, 1)]);
    assert_eq!(plain.instances[0].pixels, 24 * 24);
    assert_eq!(plain.class_ids[4 * W + 13], 1);
    assert_eq!(plain.class_ids[3 * W + 13] + plain.class_ids[4 * W + 12], 0);

    // The mask into an O2M: a wall 2 m ahead of a level camera 0.5 m up; the red square is left
    // of the optical axis (x −1.0..0 m), so the chair channel rises there and nowhere else.
    let cam = Pinhole { width: W, height: H, fx: 32.0, fy: 32.0, cx: 32.0, cy: 24.0 };
    let depth = vec![2.0f32; W * H];
    let view = PinholeView::new(&depth, &out.class_ids, cam, PinholeMount::level(0.5)).unwrap();
    let o2m = O2m::from_pinhole(O2mConfig::default(), &view).unwrap();
    let grid = *o2m.grid();
    let mut chair_cells = Vec::new();
    for row in 0..grid.height {
        for col in 0..grid.width {
            if o2m.class_probability(ObjectClass::Chair, col, row) > 0.5 {
                chair_cells.push(grid.center(col, row));
            }
        }
    }
    assert!(chair_cells.len() >= 10, "{} chair cells", chair_cells.len());
    for &(x, z) in &chair_cells {
        assert!((-1.1..0.1).contains(&x) && (z + 2.0).abs() < 0.15, "a chair cell at x {x:.2}, z {z:.2}");
    }
    assert!(chair_cells.iter().any(|&(x, _)| x < -0.8) && chair_cells.iter().any(|&(x, _)| x > -0.2));
    // The other classes stay down, and without the mask no class rises at all.
    let no_mask = O2m::from_pinhole(
        O2mConfig::default(),
        &PinholeView::new(&depth, &[], cam, PinholeMount::level(0.5)).unwrap(),
    )
    .unwrap();
    for row in 0..grid.height {
        for col in 0..grid.width {
            for c in ObjectClass::ALL {
                assert!(no_mask.class_probability(c, col, row) <= 0.5);
                if c != ObjectClass::Chair {
                    assert!(o2m.class_probability(c, col, row) <= 0.5, "{c:?} at {col}, {row}");
                }
            }
        }
    }
    std::fs::remove_dir_all(model.parent().unwrap()).unwrap();
}

#[test]
fn models_without_the_layout_are_errors_naming_the_file() {
    let Some(one) = tiny_model("models_without_the_layout_are_errors_naming_the_file", "one-output") else {
        return;
    };
    let err = Segmenter::open(&one, SegmentConfig::default()).unwrap_err();
    assert!(matches!(err, SegmentError::Model { .. }), "{err:?}");
    let text = err.to_string();
    assert!(text.starts_with(&one.display().to_string()) && text.contains("found 1: output0"), "{text}");

    // 60 classes against the COCO map: caught at open, naming the output.
    let Some(nc60) = tiny_model("models_without_the_layout_are_errors_naming_the_file", "nc60") else {
        return;
    };
    let text = Segmenter::open(&nc60, SegmentConfig::default()).unwrap_err().to_string();
    assert!(text.starts_with(&format!("{}: output output0: ", nc60.display())), "{text}");
    assert!(text.contains("a model of 60 classes"), "{text}");

    // Not a model at all, and no file.
    let junk = nc60.with_file_name("junk.onnx");
    std::fs::write(&junk, b"not a protobuf").unwrap();
    let text = Segmenter::open(&junk, SegmentConfig::default()).unwrap_err().to_string();
    assert!(text.starts_with(&format!("{}: reading the model", junk.display())), "{text}");
    let missing = nc60.with_file_name("missing.onnx");
    let text = Segmenter::open(&missing, SegmentConfig::default()).unwrap_err().to_string();
    assert!(text.starts_with(&missing.display().to_string()), "{text}");

    // A good model and a bad image.
    let Some(good) = tiny_model("models_without_the_layout_are_errors_naming_the_file", "good") else {
        return;
    };
    let seg = Segmenter::open(&good, SegmentConfig::default()).unwrap();
    assert!(matches!(seg.segment(W, H, &[0; 5]), Err(SegmentError::Image { .. })));
    assert!(matches!(seg.segment(0, H, &[]), Err(SegmentError::Image { .. })));
    for m in [one, nc60, good] {
        let _ = std::fs::remove_dir_all(m.parent().unwrap());
    }
}
