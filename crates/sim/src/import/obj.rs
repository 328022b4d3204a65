//! Wavefront OBJ (+ MTL) scenes, parsed by `tobj`.
//!
//! Mapping: each `o`/`g` group is one object (`tobj` splits a group at every `usemtl`; consecutive
//! pieces with the same name are joined back into one object, so a chair with two materials stays
//! one instance). Faces are triangulated as fans; points and lines are ignored. A material's `Kd`
//! is taken as linear RGB (clamped to [0, 1]); a group without a material, a material that is not
//! defined, or an `.mtl` file that is missing or malformed gives the default grey
//! ([`DEFAULT_COLOR`]): a scene with wrong colours is still a usable scene.

use super::polygon::triangulate_face;
use super::{DEFAULT_COLOR, kind_from_name, solid_material};
use crate::error::{Result, SimError};
use crate::scene::{MaterialId, ObjectId, Scene, SceneBuilder};
use glam::{Affine3A, Vec3};
use std::collections::HashMap;
use std::io::BufReader;
use std::path::Path;
use tlo2m_core::class_from_object_name;

/// Loads an OBJ file (and the `.mtl` files it names, relative to its directory) as a scene named
/// by the path.
pub fn load_obj(path: &Path) -> Result<Scene> {
    let parse = |message: String| SimError::Parse { path: path.to_path_buf(), message };
    let bytes = tlo2m_sequence::read_input(path)
        .map_err(|source| SimError::Io { path: path.to_path_buf(), source })?;
    let text = String::from_utf8_lossy(&bytes);
    let dir = path.parent().unwrap_or_else(|| Path::new(""));
    let parts = obj_parts(&text, false, |mtl_path| tlo2m_sequence::read_input(dir.join(mtl_path)).ok())
        .map_err(parse)?;

    let mut builder = SceneBuilder::new(path.display().to_string());
    let mut material_ids: HashMap<Option<usize>, MaterialId> = HashMap::new();
    let mut last_object: Option<(&str, ObjectId)> = None;
    for part in &parts {
        let object = match last_object {
            Some((name, id)) if name == part.name => id,
            _ => {
                let class = class_from_object_name(&part.name);
                let id = builder.object(part.name.clone(), class, kind_from_name(&part.name, class));
                last_object = Some((&part.name, id));
                id
            }
        };
        let material = *material_ids
            .entry(part.material_index)
            .or_insert_with(|| builder.material(solid_material(part.color.unwrap_or(DEFAULT_COLOR))));
        builder.add_mesh(object, material, &Affine3A::IDENTITY, &part.positions, &part.triangles);
    }
    builder.build()
}

/// One `o`/`g` group of an OBJ file under one material (as `tobj` splits them), in file order.
#[derive(Clone, Debug)]
pub(crate) struct ObjPart {
    /// The group's name.
    pub name: String,
    /// Index of its material among the file's (`None` without one).
    pub material_index: Option<usize>,
    /// The material's name (`usemtl`), when it has one.
    pub material_name: Option<String>,
    /// The material's `Kd` (linear RGB, unclamped), when defined.
    pub color: Option<[f32; 3]>,
    /// Vertex positions, the file's frame and units.
    pub positions: Vec<Vec3>,
    /// Triangles indexing `positions`.
    pub triangles: Vec<[u32; 3]>,
}

/// The name under which [`obj_parts`] declares the materials of `usemtl` lines that no material
/// library defines (Sweet Home 3D's models name built-in materials without an `mtllib`).
const UNDECLARED_MTL: &str = "tlo2m-undeclared-materials.mtl";

