//! Algorithm 1 over pinhole RGB-D frames and odometry increments (a recorded walk), and prebuilt
//! frame maps; the panorama path is covered by `memory.rs`.

use tlo2m_core::{FORWARD_STEP_M, Pinhole, Se2};
use tlo2m_mapping::O2m;
use tlo2m_nav::{Assignment, Memory, MemoryBuilder, MemoryConfig, Method, NavError, NodeRule, PoseSigma};
use tlo2m_sequence::{PinholeCameraInfo, PinholeObservation};

fn camera() -> PinholeCameraInfo {
    PinholeCameraInfo {
        pinhole: Pinhole::from_hfov(80, 60, 60f32.to_radians()),
        height_m: 0.88,
        pitch_rad: 0.0,
        depth_units_per_m: 5000.0,
    }
}

/// Pillars (x, z, radius) of class 3 in the room of [`frame`].
const PILLARS: [(f64, f64, f64); 5] =
    [(1.4, -1.0, 0.3), (-1.6, -2.4, 0.4), (1.1, -4.0, 0.25), (-0.9, -5.6, 0.3), (1.8, -6.8, 0.35)];

/// A level pinhole frame at `pose` in a 6 × 12 m room (walls at x = ±3, z = +2 and z = −10) with
/// pillars, the wall at x = +3 of class 1, the one at z = −10 of class 2, the pillars of class 3.
fn frame(pose: Se2) -> PinholeObservation {
    let cam = camera();
    let p = cam.pinhole;
    let mut obs = PinholeObservation::blank(p.width, p.height);
    let (f, r) = ([-pose.yaw.sin(), -pose.yaw.cos()], [pose.yaw.cos(), -pose.yaw.sin()]);
    let mut semantic = vec![0u8; p.width * p.height];
    for j in 0..p.height {
        for i in 0..p.width {
            let xn = ((i as f32 + 0.5 - p.cx) / p.fx) as f64;
            let yn = -((j as f32 + 0.5 - p.cy) / p.fy) as f64;
            // Ray per metre of z-depth, world (x, z).
            let d = [f[0] + xn * r[0], f[1] + xn * r[1]];
            let hit = |lo: f64, hi: f64, o: f64, d: f64| {
                if d > 1e-9 {
                    (hi - o) / d
                } else if d < -1e-9 {
                    (lo - o) / d
                } else {
                    f64::INFINITY
                }
            };
            let tx = hit(-3.0, 3.0, pose.x, d[0]);
            let tz = hit(-10.0, 2.0, pose.z, d[1]);
            let t_floor = if yn < 0.0 { 0.88 / -yn } else { f64::INFINITY };
            // The nearest pillar along the ray (2-D ray–circle, per metre of z-depth).
            let t_pillar = PILLARS
                .iter()
                .filter_map(|&(cx, cz, rad)| {
                    let (ox, oz) = (pose.x - cx, pose.z - cz);
                    let a = d[0] * d[0] + d[1] * d[1];
                    let b = 2.0 * (ox * d[0] + oz * d[1]);
                    let c = ox * ox + oz * oz - rad * rad;
                    let disc = b * b - 4.0 * a * c;
                    (disc >= 0.0).then(|| (-b - disc.sqrt()) / (2.0 * a)).filter(|t| *t > 0.0)
                })
                .fold(f64::INFINITY, f64::min);
            let t = tx.min(tz).min(t_floor).min(t_pillar);
            let k = j * p.width + i;
            obs.depth_m[k] = t as f32;
            if t == t_pillar {
                semantic[k] = 3;
            } else if t < t_floor {
                semantic[k] = if tx < tz && d[0] > 0.0 {
                    1
                } else if tz < tx && d[1] < 0.0 {
                    2
                } else {
                    0
                };
            }
        }
    }
    obs.semantic = Some(semantic);
    obs
}

/// The true poses of a walk 4 m down the room's −Z axis, 0.1 m per frame, turning slowly.
fn truth() -> Vec<Se2> {
    (0..=40)
        .map(|k| {
            Se2::new(0.0, 0.0, 0.0).advanced(0.1 * k as f64, 0.0).compose(&Se2::new(
                0.0,
                0.0,
                0.002 * k as f64,
            ))
        })
        .collect()
}

