//! The inverse sensor model on scenes whose answer is known analytically.

use crate::common::{CAMERA_HEIGHT_M, camera_info, centre_radius, is_unknown, round_room};
use glam::Vec3;
use std::f32::consts::PI;
use tlo2m_core::{Equirect, LocalGrid, ObjectClass, Pinhole, Rng, Se2};
use tlo2m_mapping::{
    LabelledPoint, MappingError, O2m, O2mBuilder, O2mConfig, PanoramaView, PinholeMount, PointCloud,
    points_from_panorama, points_from_pinhole,
};

const RADIUS_M: f32 = 2.0;
const CEILING_M: f32 = 2.5;

fn room_map(label: impl Fn(&crate::common::RoomHit) -> u8) -> O2m {
    let cam = Equirect::default();
    let obs = round_room(&cam, RADIUS_M, CEILING_M, label);
    let view = PanoramaView::from_observation(&obs, &camera_info(cam)).unwrap();
    O2m::from_panorama(O2mConfig::default(), &view).unwrap()
}

#[test]
fn round_room_is_occupied_at_the_wall_free_inside_and_unknown_behind() {
    let map = room_map(|_| 0);
    let g = *map.grid();
    let (mut inside, mut inside_free, mut occupied) = (0, 0, 0);
    for r in 0..g.height {
        for c in 0..g.width {
            let rad = centre_radius(&g, c, r);
            if map.is_occupied(c, r) {
                occupied += 1;
                assert!((rad - RADIUS_M as f64).abs() < 0.04, "occupied cell {c},{r} at radius {rad}");
            }
            if rad < RADIUS_M as f64 - 0.1 {
                inside += 1;
                inside_free += map.is_free(c, r) as usize;
            }
            if rad > RADIUS_M as f64 + 0.04 {
                assert!(is_unknown(&map, r * g.width + c), "cell {c},{r} behind the wall is known");
            }
        }
    }
    // Every cell well inside is seen free: the column sectors leave no gaps.
    assert_eq!(inside_free, inside);
    // The wall's ring of cells (2π · 2 m / 5 cm ≈ 251) is mostly hit.
    assert!((200..=400).contains(&occupied), "{occupied} occupied cells");
    assert_eq!(map.occupied_cells(), occupied);
    assert!(map.free_cells() >= inside && map.known_cells() >= inside + occupied);
    // Nothing saw an object.
    assert!((0..g.len()).all(|i| map.most_likely_class(i % g.width, i / g.width).is_none()));
}

#[test]
fn classes_rise_where_seen_and_several_share_a_cell() {
    // Ahead (±15°), the wall carries a table below 0.5 m and a vase above it: the same cells.
    let ahead = |az: f32| !(15f32.to_radians()..2.0 * PI - 15f32.to_radians()).contains(&az);
    let map = room_map(|h| {
        if h.wall && ahead(h.azimuth_rad) {
            if h.y_m < 0.5 { ObjectClass::DiningTable.id() } else { ObjectClass::Vase.id() }
        } else {
            0
        }
    });
    let g = *map.grid();
    let (c, r) = g.cell_of(0.0, -(RADIUS_M as f64) + 0.01).unwrap();
    assert!(map.class_probability(ObjectClass::DiningTable, c, r) > 0.5);
    assert!(map.class_probability(ObjectClass::Vase, c, r) > 0.5);
    assert!(map.most_likely_class(c, r).is_some());
    for other in ObjectClass::ALL {
        if other != ObjectClass::DiningTable && other != ObjectClass::Vase {
            assert!(map.class_probability(other, c, r) < 0.5, "{other}");
        }
    }
    // Behind the agent the wall is seen without classes: known, unlikely.
    let (cb, rb) = g.cell_of(0.0, RADIUS_M as f64 - 0.01).unwrap();
    assert!(map.is_occupied(cb, rb));
    assert!(map.class_probability(ObjectClass::Vase, cb, rb) < 0.5);
    // Free space in front is seen free of vases, not unknown.
    let (cf, rf) = g.cell_of(0.0, -1.0).unwrap();
    assert!(map.class_probability(ObjectClass::Vase, cf, rf) < 0.5);
    // Every cell with a likely class is on the wall ahead.
    for i in 0..g.len() {
        let (c, r) = (i % g.width, i / g.width);
        if map.most_likely_class(c, r).is_some() {
            let (x, z) = g.center(c, r);
            assert!(z < -1.9 && x.abs() < 0.6, "class at {x},{z}");
        }
    }
}

#[test]
fn unseen_is_unknown() {
    let cam = Equirect::default();
    let depth = vec![0.0f32; cam.width * cam.height];
    let view = PanoramaView::new(&depth, &[], cam, CAMERA_HEIGHT_M).unwrap();
    let map = O2m::from_panorama(O2mConfig::default(), &view).unwrap();
    assert_eq!(map.known_cells(), 0);
    assert!(map.log_odds().iter().all(|&l| l == 0.0));
    assert_eq!(O2m::from_points(O2mConfig::default(), &PointCloud::default()).unwrap().known_cells(), 0);
}