/// Parses OBJ text into its parts, reading material libraries through `load_mtl` (a missing or
/// malformed library costs only the colours). With `keep_undeclared_materials`, a `usemtl` name
/// that no library defines still splits the groups and is reported in
/// [`ObjPart::material_name`] (without a colour), so that a caller can colour it by name.
/// Errors (a non-finite vertex, text `tobj` rejects, no faces) are messages for the caller to
/// attach to the file.
pub(crate) fn obj_parts(
    text: &str,
    keep_undeclared_materials: bool,
    load_mtl: impl Fn(&Path) -> Option<Vec<u8>>,
) -> std::result::Result<Vec<ObjPart>, String> {
    check_vertices_finite(text)?;
    // Later libraries override earlier definitions of a name (tobj merges them in order), so the
    // placeholder library goes first.
    let mut undeclared = String::new();
    let text: std::borrow::Cow<'_, str> = if keep_undeclared_materials {
        let mut names: Vec<&str> = text
            .lines()
            .filter_map(|l| l.trim_start().strip_prefix("usemtl"))
            .map(str::trim)
            .filter(|n| !n.is_empty())
            .collect();
        names.sort_unstable();
        names.dedup();
        for n in names {
            undeclared.push_str(&format!("newmtl {n}\n"));
        }
        format!("mtllib {UNDECLARED_MTL}\n{text}").into()
    } else {
        text.into()
    };
    // `..Default::default()` is not needless: `tobj` adds fields under cargo features that
    // another crate of the build may switch on.
    #[allow(clippy::needless_update)]
    // Faces are triangulated below (`triangulate_face`): `tobj` fans every polygon, which covers
    // the notches of concave ones.
    let options = tobj::LoadOptions {
        triangulate: false,
        ignore_points: true,
        ignore_lines: true,
        single_index: false,
        ..Default::default()
    };
    let (models, materials) = tobj::load_obj_buf(&mut text.as_bytes(), &options, |mtl_path| {
        let bytes = if mtl_path == Path::new(UNDECLARED_MTL) {
            Some(undeclared.clone().into_bytes())
        } else {
            load_mtl(mtl_path)
        };
        let bytes = bytes.ok_or(tobj::LoadError::OpenFileFailed)?;
        if !mtl_colours_complete(&bytes) {
            return Err(tobj::LoadError::MaterialParseError);
        }
        tobj::load_mtl_buf(&mut BufReader::new(bytes.as_slice()))
    })
    .map_err(|e| format!("not a valid OBJ file: {}", tlo2m_sequence::one_line(e)))?;
    // A missing or malformed material library only costs the colours (module docs).
    let materials = materials.unwrap_or_default();

    let mut parts = Vec::with_capacity(models.len());
    for model in models {
        let mesh = model.mesh;
        let positions: Vec<Vec3> =
            mesh.positions.chunks_exact(3).map(|p| Vec3::new(p[0], p[1], p[2])).collect();
        let triangles: Vec<[u32; 3]> = if mesh.face_arities.is_empty() {
            mesh.indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect()
        } else {
            let mut out = Vec::with_capacity(mesh.indices.len());
            let mut start = 0usize;
            for &arity in &mesh.face_arities {
                let end = (start + arity as usize).min(mesh.indices.len());
                out.extend(triangulate_face(&positions, &mesh.indices[start..end]));
                start = end;
            }
            out
        };
        if triangles.is_empty() {
            continue;
        }
        let material_index = mesh.material_id.filter(|&m| m < materials.len());
        let material = material_index.map(|m| &materials[m]);
        parts.push(ObjPart {
            name: model.name,
            material_index,
            material_name: material.map(|m| m.name.clone()),
            color: material.and_then(|m| m.diffuse),
            positions,
            triangles,
        });
    }
    if parts.is_empty() {
        return Err("no faces (an OBJ scene needs at least one `f` line with three vertices)".into());
    }
    Ok(parts)
}

/// Whether every colour line of a material library (`Ka`, `Kd`, `Ks`, `Ke`) has three values:
/// `tobj` 4.0.5 panics on one with fewer (its `parse_float3` unwraps a short array; found by
/// fuzzing, fuzz/regressions/obj/), so such a library is refused before `tobj` reads it, and
/// costs only the colours, as any malformed library does.
fn mtl_colours_complete(bytes: &[u8]) -> bool {
    String::from_utf8_lossy(bytes).lines().all(|line| {
        let mut words = line.split_whitespace();
        !matches!(words.next(), Some("Ka" | "Kd" | "Ks" | "Ke")) || words.count() >= 3
    })
}

