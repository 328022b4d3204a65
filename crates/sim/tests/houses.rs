//! Every built-in house is one connected navigable region of 40–150 m² and contains every class.

use std::collections::BTreeSet;
use tlo2m_core::ObjectClass;
use tlo2m_sim::{Split, World};

fn check_split(split: Split) {
    let mut split_classes = BTreeSet::new();
    for name in split.scene_names() {
        let world = World::load(&name).unwrap();
        let info = world.info();
        let area = info.navigable_area_m2;
        assert!((40.0..=150.0).contains(&area), "{name}: navigable area {area:.1} m²");
        // Connected: one region where the agent can stand, and it is the navigable one.
        assert_eq!(world.nav.free_component_count(), 1, "{name}: separate standable regions");
        let standable: usize = (0..world.nav.spec().len())
            .filter(|&i| !world.nav.is_blocked_index(i) && world.nav.clearance_at_index(i) >= 0.18)
            .count();
        let main = world.nav.navigable_cells().len();
        assert!(
            main as f64 >= 0.99 * standable as f64,
            "{name}: {main} of {standable} standable cells in the main region"
        );
        // Every room of the plan is reachable: its centre area has navigable cells.
        for room in &world.scene.rooms {
            let reachable = world.nav.navigable_cells().iter().any(|&i| {
                let (c, r) = world.nav.spec().cell_from_index(i as usize);
                let (x, z) = world.nav.spec().center(c, r);
                (room.min[0] as f64..room.max[0] as f64).contains(&x)
                    && (room.min[1] as f64..room.max[1] as f64).contains(&z)
            });
            assert!(
                reachable,
                "{name}: the {} at {:?}–{:?} is not reachable",
                room.kind.name(),
                room.min,
                room.max
            );
        }
        for (class, n) in &info.objects_per_class {
            if *n > 0 {
                split_classes.insert(class.clone());
            }
        }
    }
    for c in ObjectClass::ALL {
        assert!(split_classes.contains(c.name()), "{split:?}: no {c} in any house");
    }
}

#[test]
fn train_houses_are_connected_sized_and_furnished() {
    check_split(Split::Train);
}

#[test]
fn test_houses_are_connected_sized_and_furnished() {
    check_split(Split::Test);
}
