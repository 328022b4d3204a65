//! Pinhole images into O2Ms: the fast path against its reference, twelve views cut from a
//! panorama against the panorama, frames fused at known poses.

use crate::common::{CAMERA_HEIGHT_M, House, agreement, camera_info, differing_states, round_room};
use glam::Vec3;
use std::f64::consts::PI;
use tlo2m_core::{Equirect, ObjectClass, Pinhole, Rng, Se2};
use tlo2m_mapping::{
    MappingError, O2m, O2mBuilder, O2mConfig, PanoramaView, PinholeMount, PinholeView, points_from_pinhole,
};
use tlo2m_sequence::{CameraInfo, Observation, pinhole_from_panorama};

/// A 30° × 90° pinhole: twelve of them at 30° steps see what a default panorama sees.
fn ring_camera() -> Pinhole {
    let fx = 16.0 / 15f32.to_radians().tan();
    Pinhole { width: 32, height: 120, fx, fy: fx, cx: 16.0, cy: 60.0 }
}

/// The twelve 30° views of a panorama fused into one map at their yaws.
fn ring_map(obs: &Observation, info: &CameraInfo) -> O2m {
    let cam = ring_camera();
    let mut map = O2m::new(O2mConfig::default()).unwrap();
    for j in 0..12 {
        let yaw = j as f64 * PI / 6.0;
        let cut = pinhole_from_panorama(obs, &info.equirect, &cam, yaw as f32);
        let semantic = cut.semantic.as_deref().unwrap();
        let view = PinholeView::new(&cut.depth_m, semantic, cam, PinholeMount::level(info.height_m)).unwrap();
        map.integrate_pinhole(&view, Se2::new(0.0, 0.0, yaw)).unwrap();
    }
    map
}

fn pano_map(obs: &Observation, info: &CameraInfo) -> O2m {
    O2m::from_panorama(O2mConfig::default(), &PanoramaView::from_observation(obs, info).unwrap()).unwrap()
}

#[test]
fn seeded_fast_pinhole_path_equals_the_reference() {
    let mut rng = Rng::new(71);
    let cfg = O2mConfig::default();
    // One builder throughout, so that its cached tables and cell geometry change under it.
    let mut builder = O2mBuilder::new();
    for case in 0..8 {
        let (w, h) = (24 + rng.below(24), 16 + rng.below(16));
        let fx = rng.uniform(15.0, 60.0) as f32;
        let cam = Pinhole {
            width: w,
            height: h,
            fx,
            fy: fx * rng.uniform(0.9, 1.1) as f32,
            cx: w as f32 / 2.0 + rng.uniform(-3.0, 3.0) as f32,
            cy: h as f32 / 2.0 + rng.uniform(-3.0, 3.0) as f32,
        };
        let height_m = [0.88, 1.3, 0.5, 0.05][case % 4];
        let mount = PinholeMount { height_m, pitch_rad: rng.uniform(-0.6, 0.4) as f32 };
        let n = w * h;
        // Smooth stretches (runs that merge) broken by jumps, holes, bad values and far returns.
        let mut d = rng.uniform(0.3, 4.0);
        let depth: Vec<f32> = (0..n)
            .map(|_| {
                if rng.below(8) == 0 {
                    d = rng.uniform(0.2, 7.0);
                }
                d = (d + rng.uniform(-0.05, 0.05)).max(0.05);
                match rng.below(40) {
                    0 => 0.0,
                    1 => f32::NAN,
                    2 => -1.0,
                    _ => d as f32,
                }
            })
            .collect();
        let semantic: Vec<u8> =
            (0..n).map(|_| if rng.below(3) == 0 { rng.below(16) as u8 } else { 0 }).collect();
        let view = PinholeView::new(&depth, &semantic, cam, mount).unwrap();
        let pose = if case % 3 == 0 {
            Se2::IDENTITY
        } else {
            Se2::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-PI, PI))
        };
        let mut fast = O2m::new(cfg).unwrap();
        builder.integrate_pinhole(&mut fast, &view, pose).unwrap();
        let mut reference = O2m::new(cfg).unwrap();
        reference.integrate_pinhole_reference(&view, pose).unwrap();
        assert!(fast.known_cells() > 20, "case {case}: {} known", fast.known_cells());
        assert_eq!(fast, reference, "case {case}");
        if pose == Se2::IDENTITY {
            assert_eq!(builder.from_pinhole(cfg, &view).unwrap(), reference, "case {case}");
        }
        // Integrating twice at the same pose (warm caches) is the reference's second update.
        builder.integrate_pinhole(&mut fast, &view, pose).unwrap();
        reference.integrate_pinhole_reference(&view, pose).unwrap();
        assert_eq!(fast, reference, "case {case}, second frame");
    }
}

