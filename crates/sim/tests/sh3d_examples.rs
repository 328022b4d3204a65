//! Sweet Home 3D's nine example homes, when `scripts/setup-sh3d.sh` has installed them: each
//! imports, has walls, floors and classed furniture, and has a navigable floor. Without the
//! package the tests say so and pass.

use std::collections::BTreeMap;
use tlo2m_sim::import::sh3d::{EXAMPLE_HOMES, Sh3dOptions, import_example_home, sh3d_install_dir};
use tlo2m_sim::{Bvh, NavGrid, NavGridConfig, ObjectKind};

fn installed() -> bool {
    let jar = sh3d_install_dir().join("sweethome3d.jar");
    if !jar.is_file() {
        eprintln!(
            "skipped: Sweet Home 3D is not installed ({} missing; run scripts/setup-sh3d.sh)",
            jar.display()
        );
    }
    jar.is_file()
}

#[test]
fn example_homes_import_with_classes_and_floors() {
    if !installed() {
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
    }
}
