//! Unit tests of the TUM text formats, association, pose conventions and presets.

use super::*;
use std::path::{Path, PathBuf};
use tlo2m_core::{DQuat, DVec3, Se3};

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
