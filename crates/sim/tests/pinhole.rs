//! Pinhole views rendered through their own rays: each pixel's range is the cast of its ray, and
//! the points a pinhole camera sees lie where the panorama renderer sees them (the two make
//! their rays apart, so a wrong mount rotation or depth conversion shows).

use tlo2m_core::{Pinhole, Rng, Se2, Vec3};
use tlo2m_sim::{Detector, Observer, PinholeMount, Ray, RenderConfig, World, pinhole_rays};

fn mounts() -> Vec<PinholeMount> {
    let realsense = Pinhole::from_hfov(160, 120, 87f32.to_radians());
    let height_m = RenderConfig::default().camera_height_m;
    vec![
        PinholeMount { camera: realsense, height_m, yaw_rad: 0.0, pitch_rad: 0.0 },
        PinholeMount { camera: realsense, height_m, yaw_rad: std::f32::consts::PI, pitch_rad: 0.0 },
        PinholeMount {
            camera: Pinhole::from_hfov(64, 48, 60f32.to_radians()),
            height_m,
            yaw_rad: 1.0,
            pitch_rad: -0.3,
        },
    ]
}

#[test]
fn each_pixel_s_range_is_its_ray_s_cast() {
    let world = World::load("house:test/2").unwrap();
    let observer = Observer::new(&world, RenderConfig::default(), Detector::Oracle);
    let config = RenderConfig::default();
    let mut rng = Rng::new(5);
    for (k, mount) in mounts().iter().enumerate() {
        let (x, z) = world.nav.random_navigable_point(&mut rng);
        let pose = Se2::new(x, z, rng.uniform(-3.0, 3.0));
        let (obs, frame) = observer.observe_pinhole(&pose, k as u64, mount);
        let c = &mount.camera;
        assert_eq!((obs.width, obs.height, frame.depth_m.len()), (c.width, c.height, c.width * c.height));
        let origin = Vec3::new(pose.x as f32, mount.height_m, pose.z as f32);
        let (s, co) = (pose.yaw as f32).sin_cos();
        let mut hits = 0;
        for (i, d) in pinhole_rays(c, mount.yaw_rad, mount.pitch_rad).into_iter().enumerate() {
            let dir = Vec3::new(d.x * co + d.z * s, d.y, -d.x * s + d.z * co);
            let expected = world.bvh.cast(&Ray { origin, dir }, 1e-4, config.far_m).map_or(0.0, |h| {
                if h.t >= config.min_depth_m && h.t <= config.max_depth_m { h.t } else { 0.0 }
            });
            assert!((frame.depth_m[i] - expected).abs() <= 1e-5 * expected.max(1.0), "mount {k} pixel {i}");
            // z-depth: the range times the cosine to the optical axis.
            let (u, v) = (i % c.width, i / c.width);
            let z = frame.depth_m[i] * -c.ray_at_pixel(u, v).z;
            assert!((obs.depth_m[i] - z).abs() < 1e-6, "mount {k} pixel {i}");
            hits += usize::from(expected > 0.0);
        }
        assert!(hits > c.width * c.height / 2, "mount {k}: {hits} returns");
        assert_eq!(obs.semantic.as_ref().map(Vec::len), Some(c.width * c.height));
    }
}