fn build(method: Method, config: MemoryConfig, odometry: &[Se2]) -> Memory {
    let mut b = MemoryBuilder::for_pinhole(method, config, camera()).unwrap();
    let poses = truth();
    for (k, p) in poses.iter().enumerate() {
        if k > 0 {
            let delta = odometry[k - 1].inverse().compose(&odometry[k]);
            let sigma = b.odometry_sigma(&delta);
            b.moved_by(delta, sigma).unwrap();
        }
        b.observe_pinhole(&frame(*p)).unwrap();
    }
    b.finish().unwrap()
}

fn dead_reckoning_only() -> MemoryConfig {
    let mut c = MemoryConfig::default();
    c.registration.enabled = false;
    c
}

#[test]
fn pinhole_frames_with_odometry_make_nodes_every_th_dist_with_the_distance_rule_recorded() {
    let m = build(Method::Tlo2m, dead_reckoning_only(), &truth());
    assert_eq!(m.config.selection.rule, NodeRule::DISTANCE_ONLY, "learned rules need panoramas");
    assert_eq!(m.models, Default::default());
    let frames: Vec<usize> = m.nodes.iter().map(|n| n.frame).collect();
    // 1.5 m at 0.1 m per frame (15 steps add up to a hair under 1.5 m): nodes at frames 0, 16,
    // 32, and the end (40) is within 1.5 m of node 2.
    assert_eq!(frames, vec![0, 16, 32]);
    assert!(m.actions.is_empty() && m.bumped.is_empty());
    assert_eq!(m.odometry_moves, 40);
    assert_eq!(m.outbound_actions(), 40);
    assert_eq!(m.edges[0].actions, 16, "an edge counts the frames between its nodes");
    assert!(m.pinhole == Some(camera()));
    assert!(m.end_pose.distance_to(&truth()[40]) < 1e-9);
    assert_eq!(m.nodes[0].observations, 16);
    // The node maps see the room's classes.
    let map = m.nodes[0].map.to_o2m().unwrap();
    assert!(map.known_cells() > 500, "{}", map.known_cells());
    // The odometry's deviation grows like the actions' model: 1.6 m walked → 0.16 m.
    assert!((m.edges[0].sigma_m - 0.16).abs() < 1e-9, "{}", m.edges[0].sigma_m);
    let bytes = m.to_bytes().unwrap();
    let back = Memory::from_bytes(&bytes).unwrap();
    assert_eq!(back, m);
    assert_eq!(back.to_bytes().unwrap(), bytes);
    assert!(m.path_map(512).unwrap().is_some());
}

/// Registration of narrow views against the node map (measured here, not asserted as a goal):
/// with exact odometry along this 4 m walk it pins the pose near the start (the known wedge of
/// each frame's map matches the node's own wedge best at no motion), so the CLI leaves it off
/// for pinhole frames. This test keeps that known limit visible: if it starts failing, the
/// registration has learnt to follow narrow views and the CLI default can change.
#[test]
fn registration_of_narrow_views_is_biased_to_no_motion() {
    let m = build(Method::DistanceOnly, MemoryConfig::default(), &truth());
    assert!(m.registered > 0);
    assert!(m.end_pose.distance_to(&truth()[40]) > 1.0, "{:?}", m.end_pose);
}

#[test]
fn prebuilt_frame_maps_are_fused_with_integrate_map() {
    let config = dead_reckoning_only();
    let mut b = MemoryBuilder::for_pinhole(Method::DistanceOnly, config, camera()).unwrap();
    let poses = truth();
    for (k, p) in poses.iter().take(10).enumerate() {
        if k > 0 {
            let delta = poses[k - 1].inverse().compose(p);
            b.moved_by(delta, PoseSigma::new(0.01, 0.001)).unwrap();
        }
        let obs = frame(*p);
        let view = tlo2m_mapping::PinholeView::from_observation(&obs, &camera()).unwrap();
        let map = O2m::from_pinhole(config.o2m, &view).unwrap();
        assert_eq!(
            b.observe_map(map).unwrap(),
            if k == 0 { Assignment::Opens(0) } else { Assignment::FusedInto(0) }
        );
    }
    let m = b.finish().unwrap();
    assert_eq!(m.nodes.len(), 1);
    assert_eq!(m.nodes[0].observations, 10);
    // Another grid is refused, and so is a bad increment.
    let mut b = MemoryBuilder::for_pinhole(Method::DistanceOnly, config, camera()).unwrap();
    let mut other = config.o2m;
    other.grid = tlo2m_core::LocalGrid::new(16, 16, 0.05);
    let e = b.observe_map(O2m::new(other).unwrap()).unwrap_err();
    assert!(matches!(e, NavError::Config(_)), "{e}");
    assert!(b.moved_by(Se2::new(f64::NAN, 0.0, 0.0), PoseSigma::default()).is_err());
    assert!(b.moved_by(Se2::new(0.0, -FORWARD_STEP_M, 0.0), PoseSigma::new(-1.0, 0.0)).is_err());
}