#[test]
fn returns_ahead_land_ahead_and_turn_with_the_pose() {
    let cam = Equirect::default();
    let mut depth = vec![0.0f32; cam.width * cam.height];
    // Columns within ±7° of ahead (column 0), on the row just below the horizon: a wall 1.5 m
    // away at about 0.86 m.
    let v = cam.height / 2;
    for du in 0..=5 {
        depth[v * cam.width + du] = 1.5;
        depth[v * cam.width + (cam.width - du) % cam.width] = 1.5;
    }
    let view = PanoramaView::new(&depth, &[], cam, CAMERA_HEIGHT_M).unwrap();
    let cfg = O2mConfig::default();
    let map = O2m::from_panorama(cfg, &view).unwrap();
    let g = *map.grid();
    let (c, r) = g.cell_of(0.01, -1.5).unwrap();
    assert!(map.is_occupied(c, r));
    let (c, r) = g.cell_of(0.01, -0.7).unwrap();
    assert!(map.is_free(c, r));
    for i in 0..g.len() {
        let (c, r) = (i % g.width, i / g.width);
        if map.is_occupied(c, r) {
            let (x, z) = g.center(c, r);
            assert!(z < -1.4 && x.abs() < 0.25 && (x.hypot(z) - 1.5).abs() < 0.05, "{x},{z}");
        }
        if map.is_known(c, r) {
            assert!(g.center(c, r).1 < 0.05, "known behind the agent");
        }
    }
    // Turned left by 90°: ahead of the body is −X of the map.
    let mut turned = O2m::new(cfg).unwrap();
    turned.integrate_panorama(&view, Se2::new(0.0, 0.0, PI as f64 / 2.0)).unwrap();
    let (c, r) = g.cell_of(-1.5, 0.01).unwrap();
    assert!(turned.is_occupied(c, r));
    let (c, r) = g.cell_of(-0.7, 0.01).unwrap();
    assert!(turned.is_free(c, r));
    assert_eq!(turned.occupied_cells(), map.occupied_cells());
}

/// Random panoramas with invalid pixels, random classes and random poses: the fast path equals
/// the per-pixel reference bit for bit.
#[test]
fn seeded_fast_panorama_path_equals_the_reference() {
    let cam = Equirect::new(128, 24, 40f32.to_radians());
    let cfg = O2mConfig { grid: LocalGrid::new(64, 48, 0.08), ..O2mConfig::default() };
    let mut rng = Rng::new(41);
    for trial in 0..6 {
        let n = cam.width * cam.height;
        let depth: Vec<f32> = (0..n)
            .map(|_| match rng.below(10) {
                0 => 0.0,
                1 => f32::NAN,
                2 => -1.0,
                3 => rng.uniform(4.0, 9.0) as f32, // beyond the range: free up to it, no hit
                _ => rng.uniform(0.1, 4.0) as f32,
            })
            .collect();
        let sem: Vec<u8> = (0..n).map(|_| if rng.chance(0.3) { rng.below(16) as u8 } else { 0 }).collect();
        let height = rng.uniform(0.3, 1.2) as f32;
        let view = PanoramaView::new(&depth, &sem, cam, height).unwrap();
        let pose = if trial == 0 {
            Se2::IDENTITY
        } else {
            Se2::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-3.1, 3.1))
        };
        let mut fast = O2m::new(cfg).unwrap();
        fast.integrate_panorama(&view, pose).unwrap();
        let mut slow = O2m::new(cfg).unwrap();
        slow.integrate_panorama_reference(&view, pose).unwrap();
        assert!(fast.known_cells() > 100);
        assert_eq!(fast.log_odds(), slow.log_odds(), "trial {trial}");
    }
}

