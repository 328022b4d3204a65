//! Scene names: the built-in procedural houses and scene files.
//!
//! - `house:train/0` … `house:train/19`: the 20 training houses;
//! - `house:test/0` … `house:test/11`: the 12 held-out test houses (never used for training or tuning);
//! - `house:seed/N`: the house of any other seed;
//! - `sh3d:NAME` (or `sh3d:NAME@LEVEL`): one of Sweet Home 3D's nine example homes
//!   ([`EXAMPLE_HOMES`](crate::import::sh3d::EXAMPLE_HOMES), installed by
//!   `scripts/setup-sh3d.sh`), at its largest level or the level named;
//! - a path to a `.obj`, `.gltf`, `.glb`, `.sh3d` or `Home.xml` (`.xml`) file.

use crate::error::{Result, SimError};
use crate::house::{TEST_HOUSES, TRAIN_HOUSES, house, test_seed, train_seed};
use crate::import::load_scene_file;
use crate::import::sh3d::{EXAMPLE_HOMES, Sh3dOptions, import_example_home};
use crate::scene::{Material, ObjectKind, Scene, SceneBuilder};
use glam::{Affine3A, Vec3};
use std::path::Path;

/// Which built-in split a house belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Split {
    /// The 20 training houses.
    Train,
    /// The 12 test houses.
    Test,
}

impl Split {
    /// Scene names of the split, in order.
    pub fn scene_names(self) -> Vec<String> {
        match self {
            Split::Train => (0..TRAIN_HOUSES).map(|i| format!("house:train/{i}")).collect(),
            Split::Test => (0..TEST_HOUSES).map(|i| format!("house:test/{i}")).collect(),
        }
    }
}

/// The house seed a `house:…` name stands for, `None` for names of other forms.
pub fn house_seed(name: &str) -> Option<Result<u64>> {
    let rest = name.strip_prefix("house:")?;
    let bad = || SimError::UnknownScene(name.to_string());
    let parse = |s: &str| s.parse::<usize>().map_err(|_| bad());
    Some((|| {
        if let Some(i) = rest.strip_prefix("train/") {
            let i = parse(i)?;
            if i < TRAIN_HOUSES { Ok(train_seed(i)) } else { Err(bad()) }
        } else if let Some(i) = rest.strip_prefix("test/") {
            let i = parse(i)?;
            if i < TEST_HOUSES { Ok(test_seed(i)) } else { Err(bad()) }
        } else if let Some(n) = rest.strip_prefix("seed/") {
            n.parse::<u64>().map_err(|_| bad())
        } else {
            Err(bad())
        }
    })())
}

/// Loads a scene by name or path.
pub fn load_scene(name: &str) -> Result<Scene> {
    if let Some(seed) = house_seed(name) {
        return house(seed?, name);
    }
    if let Some(rest) = name.strip_prefix("sh3d:") {
        let (home, level) = match rest.split_once('@') {
            Some((h, l)) => (h, Some(l.to_string())),
            None => (rest, None),
        };
        return import_example_home(home, &Sh3dOptions { level }).map(|i| i.scene);
    }
    let path = Path::new(name);
    if path.extension().is_some() || path.exists() {
        return load_scene_file(path);
    }
    Err(SimError::UnknownScene(name.to_string()))
}

/// The scene names of Sweet Home 3D's nine example homes (`sh3d:Studio`, …).
pub fn sh3d_scene_names() -> Vec<String> {
    EXAMPLE_HOMES.iter().map(|h| format!("sh3d:{h}")).collect()
}

/// The scene names of a list: `test` (the 12 held-out houses), `train` (the 20 training houses),
/// `sh3d` (Sweet Home 3D's nine example homes), a folder (its `.obj`, `.gltf`, `.glb` and `.sh3d`
/// files, sorted by name), or names and files separated by commas. The names are not loaded
/// here; a list that names no scene is an error.
pub fn scene_list(spec: &str) -> Result<Vec<String>> {
    let fail = |message: &str| SimError::SceneList { spec: spec.to_string(), message: message.to_string() };
    let names: Vec<String> = match spec {
        "test" => Split::Test.scene_names(),
        "train" => Split::Train.scene_names(),
        "sh3d" => sh3d_scene_names(),
        _ if Path::new(spec).is_dir() => {
            let entries = std::fs::read_dir(spec)
                .map_err(|source| SimError::Io { path: Path::new(spec).to_path_buf(), source })?;
            let mut files: Vec<String> = entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    let ext = p.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
                    matches!(ext.as_deref(), Some("obj" | "gltf" | "glb" | "sh3d"))
                })
                .map(|p| p.display().to_string())
                .collect();
            files.sort();
            if files.is_empty() {
                return Err(fail("the folder holds no scene files (.obj, .gltf, .glb, .sh3d)"));
            }
            files
        }
        _ => spec.split(',').map(|p| p.trim().to_string()).filter(|p| !p.is_empty()).collect(),
    };
    if names.is_empty() {
        return Err(fail("no scenes named"));
    }
    Ok(names)
}

