//! The wide tree against brute force and against the binary traversal, on seeded random rays.

use super::*;
use crate::scene::{Material, ObjectKind, SceneBuilder};
use glam::Affine3A;
use tlo2m_core::Rng;

fn random_scene(seed: u64, n: usize) -> Scene {
    let mut rng = Rng::new(seed);
    let mut b = SceneBuilder::new("random");
    let m = b.material(Material::solid_srgb([128, 128, 128]));
    let o = b.object("soup", None, ObjectKind::Clutter);
    let mut r = |lo: f64, hi: f64| rng.uniform(lo, hi) as f32;
    for _ in 0..n {
        let c = Vec3::new(r(-5.0, 5.0), r(0.0, 3.0), r(-5.0, 5.0));
        let v = [
            c,
            c + Vec3::new(r(-0.5, 0.5), r(-0.5, 0.5), r(-0.5, 0.5)),
            c + Vec3::new(r(-0.5, 0.5), r(-0.5, 0.5), r(-0.5, 0.5)),
        ];
        b.add_triangle(o, m, v);
    }
    // Some axis-aligned boxes too: the planar, slab-edge cases of real scenes.
    for _ in 0..20 {
        let lo = Vec3::new(r(-5.0, 4.0), r(0.0, 2.0), r(-5.0, 4.0));
        b.add_box(o, m, &Affine3A::IDENTITY, lo, lo + Vec3::new(r(0.1, 1.0), r(0.1, 1.0), r(0.1, 1.0)));
    }
    b.build().unwrap()
}

/// A point drawn uniformly in the box of per-axis ranges `(lo, hi)`, x then y then z.
fn random_point(rng: &mut Rng, ranges: [(f64, f64); 3]) -> Vec3 {
    let [x, y, z] = ranges.map(|(lo, hi)| rng.uniform(lo, hi) as f32);
    Vec3::new(x, y, z)
}

/// Seeded rays through the scene's volume; every 10th is axis-aligned, as zero direction
/// components stress the slab test.
fn random_rays(seed: u64, n: usize) -> Vec<Ray> {
    let mut rng = Rng::new(seed);
    (0..n)
        .map(|k| {
            let origin = random_point(&mut rng, [(-6.0, 6.0), (-1.0, 4.0), (-6.0, 6.0)]);
            let dir = if k % 10 == 0 {
                [Vec3::X, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_X][k / 10 % 4]
            } else {
                let target = random_point(&mut rng, [(-5.0, 5.0), (0.0, 3.0), (-5.0, 5.0)]);
                (target - origin).normalize()
            };
            Ray { origin, dir }
        })
        .collect()
}

#[test]
fn seeded_bvh_equals_brute_force() {
    for seed in 0..4 {
        let scene = random_scene(seed, 300 + 200 * seed as usize);
        let bvh = Bvh::build(&scene);
        assert_eq!(bvh.triangle_count(), scene.triangles.len());
        let mut hits = 0;
        for (k, ray) in random_rays(100 + seed, 3000).iter().enumerate() {
            let a = bvh.cast(ray, 0.0, 100.0);
            let b = bvh.cast_brute_force(ray, 0.0, 100.0);
            match (a, b) {
                (Some(a), Some(b)) => {
                    hits += 1;
                    assert!((a.t - b.t).abs() < 1e-4, "seed {seed} ray {k}: {a:?} vs {b:?}");
                }
                (None, None) => {}
                _ => panic!("seed {seed} ray {k}: bvh {a:?} brute force {b:?}"),
            }
        }
        assert!(hits > 1000, "too few hits to mean anything: {hits}");
    }
}

#[test]
fn seeded_wide_traversal_equals_the_binary_one_bit_for_bit() {
    for seed in 0..4 {
        let scene = random_scene(seed, 300 + 200 * seed as usize);
        let binary = BinaryBvh::build(&scene);
        let wide = Bvh::from_binary(&binary);
        assert!(wide.node_count() < binary.node_count() / 2, "{} {}", wide.node_count(), binary.node_count());
        for (k, ray) in random_rays(200 + seed, 3000).iter().enumerate() {
            for (t_min, t_max) in [(0.0, 100.0), (1e-4, 100.0), (0.5, 3.0)] {
                let a = wide.cast(ray, t_min, t_max);
                let b = binary.cast(ray, t_min, t_max);
                let bits =
                    |h: Option<Hit>| h.map(|h| (h.t.to_bits(), h.triangle, h.u.to_bits(), h.v.to_bits()));
                assert_eq!(bits(a), bits(b), "seed {seed} ray {k} in ({t_min}, {t_max})");
            }
        }
    }
}

