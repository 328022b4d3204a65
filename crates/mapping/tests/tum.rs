//! A native sequence exported in TUM layout and read back: the same frames, odometry and maps,
//! up to the depth PNGs' quantisation.

use crate::common::{House, differing_states};
use std::path::{Path, PathBuf};
use tlo2m_core::{Action, Pinhole, Se2, wrap_angle};
use tlo2m_mapping::{O2m, O2mConfig, PinholeView};
use tlo2m_sequence::{
    AnySequence, ExportViews, FrameImage, SequenceKind, SequenceReader, SequenceWriter, TumExportOptions,
    TumOptions, TumSequence, export_tum, pinhole_from_panorama,
};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tlo2m-mapping-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A short noise-free walk in the house, recorded as a native sequence: the true poses follow the
/// nominal actions, so dead reckoning is the truth here.
fn record(dir: &Path) -> Vec<Se2> {
    let h = House::load();
    let start = h.poses(81, 1)[0];
    let actions =
        [Action::MoveForward, Action::TurnLeft, Action::MoveForward, Action::TurnRight, Action::Stop];
    let mut pose = start;
    let mut poses = Vec::new();
    let mut writer = None;
    for (k, &a) in actions.iter().enumerate() {
        let (obs, _, info) = h.observe(&pose, k as u64);
        let w = writer.get_or_insert_with(|| SequenceWriter::create(dir, info).unwrap());
        w.push(&obs, a, false).unwrap();
        poses.push(start.inverse().compose(&pose));
        let (fwd, dyaw) = a.nominal();
        pose = pose.advanced(fwd, dyaw);
    }
    writer.unwrap().finish(1.0, serde_json::json!({"test": "tum round trip"})).unwrap();
    poses
}

#[test]
fn an_exported_sequence_reads_back_as_its_cut_views() {
    let native = tmp("native");
    let out = tmp("tum");
    let truth = record(&native);
    let reader = SequenceReader::open(&native).unwrap();
    let dr = reader.dead_reckoned_poses();
    for (a, b) in dr.iter().zip(&truth) {
        assert!(a.distance_to(b) < 1e-9 && wrap_angle(a.yaw - b.yaw).abs() < 1e-9, "{a:?} {b:?}");
    }
    let camera = Pinhole::from_hfov(128, 96, 60f32.to_radians());
    let options = TumExportOptions { camera, views: ExportViews::Ring, ..Default::default() };
    let summary = export_tum(&reader, &out, &options).unwrap();
    assert_eq!(summary.frames, 12 * reader.len());
    for f in ["rgb.txt", "depth.txt", "associations.txt", "camera.json", "odometry.txt"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    assert!(!out.join("groundtruth.txt").exists(), "the export writes no ground truth");

    let opts = TumOptions { poses: Some(out.join("odometry.txt")), ..Default::default() };
    let tum = TumSequence::open(&out, &opts).unwrap();
    assert_eq!(tum.len(), summary.frames);
    assert_eq!(tum.unmatched(), (0, 0));
    assert_eq!(*tum.camera(), summary.camera);
    assert!(tum.masks_dir().is_some());
    let cfg = O2mConfig::default();
    let (mut read_local, mut cut_local) = (O2m::new(cfg).unwrap(), O2m::new(cfg).unwrap());
    let mut worst = 0f64;
    for k in 0..reader.len() {
        let pano = reader.frame(k).unwrap();
        for (j, yaw) in ExportViews::Ring.yaws().into_iter().enumerate() {
            let f = 12 * k + j;
            let back = tum.frame(f).unwrap();
            let cut = pinhole_from_panorama(&pano, &reader.info().camera.equirect, &camera, yaw as f32);
            assert_eq!(back.rgb, cut.rgb, "frame {f}");
            assert_eq!(back.semantic, cut.semantic, "frame {f}");
            for (a, b) in back.depth_m.iter().zip(&cut.depth_m) {
                assert!((a - b).abs() <= 0.5 / 5000.0 + 1e-5 * b, "frame {f}: {a} {b}");
            }
            // The odometry is the dead reckoning turned by the view's yaw.
            let want = dr[k].compose(&Se2::new(0.0, 0.0, yaw));
            let got = tum.frames()[f].odometry().unwrap();
            assert!(got.distance_to(&want) < 1e-6 && wrap_angle(got.yaw - want.yaw).abs() < 1e-6, "{got:?}");
            // One frame's maps: equal up to the depth quantisation.
            let view_back = PinholeView::from_observation(&back, tum.camera()).unwrap();
            let view_cut = PinholeView::from_observation(&cut, tum.camera()).unwrap();
            let (a, b) =
                (O2m::from_pinhole(cfg, &view_back).unwrap(), O2m::from_pinhole(cfg, &view_cut).unwrap());
            let d = differing_states(&a, &b);
            worst = worst.max(d as f64 / a.known_cells().max(1) as f64);
            assert!(d <= 3 + a.known_cells() / 200, "frame {f}: {d} of {} cells differ", a.known_cells());
            // Every view fused into the first frame's local map at its odometry.
            let first_from_view = tum.frames()[0].odometry().unwrap().inverse().compose(&got);
            read_local.integrate_pinhole(&view_back, first_from_view).unwrap();
            cut_local.integrate_pinhole(&view_cut, dr[0].inverse().compose(&want)).unwrap();
        }
    }
    let d = differing_states(&read_local, &cut_local);
    eprintln!(
        "worst single frame: {:.3} % of known cells differ; local map of {} frames: {d} of {} known differ",
        100.0 * worst,
        tum.len(),
        read_local.known_cells()
    );
    assert!(d as f64 <= 0.005 * read_local.known_cells() as f64, "{d}");

    // Both folders open as "a sequence of either kind".
    let any = AnySequence::open(&native).unwrap();
    assert_eq!(any.kind(), SequenceKind::Native);
    assert_eq!(any.odometry()[2], Some(dr[2]));
    assert!(matches!(any.frame(1).unwrap().image, FrameImage::Panorama { .. }));
    let any = AnySequence::open_with(&out, &opts).unwrap();
    assert_eq!((any.kind(), any.len()), (SequenceKind::Tum, summary.frames));
    let f = any.frame(13).unwrap();
    assert!((f.timestamp_s - (1.0 + 1.0 / 12.0)).abs() < 1e-6);
    assert!(matches!(f.image, FrameImage::Pinhole { ref obs, .. } if obs.semantic.is_some()));
    std::fs::remove_dir_all(&native).unwrap();
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn the_front_view_export_has_one_frame_per_panorama() {
    let native = tmp("native-front");
    let out = tmp("tum-front");
    record(&native);
    let reader = SequenceReader::open(&native).unwrap();
    let camera = Pinhole::from_hfov(64, 48, 60f32.to_radians());
    let options = TumExportOptions { camera, ..Default::default() };
    assert_eq!(export_tum(&reader, &out, &options).unwrap().frames, reader.len());
    // Exporting again over the folder replaces it.
    assert_eq!(export_tum(&reader, &out, &options).unwrap().frames, reader.len());
    let tum = TumSequence::open(&out, &TumOptions::default()).unwrap();
    assert_eq!(tum.len(), reader.len());
    assert!(tum.frames().iter().all(|f| f.odometry().is_none()), "odometry only when asked for");
    let assoc = std::fs::read_to_string(out.join("associations.txt")).unwrap();
    assert_eq!(assoc.lines().filter(|l| !l.starts_with('#')).count(), reader.len());
    std::fs::remove_dir_all(&native).unwrap();
    std::fs::remove_dir_all(&out).unwrap();
}
