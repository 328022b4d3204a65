//! Rendering of built-in houses and imported files: determinism, classes survive import.

use tlo2m_core::{ObjectClass, Rng, Se2};
use tlo2m_sim::{Detector, Observer, RenderConfig, World, load_scene};

#[test]
fn same_seed_same_images_on_any_thread_count() {
    let w = World::load("house:test/0").unwrap();
    let obs =
        Observer::new(&w, RenderConfig { depth_noise_rel: 0.01, ..Default::default() }, Detector::default());
    let mut rng = Rng::new(5);
    let (x, z) = w.nav.random_navigable_point(&mut rng);
    let pose = Se2::new(x, z, 0.3);
    let (a, fa) = obs.observe(&pose, 9);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let (b, fb) = pool.install(|| obs.observe(&pose, 9));
    assert_eq!(a, b);
    assert_eq!(fa, fb);
    // A furnished home: several classes in view from most places, and depth returns everywhere.
    let valid = a.depth_m.iter().filter(|d| **d > 0.0).count();
    assert!(valid as f64 > 0.95 * a.depth_m.len() as f64, "{valid} valid depth pixels");
}

fn write(path: &std::path::Path, text: &str) {
    std::fs::write(path, text).unwrap();
}

#[test]
fn an_obj_room_keeps_its_classes_through_rendering() {
    let dir = std::env::temp_dir().join(format!("tlo2m-import-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A 4 m × 4 m floor, a wall behind, and a box named like a chair 1.5 m ahead of (0, 0).
    let obj = "\
o floor
v -2 0 -2
v 2 0 -2
v 2 0 2
v -2 0 2
f 1 2 3
f 1 3 4
o Chair_1
v -0.3 0 -1.8
v 0.3 0 -1.8
v 0.3 1 -1.8
v -0.3 1 -1.8
v -0.3 0 -1.5
v 0.3 0 -1.5
v 0.3 1 -1.5
v -0.3 1 -1.5
f 5 6 7
f 5 7 8
f 9 10 11
f 9 11 12
f 5 9 12
f 5 12 8
f 6 10 11
f 6 11 7
";
    let path = dir.join("room.obj");
    write(&path, obj);
    let scene = load_scene(path.to_str().unwrap()).unwrap();
    assert!(scene.objects.iter().any(|o| o.class == Some(ObjectClass::Chair)));
    let w = World::from_scene(scene, Default::default()).unwrap();
    let obs = Observer::new(&w, RenderConfig::default(), Detector::Oracle);
    let (o, _) = obs.observe(&Se2::new(0.0, 0.5, 0.0), 0);
    let mid = (o.height / 2) * o.width;
    assert_eq!(o.semantic[mid], ObjectClass::Chair.id());
    std::fs::remove_dir_all(&dir).unwrap();
}