/// One builder reused across cameras, grids, sensor heights and poses (so that every cache is
/// hit, missed and rebuilt in turn) gives, for fresh maps and for maps it adds to, exactly the
/// per-pixel reference's log-odds.
#[test]
fn seeded_reused_builder_equals_the_reference_as_its_caches_change() {
    let cams = [Equirect::new(128, 24, 40f32.to_radians()), Equirect::new(96, 16, 30f32.to_radians())];
    let cfgs = [
        O2mConfig { grid: LocalGrid::new(64, 48, 0.08), ..O2mConfig::default() },
        O2mConfig { grid: LocalGrid::new(40, 40, 0.1), class_miss_log_odds: -0.3, ..O2mConfig::default() },
    ];
    let mut rng = Rng::new(42);
    let mut builder = O2mBuilder::new();
    for trial in 0..12 {
        let cam = cams[(trial / 2) % 2];
        let cfg = cfgs[(trial / 4) % 2];
        let n = cam.width * cam.height;
        let depth: Vec<f32> = (0..n)
            .map(|_| match rng.below(8) {
                0 => 0.0,
                1 => rng.uniform(4.0, 9.0) as f32,
                _ => rng.uniform(0.1, 4.0) as f32,
            })
            .collect();
        let sem: Vec<u8> = (0..n).map(|_| if rng.chance(0.2) { rng.below(6) as u8 } else { 0 }).collect();
        // Every other trial at the band's top (all free parts start at the agent), else anywhere.
        let height = if trial % 2 == 0 { cfg.obstacle_max_height_m } else { rng.uniform(0.05, 1.3) as f32 };
        let view = PanoramaView::new(&depth, &sem, cam, height).unwrap();
        let fresh = builder.from_panorama(cfg, &view).unwrap();
        let mut slow = O2m::new(cfg).unwrap();
        slow.integrate_panorama_reference(&view, Se2::IDENTITY).unwrap();
        assert_eq!(fresh.log_odds(), slow.log_odds(), "trial {trial}: fresh map");
        assert_eq!(fresh, O2m::from_panorama(cfg, &view).unwrap(), "trial {trial}: thread builder");
        // Then twice at a pose (a cache miss, then a hit), and once more at the identity.
        let pose = Se2::new(rng.uniform(-0.8, 0.8), rng.uniform(-0.8, 0.8), rng.uniform(-3.1, 3.1));
        let mut fast = fresh;
        for p in [pose, pose, Se2::IDENTITY] {
            builder.integrate_panorama(&mut fast, &view, p).unwrap();
            slow.integrate_panorama_reference(&view, p).unwrap();
            assert_eq!(fast.log_odds(), slow.log_odds(), "trial {trial}: at {p:?}");
        }
    }
    let bad = Se2::new(f64::NAN, 0.0, 0.0);
    let cam = cams[0];
    let depth = vec![1.0f32; cam.width * cam.height];
    let view = PanoramaView::new(&depth, &[], cam, 0.88).unwrap();
    let mut m = O2m::new(cfgs[0]).unwrap();
    assert!(builder.integrate_panorama(&mut m, &view, bad).is_err());
    assert_eq!(m.known_cells(), 0);
    let invalid = O2mConfig { max_range_m: -1.0, ..cfgs[0] };
    assert!(matches!(builder.from_panorama(invalid, &view), Err(MappingError::InvalidConfig(_))));
}

/// The general per-point path (one line per ray) agrees with the panorama path on hits exactly
/// and on free space up to the gaps its lines leave between columns.
#[test]
fn point_path_agrees_with_the_panorama_path() {
    let cam = Equirect::default();
    let obs = round_room(&cam, RADIUS_M, CEILING_M, |h| if h.y_m > 1.2 && h.wall { 13 } else { 0 });
    let view = PanoramaView::from_observation(&obs, &camera_info(cam)).unwrap();
    let cfg = O2mConfig::default();
    let pano = O2m::from_panorama(cfg, &view).unwrap();
    let points = O2m::from_points(cfg, &points_from_panorama(&view)).unwrap();
    let g = *pano.grid();
    let (mut free_pts, mut free_both) = (0, 0);
    for r in 0..g.height {
        for c in 0..g.width {
            assert_eq!(pano.is_occupied(c, r), points.is_occupied(c, r), "cell {c},{r}");
            assert_eq!(pano.most_likely_class(c, r), points.most_likely_class(c, r), "cell {c},{r}");
            if points.is_free(c, r) {
                free_pts += 1;
                free_both += pano.is_free(c, r) as usize;
            }
        }
    }
    assert!(free_both as f64 >= 0.97 * free_pts as f64, "{free_both} of {free_pts}");
    // The clock high on the wall is seen (classes count at any height) but is no obstacle there.
    assert!(
        (0..g.len()).any(|i| pano.most_likely_class(i % g.width, i / g.width) == Some(ObjectClass::Clock))
    );
    // Sectors leave no gaps between columns (lines could, farther out than this room).
    let ring = |m: &O2m| {
        (0..g.len())
            .filter(|&i| (1.3..1.9).contains(&centre_radius(&g, i % g.width, i / g.width)))
            .filter(|&i| m.is_free(i % g.width, i / g.width))
            .count()
    };
    let total =
        (0..g.len()).filter(|&i| (1.3..1.9).contains(&centre_radius(&g, i % g.width, i / g.width))).count();
    assert_eq!(ring(&pano), total);
    assert!(ring(&points) <= total);
}