#[test]
fn twelve_views_cut_from_a_panorama_give_the_panorama_map() {
    let cam = Equirect::default();
    let info = camera_info(cam);
    let room =
        round_room(
            &cam,
            2.0,
            2.5,
            |h| {
                if h.wall && h.azimuth_rad < 0.5 { ObjectClass::Couch.id() } else { 0 }
            },
        );
    let h = House::load();
    let mut cases = vec![("round room", room)];
    for (k, pose) in h.poses(73, 3).iter().enumerate() {
        cases.push(("house", h.observe(pose, k as u64).0));
    }
    for (name, obs) in &cases {
        let pano = pano_map(obs, &info);
        let ring = ring_map(obs, &info);
        let (iou, occ, cls) = agreement(&pano, &ring, |_, _| true);
        let (_, _, cls_back) = agreement(&ring, &pano, |_, _| true);
        let diff = differing_states(&pano, &ring);
        eprintln!(
            "{name}: known IoU {iou:.4}, occupancy {occ:.4}, classes {cls:.4} / {cls_back:.4}, {diff} cells differ \
             (of {} known)",
            pano.known_cells()
        );
        // The views resample the panorama (nearest pixel) and cut the azimuth into their own
        // sectors, about 1° against the panorama's 1.4° columns: where a sector straddles two
        // columns at a depth edge it takes both columns' free space, so the ring knows a few
        // more cells at depth edges; walls, obstacles and classes agree.
        assert!(
            iou > 0.95 && occ > 0.98 && cls > 0.95 && cls_back > 0.95,
            "{name}: {iou} {occ} {cls} {cls_back}"
        );
        assert!(diff as f64 <= 0.06 * pano.known_cells() as f64, "{name}: {diff} cells differ");
    }
}

/// A level pinhole at `map_from_body` facing a wall at map z = `wall_z` (its plane facing +Z) over
/// a floor at y = 0: the analytic z-depth image.
fn wall_view(cam: &Pinhole, mount: PinholeMount, map_from_body: Se2, wall_z: f64) -> Vec<f32> {
    let mut depth = vec![0f32; cam.width * cam.height];
    for j in 0..cam.height {
        for i in 0..cam.width {
            let p =
                mount.body_from_camera(cam.point_from_depth(i, j, 1.0)) - Vec3::new(0.0, mount.height_m, 0.0);
            let r = map_from_body.rotate([p.x as f64, p.z as f64]);
            let origin_z = map_from_body.z;
            let t_wall = if r[1] < 0.0 { (wall_z - origin_z) / r[1] } else { f64::INFINITY };
            let t_floor = if p.y < 0.0 { mount.height_m as f64 / -p.y as f64 } else { f64::INFINITY };
            let t = t_wall.min(t_floor);
            depth[j * cam.width + i] = if t.is_finite() { t as f32 } else { 0.0 };
        }
    }
    depth
}