#[test]
fn odometry_sigma_of_a_nominal_step_is_one_actions_and_panorama_builders_refuse_pinhole_frames() {
    let b = MemoryBuilder::for_pinhole(Method::Tlo2m, MemoryConfig::default(), camera()).unwrap();
    let sel = MemoryConfig::default().selection;
    let PoseSigma { position_m: s, heading_rad: y } = b.odometry_sigma(&Se2::new(0.0, -FORWARD_STEP_M, 0.0));
    assert!((s - sel.edge_sigma_per_m * FORWARD_STEP_M).abs() < 1e-12);
    assert!((y - sel.yaw_sigma_per_action_rad).abs() < 1e-12);
    let PoseSigma { position_m: s, heading_rad: y } =
        b.odometry_sigma(&Se2::new(0.0, 0.0, tlo2m_core::TURN_STEP_RAD));
    assert!(s == 0.0 && (y - sel.yaw_sigma_per_action_rad).abs() < 1e-12);
    let pano = tlo2m_sequence::CameraInfo {
        equirect: tlo2m_core::Equirect::default(),
        height_m: 0.88,
        depth_units_per_m: 1000.0,
        min_depth_m: 0.1,
        max_depth_m: 10.0,
    };
    let mut b = MemoryBuilder::new(Method::Tlo2m, MemoryConfig::default(), pano, None).unwrap();
    assert!(b.observe_pinhole(&frame(Se2::IDENTITY)).is_err());
}

#[test]
fn panorama_map_files_do_not_carry_the_frame_fields() {
    // A panorama walk's file is byte for byte what it was before pinhole frames existed (the
    // benchmark reports map bytes): the new fields are left out when absent.
    let pano = tlo2m_sequence::CameraInfo {
        equirect: tlo2m_core::Equirect::default(),
        height_m: 0.88,
        depth_units_per_m: 1000.0,
        min_depth_m: 0.1,
        max_depth_m: 10.0,
    };
    let has = |bytes: &[u8], key: &[u8]| bytes.windows(key.len()).any(|w| w == key);
    let b = MemoryBuilder::new(Method::DistanceOnly, MemoryConfig::default(), pano, None).unwrap();
    let bytes = b.finish().unwrap().to_bytes().unwrap();
    assert!(!has(&bytes, b"pinhole") && !has(&bytes, b"odometry_moves"));
    let m = build(Method::DistanceOnly, dead_reckoning_only(), &truth());
    let bytes = m.to_bytes().unwrap();
    assert!(has(&bytes, b"pinhole") && has(&bytes, b"odometry_moves"));
}

#[test]
fn a_map_image_past_the_memory_budget_is_refused_naming_it() {
    let mut m = build(Method::Tlo2m, dead_reckoning_only(), &truth());
    assert!(m.image(32).unwrap().is_some(), "a short walk draws at 32 px a cell");
    // A node 300 m away on both axes: the fused map takes its most cells (2048 a side), and at
    // 32 px a cell the image would be 65 536 px square, 12 GiB.
    let mut far = m.nodes[0].clone();
    far.pose = Se2::new(300.0, 300.0, 0.0);
    m.nodes.push(far);
    let e = m.image(32).unwrap_err().to_string();
    assert!(e.contains("65536 × 65536 px map image") && e.contains("GiB"), "{e}");
    assert!(m.image(1).unwrap().is_some());
}