/// Two 3 m × 3 m rooms side by side along X, joined by a door `door_m` wide (0 = no door).
#[allow(clippy::expect_used)] // built from constants: it cannot fail
pub fn two_rooms(door_m: f32) -> Scene {
    let mut b = SceneBuilder::new("two_rooms");
    let m = b.material(Material::solid_srgb([180, 180, 180]));
    let s = b.object("structure", None, ObjectKind::Structure);
    let id = Affine3A::IDENTITY;
    b.add_box(s, m, &id, Vec3::new(0.0, -0.1, 0.0), Vec3::new(6.0, 0.0, 3.0));
    b.add_box(s, m, &id, Vec3::new(0.0, 2.5, 0.0), Vec3::new(6.0, 2.6, 3.0));
    let t = 0.1;
    b.add_box(s, m, &id, Vec3::new(-t, 0.0, -t), Vec3::new(6.0 + t, 2.5, 0.0));
    b.add_box(s, m, &id, Vec3::new(-t, 0.0, 3.0), Vec3::new(6.0 + t, 2.5, 3.0 + t));
    b.add_box(s, m, &id, Vec3::new(-t, 0.0, 0.0), Vec3::new(0.0, 2.5, 3.0));
    b.add_box(s, m, &id, Vec3::new(6.0, 0.0, 0.0), Vec3::new(6.0 + t, 2.5, 3.0));
    // Middle wall at x = 3 with a door centred at z = 1.5.
    let (d0, d1) = (1.5 - door_m / 2.0, 1.5 + door_m / 2.0);
    b.add_box(s, m, &id, Vec3::new(2.95, 0.0, 0.0), Vec3::new(3.05, 2.5, d0));
    b.add_box(s, m, &id, Vec3::new(2.95, 0.0, d1), Vec3::new(3.05, 2.5, 3.0));
    b.add_box(s, m, &id, Vec3::new(2.95, 2.05, d0), Vec3::new(3.05, 2.5, d1));
    // A table: top at 0.75 m on four thin legs (free under it but for the legs).
    let tbl = b.object("dining_table_0", Some(tlo2m_core::ObjectClass::DiningTable), ObjectKind::Furniture);
    b.add_box(tbl, m, &id, Vec3::new(1.0, 0.72, 1.0), Vec3::new(2.0, 0.75, 2.0));
    for (x, z) in [(1.0, 1.0), (1.96, 1.0), (1.0, 1.96), (1.96, 1.96)] {
        b.add_box(tbl, m, &id, Vec3::new(x, 0.0, z), Vec3::new(x + 0.04, 0.72, z + 0.04));
    }
    b.build().expect("the canonical scene is valid")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_resolve() {
        assert_eq!(house_seed("house:train/0").unwrap().unwrap(), train_seed(0));
        assert_eq!(house_seed("house:test/11").unwrap().unwrap(), test_seed(11));
        assert_eq!(house_seed("house:seed/77").unwrap().unwrap(), 77);
        assert!(house_seed("house:test/12").unwrap().is_err());
        assert!(house_seed("house:train/x").unwrap().is_err());
        assert!(house_seed("house:attic/1").unwrap().is_err());
        assert!(house_seed("kitchen.obj").is_none());
        let e = load_scene("castle").unwrap_err().to_string();
        assert!(e.contains("unknown scene \"castle\""), "{e}");
        let e = load_scene("/no/such/file.obj").unwrap_err().to_string();
        assert!(e.contains("/no/such/file.obj"), "{e}");
        assert_eq!(scene_list("test").unwrap().len(), TEST_HOUSES);
        assert_eq!(scene_list(" house:test/1, a.obj ,").unwrap(), ["house:test/1", "a.obj"]);
        let e = scene_list(" , ").unwrap_err().to_string();
        assert!(e.contains("no scenes named"), "{e}");
        // Train and test seeds never overlap.
        for i in 0..TRAIN_HOUSES {
            for j in 0..TEST_HOUSES {
                assert_ne!(train_seed(i), test_seed(j));
            }
        }
    }
}
