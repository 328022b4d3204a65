//! Scene importers for user scenes (docs/protocol.md, "User scenes"): Wavefront OBJ (+ MTL colours) and
//! glTF 2.0 (`.gltf` JSON or `.glb` binary), in metres, Y up, floor at y = 0; and Sweet Home 3D
//! homes (`.sh3d` archives or `Home.xml`, in [`sh3d`]'s own units and frames, converted).
//!
//! Both formats map onto the same [`Scene`] model: every named part of the file (an OBJ `o`/`g`
//! group, a glTF node) becomes a [`SceneObject`](crate::SceneObject) whose class comes from its name by
//! [`tlo2m_core::class_from_object_name`]; colours become [`Texture::Solid`]
//! materials. The two formats live in their own files because they share nothing but that mapping
//! (kept here in [`kind_from_name`]): OBJ is parsed by `tobj`, glTF by `gltf` with the buffers
//! loaded here (the `gltf` crate's own loader drags in an image stack the simulator does not need).
//! Sweet Home 3D homes are a different kind of file (a plan of walls, rooms and placed models),
//! read from XML by `roxmltree`, from zip archives by the small reader in `zipfile`, with their
//! furniture models parsed by the OBJ code; their classes come from a keyword table
//! ([`sh3d::CLASS_KEYWORDS`]) rather than the naming rule.
//!
//! Errors name the file: a missing file is [`SimError::Io`], anything malformed is
//! [`SimError::Parse`], and a file without usable triangles is [`SimError::InvalidScene`] from
//! [`SceneBuilder::build`](crate::SceneBuilder::build) with the path as the scene name.

mod gltf;
mod obj;
mod polygon;
pub mod sh3d;
mod zipfile;

use crate::error::{Result, SimError};
use crate::scene::{Material, ObjectKind, Scene, Texture};
use std::path::Path;
use tlo2m_core::ObjectClass;

pub use self::gltf::load_gltf;
pub use self::obj::load_obj;
pub use self::sh3d::{Sh3dImport, Sh3dOptions, import_sh3d, load_sh3d};

/// File extensions [`load_scene_file`] understands (matched case-insensitively).
pub const SUPPORTED_EXTENSIONS: [&str; 5] = ["obj", "gltf", "glb", "sh3d", "xml"];

/// Linear RGB of parts that have no material (or whose material cannot be found): a neutral,
/// mid-grey (sRGB ≈ 128) that neither dominates nor vanishes in a rendered panorama.
pub const DEFAULT_COLOR: [f32; 3] = [0.215, 0.215, 0.215];

/// Names (spaces as `_`, any case, followed by nothing, a digit, `_`, `.` or `-`) of building
/// parts: such objects are [`ObjectKind::Structure`] rather than clutter.
const STRUCTURE_NAMES: [&str; 14] = [
    "wall",
    "walls",
    "floor",
    "floors",
    "ceiling",
    "ceilings",
    "door",
    "doors",
    "doorframe",
    "window",
    "windows",
    "stairs",
    "staircase",
    "roof",
];

/// Loads a scene file, dispatching on its extension (`.obj`, `.gltf`, `.glb`, `.sh3d`, and
/// `.xml` for a Sweet Home 3D `Home.xml`; any case). The scene is named by the path as given.
///
/// ```no_run
/// let scene = tlo2m_sim::import::load_scene_file(std::path::Path::new("home.glb"))?;
/// println!("{} objects", scene.objects.len());
/// # Ok::<(), tlo2m_sim::SimError>(())
/// ```
pub fn load_scene_file(path: &Path) -> Result<Scene> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("obj") => load_obj(path),
        Some("gltf" | "glb") => load_gltf(path),
        Some("sh3d" | "xml") => load_sh3d(path),
        _ => Err(SimError::Parse {
            path: path.to_path_buf(),
            message: format!(
                "unsupported scene file extension (supported: {})",
                SUPPORTED_EXTENSIONS.map(|e| format!(".{e}")).join(", ")
            ),
        }),
    }
}

/// The kind of an object of a scene file: furniture when it carries a class, structure when its
/// name is a building part (`wall_2`, `Floor.001`, `door-kitchen`), clutter otherwise.
pub fn kind_from_name(name: &str, class: Option<ObjectClass>) -> ObjectKind {
    if class.is_some() {
        return ObjectKind::Furniture;
    }
    let norm: String =
        name.trim().chars().map(|c| if c == ' ' { '_' } else { c.to_ascii_lowercase() }).collect();
    let is_structure = STRUCTURE_NAMES.iter().any(|s| {
        norm.strip_prefix(s).is_some_and(|rest| match rest.chars().next() {
            None => true,
            Some(ch) => matches!(ch, '_' | '.' | '-') || ch.is_ascii_digit(),
        })
    });
    if is_structure { ObjectKind::Structure } else { ObjectKind::Clutter }
}

/// A solid material of a linear colour read from a file: clamped to [0, 1], non-finite channels
/// replaced by the default grey's.
fn solid_material(color: [f32; 3]) -> Material {
    let mut c = DEFAULT_COLOR;
    for (out, v) in c.iter_mut().zip(color) {
        if v.is_finite() {
            *out = v.clamp(0.0, 1.0);
        }
    }
    Material { color: c, texture: Texture::Solid }
}

/// A unique scratch path under the system temp dir, for the importers' tests.
#[cfg(test)]
pub(crate) fn temp_path(stem: &str, ext: &str) -> std::path::PathBuf {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    std::env::temp_dir().join(format!("tlo2m-import-{}-{n}-{stem}.{ext}", std::process::id()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_extension_is_an_error() {
        let path = temp_path("scene", "stl");
        std::fs::write(&path, "solid x\nendsolid x\n").unwrap();
        let err = load_scene_file(&path).unwrap_err();
        let msg = err.to_string();
        assert!(matches!(err, SimError::Parse { .. }), "{msg}");
        assert!(
            msg.contains(&path.display().to_string()) && msg.contains(".obj, .gltf, .glb, .sh3d, .xml"),
            "{msg}"
        );
        let no_ext = load_scene_file(Path::new("no_extension")).unwrap_err().to_string();
        assert!(no_ext.contains("no_extension"), "{no_ext}");
        std::fs::remove_file(&path).ok();
    }

    #[test]
    fn missing_file_names_the_path() {
        for ext in SUPPORTED_EXTENSIONS {
            let path = temp_path("does-not-exist", ext);
            let err = load_scene_file(&path).unwrap_err();
            assert!(matches!(err, SimError::Io { .. }), "{err}");
            assert!(err.to_string().contains(&path.display().to_string()), "{err}");
        }
    }

    #[test]
    fn structure_names() {
        assert_eq!(kind_from_name("Wall_3", None), ObjectKind::Structure);
        assert_eq!(kind_from_name("floor.001", None), ObjectKind::Structure);
        assert_eq!(kind_from_name("door-kitchen", None), ObjectKind::Structure);
        assert_eq!(kind_from_name("wallpaper_box", None), ObjectKind::Clutter);
        assert_eq!(kind_from_name("shelf", None), ObjectKind::Clutter);
        assert_eq!(kind_from_name("chair_1", Some(ObjectClass::Chair)), ObjectKind::Furniture);
    }

    #[test]
    fn file_colours_are_sanitised() {
        assert_eq!(solid_material([2.0, -1.0, f32::NAN]).color, [1.0, 0.0, DEFAULT_COLOR[2]]);
    }
}