/// Checks that every `v` line gives finite coordinates (after the optional `w` division), so
/// that a NaN or infinite vertex is reported with its line rather than as an anonymous vertex of
/// the assembled scene. Lines `tobj` cannot parse are left for it to reject.
fn check_vertices_finite(text: &str) -> std::result::Result<(), String> {
    let mut vertex = 0usize;
    for (line_index, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        if words.next() != Some("v") {
            continue;
        }
        vertex += 1;
        let words: Vec<&str> = words.collect();
        let Some(xyz) =
            words.get(..3).and_then(|w| w.iter().map(|s| s.parse::<f32>().ok()).collect::<Option<Vec<_>>>())
        else {
            continue;
        };
        let w = match words.len() {
            4 => words[3].parse::<f32>().unwrap_or(1.0),
            _ => 1.0,
        };
        if xyz.iter().any(|c| !(c / w).is_finite()) {
            return Err(format!(
                "line {}: vertex {vertex} ({}) is not finite",
                line_index + 1,
                words.join(" ")
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::import::{load_scene_file, temp_path};
    use crate::scene::ObjectKind;
    use tlo2m_core::ObjectClass;

    const THREE_OBJECTS: &str = "\
mtllib {MTL}
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 0 0 1
v 1 0 1
o chair_1
usemtl red
f 1 2 3 4
usemtl blue
f 1 2 6
o Potted_Plant.001
usemtl blue
f 1 5 6
o wall
f 1 2 3
f 1 3 4
f 1 4 5
";

    const MTL: &str = "newmtl red\nKd 0.8 0.1 0.1\n\nnewmtl blue\nKd 0.1 0.2 1.5\n";

    fn write_obj(stem: &str, obj: &str, mtl: Option<&str>) -> std::path::PathBuf {
        let obj_path = temp_path(stem, "obj");
        let mtl_path = obj_path.with_extension("mtl");
        let mtl_name = mtl_path.file_name().unwrap().to_str().unwrap().to_owned();
        std::fs::write(&obj_path, obj.replace("{MTL}", &mtl_name)).unwrap();
        if let Some(mtl) = mtl {
            std::fs::write(&mtl_path, mtl).unwrap();
        }
        obj_path
    }

    fn cleanup(obj_path: &Path) {
        std::fs::remove_file(obj_path).ok();
        std::fs::remove_file(obj_path.with_extension("mtl")).ok();
    }

    fn object_triangles(scene: &Scene, object: usize) -> Vec<usize> {
        (0..scene.triangles.len()).filter(|&t| scene.triangle_object[t] as usize == object).collect()
    }

    #[test]
    fn objects_keep_classes_triangles_and_colours() {
        let path = write_obj("three", THREE_OBJECTS, Some(MTL));
        let scene = load_scene_file(&path).unwrap();
        assert_eq!(scene.name, path.display().to_string());
        let summary: Vec<(&str, Option<ObjectClass>, ObjectKind)> =
            scene.objects.iter().map(|o| (o.name.as_str(), o.class, o.kind)).collect();
        assert_eq!(
            summary,
            [
                ("chair_1", Some(ObjectClass::Chair), ObjectKind::Furniture),
                ("Potted_Plant.001", Some(ObjectClass::PottedPlant), ObjectKind::Furniture),
                ("wall", None, ObjectKind::Structure),
            ]
        );
        // The chair's quad is two triangles plus one more after `usemtl blue`: still one object.
        assert_eq!(object_triangles(&scene, 0).len(), 3);
        assert_eq!(object_triangles(&scene, 1).len(), 1);
        assert_eq!(object_triangles(&scene, 2).len(), 3);

        let color = |t: usize| scene.materials[scene.triangle_material[t] as usize].color;
        let chair = object_triangles(&scene, 0);
        assert_eq!(color(chair[0]), [0.8, 0.1, 0.1]);
        assert_eq!(color(chair[2]), [0.1, 0.2, 1.0], "Kd is clamped to [0, 1]");
        assert_eq!(color(object_triangles(&scene, 2)[0]), [0.1, 0.2, 1.0], "usemtl carries over groups");
        cleanup(&path);
    }

    #[test]
    fn missing_mtl_gives_grey_not_an_error() {
        let path = write_obj("nomtl", THREE_OBJECTS, None);
        let scene = load_scene_file(&path).unwrap();
        assert_eq!(scene.objects.len(), 3);
        assert!(scene.materials.iter().all(|m| m.color == DEFAULT_COLOR));
        cleanup(&path);
    }

    #[test]
    fn no_faces_is_an_error() {
        let path = write_obj("nofaces", "v 0 0 0\nv 1 0 0\nv 0 1 0\no empty\nl 1 2\n", None);
        let err = load_scene_file(&path).unwrap_err().to_string();
        assert!(err.contains("no faces") && err.contains(&path.display().to_string()), "{err}");
        cleanup(&path);
    }

    #[test]
    fn nan_vertex_names_file_and_vertex() {
        let path = write_obj("nan", "v 0 0 0\nv 1 0 0\nv nan 0 0\no chair\nf 1 2 3\n", None);
        let err = load_scene_file(&path).unwrap_err();
        let msg = err.to_string();
        assert!(matches!(err, SimError::Parse { .. }), "{msg}");
        assert!(
            msg.contains(&path.display().to_string()) && msg.contains("vertex 3") && msg.contains("line 3"),
            "{msg}"
        );

        let path_w = write_obj("tiny-w", "v 1 0 0 1e-45\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", None);
        let msg = load_scene_file(&path_w).unwrap_err().to_string();
        assert!(msg.contains("vertex 1") && msg.contains("not finite"), "{msg}");
        cleanup(&path);
        cleanup(&path_w);
    }

    #[test]
    fn malformed_obj_is_a_parse_error() {
        let path = write_obj("bad-index", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", None);
        let err = load_scene_file(&path).unwrap_err();
        assert!(matches!(err, SimError::Parse { .. }), "{err}");
        cleanup(&path);
    }
}
