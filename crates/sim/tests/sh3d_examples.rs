//! Sweet Home 3D's nine example homes, when `scripts/setup-sh3d.sh` has installed them: each
//! imports, has walls, floors and classed furniture, and has a navigable floor. Without the
//! package the tests say so (`SKIPPED …` on standard error) and pass, or fail where
//! `TLO2M_REQUIRE_ALL` is set.

use std::collections::BTreeMap;
use tlo2m_core::skip::skip_test;
use tlo2m_sim::import::sh3d::{
    EXAMPLE_HOMES, SH3D_SETUP_HINT, Sh3dOptions, Sh3dRoom, import_example_home, sh3d_install_dir,
};
use tlo2m_sim::{Bvh, NavGrid, NavGridConfig, ObjectKind};

fn installed(test: &str) -> bool {
    let jar = sh3d_install_dir().join("sweethome3d.jar");
    if !jar.is_file() {
        skip_test(
            test,
            &format!("Sweet Home 3D is not installed ({} missing)", jar.display()),
            SH3D_SETUP_HINT,
        );
    }
    jar.is_file()
}

#[test]
fn example_homes_import_with_classes_and_floors() {
    if !installed("example_homes_import_with_classes_and_floors") {
        return;
    }
    for home in EXAMPLE_HOMES {
        let import = import_example_home(home, &Sh3dOptions::default()).unwrap();
        let scene = &import.scene;
        let mut per_class: BTreeMap<String, usize> = BTreeMap::new();
        for o in &scene.objects {
            let key = match (o.class, o.kind) {
                (Some(c), _) => c.name().to_string(),
                (None, ObjectKind::Clutter) => "(clutter)".into(),
                (None, _) => continue,
            };
            *per_class.entry(key).or_default() += 1;
        }
        let (lo, hi) = scene.bounds();
        eprintln!(
            "sh3d:{home} level {:?} of {:?}: {} wall blocks, {} rooms, {} openings, {} pieces, {} triangles, {} warnings, bounds {lo:.2} {hi:.2}\n  {per_class:?}",
            import.level,
            import.levels,
            import.walls,
            import.rooms,
            import.openings,
            import.pieces,
            scene.triangles.len(),
            import.warnings.len()
        );
        for w in &import.warnings {
            eprintln!("  warning: {w}");
        }
        assert!(import.walls > 0 && import.rooms > 0 && import.openings > 0, "{home}");
        assert!(per_class.keys().any(|k| k != "(clutter)"), "{home}: no classed furniture");
        assert!(lo.y > -0.5 && hi.y < 12.0, "{home}: heights in metres, floor at 0");
        let bvh = Bvh::build(scene);
        let grid = NavGrid::build(scene, &bvh, NavGridConfig::default()).unwrap();
        eprintln!(
            "  navigable {:.1} m² in the largest of {} free regions",
            grid.navigable_area_m2(),
            grid.free_component_count()
        );
        assert!(grid.navigable_area_m2() > 5.0, "{home}");
        // Terraces and balconies are outdoor floors: walkable, no episode ends there.
        let outdoor_rooms = import
            .room_plans
            .iter()
            .filter(|r| {
                let n = r.name.to_lowercase();
                ["terrace", "balcony"].iter().any(|k| n.contains(k))
            })
            .count();
        assert!(scene.outdoor.len() >= outdoor_rooms, "{home}");
        eprintln!("  outdoor navigable {:.1} m²", grid.outdoor_area_m2());
        if home == "4BedroomHouse" {
            assert!(grid.outdoor_area_m2() > 50.0, "{home}: the terrace, {}", grid.outdoor_area_m2());
        }
        let indoor_m2 = grid.navigable_area_m2() - grid.outdoor_area_m2();
        assert!(indoor_m2 > 5.0, "{home}: {indoor_m2} m² indoors");
    }
}

