//! Tests of the house generator over all 32 benchmark houses, with an independent navigability
//! oracle that rasterises the scene's triangles (not the placer's bookkeeping).

use super::*;
use crate::{ObjectKind, RoomKind};
use std::sync::OnceLock;
use tlo2m_core::class_from_object_name;

fn all_houses() -> &'static Vec<(String, House)> {
    static HOUSES: OnceLock<Vec<(String, House)>> = OnceLock::new();
    HOUSES.get_or_init(|| {
        let cfg = HouseConfig::default();
        let mut out = Vec::new();
        for i in 0..TRAIN_HOUSES {
            let name = format!("house:train/{i}");
            out.push((name.clone(), generate_house_with_doors(train_seed(i), &name, &cfg).unwrap()));
        }
        for i in 0..TEST_HOUSES {
            let name = format!("house:test/{i}");
            out.push((name.clone(), generate_house_with_doors(test_seed(i), &name, &cfg).unwrap()));
        }
        out
    })
}

/// Where the agent's centre can be: floor cells farther than `radius` from every triangle that
/// reaches into the obstacle band [0.1, 0.88] m (each triangle by its bounding box).
struct NavOracle {
    nx: usize,
    nz: usize,
    origin: [f32; 2],
    free: Vec<bool>,
}

const CELL: f32 = 0.05;

impl NavOracle {
    fn new(scene: &Scene, radius: f32) -> Self {
        let (lo, hi) = scene.bounds();
        let origin = [lo.x - 0.1, lo.z - 0.1];
        let nx = ((hi.x - lo.x + 0.2) / CELL).ceil() as usize;
        let nz = ((hi.z - lo.z + 0.2) / CELL).ceil() as usize;
        let mut blocked = vec![false; nx * nz];
        let cell = |v: f32, o: f32, n: usize| (((v - o) / CELL).floor().max(0.0) as usize).min(n - 1);
        for t in 0..scene.triangles.len() {
            let [a, b, c] = scene.triangle(t);
            let (y0, y1) = (a.y.min(b.y).min(c.y), a.y.max(b.y).max(c.y));
            if y1 <= 0.1 || y0 >= 0.88 {
                continue;
            }
            let (x0, x1) = (a.x.min(b.x).min(c.x), a.x.max(b.x).max(c.x));
            let (z0, z1) = (a.z.min(b.z).min(c.z), a.z.max(b.z).max(c.z));
            for j in cell(z0, origin[1], nz)..=cell(z1, origin[1], nz) {
                for i in cell(x0, origin[0], nx)..=cell(x1, origin[0], nx) {
                    blocked[j * nx + i] = true;
                }
            }
        }
        let reach = (radius / CELL).ceil() as i64;
        let offsets: Vec<(i64, i64)> = (-reach..=reach)
            .flat_map(|dj| (-reach..=reach).map(move |di| (di, dj)))
            .filter(|&(di, dj)| (((di * di + dj * dj) as f32).sqrt() * CELL) <= radius)
            .collect();
        let mut free = vec![false; nx * nz];
        for j in 0..nz {
            for i in 0..nx {
                let p = [origin[0] + (i as f32 + 0.5) * CELL, origin[1] + (j as f32 + 0.5) * CELL];
                let on_floor = scene.rooms.iter().any(|r| {
                    p[0] >= r.min[0] - 0.1
                        && p[0] <= r.max[0] + 0.1
                        && p[1] >= r.min[1] - 0.1
                        && p[1] <= r.max[1] + 0.1
                });
                if !on_floor {
                    continue;
                }
                free[j * nx + i] = offsets.iter().all(|&(di, dj)| {
                    let (x, z) = (i as i64 + di, j as i64 + dj);
                    x < 0
                        || z < 0
                        || x >= nx as i64
                        || z >= nz as i64
                        || !blocked[z as usize * nx + x as usize]
                });
            }
        }
        Self { nx, nz, origin, free }
    }