#[test]
fn tiny_scenes_cast_through_a_single_leaf() {
    let mut b = SceneBuilder::new("one");
    let m = b.material(Material::solid_srgb([1, 2, 3]));
    let o = b.object("t", None, ObjectKind::Clutter);
    b.add_triangle(o, m, [Vec3::ZERO, Vec3::X, Vec3::Y]);
    let one = Bvh::build(&b.build().unwrap());
    assert_eq!(one.node_count(), 1);
    let ray = Ray { origin: Vec3::new(0.2, 0.2, 1.0), dir: Vec3::NEG_Z };
    let hit = one.cast(&ray, 0.0, 10.0).unwrap();
    assert_eq!((hit.t, hit.triangle), (1.0, 0));
    assert!(one.cast(&ray, 0.0, 0.5).is_none());
    // Unused slots are unreachable within a finite range and harmless without one.
    assert_eq!(one.cast(&ray, 0.0, f32::INFINITY), Some(hit));
    let away = Ray { origin: Vec3::new(0.2, 0.2, 1.0), dir: Vec3::ONE.normalize() };
    assert_eq!(one.cast(&away, 0.0, f32::INFINITY), None);
}

#[test]
fn t_range_is_respected() {
    let scene = random_scene(9, 200);
    let bvh = Bvh::build(&scene);
    let ray = Ray { origin: Vec3::new(-6.0, 1.0, 0.0), dir: Vec3::X };
    if let Some(h) = bvh.cast(&ray, 0.0, 100.0) {
        assert!(bvh.cast(&ray, 0.0, h.t * 0.999).is_none());
        let later = bvh.cast(&ray, h.t + 1e-3, 100.0);
        assert_eq!(later.map(|x| x.t), bvh.cast_brute_force(&ray, h.t + 1e-3, 100.0).map(|x| x.t));
    }
}

#[test]
fn the_traversal_stack_bound_holds() {
    for seed in 0..4 {
        let bvh = Bvh::build(&random_scene(seed, 2000));
        assert!(bvh.stack_needed > 0 && bvh.stack_needed <= STACK, "{}", bvh.stack_needed);
    }
}

/// Rays that start on box faces and run along them (0 × ∞ in the slab test). The navigability
/// grid's rays on `two_rooms` once reached a node whose slots passed while both its groups
/// failed, and the traversal indexed past its empty visiting order; these are rays of that kind.
#[test]
fn rays_along_box_faces_agree_with_the_binary_traversal() {
    let scene = crate::scenes::two_rooms(0.9);
    let binary = BinaryBvh::build(&scene);
    let wide = Bvh::from_binary(&binary);
    let dirs = [Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z];
    let mut checked = 0;
    for i in -2..=14 {
        for j in -2..=14 {
            for y in [-0.1f32, 0.0, 0.5, 2.5, 2.6] {
                let origin = Vec3::new(i as f32 * 0.5, y, j as f32 * 0.25);
                for dir in dirs {
                    let ray = Ray { origin, dir };
                    for t_min in [0.0, 1e-4] {
                        let bits = |h: Option<Hit>| h.map(|h| (h.t.to_bits(), h.triangle));
                        assert_eq!(
                            bits(wide.cast(&ray, t_min, 20.0)),
                            bits(binary.cast(&ray, t_min, 20.0)),
                            "{ray:?} from {t_min}"
                        );
                        checked += 1;
                    }
                }
            }
        }
    }
    assert!(checked > 10_000);
}

/// `a` is the binary traversal's hit or, at exactly the same distance, another triangle that the
/// ray hits there too (the packet may visit equally near leaves in another order).
fn same_or_tie(bvh: &BinaryBvh, ray: &Ray, a: Option<Hit>, b: Option<Hit>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(a), Some(b)) if a.t.to_bits() == b.t.to_bits() => {
            a.triangle == b.triangle || {
                let i = bvh.original.iter().position(|&t| t == a.triangle).unwrap();
                let (o, d) = (Vec3A::from(ray.origin), Vec3A::from(ray.dir));
                moller_trumbore(o, d, bvh.tris[i][0], bvh.tris[i][1], bvh.tris[i][2]).map(|h| h.0.to_bits())
                    == Some(a.t.to_bits())
            }
        }
        _ => false,
    }
}

