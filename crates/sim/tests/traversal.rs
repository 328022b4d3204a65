//! The renderer's packets of rays (`Bvh::cast_fan`) render what the binary traversal renders ray
//! by ray: range bit for bit everywhere; classes, instances and colour too but where two faces lie
//! at exactly the same distance and the packet's visiting order picks the other one — on
//! procedural houses and (when installed) Sweet Home 3D homes, whose furniture meshes hold many
//! coincident and adjacent faces at equal distances.

use tlo2m_core::skip::skip_test;
use tlo2m_core::{Rng, Se2};
use tlo2m_sim::import::sh3d::{SH3D_SETUP_HINT, sh3d_install_dir};
use tlo2m_sim::{BinaryBvh, Frame, RenderConfig, Renderer, World};

/// Panoramas compared per scene.
const POSES: usize = 6;

/// Compares `poses` panoramas of `name`; returns the pixels whose surface differs (equal-distance ties).
fn assert_same_renders(name: &str, poses: usize, max_ties_per_frame: usize) -> usize {
    let mut ties = 0;
    let world = World::load(name).unwrap();
    let binary = BinaryBvh::build(&world.scene);
    let config = RenderConfig { depth_noise_rel: 0.01, ..Default::default() };
    let packets = Renderer::new(&world.scene, &world.bvh, config);
    let reference = Renderer::new(&world.scene, &binary, config);
    let mut rng = Rng::new(11);
    for k in 0..poses {
        let (x, z) = world.nav.random_navigable_point(&mut rng);
        let pose = Se2::new(x, z, rng.uniform(-3.2, 3.2));
        let (a, b): (Frame, Frame) = (packets.render(&pose, k as u64), reference.render(&pose, k as u64));
        let bits = |f: &Frame| f.depth_m.iter().map(|d| d.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&b), "{name} pose {k}: range");
        let differing = (0..a.depth_m.len())
            .filter(|&i| {
                a.class_id[i] != b.class_id[i]
                    || a.instance[i] != b.instance[i]
                    || a.rgb[3 * i..3 * i + 3] != b.rgb[3 * i..3 * i + 3]
            })
            .count();
        assert!(differing <= max_ties_per_frame, "{name} pose {k}: {differing} pixels differ");
        ties += differing;
    }
    ties
}

#[test]
fn packets_render_houses_like_the_binary_traversal() {
    let ties: usize = ["house:train/0", "house:test/0", "house:train/5"]
        .iter()
        .map(|n| assert_same_renders(n, POSES, 0))
        .sum();
    assert_eq!(ties, 0, "procedural houses have no equal-distance faces in view");
}

#[test]
fn packets_render_sh3d_homes_like_the_binary_traversal() {
    let jar = sh3d_install_dir().join("sweethome3d.jar");
    if !jar.is_file() {
        let why = format!("Sweet Home 3D is not installed ({} missing)", jar.display());
        skip_test("packets_render_sh3d_homes_like_the_binary_traversal", &why, SH3D_SETUP_HINT);
        return;
    }
    for name in ["sh3d:2BedroomApartment", "sh3d:4BedroomHouse"] {
        // Coincident faces are common in these meshes (`tlo2m perf --scene sh3d:…` counted up to
        // 90 such pixels in 50 panoramas per home, 0.01 %); allow 1 % of a frame.
        let ties = assert_same_renders(name, 3, 64 * 256 / 100);
        eprintln!("{name}: {ties} pixels on equal-distance faces picked differently");
    }
}