/// A room's cells where the agent's centre fits (a free region holds them) and how many of those
/// the navigable region holds.
fn room_cells(room: &Sh3dRoom, grid: &NavGrid) -> (usize, usize) {
    let spec = *grid.spec();
    let (mut lo, mut hi) = ([f32::INFINITY; 2], [f32::NEG_INFINITY; 2]);
    for p in &room.polygon {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let c0 = ((lo[0] as f64 - spec.min_x) / spec.cell_m).floor().max(0.0) as usize;
    let r0 = ((lo[1] as f64 - spec.min_z) / spec.cell_m).floor().max(0.0) as usize;
    let c1 = (((hi[0] as f64 - spec.min_x) / spec.cell_m).ceil() as usize).min(spec.width);
    let r1 = (((hi[1] as f64 - spec.min_z) / spec.cell_m).ceil() as usize).min(spec.height);
    let (mut free, mut navigable) = (0, 0);
    for r in r0..r1 {
        for c in c0..c1 {
            let (x, z) = spec.center(c, r);
            let i = spec.index(c, r);
            if room.contains(x as f32, z as f32) && grid.component_at_index(i).is_some() {
                free += 1;
                navigable += usize::from(grid.is_navigable_index(i));
            }
        }
    }
    (free, navigable)
}

/// The free region of the free cell nearest to (x, z) within `reach_m`, if any.
fn region_near(grid: &NavGrid, x: f32, z: f32, reach_m: f64) -> Option<usize> {
    let spec = *grid.spec();
    let (c, r) = spec.cell_of(x as f64, z as f64)?;
    let k = (reach_m / spec.cell_m).ceil() as i64;
    let mut best: Option<(i64, usize)> = None;
    for dr in -k..=k {
        for dc in -k..=k {
            let (cc, rr) = (c as i64 + dc, r as i64 + dr);
            if dc * dc + dr * dr > k * k
                || cc < 0
                || rr < 0
                || cc as usize >= spec.width
                || rr as usize >= spec.height
            {
                continue;
            }
            if let Some(region) = grid.component_at_index(spec.index(cc as usize, rr as usize))
                && best.is_none_or(|(d, _)| dc * dc + dr * dr < d)
            {
                best = Some((dc * dc + dr * dr, region));
            }
        }
    }
    best.map(|(_, region)| region)
}

/// The requirement: each home is one navigable region that reaches every room with a
/// door. A room **has a door** when a doorway (a wall cut by a door, `Sh3dImport::doorways`)
/// leads from it into another room, both with a floor. A room is **reached** when the navigable
/// region holds at least half of the room's cells where the agent's centre fits (closets behind
/// sliding doors and the space under a staircase are pockets of their own), and every such
/// doorway is **passable**: the free cells nearest to its two sides (within 0.3 m) are navigable.
/// Apart may be: rooms without a floor (a stairwell, an outdoor porch drawn for its outline),
/// rooms whose only doors lead outside (a garage), and balconies and terraces behind French or
/// sliding windows, which stand on an upstand of 10 cm or more (windows to this importer).
#[test]
fn every_room_with_a_door_is_in_the_navigable_region() {
    if !installed("every_room_with_a_door_is_in_the_navigable_region") {
        return;
    }
    let mut failures = Vec::new();
    for home in EXAMPLE_HOMES {
        let import = import_example_home(home, &Sh3dOptions::default()).unwrap();
        let scene = &import.scene;
        let bvh = Bvh::build(scene);
        let grid = NavGrid::build(scene, &bvh, NavGridConfig::default()).unwrap();
        let rooms: Vec<&Sh3dRoom> = import.room_plans.iter().filter(|r| r.floor).collect();
        let in_room = |p: &[f32; 2]| rooms.iter().any(|r| r.contains(p[0], p[1]));
        let mut with_door = vec![false; rooms.len()];
        let mut passable = 0;
        let mut interior = 0;
        for d in import.doorways.iter().filter(|d| d.sides.iter().all(in_room)) {
            interior += 1;
            for (k, r) in rooms.iter().enumerate() {
                with_door[k] |= d.sides.iter().any(|p| r.contains(p[0], p[1]));
            }
            let main = Some(grid.main_component());
            if d.sides.iter().all(|p| region_near(&grid, p[0], p[1], 0.3) == main) {
                passable += 1;
            } else {
                failures.push(format!("sh3d:{home}: doorway of {} at {:?} not passable", d.door, d.center));
            }
        }
        for w in import.warnings.iter().filter(|w| w.contains("cuts no wall")) {
            failures.push(format!("sh3d:{home}: {w}"));
        }
        if with_door.iter().filter(|&&d| d).count() < 2 {
            failures.push(format!("sh3d:{home}: fewer than two rooms with a door"));
        }
        let cell_area = grid.spec().cell_m * grid.spec().cell_m;
        let mut reached = 0;
        let mut apart = Vec::new();
        for (k, room) in rooms.iter().enumerate() {
            let (free, navigable) = room_cells(room, &grid);
            if free > 0 && 2 * navigable >= free {
                reached += usize::from(with_door[k]);
            } else if with_door[k] {
                failures.push(format!(
                    "sh3d:{home}: room {:?} with a door: {:.2} of its {:.2} m² free are navigable",
                    room.name,
                    navigable as f64 * cell_area,
                    free as f64 * cell_area
                ));
            } else {
                apart.push(format!("{} ({:.1} m² free)", room.name, free as f64 * cell_area));
            }
        }
        eprintln!(
            "sh3d:{home}: navigable {:.1} m², {} free regions; rooms with a door reached {reached}/{}, doorways passable {passable}/{interior}; rooms apart without a door: {apart:?}",
            grid.navigable_area_m2(),
            grid.free_component_count(),
            with_door.iter().filter(|&&d| d).count(),
        );
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
