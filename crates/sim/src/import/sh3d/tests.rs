//! Tests of the Sweet Home 3D importer on small homes written here: walls, openings, rooms,
//! furniture and their classes, levels, arc walls, and the errors of malformed files.

use super::*;
use crate::import::DEFAULT_COLOR;
use crate::import::polygon::{polygon_area, triangulate};
use crate::import::temp_path;
use crate::import::zipfile::write_zip;
use crate::scene::ObjectKind;
use glam::{Vec2, Vec3};
use tlo2m_core::ObjectClass;

/// Two 3 m × 3 m rooms side by side along X (plan cm), four outer walls, a middle wall at
/// x = 300 with a door, a window in the north wall, and a chair (a unit-cube OBJ with two
/// materials, one recoloured by the home).
const HOME_XML: &str = r#"<?xml version='1.0'?>
<home version='7000' name='test.sh3d' wallHeight='250.0'>
  <wall id='w0' wallAtEnd='w1' wallAtStart='w3' xStart='0' yStart='0' xEnd='600' yEnd='0' thickness='10' height='250'/>
  <wall id='w1' wallAtStart='w0' wallAtEnd='w2' xStart='600' yStart='0' xEnd='600' yEnd='300' thickness='10'/>
  <wall id='w2' wallAtStart='w1' wallAtEnd='w3' xStart='600' yStart='300' xEnd='0' yEnd='300' thickness='10' leftSideColor='FF808080'/>
  <wall id='w3' wallAtStart='w2' wallAtEnd='w0' xStart='0' yStart='300' xEnd='0' yEnd='0' thickness='10'/>
  <wall id='mid' xStart='300' yStart='0' xEnd='300' yEnd='300' thickness='10'/>
  <room name='Kitchen' floorColor='FF6F6F6F'>
    <point x='5' y='5'/><point x='295' y='5'/><point x='295' y='295'/><point x='5' y='295'/>
  </room>
  <room name='Living room'>
    <point x='305' y='5'/><point x='595' y='5'/><point x='595' y='295'/><point x='305' y='295'/>
  </room>
  <doorOrWindow catalogId='eTeks#door' name='Door' model='door.obj' x='300' y='150' angle='1.5707964' width='90' depth='12' height='208'/>
  <doorOrWindow catalogId='eTeks#window' name='Window' model='cube.obj' x='150' y='0' elevation='100' width='80' depth='12' height='100'/>
  <pieceOfFurniture catalogId='eTeks#armchair' name='Armchair' model='models/cube.obj' x='450' y='150' angle='0.5' width='80' depth='90' height='85' modelMirrored='true'>
    <material name='seat' color='FFFF0000'/>
  </pieceOfFurniture>
  <pieceOfFurniture catalogId='eTeks#bookcase' name='Bookcase' model='models/cube.obj' x='100' y='250' elevation='20' width='100' depth='40' height='180' color='FF0000FF'/>
</home>
"#;

/// A unit cube in two material groups; `seat` has no library (Sweet Home 3D's way).
const CUBE_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
g body\nusemtl seat\nf 1 2 3 4\nf 5 6 7 8\nusemtl frame\nf 1 2 6 5\nf 4 3 7 8\nf 1 4 8 5\nf 2 3 7 6\n";

/// A door in the unit cube (width X, height Y, depth Z), as Sweet Home 3D's models are: a
/// frame of two jambs and a head, and a leaf named as a part that opens.
fn door_obj() -> String {
    let boxes = [
        ("frame", [0.0, 0.0, 0.0], [0.05, 1.0, 1.0]),
        ("frame", [0.95, 0.0, 0.0], [1.0, 1.0, 1.0]),
        ("frame", [0.05, 0.95, 0.0], [0.95, 1.0, 1.0]),
        ("sweethome3d_opening_on_hinge_1_door", [0.05, 0.0, 0.4], [0.95, 0.95, 0.6]),
    ];
    let mut out = String::new();
    for (k, (group, lo, hi)) in boxes.iter().enumerate() {
        out.push_str(&format!("g {group}\n"));
        for i in 0..8 {
            let c = |a: usize| if i >> a & 1 == 0 { lo[a] } else { hi[a] };
            out.push_str(&format!("v {} {} {}\n", c(0), c(1), c(2)));
        }
        let o = 8 * k + 1;
        for f in [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]] {
            out.push_str(&format!("f {} {} {} {}\n", o + f[0], o + f[1], o + f[2], o + f[3]));
        }
    }
    out
}