/// Fans of `n` rays from one seeded origin: a coherent bundle (neighbouring directions, as a
/// panorama's tile) or scattered ones, every 7th along an axis.
fn random_fans(seed: u64, fans: usize, n: usize) -> Vec<(Vec3, Vec<Vec3>)> {
    let mut rng = Rng::new(seed);
    (0..fans)
        .map(|f| {
            let origin = random_point(&mut rng, [(-6.0, 6.0), (-1.0, 4.0), (-6.0, 6.0)]);
            let centre = random_point(&mut rng, [(-1.0, 1.0), (-1.0, 1.0), (-1.0, 1.0)]);
            let spread = if f % 2 == 0 { 0.03 } else { 1.0 };
            let dirs = (0..n)
                .map(|k| {
                    if (f + k) % 7 == 0 {
                        return [Vec3::X, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_X][k % 4];
                    }
                    let jitter = random_point(&mut rng, [(-1.0, 1.0), (-1.0, 1.0), (-1.0, 1.0)]);
                    (centre + spread * jitter).normalize_or(Vec3::Y)
                })
                .collect();
            (origin, dirs)
        })
        .collect()
}

#[test]
fn seeded_packets_find_every_rays_own_hit() {
    for seed in 0..4 {
        let scene = random_scene(seed, 300 + 200 * seed as usize);
        let binary = BinaryBvh::build(&scene);
        let mut hits_seen = 0;
        for n in [1, 3, 4] {
            for (origin, dirs) in random_fans(300 + seed, 800, n) {
                for (t_min, t_max) in [(0.0, 100.0), (1e-4, 100.0), (0.5, 3.0)] {
                    let mut hits = vec![Some(Hit { t: -1.0, triangle: 0, u: 0.0, v: 0.0 }); n];
                    binary.cast_packet::<1>(origin, &dirs, t_min, t_max, &mut hits);
                    for (dir, hit) in dirs.iter().zip(&hits) {
                        let ray = Ray { origin, dir: *dir };
                        let reference = binary.cast(&ray, t_min, t_max);
                        assert!(
                            same_or_tie(&binary, &ray, *hit, reference),
                            "seed {seed} {ray:?} in ({t_min}, {t_max}): packet {hit:?}, ray {reference:?}"
                        );
                        hits_seen += usize::from(hit.is_some());
                    }
                }
            }
        }
        assert!(hits_seen > 1000, "too few hits to mean anything: {hits_seen}");
    }
}

#[test]
fn fans_through_the_tree_equal_its_rays_and_an_empty_fan_is_fine() {
    let scene = random_scene(5, 600);
    let bvh = Bvh::build(&scene);
    for (origin, dirs) in random_fans(77, 50, 37) {
        let mut hits = vec![None; dirs.len()];
        bvh.cast_fan(origin, &dirs, 1e-4, 100.0, &mut hits);
        for (dir, hit) in dirs.iter().zip(&hits) {
            let ray = Ray { origin, dir: *dir };
            assert!(same_or_tie(&bvh.binary, &ray, *hit, bvh.cast(&ray, 1e-4, 100.0)), "{ray:?}");
        }
    }
    bvh.cast_fan(Vec3::ZERO, &[], 0.0, 1.0, &mut []);
}

/// Fans of axis-aligned rays from points on box faces: every lane's slab test meets 0 × ∞.
#[test]
fn packets_along_box_faces_agree_with_the_binary_traversal() {
    let scene = crate::scenes::two_rooms(0.9);
    let binary = BinaryBvh::build(&scene);
    let dirs = [Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z];
    let mut checked = 0;
    for i in -2..=14 {
        for j in -2..=14 {
            for y in [-0.1f32, 0.0, 0.5, 2.5, 2.6] {
                let origin = Vec3::new(i as f32 * 0.5, y, j as f32 * 0.25);
                for fan in [&dirs[..4], &dirs[2..]] {
                    let mut hits = [None; 4];
                    binary.cast_packet::<1>(origin, fan, 1e-4, 20.0, &mut hits);
                    for (dir, hit) in fan.iter().zip(hits) {
                        let ray = Ray { origin, dir: *dir };
                        assert!(same_or_tie(&binary, &ray, hit, binary.cast(&ray, 1e-4, 20.0)), "{ray:?}");
                        checked += 1;
                    }
                }
            }
        }
    }
    assert!(checked > 10_000);
}