#[test]
fn pinhole_sees_a_wall_ahead() {
    // A level camera 1 m up facing a wall 2 m ahead (z = −2), tilted down 10°.
    let cam = Pinhole::from_hfov(80, 60, 70f32.to_radians());
    let mount = PinholeMount { height_m: 1.0, pitch_rad: -10f32.to_radians() };
    let mut depth = vec![0.0f32; cam.width * cam.height];
    for j in 0..cam.height {
        for i in 0..cam.width {
            let ray = mount.body_from_camera(cam.ray_at_pixel(i, j)) - Vec3::new(0.0, 1.0, 0.0);
            let t_wall = 2.0 / -ray.z;
            let t_floor = if ray.y < 0.0 { 1.0 / -ray.y } else { f32::INFINITY };
            let t = t_wall.min(t_floor);
            // z-depth along the optical axis.
            let p_cam = mount.camera_from_body(Vec3::new(0.0, 1.0, 0.0) + ray * t);
            depth[j * cam.width + i] = -p_cam.z;
        }
    }
    let cloud = points_from_pinhole(&depth, &[], &cam, mount).unwrap();
    let map = O2m::from_points(O2mConfig::default(), &cloud).unwrap();
    let g = *map.grid();
    let (c, r) = g.cell_of(0.0, -2.0 + 0.01).unwrap();
    assert!(map.is_occupied(c, r));
    let (c, r) = g.cell_of(0.0, -1.0).unwrap();
    assert!(map.is_free(c, r));
    let (c, r) = g.cell_of(0.0, 1.0).unwrap();
    assert!(!map.is_known(c, r), "behind the camera");
    for i in 0..g.len() {
        let (c, r) = (i % g.width, i / g.width);
        if map.is_occupied(c, r) {
            assert!((g.center(c, r).1 + 2.0).abs() < 0.05);
        }
    }
}

#[test]
fn bad_input_is_skipped_or_refused_never_a_panic() {
    let cam = Equirect::default();
    let obs = round_room(&cam, RADIUS_M, CEILING_M, |_| 0);
    let mut bad = obs.clone();
    let mut rng = Rng::new(43);
    for _ in 0..2000 {
        let i = rng.below(bad.depth_m.len());
        bad.depth_m[i] = [f32::NAN, -2.0, f32::NEG_INFINITY, f32::INFINITY][rng.below(4)];
    }
    // Bad depths read as "no return": the same map as with zeros there.
    let mut zeroed = bad.clone();
    for d in &mut zeroed.depth_m {
        if !(d.is_finite() && *d > 0.0) {
            *d = 0.0;
        }
    }
    let info = camera_info(cam);
    let cfg = O2mConfig::default();
    let a = O2m::from_panorama(cfg, &PanoramaView::from_observation(&bad, &info).unwrap()).unwrap();
    let b = O2m::from_panorama(cfg, &PanoramaView::from_observation(&zeroed, &info).unwrap()).unwrap();
    assert_eq!(a, b);
    // Mismatched sizes are errors.
    let mut short = obs.clone();
    short.depth_m.pop();
    assert!(matches!(PanoramaView::from_observation(&short, &info), Err(MappingError::SizeMismatch { .. })));
    let mut small = obs.clone();
    small.width -= 1;
    assert!(PanoramaView::from_observation(&small, &info).is_err());
    // Non-finite poses and configs are errors.
    let view = PanoramaView::from_observation(&obs, &info).unwrap();
    let mut m = O2m::new(cfg).unwrap();
    assert!(m.integrate_panorama(&view, Se2::new(f64::NAN, 0.0, 0.0)).is_err());
    assert!(m.integrate_points(&PointCloud::default(), Se2::new(0.0, 0.0, f64::INFINITY)).is_err());
    assert!(m.integrate_map(&a, Se2::new(0.0, f64::NAN, 0.0)).is_err());
    assert!(O2m::new(O2mConfig { max_range_m: f32::NAN, ..cfg }).is_err());
    assert_eq!(m.known_cells(), 0, "a refused call changes nothing");
    // Non-finite points are skipped.
    let cloud = PointCloud {
        sensor_in_body: Vec3::new(0.0, 0.88, 0.0),
        points: vec![
            LabelledPoint { position_in_body: Vec3::new(f32::NAN, 0.5, -1.0), class: None },
            LabelledPoint { position_in_body: Vec3::new(0.0, f32::INFINITY, -1.0), class: None },
            LabelledPoint { position_in_body: Vec3::new(0.0, 0.88, 0.0), class: None },
            LabelledPoint { position_in_body: Vec3::new(0.0, 0.5, -1.0), class: Some(ObjectClass::Tv) },
        ],
    };
    let m = O2m::from_points(cfg, &cloud).unwrap();
    assert_eq!(m.occupied_cells(), 1);
    let bad_sensor = PointCloud { sensor_in_body: Vec3::NAN, points: vec![] };
    assert!(O2m::from_points(cfg, &bad_sensor).is_err());
}