fn write_home(stem: &str, entries: &[(&str, &[u8], bool)]) -> PathBuf {
    let path = temp_path(stem, "sh3d");
    std::fs::write(&path, write_zip(entries)).unwrap();
    path
}

fn good_home() -> PathBuf {
    write_home(
        "good",
        &[
            ("Home.xml", HOME_XML.as_bytes(), true),
            ("models/cube.obj", CUBE_OBJ.as_bytes(), false),
            ("cube.obj", CUBE_OBJ.as_bytes(), true),
            ("door.obj", door_obj().as_bytes(), true),
        ],
    )
}

fn objects_of(scene: &Scene, f: impl Fn(&crate::SceneObject) -> bool) -> Vec<usize> {
    (0..scene.objects.len()).filter(|&i| f(&scene.objects[i])).collect()
}

#[test]
fn minimal_home_imports() {
    let path = good_home();
    let import = import_sh3d(&path, &Sh3dOptions::default()).unwrap();
    let scene = &import.scene;
    assert_eq!(scene.name, path.display().to_string());
    assert_eq!(import.rooms, 2);
    // The door cuts the middle wall (2 blocks beside it, 1 lintel); the window cuts the
    // north wall (2 beside, 1 below, 1 above); the other three walls are one block each.
    assert_eq!(import.openings, 2);
    assert_eq!(import.walls, 3 + 4 + 3);
    assert_eq!(import.pieces, 4, "door (its frame), window, armchair, bookcase");
    assert!(import.warnings.is_empty(), "{:?}", import.warnings);

    let chairs = objects_of(scene, |o| o.class == Some(ObjectClass::Chair));
    assert_eq!(chairs.len(), 1);
    assert_eq!(scene.objects[chairs[0]].kind, ObjectKind::Furniture);
    let bookcase = objects_of(scene, |o| o.name.starts_with("Bookcase"));
    assert_eq!(scene.objects[bookcase[0]].kind, ObjectKind::Clutter);
    assert_eq!(scene.objects[bookcase[0]].class, None);
    let window = objects_of(scene, |o| o.name.starts_with("Window"));
    assert_eq!(scene.objects[window[0]].kind, ObjectKind::Structure);
    // The door keeps its frame (3 boxes), not its leaf.
    let door = objects_of(scene, |o| o.name.starts_with("Door"));
    assert_eq!(scene.objects[door[0]].kind, ObjectKind::Structure);
    let door_tris = (0..scene.triangles.len()).filter(|&t| scene.triangle_object[t] as usize == door[0]);
    assert_eq!(door_tris.count(), 3 * 12);
    assert_eq!(import.doorways.len(), 1);
    let d = &import.doorways[0];
    assert!((d.center[0] - 3.0).abs() < 1e-4 && (d.center[1] - 1.5).abs() < 1e-4, "{d:?}");
    assert!((d.width_m - 0.9).abs() < 1e-4, "{d:?}");
    for room in &import.room_plans {
        assert_eq!(d.sides.iter().filter(|p| room.contains(p[0], p[1])).count(), 1, "{d:?}");
    }
    assert!(!import.room_plans[0].contains(4.0, 1.0) && import.room_plans[1].contains(4.0, 1.0));

    // Metres, Y up, floor at 0; the plan's 600 × 300 cm (plus half-walls) spans X and Z,
    // and the 12 cm deep window model sticks out of the 10 cm north wall by 1 cm.
    let (lo, hi) = scene.bounds();
    assert!((lo.x + 0.05).abs() < 1e-4 && (hi.x - 6.05).abs() < 1e-4, "{lo} {hi}");
    assert!((lo.z + 0.06).abs() < 1e-4 && (hi.z - 3.05).abs() < 1e-4, "{lo} {hi}");
    assert!(lo.y.abs() < 1e-6 && (hi.y - 2.5).abs() < 1e-4, "{lo} {hi}");

    // The chair: 80 × 85 × 90 cm scaled, standing on the floor around (4.5, 1.5).
    let tris = |o: usize| (0..scene.triangles.len()).filter(move |&t| scene.triangle_object[t] as usize == o);
    let mut clo = Vec3::splat(f32::INFINITY);
    let mut chi = Vec3::splat(f32::NEG_INFINITY);
    for t in tris(chairs[0]) {
        for v in scene.triangle(t) {
            clo = clo.min(v);
            chi = chi.max(v);
        }
    }
    assert!(clo.y.abs() < 1e-5 && (chi.y - 0.85).abs() < 1e-5, "{clo} {chi}");
    let c = (clo + chi) / 2.0;
    assert!((c.x - 4.5).abs() < 1e-4 && (c.z - 1.5).abs() < 1e-4, "{c}");
    // The `seat` material is recoloured red by the home; `frame` keeps the default grey.
    let colors: Vec<[f32; 3]> =
        tris(chairs[0]).map(|t| scene.materials[scene.triangle_material[t] as usize].color).collect();
    assert!(colors.contains(&[1.0, 0.0, 0.0]) && colors.contains(&DEFAULT_COLOR), "{colors:?}");
    // The bookcase's `color` paints all of it, 20 cm above the floor.
    assert!(
        tris(bookcase[0])
            .all(|t| scene.materials[scene.triangle_material[t] as usize].color == [0.0, 0.0, 1.0])
    );

    // The doorway is open: a ray along X at 1 m height crosses the middle wall at z = 1.5
    // but not at z = 0.5.
    let bvh = crate::Bvh::build(scene);
    let hit = |z: f32| bvh.cast(&crate::Ray { origin: Vec3::new(1.0, 1.0, z), dir: Vec3::X }, 0.0, 10.0);
    assert!(hit(1.5).is_none_or(|h| h.t > 3.0), "the door is cut and open");
    assert!(hit(0.5).is_some_and(|h| (h.t - 1.95).abs() < 1e-3), "the wall stands beside it");
    assert!(hit(1.07).is_some_and(|h| (h.t - 1.94).abs() < 1e-3), "the frame's jamb (12 cm deep)");

    // The two rooms are one navigable region through the door.
    let grid = crate::NavGrid::build(scene, &bvh, crate::NavGridConfig::default()).unwrap();
    assert!(grid.is_navigable(1.5, 1.5) && grid.is_navigable(4.0, 0.6), "both rooms navigable");
    std::fs::remove_file(&path).ok();
}