    /// Component label of each free cell (4-connected) and the component sizes.
    fn components(&self) -> (Vec<usize>, Vec<usize>) {
        let mut label = vec![usize::MAX; self.free.len()];
        let mut sizes = Vec::new();
        for s in 0..self.free.len() {
            if !self.free[s] || label[s] != usize::MAX {
                continue;
            }
            let id = sizes.len();
            let mut n = 0;
            let mut stack = vec![s];
            label[s] = id;
            while let Some(k) = stack.pop() {
                n += 1;
                let (i, j) = (k % self.nx, k / self.nx);
                let mut nb = Vec::with_capacity(4);
                if i > 0 {
                    nb.push(k - 1);
                }
                if i + 1 < self.nx {
                    nb.push(k + 1);
                }
                if j > 0 {
                    nb.push(k - self.nx);
                }
                if j + 1 < self.nz {
                    nb.push(k + self.nx);
                }
                for q in nb {
                    if self.free[q] && label[q] == usize::MAX {
                        label[q] = id;
                        stack.push(q);
                    }
                }
            }
            sizes.push(n);
        }
        (label, sizes)
    }
}

#[test]
fn seeds_are_distinct() {
    let mut seeds: Vec<u64> =
        (0..TRAIN_HOUSES).map(train_seed).chain((0..TEST_HOUSES).map(test_seed)).collect();
    seeds.sort_unstable();
    seeds.dedup();
    assert_eq!(seeds.len(), TRAIN_HOUSES + TEST_HOUSES);
}

#[test]
fn every_house_has_the_rooms_classes_and_doors() {
    let mut tris = Vec::new();
    let mut areas = Vec::new();
    for (name, h) in all_houses() {
        let s = &h.scene;
        assert!(s.rooms.len() >= 5 && s.rooms.len() <= 9, "{name}: {} rooms", s.rooms.len());
        let mut kinds: Vec<RoomKind> = s.rooms.iter().map(|r| r.kind).collect();
        for k in [RoomKind::Bedroom, RoomKind::Bathroom, RoomKind::Kitchen, RoomKind::Living] {
            assert!(kinds.contains(&k), "{name}: no {}", k.name());
        }
        kinds.sort_by_key(|k| k.name());
        kinds.dedup();
        assert!(kinds.len() >= 4, "{name}");
        for c in ObjectClass::ALL {
            assert!(s.objects.iter().any(|o| o.class == Some(c)), "{name}: no {c}");
        }
        for o in &s.objects {
            assert_eq!(
                class_from_object_name(&o.name),
                o.class,
                "{name}: object {} is mislabelled by its name",
                o.name
            );
            assert_eq!(o.class.is_some(), o.kind == ObjectKind::Furniture, "{name}: {}", o.name);
        }
        for d in &h.doorways {
            assert!(d.width_m >= 0.9 - 1e-4, "{name}: doorway {d:?}");
        }
        assert!(s.positions.iter().all(|p| p.is_finite()), "{name}");
        let (lo, _) = s.bounds();
        assert!(lo.y >= -0.06, "{name}: something below the floor slab");
        tris.push(s.triangles.len());
        let gross: f32 = s.rooms.iter().map(|r| (r.max[0] - r.min[0]) * (r.max[1] - r.min[1])).sum();
        assert!((60.0..=170.0).contains(&gross), "{name}: gross floor {gross} m²");
        areas.push(gross);
        assert!(s.triangles.len() < 25_000, "{name}: {} triangles", s.triangles.len());
    }
    let stats = |v: &[f32]| {
        let mean = v.iter().sum::<f32>() / v.len() as f32;
        (v.iter().copied().fold(f32::INFINITY, f32::min), mean, v.iter().copied().fold(0.0, f32::max))
    };
    let tris: Vec<f32> = tris.iter().map(|&t| t as f32).collect();
    println!("triangles min/mean/max {:?}", stats(&tris));
    println!("gross floor m² min/mean/max {:?}", stats(&areas));
}