#[test]
fn pinhole_points_lie_where_the_panorama_sees_them() {
    let world = World::load("house:test/4").unwrap();
    let config = RenderConfig::default();
    let observer = Observer::new(&world, config, Detector::Oracle);
    let pano = config.camera;
    let mut rng = Rng::new(9);
    for (k, mount) in mounts().iter().enumerate() {
        let (x, z) = world.nav.random_navigable_point(&mut rng);
        let pose = Se2::new(x, z, rng.uniform(-3.0, 3.0));
        let (pin, _) = observer.observe_pinhole(&pose, 1, mount);
        let (panorama, _) = observer.observe(&pose, 1);
        let c = &mount.camera;
        // The camera's axes in the body frame, from its mount: it looks along `forward` (yaw to
        // the left of −Z, pitch up), `right` stays level.
        let (sy, cy) = mount.yaw_rad.sin_cos();
        let (sp, cp) = mount.pitch_rad.sin_cos();
        let forward = Vec3::new(-sy * cp, sp, -cy * cp);
        let right = Vec3::new(cy, 0.0, -sy);
        let up = (-forward).cross(right);
        let mut errors = Vec::new();
        for j in 0..c.height {
            for i in 0..c.width {
                let zd = pin.depth_m[j * c.width + i];
                if zd <= 0.0 {
                    continue;
                }
                // The point in the camera frame (X right, Y up, Z back) in the body frame (the
                // panorama's camera frame; both sit at the same height).
                let p = c.point_from_depth(i, j, zd);
                let b = right * p.x + up * p.y - forward * p.z;
                let Some((u, v)) = pano.pixel_of(b) else { continue };
                let range = panorama.depth_m[v * pano.width + u];
                if range > 0.0 {
                    errors.push((range - b.length()).abs());
                }
            }
        }
        errors.sort_by(f32::total_cmp);
        let n = errors.len();
        assert!(n > c.width * c.height / 3, "mount {k}: {n} points compared");
        // Nearest panorama pixel against an exact ray: equal on flat surfaces up to the
        // panorama's pixel (1.4° here); depth edges make a tail.
        let (median, p80) = (errors[n / 2], errors[n * 4 / 5]);
        assert!(median < 0.03 && p80 < 0.10, "mount {k}: median {median} m, 80th percentile {p80} m");
    }
}

#[test]
fn export_tum_renders_a_recording_s_views_from_its_scene() {
    use tlo2m_sequence::{ExportViews, TumExportOptions, TumOptions, TumSequence};
    let dir = std::env::temp_dir().join(format!("tlo2m-tum-render-{}", std::process::id()));
    let (rec, out) = (dir.join("rec"), dir.join("tum"));
    let _ = std::fs::remove_dir_all(&dir);
    let world = World::load("house:test/0").unwrap();
    let episode = tlo2m_sim::record_episode(&world, &Default::default(), 3, &rec, |_, _| {}).unwrap();
    assert!(tlo2m_sim::has_episode(&rec));
    let camera = Pinhole::from_hfov(96, 72, 87f32.to_radians());
    let options = TumExportOptions { camera, views: ExportViews::Ring, ..Default::default() };
    let done = tlo2m_sim::export_tum_rendered(&rec, &out, &options, &mut |_, _| {}).unwrap();
    assert_eq!(done.frames, 12 * episode.poses.len());
    let tum = TumSequence::open(&out, &TumOptions::default()).unwrap();
    let observer = Observer::new(&world, RenderConfig::default(), Detector::Oracle);
    let height_m = RenderConfig::default().camera_height_m;
    for (k, pose) in episode.poses.iter().enumerate().step_by(7) {
        for (j, yaw) in ExportViews::Ring.yaws().into_iter().enumerate().step_by(5) {
            let back = tum.frame(12 * k + j).unwrap();
            let mount = PinholeMount { camera, height_m, yaw_rad: yaw as f32, pitch_rad: 0.0 };
            // Colour and depth do not depend on the seed (no depth noise): the view at the
            // frame's true pose, at the camera's own resolution.
            let (want, _) = observer.observe_pinhole(pose, 0, &mount);
            assert_eq!((back.width, back.height), (96, 72));
            assert_eq!(back.rgb, want.rgb, "frame {k} view {j}");
            for (a, b) in back.depth_m.iter().zip(&want.depth_m) {
                assert!((a - b).abs() <= 0.5 / 5000.0 + 1e-5 * b, "frame {k} view {j}: {a} {b}");
            }
            assert_eq!(back.semantic.as_ref().map(Vec::len), Some(96 * 72));
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