#[test]
fn bare_home_xml_reads_models_beside_it() {
    let dir = temp_path("bare", "d");
    std::fs::create_dir_all(dir.join("models")).unwrap();
    let xml = dir.join("Home.xml");
    std::fs::write(&xml, HOME_XML).unwrap();
    std::fs::write(dir.join("models/cube.obj"), CUBE_OBJ).unwrap();
    std::fs::write(dir.join("cube.obj"), CUBE_OBJ).unwrap();
    let scene = crate::import::load_scene_file(&xml).unwrap();
    assert_eq!(objects_of(&scene, |o| o.class == Some(ObjectClass::Chair)).len(), 1);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn corrupt_zip_is_an_error_naming_the_file() {
    let mut bytes = std::fs::read(good_home()).unwrap();
    let n = bytes.len();
    bytes.truncate(n - 30);
    let path = temp_path("corrupt", "sh3d");
    std::fs::write(&path, &bytes).unwrap();
    let err = load_sh3d(&path).unwrap_err().to_string();
    assert!(err.contains(&path.display().to_string()) && err.contains("zip"), "{err}");

    let no_home = write_home("nohome", &[("Home", b"\xac\xed", false)]);
    let err = load_sh3d(&no_home).unwrap_err().to_string();
    assert!(err.contains("no Home.xml"), "{err}");
    std::fs::remove_file(&path).ok();
    std::fs::remove_file(&no_home).ok();
}

#[test]
fn missing_attributes_and_bad_xml_name_file_and_line() {
    let bad = HOME_XML.replace("xStart='600' yStart='0'", "yStart='0'");
    let path = write_home("noattr", &[("Home.xml", bad.as_bytes(), true)]);
    let err = load_sh3d(&path).unwrap_err().to_string();
    assert!(
        err.contains(&path.display().to_string()) && err.contains("line 4") && err.contains("xStart"),
        "{err}"
    );
    let bad = HOME_XML.replace("width='80' depth='90'", "depth='90'");
    let path2 = write_home("nowidth", &[("Home.xml", bad.as_bytes(), true)]);
    let err = load_sh3d(&path2).unwrap_err().to_string();
    assert!(err.contains("width") && err.contains("pieceOfFurniture"), "{err}");
    let path3 = write_home("badxml", &[("Home.xml", b"<home><wall></home>", true)]);
    let err = load_sh3d(&path3).unwrap_err().to_string();
    assert!(err.contains("not valid XML"), "{err}");
    let bad = HOME_XML.replace("angle='0.5'", "angle='NaN'");
    let path4 = write_home("nan", &[("Home.xml", bad.as_bytes(), true)]);
    assert!(load_sh3d(&path4).unwrap_err().to_string().contains("not a finite number"));
    for p in [path, path2, path3, path4] {
        std::fs::remove_file(&p).ok();
    }
}

#[test]
fn missing_model_skips_the_piece_with_a_warning() {
    // No jar is consulted for names it does not hold; `models/cube.obj` is absent.
    let path = write_home(
        "nomodel",
        &[
            ("Home.xml", HOME_XML.as_bytes(), true),
            ("cube.obj", CUBE_OBJ.as_bytes(), true),
            ("door.obj", door_obj().as_bytes(), true),
        ],
    );
    let import = import_sh3d(&path, &Sh3dOptions::default()).unwrap();
    assert_eq!(import.pieces, 2, "only the door and the window");
    assert_eq!(import.warnings.len(), 2, "{:?}", import.warnings);
    assert!(
        import.warnings[0].contains("models/cube.obj not found") && import.warnings[0].contains("Armchair")
    );
    // The scene carries them, so that `scene info` and the commands that load it say so.
    assert_eq!(import.scene.warnings, import.warnings);
    let broken = write_home(
        "badmodel",
        &[
            ("Home.xml", HOME_XML.as_bytes(), true),
            ("cube.obj", CUBE_OBJ.as_bytes(), true),
            ("door.obj", door_obj().as_bytes(), true),
            ("models/cube.obj", b"v 0 0 0\nf 1 2 3\n", true),
        ],
    );
    let import = import_sh3d(&broken, &Sh3dOptions::default()).unwrap();
    assert_eq!(import.warnings.len(), 2, "{:?}", import.warnings);
    std::fs::remove_file(&path).ok();
    std::fs::remove_file(&broken).ok();
}

#[test]
fn levels_are_chosen_by_area_or_name() {
    let xml = "<home wallHeight='250'>
  <level id='l0' name='Ground' elevation='0' height='250'/>
  <level id='l1' name='Upstairs' elevation='262' height='240'/>
  <room level='l0'><point x='0' y='0'/><point x='100' y='0'/><point x='100' y='100'/></room>
  <room level='l1'><point x='0' y='0'/><point x='400' y='0'/><point x='400' y='400'/><point x='0' y='400'/></room>
</home>";
    let path = temp_path("levels", "xml");
    std::fs::write(&path, xml).unwrap();
    let import = import_sh3d(&path, &Sh3dOptions::default()).unwrap();
    assert_eq!(import.level.as_deref(), Some("Upstairs"));
    assert!((import.scene.bounds().1.y - 2.4).abs() < 1e-5, "the ceiling at the level's height");
    let import = import_sh3d(&path, &Sh3dOptions { level: Some("l0".into()) }).unwrap();
    assert_eq!(import.level.as_deref(), Some("Ground"));
    let err = import_sh3d(&path, &Sh3dOptions { level: Some("Attic".into()) }).unwrap_err().to_string();
    assert!(err.contains("no level \"Attic\"") && err.contains("Ground, Upstairs"), "{err}");
    std::fs::remove_file(&path).ok();
}

#[test]
fn arc_walls_are_segmented_on_their_arc() {
    let xml = "<home><wall xStart='0' yStart='0' xEnd='200' yEnd='0' thickness='10' height='250' arcExtent='1.5707964'/>
  <room><point x='0' y='0'/><point x='200' y='0'/><point x='100' y='100'/></room></home>";
    let path = temp_path("arc", "xml");
    std::fs::write(&path, xml).unwrap();
    let import = import_sh3d(&path, &Sh3dOptions::default()).unwrap();
    assert_eq!(import.walls, 18, "90° in 5° steps");
    // Every wall vertex is within half the thickness of the circle through both ends.
    let r = 100.0 * std::f32::consts::SQRT_2 / CM_PER_M;
    let scene = &import.scene;
    let walls = objects_of(scene, |o| o.name.starts_with("wall"));
    for t in (0..scene.triangles.len()).filter(|&t| walls.contains(&(scene.triangle_object[t] as usize))) {
        for v in scene.triangle(t) {
            let d = [Vec2::new(1.0, 1.0), Vec2::new(1.0, -1.0)]
                .map(|c| (Vec2::new(v.x, v.z).distance(c) - r).abs())
                .into_iter()
                .fold(f32::INFINITY, f32::min);
            assert!(d < 0.051, "{v}");
        }
    }
    std::fs::remove_file(&path).ok();
    // An extent past a full turn is refused, naming the attribute: 1e30 rad once asked for more
    // segments than a Vec holds, 30000 rad took seconds (found by fuzzing).
    for extent in ["1e30", "30000", "-6.3"] {
        let xml = xml.replace("1.5707964", extent);
        std::fs::write(&path, xml).unwrap();
        let e = import_sh3d(&path, &Sh3dOptions::default()).unwrap_err().to_string();
        assert!(e.contains("arcExtent") && e.contains("full circle"), "{e}");
    }
    std::fs::remove_file(&path).ok();
}

#[test]
fn class_keywords() {
    let c = |name: &str, id: &str| class_from_sh3d(name, Some(id), None);
    assert_eq!(c("Armchair", "eTeks#armchair"), Some(ObjectClass::Chair));
    assert_eq!(c("Corner sofa", "eTeks#cornerSofa"), Some(ObjectClass::Couch));
    assert_eq!(c("Fridge & Freezer", "eTeks#fridgeFreezer"), Some(ObjectClass::Refrigerator));
    assert_eq!(c("Bedside table", "eTeks#bedsideTable"), None);
    assert_eq!(c("Table", "eTeks#bedsideTable"), Some(ObjectClass::DiningTable));
    assert_eq!(c("TV unit", "eTeks#tvUnit"), None);
    assert_eq!(c("Flat TV", "eTeks#flatTV"), Some(ObjectClass::Tv));
    assert_eq!(c("Cooker", "eTeks#cooker"), Some(ObjectClass::Oven));
    assert_eq!(c("Washbasin with cabinet", "x"), Some(ObjectClass::Sink));
    assert_eq!(c("Toilet unit", "x"), Some(ObjectClass::Toilet));
    assert_eq!(c("Bunk bed", "x"), Some(ObjectClass::Bed));
    assert_eq!(c("Plant", "x"), Some(ObjectClass::PottedPlant));
    assert_eq!(c("Flowers", "x"), Some(ObjectClass::Vase));
    assert_eq!(c("Bookcase", "eTeks#bookcase"), None);
    assert_eq!(c("Wardrobe", "eTeks#wardrobe"), None);
    assert_eq!(class_from_sh3d("Thing", None, Some("Kitchen microwave")), Some(ObjectClass::Microwave));
}

#[test]
fn triangulation_of_an_l_shaped_room() {
    let l = [(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 1.0), (1.0, 2.0), (0.0, 2.0)]
        .map(|(x, y)| Vec2::new(x, y));
    for pts in [l.to_vec(), l.iter().rev().copied().collect()] {
        let tris = triangulate(&pts);
        assert_eq!(tris.len(), 4);
        let area: f32 = tris.iter().map(|t| polygon_area(&[pts[t[0]], pts[t[1]], pts[t[2]]])).sum();
        assert!((area - 3.0).abs() < 1e-5, "{area}");
    }
}

#[test]
fn example_home_names_are_checked() {
    let err = import_example_home("Castle", &Sh3dOptions::default()).unwrap_err().to_string();
    assert!(err.starts_with("scene sh3d:Castle: not one of") && err.contains("sh3d:Studio"), "{err}");
    if !sh3d_install_dir().join(JAR_NAME).is_file() {
        let err = import_example_home("Studio", &Sh3dOptions::default()).unwrap_err().to_string();
        assert!(err.contains("scripts/setup-sh3d.sh"), "{err}");
    }
}