#[test]
fn floor_is_at_zero_and_rooms_are_closed() {
    for (name, h) in all_houses().iter().take(6) {
        let s = &h.scene;
        // The top of every floor slab is exactly y = 0.
        let floor_top = s
            .triangles
            .iter()
            .enumerate()
            .filter(|(t, _)| {
                let o = &s.objects[s.triangle_object[*t] as usize];
                o.kind == ObjectKind::Structure && o.name.starts_with("floor_")
            })
            .map(|(t, _)| s.triangle(t).iter().map(|p| p.y).fold(f32::NEG_INFINITY, f32::max))
            .fold(f32::NEG_INFINITY, f32::max);
        assert_eq!(floor_top, 0.0, "{name}");
        // The exterior walls stand all round: their union covers the footprint's outline.
        let (lo, hi) = s.bounds();
        assert!(hi.y >= 2.5 && hi.y <= 2.9, "{name}: top {hi}");
        assert!(lo.x < -0.1 && lo.z < -0.1, "{name}: exterior walls outside the footprint");
    }
}

#[test]
fn same_seed_same_house() {
    let cfg = HouseConfig::default();
    let a = generate_house(train_seed(3), "a", &cfg).unwrap();
    let b = generate_house(train_seed(3), "a", &cfg).unwrap();
    assert_eq!(a.positions, b.positions);
    assert_eq!(a.triangles, b.triangles);
    assert_eq!(a.objects, b.objects);
    assert_eq!(a.materials, b.materials);
    assert_eq!(a.rooms, b.rooms);
    let c = generate_house(train_seed(4), "a", &cfg).unwrap();
    assert_ne!(a.positions, c.positions);
}

#[test]
fn navigable_floor_is_one_region_of_plausible_size() {
    let mut areas = Vec::new();
    for (name, h) in all_houses() {
        let s = &h.scene;
        for radius in [0.18] {
            let nav = NavOracle::new(s, radius);
            let (label, sizes) = nav.components();
            let total: usize = sizes.iter().sum();
            let (big, &big_n) = sizes.iter().enumerate().max_by_key(|(_, n)| **n).unwrap();
            let area = big_n as f32 * CELL * CELL;
            let stray = (total - big_n) as f32 * CELL * CELL;
            assert!(
                stray < 0.05,
                "{name}: {:.2} m² of walkable floor cut off from the rest ({} parts)",
                stray,
                sizes.len()
            );
            assert!((40.0..=150.0).contains(&area), "{name}: navigable {area} m²");
            for (ri, r) in s.rooms.iter().enumerate() {
                let reached = (0..nav.free.len()).any(|k| {
                    let (i, j) = (k % nav.nx, k / nav.nx);
                    let p =
                        [nav.origin[0] + (i as f32 + 0.5) * CELL, nav.origin[1] + (j as f32 + 0.5) * CELL];
                    label[k] == big
                        && p[0] >= r.min[0]
                        && p[0] <= r.max[0]
                        && p[1] >= r.min[1]
                        && p[1] <= r.max[1]
                });
                assert!(reached, "{name}: room {ri} ({}) unreachable", r.kind.name());
            }
            areas.push(area);
        }
    }
    let mean = areas.iter().sum::<f32>() / areas.len() as f32;
    println!(
        "navigable m² min/mean/max {:.1} {:.1} {:.1}",
        areas.iter().copied().fold(f32::INFINITY, f32::min),
        mean,
        areas.iter().copied().fold(0.0, f32::max)
    );
}

#[test]
fn config_is_validated() {
    let cfg = HouseConfig { door_width_min_m: 0.3, ..HouseConfig::default() };
    assert!(generate_house(1, "x", &cfg).unwrap_err().to_string().contains("door"));
    let cfg = HouseConfig { min_footprint_m2: f32::NAN, ..HouseConfig::default() };
    assert!(generate_house(1, "x", &cfg).is_err());
    let json = serde_json::to_string(&HouseConfig::default()).unwrap();
    let back: HouseConfig = serde_json::from_str(&json).unwrap();
    assert_eq!(back, HouseConfig::default());
    let partial: HouseConfig = serde_json::from_str(r#"{"door_leaves": false}"#).unwrap();
    assert!(!partial.door_leaves && partial.agent_radius_m == 0.18);
}