#[test]
fn a_frame_fused_at_a_known_pose_lands_at_the_right_cells() {
    let cam = Pinhole::from_hfov(160, 120, 60f32.to_radians());
    let mount = PinholeMount::level(CAMERA_HEIGHT_M);
    let wall_z = -2.01;
    let pose = Se2::new(0.6, 0.4, 0.5);
    let depth = wall_view(&cam, mount, pose, wall_z);
    let view = PinholeView::new(&depth, &[], cam, mount).unwrap();
    let mut map = O2m::new(O2mConfig::default()).unwrap();
    map.integrate_pinhole(&view, pose).unwrap();
    let g = *map.grid();
    let wall_row = g.cell_of(0.0, wall_z).unwrap().1;
    let mut occupied = 0;
    for r in 0..g.height {
        for c in 0..g.width {
            if map.is_occupied(c, r) {
                occupied += 1;
                assert_eq!(r, wall_row, "occupied cell {c},{r} off the wall");
            }
        }
    }
    // The wall is seen over the camera's 60° field of view: 2.41 m away along the axis at a 0.5 rad
    // angle, about 3.9 m of wall, 78 cells.
    assert!((60..=100).contains(&occupied), "{occupied} occupied cells");
    // Where the optical axis meets the wall, and halfway there (free), in the map frame.
    let f = pose.forward();
    let t = (wall_z - pose.z) / f[1];
    let (c, r) = g.cell_of(pose.x + f[0] * t, wall_z).unwrap();
    assert!(map.is_occupied(c, r));
    let (c, r) = g.cell_of(pose.x + f[0] * t / 2.0, pose.z + f[1] * t / 2.0).unwrap();
    assert!(map.is_free(c, r));
    // Behind the camera and beyond the wall: unknown.
    let (c, r) = g.cell_of(pose.x - f[0], pose.z - f[1]).unwrap();
    assert!(!map.is_known(c, r));
    let (c, r) = g.cell_of(pose.x + f[0] * t, wall_z - 0.3).unwrap();
    assert!(!map.is_known(c, r));
    // The frame's own map fused at the pose lands on the same wall (up to resampling), where
    // the frame's own grid reaches.
    let own = O2m::from_pinhole(O2mConfig::default(), &view).unwrap();
    let mut fused = O2m::new(O2mConfig::default()).unwrap();
    fused.integrate_map(&own, pose).unwrap();
    let inside = |c, r| {
        let (x, z) = g.center(c, r);
        let p = pose.inverse().transform_point([x, z]);
        let (u, v) = own.grid().cell_coords(p[0], p[1]);
        (1.0..g.width as f64 - 1.0).contains(&u) && (1.0..g.height as f64 - 1.0).contains(&v)
    };
    let (iou, occ, _) = agreement(&map, &fused, inside);
    assert!(iou > 0.95 && occ > 0.97, "{iou} {occ}");
}

#[test]
fn frames_of_a_walk_fuse_into_one_local_map() {
    // Three frames along a turn, each fused at its pose relative to the first: the map covers the
    // union of their fields of view, and the wall stays one row thick.
    let cam = Pinhole::from_hfov(120, 90, 60f32.to_radians());
    let mount = PinholeMount::level(CAMERA_HEIGHT_M);
    let poses = [Se2::new(0.0, 0.0, 0.0), Se2::new(0.0, -0.25, 0.5), Se2::new(-0.1, -0.45, -0.5)];
    let mut map = O2m::new(O2mConfig::default()).unwrap();
    let mut known = Vec::new();
    for p in &poses {
        let depth = wall_view(&cam, mount, *p, -2.01);
        map.integrate_pinhole(&PinholeView::new(&depth, &[], cam, mount).unwrap(), *p).unwrap();
        known.push(map.known_cells());
    }
    assert!(known[0] < known[1] && known[1] < known[2], "{known:?}");
    let g = *map.grid();
    let rows: std::collections::BTreeSet<usize> =
        (0..g.len()).filter(|&i| map.is_occupied(i % g.width, i / g.width)).map(|i| i / g.width).collect();
    assert_eq!(rows.len(), 1, "{rows:?}");
}

