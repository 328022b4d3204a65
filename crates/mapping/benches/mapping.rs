//! Benchmarks of the O2M hot paths, the fast panorama path beside its per-pixel reference.
//!
//! `cargo bench -p tlo2m-mapping` (divan runs each benchmark on one thread).
#![allow(clippy::expect_used)] // a benchmark without its scene has nothing to measure

use divan::{Bencher, black_box};
use tlo2m_core::{Pinhole, Rng, Se2, Vec3};
use tlo2m_mapping::{
    FeatureMode, O2m, O2mBuilder, O2mConfig, PanoramaView, PinholeMount, PinholeView, QuantizedO2m,
    Resampling, o2m_image, points_from_panorama, points_from_pinhole,
};
use tlo2m_sequence::{CameraInfo, Observation};
use tlo2m_sim::{CAMERA_HEIGHT_M, Detector, Observer, Ray, RenderConfig, World};

/// The workload scene.
const SCENE: &str = "house:train/0";
/// Seed of the pose and the render.
const SEED: u64 = 3;

fn main() {
    divan::main();
}

/// A rendered 64 × 256 panorama at a seeded navigable pose, with its camera.
fn observation() -> (Observation, CameraInfo) {
    let world = World::load(SCENE).expect("the benchmark scene loads");
    let observer = Observer::new(&world, RenderConfig::default(), Detector::Oracle);
    let mut rng = Rng::new(SEED);
    let (x, z) = world.nav.random_navigable_point(&mut rng);
    let (obs, _) = observer.observe(&Se2::new(x, z, rng.uniform(-3.1, 3.1)), SEED);
    (obs, observer.camera_info())
}

/// A ray-cast 640 × 480 depth frame (TUM's ROS-default intrinsics, level at the protocol's
/// height) with its classes, at the seeded pose of [`observation`].
fn pinhole_frame() -> (Vec<f32>, Vec<u8>, Pinhole, PinholeMount) {
    let world = World::load(SCENE).expect("the benchmark scene loads");
    let mut rng = Rng::new(SEED);
    let (x, z) = world.nav.random_navigable_point(&mut rng);
    let pose = Se2::new(x, z, rng.uniform(-3.1, 3.1));
    let cam = Pinhole { width: 640, height: 480, fx: 525.0, fy: 525.0, cx: 319.5, cy: 239.5 };
    let mount = PinholeMount::level(CAMERA_HEIGHT_M);
    let (mut depth, mut semantic) = (Vec::new(), Vec::new());
    let (s, c) = (pose.yaw as f32).sin_cos();
    let origin = Vec3::new(pose.x as f32, CAMERA_HEIGHT_M, pose.z as f32);
    for j in 0..cam.height {
        for i in 0..cam.width {
            let p = cam.point_from_depth(i, j, 1.0); // the ray per metre of z-depth
            let dir = Vec3::new(p.x * c + p.z * s, p.y, -p.x * s + p.z * c);
            let hit = world.bvh.cast(&Ray { origin, dir }, 1e-4, 100.0);
            depth.push(hit.map_or(0.0, |h| if h.t <= 10.0 { h.t } else { 0.0 }));
            let class = hit.and_then(|h| {
                world.scene.objects[world.scene.triangle_object[h.triangle as usize] as usize].class
            });
            semantic.push(class.map_or(0, |c| c.id()));
        }
    }
    (depth, semantic, cam, mount)
}

/// One 640 × 480 depth frame into a fresh O2M (the fast pinhole path, warm tables).
#[divan::bench(sample_count = 100)]
fn o2m_from_pinhole_640x480(b: Bencher) {
    let (depth, semantic, cam, mount) = pinhole_frame();
    let view = PinholeView::new(&depth, &semantic, cam, mount).expect("sizes match");
    b.bench(|| O2m::from_pinhole(O2mConfig::default(), black_box(&view)).expect("valid config"));
}

/// One 640 × 480 frame fused into a map at a new pose every time (the cell geometry rebuilt, as
/// for every frame of a walk).
#[divan::bench(sample_count = 100)]
fn o2m_integrate_pinhole_640x480_new_pose(b: Bencher) {
    let (depth, semantic, cam, mount) = pinhole_frame();
    let view = PinholeView::new(&depth, &semantic, cam, mount).expect("sizes match");
    let mut map = O2m::new(O2mConfig::default()).expect("valid config");
    let mut k = 0u32;
    b.bench_local(|| {
        k += 1;
        let pose = Se2::new(0.01 * (k % 7) as f64, -0.01 * (k % 5) as f64, 0.01 * (k % 11) as f64);
        map.integrate_pinhole(black_box(&view), pose).expect("finite pose");
    });
}

