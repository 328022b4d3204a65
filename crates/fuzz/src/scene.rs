//! Scene files: OBJ with its material library, glTF with its buffer, GLB, and Sweet Home 3D
//! homes (the XML alone, and whole archives). A scene that loads is then prepared as every
//! command prepares one (BVH, navigability grid, `scene info`) and rendered once where the
//! robot could stand, so that sizes and coordinates taken from the file reach the code that
//! allocates and loops on them.

use crate::bundle::Scratch;
use crate::checked;
use std::path::Path;
use tlo2m_core::Se2;
use tlo2m_sim::import::{Sh3dOptions, import_sh3d, load_scene_file};
use tlo2m_sim::{NavGrid, NavGridConfig, RenderConfig, Renderer, Scene, World};

/// The most cells of a navigability grid a target builds. Building takes time in proportion to
/// the floor's area (about 75 ns a cell on the 2-core host, several times that instrumented): a
/// scene of a legitimate but large extent (a 2 km hall: 2 s at 2.5 cm; a million cells: 0.1 s
/// optimised, over 1 s instrumented on a busy host) would pass the driver's 1 s limit with
/// nothing wrong. Such a scene gets a coarser grid, which runs the same code on fewer cells; a
/// scene past [`NavGrid::MAX_CELLS`] keeps the default, and meets its refusal.
const MAX_CELLS: f64 = 2.5e5;

/// The navigability settings for `scene`: the default, with cells coarse enough for
/// [`MAX_CELLS`].
fn nav_config(scene: &Scene) -> NavGridConfig {
    let config = NavGridConfig::default();
    let (lo, hi) = scene.bounds();
    let pad = 4.0 * config.cell_m;
    let area = (f64::from(hi.x - lo.x) + pad) * (f64::from(hi.z - lo.z) + pad);
    let cells = area / (config.cell_m * config.cell_m);
    if !(cells > MAX_CELLS && cells <= NavGrid::MAX_CELLS) {
        return config;
    }
    NavGridConfig { cell_m: (area / MAX_CELLS).sqrt(), ..config }
}

/// What a command does with a scene that loaded.
fn prepare(scene: Scene) {
    let config = nav_config(&scene);
    let Some(world) = checked(World::from_scene(scene, config)) else { return };
    let info = world.info();
    assert!(info.navigable_area_m2.is_finite() && info.navigable_area_m2 >= 0.0, "{info:?}");
    if let Some(&cell) = world.nav.navigable_cells().first() {
        let spec = world.nav.spec();
        let (col, row) = spec.cell_from_index(cell as usize);
        let (x, z) = spec.center(col, row);
        let pose = Se2::new(x, z, 0.0);
        let frame = Renderer::new(&world.scene, &world.bvh, RenderConfig::default()).render_serial(&pose, 0);
        assert!(frame.depth_m.iter().all(|d| d.is_finite() && *d >= 0.0), "a depth that cannot be");
    }
}

fn load(path: &Path) {
    if let Some(scene) = checked(load_scene_file(path)) {
        prepare(scene);
    }
}

/// `obj`.
pub(crate) fn obj(data: &[u8]) {
    let s = Scratch::new("obj");
    s.write_bundle(data, &["scene.obj", "scene.mtl"]);
    load(&s.dir().join("scene.obj"));
}

/// `gltf`.
pub(crate) fn gltf(data: &[u8]) {
    let s = Scratch::new("gltf");
    s.write_bundle(data, &["scene.gltf", "scene.bin"]);
    load(&s.dir().join("scene.gltf"));
}

/// `glb`.
pub(crate) fn glb(data: &[u8]) {
    let s = Scratch::new("glb");
    load(&s.write("scene.glb", data));
}

fn sh3d(path: &Path) {
    if let Some(import) = checked(import_sh3d(path, &Sh3dOptions::default())) {
        prepare(import.scene);
    }
}

/// `sh3d_xml`.
pub(crate) fn sh3d_xml(data: &[u8]) {
    let s = Scratch::new("sh3d_xml");
    sh3d(&s.write("Home.xml", data));
}

/// `sh3d_zip`.
pub(crate) fn sh3d_zip(data: &[u8]) {
    let s = Scratch::new("sh3d_zip");
    sh3d(&s.write("home.sh3d", data));
}