#[test]
fn hits_agree_with_the_per_point_path() {
    let h = House::load();
    let pose = h.poses(74, 1)[0];
    let (obs, _, info) = h.observe(&pose, 4);
    let cam = Pinhole::from_hfov(96, 72, 60f32.to_radians());
    let cut = pinhole_from_panorama(&obs, &info.equirect, &cam, 0.0);
    let semantic = cut.semantic.as_deref().unwrap();
    let mount = PinholeMount::level(info.height_m);
    let fast = O2m::from_pinhole(
        O2mConfig::default(),
        &PinholeView::new(&cut.depth_m, semantic, cam, mount).unwrap(),
    )
    .unwrap();
    let cloud = points_from_pinhole(&cut.depth_m, semantic, &cam, mount).unwrap();
    let points = O2m::from_points(O2mConfig::default(), &cloud).unwrap();
    let g = *fast.grid();
    let (mut occ, mut occ_same, mut free_pts, mut free_both) = (0, 0, 0, 0);
    for i in 0..g.len() {
        let (c, r) = (i % g.width, i / g.width);
        if fast.is_occupied(c, r) || points.is_occupied(c, r) {
            occ += 1;
            occ_same += (fast.is_occupied(c, r) == points.is_occupied(c, r)) as usize;
        }
        if points.is_free(c, r) {
            free_pts += 1;
            free_both += fast.is_free(c, r) as usize;
        }
    }
    eprintln!("occupied {occ_same}/{occ} agree, {free_both}/{free_pts} free of the point path free here");
    assert!(occ > 20 && occ_same as f64 >= 0.99 * occ as f64, "{occ_same} of {occ}");
    // Lines also touch the corners of cells whose centres lie beyond a free interval's end.
    assert!(free_both as f64 >= 0.95 * free_pts as f64, "{free_both} of {free_pts}");
}

#[test]
fn bad_pinhole_input_is_skipped_or_refused() {
    let cam = Pinhole::from_hfov(8, 6, 1.0);
    let mount = PinholeMount::level(0.88);
    assert!(matches!(
        PinholeView::new(&[1.0; 47], &[], cam, mount),
        Err(MappingError::SizeMismatch { expected: 48, found: 47, .. })
    ));
    assert!(PinholeView::new(&[1.0; 48], &[0; 3], cam, mount).is_err());
    assert!(PinholeView::new(&[1.0; 48], &[], Pinhole { fx: 0.0, ..cam }, mount).is_err());
    assert!(PinholeView::new(&[1.0; 48], &[], Pinhole { cy: f32::NAN, ..cam }, mount).is_err());
    assert!(
        PinholeView::new(&[1.0; 48], &[], cam, PinholeMount { height_m: 0.88, pitch_rad: f32::INFINITY })
            .is_err()
    );
    // Bad depths read as no return.
    let mut depth = vec![1.5f32; 48];
    let mut zeroed = depth.clone();
    for (k, v) in [f32::NAN, -1.0, f32::INFINITY, f32::NEG_INFINITY].into_iter().enumerate() {
        depth[k * 7] = v;
        zeroed[k * 7] = 0.0;
    }
    let cfg = O2mConfig::default();
    let a = O2m::from_pinhole(cfg, &PinholeView::new(&depth, &[], cam, mount).unwrap()).unwrap();
    let b = O2m::from_pinhole(cfg, &PinholeView::new(&zeroed, &[], cam, mount).unwrap()).unwrap();
    assert_eq!(a, b);
    assert!(a.known_cells() > 0);
    // A non-finite pose or an invalid config is refused and changes nothing.
    let view = PinholeView::new(&depth, &[], cam, mount).unwrap();
    let mut m = O2m::new(cfg).unwrap();
    assert!(m.integrate_pinhole(&view, Se2::new(0.0, f64::NAN, 0.0)).is_err());
    assert!(m.integrate_pinhole_reference(&view, Se2::new(f64::INFINITY, 0.0, 0.0)).is_err());
    assert_eq!(m.known_cells(), 0);
    assert!(O2m::from_pinhole(O2mConfig { max_range_m: -1.0, ..cfg }, &view).is_err());
    // An empty image maps to an empty map.
    let none = Pinhole { width: 0, height: 0, ..cam };
    let empty = O2m::from_pinhole(cfg, &PinholeView::new(&[], &[], none, mount).unwrap()).unwrap();
    assert_eq!(empty.known_cells(), 0);
}