/// The general path on the same frame: back-project every pixel, trace each ray on its own.
#[divan::bench(sample_count = 5)]
fn o2m_from_pinhole_points_640x480(b: Bencher) {
    let (depth, semantic, cam, mount) = pinhole_frame();
    b.bench(|| {
        let cloud = points_from_pinhole(black_box(&depth), &semantic, &cam, mount).expect("sizes match");
        O2m::from_points(O2mConfig::default(), &cloud).expect("valid config")
    });
}

#[divan::bench(sample_count = 200)]
fn o2m_from_panorama(b: Bencher) {
    let (obs, cam) = observation();
    let view = PanoramaView::from_observation(&obs, &cam).expect("sizes match");
    b.bench(|| O2m::from_panorama(O2mConfig::default(), black_box(&view)).expect("valid config"));
}

/// The fast path with nothing cached: a fresh builder per map (what every call to
/// `integrate_panorama` at a new pose costs).
#[divan::bench(sample_count = 50)]
fn o2m_from_panorama_cold(b: Bencher) {
    let (obs, cam) = observation();
    let view = PanoramaView::from_observation(&obs, &cam).expect("sizes match");
    b.bench(|| {
        O2mBuilder::new().from_panorama(O2mConfig::default(), black_box(&view)).expect("valid config")
    });
}

/// The fast path's oracle: every pixel's free interval against every cell.
#[divan::bench(sample_count = 3)]
fn o2m_from_panorama_reference(b: Bencher) {
    let (obs, cam) = observation();
    let view = PanoramaView::from_observation(&obs, &cam).expect("sizes match");
    b.bench(|| {
        let mut m = O2m::new(O2mConfig::default()).expect("valid config");
        m.integrate_panorama_reference(black_box(&view), Se2::IDENTITY).expect("finite pose");
        m
    });
}

/// The general path: back-project every pixel and trace each ray's line on its own.
#[divan::bench(sample_count = 50)]
fn o2m_from_points(b: Bencher) {
    let (obs, cam) = observation();
    let view = PanoramaView::from_observation(&obs, &cam).expect("sizes match");
    b.bench(|| {
        let cloud = points_from_panorama(black_box(&view));
        O2m::from_points(O2mConfig::default(), &cloud).expect("valid config")
    });
}

#[divan::bench(sample_count = 200)]
fn back_project_panorama(b: Bencher) {
    let (obs, cam) = observation();
    let view = PanoramaView::from_observation(&obs, &cam).expect("sizes match");
    b.bench(|| points_from_panorama(black_box(&view)));
}

#[divan::bench(args = [Resampling::Nearest, Resampling::Bilinear], sample_count = 100)]
fn integrate_map(b: Bencher, resampling: Resampling) {
    let (obs, cam) = observation();
    let view = PanoramaView::from_observation(&obs, &cam).expect("sizes match");
    let other = O2m::from_panorama(O2mConfig::default(), &view).expect("valid config");
    let pose = Se2::new(0.3, -0.25, 0.5);
    b.with_inputs(|| other.clone()).bench_local_refs(|m| m.integrate_map_with(&other, pose, resampling));
}

#[divan::bench(sample_count = 100)]
fn quantize_round_trip(b: Bencher) {
    let (obs, cam) = observation();
    let view = PanoramaView::from_observation(&obs, &cam).expect("sizes match");
    let map = O2m::from_panorama(O2mConfig::default(), &view).expect("valid config");
    b.bench(|| QuantizedO2m::from_o2m(black_box(&map)).to_o2m());
}

#[divan::bench(sample_count = 100)]
fn matching_channels(b: Bencher) {
    let (obs, cam) = observation();
    let view = PanoramaView::from_observation(&obs, &cam).expect("sizes match");
    let map = O2m::from_panorama(O2mConfig::default(), &view).expect("valid config");
    b.bench(|| black_box(&map).matching_channels(FeatureMode::Full));
}

#[divan::bench(sample_count = 20)]
fn image(b: Bencher) {
    let (obs, cam) = observation();
    let view = PanoramaView::from_observation(&obs, &cam).expect("sizes match");
    let map = O2m::from_panorama(O2mConfig::default(), &view).expect("valid config");
    b.bench(|| o2m_image(black_box(&map), 4));
}
