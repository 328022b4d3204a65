//! glTF 2.0 scenes (`.gltf` JSON or `.glb` binary), parsed by the `gltf` crate with its `import`
//! feature off: buffers are loaded here (the GLB `BIN` chunk, files relative to the `.gltf`, and
//! `data:` URIs, base64 or percent-encoded), and every accessor is bounds-checked before the
//! crate's reader touches it, so that a malformed file is an error rather than a panic.
//!
//! Mapping:
//! - The default scene is walked (scene 0 when none is marked default; every parentless node when
//!   the file has no scenes), accumulating node transforms (`world_from_node = world_from_parent ·
//!   parent_from_node`).
//! - Objects follow the class rule of docs/protocol.md, "User scenes": a node carries a class when its own
//!   name does, or else its mesh's name. A classed node and every unclassed node below it form
//!   **one** object (a `chair_2` node whose legs and seat are child nodes is one chair instance,
//!   which is what the detector model and the object map need); any other node with a mesh is its
//!   own unlabelled object. Names are the node's, else the mesh's, else `node N`.
//! - Primitives in mode `TRIANGLES`, `TRIANGLE_STRIP` and `TRIANGLE_FAN`, indexed or not, become
//!   triangles; points and lines are skipped.
//! - A material's colour is its `pbrMetallicRoughness.baseColorFactor` (linear RGB, alpha dropped);
//!   a primitive without a material gets [`DEFAULT_COLOR`], as in OBJ files. Textures are ignored.

use super::{DEFAULT_COLOR, kind_from_name, solid_material};
use crate::error::{Result, SimError};
use crate::scene::{MaterialId, ObjectId, Scene, SceneBuilder};
use ::gltf::accessor::{Accessor, DataType, Dimensions};
use ::gltf::mesh::Mode;
use ::gltf::{Gltf, Node};
use glam::{Affine3A, Mat4, Vec3};
use std::collections::HashMap;
use std::path::Path;
use tlo2m_core::{ObjectClass, class_from_object_name};

/// Size of the GLB file header (magic, version, length).
const GLB_HEADER_BYTES: usize = 12;

/// Loads a `.gltf` or `.glb` file as a scene named by the path.
pub fn load_gltf(path: &Path) -> Result<Scene> {
    let parse = |message: String| SimError::Parse { path: path.to_path_buf(), message };
    let bytes = tlo2m_sequence::read_input(path)
        .map_err(|source| SimError::Io { path: path.to_path_buf(), source })?;
    let gltf = parse_document(&bytes).map_err(parse)?;
    let buffers = load_buffers(path, &gltf)?;

    let mut builder = SceneBuilder::new(path.display().to_string());
    let mut walker =
        Walker { buffers: &buffers, materials: HashMap::new(), objects: Vec::new(), triangles: 0 };
    let roots: Vec<Node> = match gltf.default_scene().or_else(|| gltf.scenes().next()) {
        Some(scene) => scene.nodes().collect(),
        None => {
            let mut is_child = vec![false; gltf.nodes().len()];
            for child in gltf.nodes().flat_map(|n| n.children()) {
                is_child[child.index()] = true;
            }
            gltf.nodes().filter(|n| !is_child[n.index()]).collect()
        }
    };
    walker.walk(&mut builder, &gltf, roots).map_err(parse)?;
    if walker.triangles == 0 {
        return Err(parse(
            "no triangles (no mesh primitive in mode TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN under the scene's nodes)"
                .into(),
        ));
    }
    builder.build()
}

/// Parses and validates the JSON (or GLB container), guarding the two places where the `gltf`
/// crate (1.4) would panic on malformed input instead of reporting: a GLB header whose declared
/// length is below the header's own, and a `POSITION` attribute naming an accessor that does not
/// exist (its validation hook indexes before checking).
fn parse_document(bytes: &[u8]) -> std::result::Result<Gltf, String> {
    if bytes.starts_with(b"glTF") {
        let declared = bytes.get(8..12).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize);
        match declared {
            Some(len) if len >= GLB_HEADER_BYTES => {}
            _ => return Err("not a valid GLB file: truncated or inconsistent header".into()),
        }
    }
    let gltf = Gltf::from_slice_without_validation(bytes)
        .map_err(|e| format!("not a valid glTF file: {}", tlo2m_sequence::one_line(e)))?;
    let root = gltf.document.as_json();
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            for accessor in primitive.attributes.values() {
                if accessor.value() >= root.accessors.len() {
                    return Err(format!(
                        "not a valid glTF file: meshes[{m}].primitives[{p}] names accessor {} of {}",
                        accessor.value(),
                        root.accessors.len()
                    ));
                }
            }
        }
    }
    use ::gltf::json::validation::Validate;
    let mut errors = Vec::new();
    root.validate(root, ::gltf::json::Path::new, &mut |path, error| {
        errors.push(format!("{}: {error}", path()))
    });
    if !errors.is_empty() {
        return Err(format!("not a valid glTF file: {}", errors.join("; ")));
    }
    Ok(gltf)
}

/// The bytes of every buffer, in document order.
fn load_buffers(path: &Path, gltf: &Gltf) -> Result<Vec<Vec<u8>>> {
    let parse = |message: String| SimError::Parse { path: path.to_path_buf(), message };
    let dir = path.parent().unwrap_or_else(|| Path::new(""));
    let mut buffers = Vec::with_capacity(gltf.buffers().len());
    for buffer in gltf.buffers() {
        let i = buffer.index();
        let data = match buffer.source() {
            ::gltf::buffer::Source::Bin => gltf.blob.clone().ok_or_else(|| {
                parse(format!("buffer {i} refers to the GLB BIN chunk, which the file lacks"))
            })?,
            ::gltf::buffer::Source::Uri(uri) => {
                if let Some(data_uri) = uri.strip_prefix("data:") {
                    decode_data_uri(data_uri).map_err(|e| {
                        parse(format!("buffer {i}: data URI: {}", tlo2m_sequence::one_line(e)))
                    })?
                } else if has_scheme(uri) {
                    return Err(parse(format!(
                        "buffer {i}: URI {uri:?} is not supported (only relative file paths and data: URIs)"
                    )));
                } else {
                    let relative = percent_decode(uri)
                        .and_then(|b| String::from_utf8(b).map_err(|_| "not UTF-8 once decoded".to_owned()))
                        .map_err(|e| {
                            parse(format!(
                                "buffer {i}: URI {}: {}",
                                tlo2m_sequence::excerpt(uri),
                                tlo2m_sequence::one_line(e)
                            ))
                        })?;
                    let file = dir.join(relative);
                    tlo2m_sequence::read_input(&file).map_err(|source| SimError::Io { path: file, source })?
                }
            }
        };
        if data.len() < buffer.length() {
            return Err(parse(format!(
                "buffer {i} has {} bytes, the file declares {}",
                data.len(),
                buffer.length()
            )));
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// A would-be object: created in the builder when its first triangle arrives, so that classed
/// group nodes without geometry of their own cost nothing.
struct PendingObject {
    name: String,
    class: Option<ObjectClass>,
    id: Option<ObjectId>,
}

/// State of the node walk.
struct Walker<'a> {
    buffers: &'a [Vec<u8>],
    /// Scene material of each glTF material index (`None`: no material).
    materials: HashMap<Option<usize>, MaterialId>,
    objects: Vec<PendingObject>,
    triangles: usize,
}

impl Walker<'_> {
    fn walk(
        &mut self,
        builder: &mut SceneBuilder,
        gltf: &Gltf,
        roots: Vec<Node>,
    ) -> std::result::Result<(), String> {
        // (node, world_from_parent, the classed object the node inherits, if any). An explicit
        // stack and a visited set: a malformed file with a cycle in its hierarchy must not recurse
        // forever.
        let mut visited = vec![false; gltf.nodes().len()];
        let mut stack: Vec<(Node, Mat4, Option<usize>)> =
            roots.into_iter().rev().map(|n| (n, Mat4::IDENTITY, None)).collect();
        while let Some((node, world_from_parent, inherited)) = stack.pop() {
            if std::mem::replace(&mut visited[node.index()], true) {
                continue;
            }
            let world_from_node = world_from_parent * Mat4::from_cols_array_2d(&node.transform().matrix());
            let mesh = node.mesh();
            let own_class = node
                .name()
                .and_then(class_from_object_name)
                .or_else(|| mesh.as_ref().and_then(|m| m.name()).and_then(class_from_object_name));
            let name = node
                .name()
                .or_else(|| mesh.as_ref().and_then(|m| m.name()))
                .map_or_else(|| format!("node {}", node.index()), str::to_owned);
            let classed = match (own_class, inherited) {
                (Some(class), _) => {
                    self.objects.push(PendingObject { name: name.clone(), class: Some(class), id: None });
                    Some(self.objects.len() - 1)
                }
                (None, inherited) => inherited,
            };
            if let Some(mesh) = mesh {
                let slot = classed.unwrap_or_else(|| {
                    self.objects.push(PendingObject { name, class: None, id: None });
                    self.objects.len() - 1
                });
                let world_from_local = Affine3A::from_mat4(world_from_node);
                for primitive in mesh.primitives() {
                    self.add_primitive(builder, slot, &world_from_local, &mesh, &primitive)?;
                }
            }
            for child in node.children().collect::<Vec<_>>().into_iter().rev() {
                stack.push((child, world_from_node, classed));
            }
        }
        Ok(())
    }

    fn add_primitive(
        &mut self,
        builder: &mut SceneBuilder,
        slot: usize,
        world_from_local: &Affine3A,
        mesh: &::gltf::Mesh,
        primitive: &::gltf::Primitive,
    ) -> std::result::Result<(), String> {
        let what = format!(
            "mesh {} primitive {}",
            mesh.name().unwrap_or(&mesh.index().to_string()),
            primitive.index()
        );
        let mode = primitive.mode();
        if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
            return Ok(());
        }
        let Some(position_accessor) = primitive.get(&::gltf::Semantic::Positions) else {
            return Err(format!("{what}: no POSITION attribute"));
        };
        check_accessor(&position_accessor, &[DataType::F32], Dimensions::Vec3, self.buffers)
            .map_err(|e| format!("{what}: POSITION: {}", tlo2m_sequence::one_line(e)))?;
        if let Some(indices) = primitive.indices() {
            check_accessor(
                &indices,
                &[DataType::U8, DataType::U16, DataType::U32],
                Dimensions::Scalar,
                self.buffers,
            )
            .map_err(|e| format!("{what}: indices: {}", tlo2m_sequence::one_line(e)))?;
        }
        let reader = primitive.reader(|b| self.buffers.get(b.index()).map(Vec::as_slice));
        let positions: Vec<Vec3> = reader
            .read_positions()
            .ok_or_else(|| format!("{what}: POSITION data out of its buffer"))?
            .map(Vec3::from_array)
            .collect();
        let indices: Vec<u32> = match reader.read_indices() {
            Some(indices) => indices.into_u32().collect(),
            None if primitive.indices().is_some() => {
                return Err(format!("{what}: index data out of its buffer"));
            }
            None => (0..positions.len() as u32).collect(),
        };
        if let Some(&bad) = indices.iter().find(|&&i| i as usize >= positions.len()) {
            return Err(format!("{what}: index {bad} beyond its {} vertices", positions.len()));
        }
        let triangles = triangles_of(mode, &indices);
        if triangles.is_empty() {
            return Ok(());
        }

        let material_index = primitive.material().index();
        let material = *self.materials.entry(material_index).or_insert_with(|| {
            let color = match material_index {
                Some(_) => {
                    let [r, g, b, _alpha] = primitive.material().pbr_metallic_roughness().base_color_factor();
                    [r, g, b]
                }
                None => DEFAULT_COLOR,
            };
            builder.material(solid_material(color))
        });
        let pending = &mut self.objects[slot];
        let object = match pending.id {
            Some(id) => id,
            None => {
                let id = builder.object(
                    pending.name.clone(),
                    pending.class,
                    kind_from_name(&pending.name, pending.class),
                );
                pending.id = Some(id);
                id
            }
        };
        self.triangles += triangles.len();
        builder.add_mesh(object, material, world_from_local, &positions, &triangles);
        Ok(())
    }
}

/// Checks that an accessor has one of the expected component types and the expected dimensions,
/// and lies entirely within its buffer view and buffer, so that the `gltf` reader (which asserts
/// or slices on these) is safe to call.
fn check_accessor(
    accessor: &Accessor,
    data_types: &[DataType],
    dimensions: Dimensions,
    buffers: &[Vec<u8>],
) -> std::result::Result<(), String> {
    let i = accessor.index();
    if accessor.sparse().is_some() {
        return Err(format!("accessor {i} is sparse, which is not supported"));
    }
    if !data_types.contains(&accessor.data_type()) || accessor.dimensions() != dimensions {
        return Err(format!(
            "accessor {i} is {:?} {:?}, expected {dimensions:?} of {data_types:?}",
            accessor.dimensions(),
            accessor.data_type()
        ));
    }
    let count = accessor.count();
    if count == 0 {
        return Err(format!("accessor {i} has no elements"));
    }
    let view = accessor.view().ok_or_else(|| format!("accessor {i} has no buffer view"))?;
    let element = accessor.size();
    let stride = view.stride().unwrap_or(element);
    if stride < element {
        return Err(format!("accessor {i}: byte stride {stride} is less than its element size {element}"));
    }
    let end = stride
        .checked_mul(count - 1)
        .and_then(|s| s.checked_add(element))
        .and_then(|s| s.checked_add(accessor.offset()));
    if end.is_none_or(|end| end > view.length()) {
        return Err(format!("accessor {i} runs past the end of buffer view {}", view.index()));
    }
    let buffer_len = buffers.get(view.buffer().index()).map_or(0, Vec::len);
    if view.offset().checked_add(view.length()).is_none_or(|end| end > buffer_len) {
        return Err(format!(
            "buffer view {} runs past the end of buffer {}",
            view.index(),
            view.buffer().index()
        ));
    }
    Ok(())
}

/// The triangles of a primitive's index list (glTF 2.0 §3.7.2.1: triangle `i` of a strip is
/// `{v_i, v_(i+1+i%2), v_(i+2-i%2)}`, so that all face the same way; fans share the first vertex).
fn triangles_of(mode: Mode, indices: &[u32]) -> Vec<[u32; 3]> {
    match mode {
        Mode::Triangles => indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
        Mode::TriangleStrip => indices
            .windows(3)
            .enumerate()
            .map(|(k, w)| if k % 2 == 0 { [w[0], w[1], w[2]] } else { [w[0], w[2], w[1]] })
            .collect(),
        Mode::TriangleFan => match indices.split_first() {
            Some((&first, rest)) => rest.windows(2).map(|w| [first, w[0], w[1]]).collect(),
            None => Vec::new(),
        },
        _ => Vec::new(),
    }
}

/// Whether a URI starts with a scheme (`http:`, `file:` …) rather than being a relative path. A
/// single letter before the colon is taken as a Windows drive, not a scheme.
fn has_scheme(uri: &str) -> bool {
    match uri.split_once(':') {
        Some((scheme, _)) => {
            scheme.len() > 1
                && scheme.starts_with(|c: char| c.is_ascii_alphabetic())
                && scheme.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.'))
        }
        None => false,
    }
}

/// The payload of a `data:` URI (RFC 2397), given what follows `data:`.
fn decode_data_uri(rest: &str) -> std::result::Result<Vec<u8>, String> {
    let (header, payload) = rest.split_once(',').ok_or("no ',' before the data")?;
    if header.ends_with(";base64") { decode_base64(payload) } else { percent_decode(payload) }
}

/// Decodes base64 (RFC 4648's standard alphabet; the padding may be left out, and bits left
/// over after the last whole byte are dropped, as decoders conventionally do).
fn decode_base64(s: &str) -> std::result::Result<Vec<u8>, String> {
    use base64::Engine;
    let engine = base64::engine::GeneralPurpose::new(
        &base64::alphabet::STANDARD,
        base64::engine::GeneralPurposeConfig::new()
            .with_decode_padding_mode(base64::engine::DecodePaddingMode::Indifferent)
            .with_decode_allow_trailing_bits(true),
    );
    engine.decode(s).map_err(|e| format!("base64: {}", tlo2m_sequence::one_line(e)))
}

/// Decodes `%XX` escapes (RFC 3986); other bytes pass through.
fn percent_decode(s: &str) -> std::result::Result<Vec<u8>, String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes.get(i + 1..i + 3).and_then(|h| std::str::from_utf8(h).ok());
            let byte = hex
                .filter(|h| h.bytes().all(|c| c.is_ascii_hexdigit()))
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("bad percent escape at byte {i}"))?;
            out.push(byte);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::import::{load_scene_file, temp_path};
    use crate::scene::ObjectKind;
    use serde_json::{Value, json};

    #[test]
    fn base64_decodes() {
        assert_eq!(decode_base64("TWFu").unwrap(), b"Man");
        assert_eq!(decode_base64("TWE=").unwrap(), b"Ma");
        assert_eq!(decode_base64("TQ==").unwrap(), b"M");
        assert_eq!(decode_base64("TWE").unwrap(), b"Ma", "padding is optional");
        assert_eq!(decode_base64("").unwrap(), b"");
        assert!(decode_base64("-_8=").is_err(), "the URL-safe alphabet is not a data URI's");
        assert!(decode_base64("T").is_err());
        assert!(decode_base64("TW@u").is_err());
        assert!(decode_base64("TQ==TQ==").is_err());
        assert!(decode_base64("TWFu=").is_err());
    }

    #[test]
    fn percent_and_data_uris() {
        assert_eq!(percent_decode("my%20file.bin").unwrap(), b"my file.bin");
        assert!(percent_decode("bad%2").is_err());
        assert!(percent_decode("bad%zz").is_err());
        assert_eq!(decode_data_uri("application/octet-stream;base64,TWFu").unwrap(), b"Man");
        assert_eq!(decode_data_uri(",a%41").unwrap(), b"aA");
        assert!(has_scheme("http://x/y.bin") && !has_scheme("y.bin") && !has_scheme("C:/y.bin"));
    }

    /// Binary payload: a triangle (3 × VEC3), a strip quad (4 × VEC3), u16 indices 0 1 2, padded.
    fn test_buffer() -> Vec<u8> {
        let mut bytes = Vec::new();
        let tri = [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let quad = [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 1.0]];
        for p in tri.iter().chain(&quad) {
            for c in p {
                bytes.extend_from_slice(&c.to_le_bytes());
            }
        }
        for i in [0u16, 1, 2] {
            bytes.extend_from_slice(&i.to_le_bytes());
        }
        bytes.resize(92, 0);
        bytes
    }

    /// The document: `Living_room` (translated by +10 x) holds `chair_2` (+5 z, the triangle) and
    /// `box` (scale 2, the strip); `Vase.002` (+1 y) holds an unnamed child with the triangle;
    /// `unused` is not in the scene.
    fn test_document(buffer: Value) -> Value {
        json!({
            "asset": {"version": "2.0"},
            "scene": 0,
            "scenes": [{"nodes": [0, 3]}],
            "nodes": [
                {"name": "Living_room", "translation": [10.0, 0.0, 0.0], "children": [1, 2]},
                {"name": "chair_2", "mesh": 0, "translation": [0.0, 0.0, 5.0]},
                {"name": "box", "mesh": 1, "scale": [2.0, 2.0, 2.0]},
                {"name": "Vase.002", "translation": [0.0, 1.0, 0.0], "children": [4]},
                {"mesh": 0},
                {"name": "unused", "mesh": 0}
            ],
            "meshes": [
                {"name": "tri_mesh", "primitives": [{"attributes": {"POSITION": 0}, "indices": 2, "material": 0}]},
                {"name": "strip_mesh", "primitives": [{"attributes": {"POSITION": 1}, "mode": 5}]}
            ],
            "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.25, 1.0, 1.0]}}],
            "buffers": [buffer],
            "bufferViews": [
                {"buffer": 0, "byteOffset": 0, "byteLength": 36},
                {"buffer": 0, "byteOffset": 36, "byteLength": 48},
                {"buffer": 0, "byteOffset": 84, "byteLength": 6}
            ],
            "accessors": [
                {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                 "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]},
                {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3",
                 "min": [0.0, 0.0, 0.0], "max": [1.0, 0.0, 1.0]},
                {"bufferView": 2, "componentType": 5123, "count": 3, "type": "SCALAR"}
            ]
        })
    }

    fn glb_bytes(document: &Value, bin: &[u8]) -> Vec<u8> {
        let mut json = serde_json::to_vec(document).unwrap();
        while !json.len().is_multiple_of(4) {
            json.push(b' ');
        }
        let mut bin = bin.to_vec();
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let total = GLB_HEADER_BYTES + 8 + json.len() + 8 + bin.len();
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(json.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&json);
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
        out
    }

    fn embedded_gltf() -> Value {
        let buffer = test_buffer();
        let uri = format!(
            "data:application/octet-stream;base64,{}",
            base64::Engine::encode(&base64::engine::general_purpose::STANDARD, &buffer)
        );
        test_document(json!({"byteLength": buffer.len(), "uri": uri}))
    }

    /// (name, class, kind, triangles as world vertices) per object.
    type Summary = Vec<(String, Option<ObjectClass>, ObjectKind, Vec<[Vec3; 3]>)>;

    fn summary(scene: &Scene) -> Summary {
        scene
            .objects
            .iter()
            .enumerate()
            .map(|(o, obj)| {
                let tris = (0..scene.triangles.len())
                    .filter(|&t| scene.triangle_object[t] as usize == o)
                    .map(|t| scene.triangle(t))
                    .collect();
                (obj.name.clone(), obj.class, obj.kind, tris)
            })
            .collect()
    }

    fn check_test_scene(scene: &Scene) {
        let s = summary(scene);
        let names: Vec<(&str, Option<ObjectClass>, ObjectKind)> =
            s.iter().map(|o| (o.0.as_str(), o.1, o.2)).collect();
        assert_eq!(
            names,
            [
                ("chair_2", Some(ObjectClass::Chair), ObjectKind::Furniture),
                ("box", None, ObjectKind::Clutter),
                ("Vase.002", Some(ObjectClass::Vase), ObjectKind::Furniture),
            ]
        );
        let v = Vec3::new;
        // Parent translation (+10 x) composed with the child's own (+5 z).
        assert_eq!(s[0].3, [[v(10.0, 0.0, 5.0), v(11.0, 0.0, 5.0), v(10.0, 1.0, 5.0)]]);
        // Strip of 4 vertices: two triangles, the second with swapped winding; scaled by 2.
        assert_eq!(
            s[1].3,
            [
                [v(10.0, 0.0, 0.0), v(12.0, 0.0, 0.0), v(10.0, 0.0, 2.0)],
                [v(12.0, 0.0, 0.0), v(12.0, 0.0, 2.0), v(10.0, 0.0, 2.0)]
            ]
        );
        // The unnamed child joins its classed parent's object and inherits its transform.
        assert_eq!(s[2].3, [[v(0.0, 1.0, 0.0), v(1.0, 1.0, 0.0), v(0.0, 2.0, 0.0)]]);
        let chair_material = scene.materials[scene.triangle_material[0] as usize];
        assert_eq!(chair_material.color, [0.5, 0.25, 1.0]);
        let box_t = (0..scene.triangles.len()).find(|&t| scene.triangle_object[t] == 1).unwrap();
        assert_eq!(scene.materials[scene.triangle_material[box_t] as usize].color, DEFAULT_COLOR);
    }

    #[test]
    fn gltf_with_embedded_buffer_keeps_classes_and_transforms() {
        let path = temp_path("embedded", "gltf");
        std::fs::write(&path, serde_json::to_vec_pretty(&embedded_gltf()).unwrap()).unwrap();
        let scene = load_scene_file(&path).unwrap();
        assert_eq!(scene.name, path.display().to_string());
        check_test_scene(&scene);
        std::fs::remove_file(&path).ok();
    }

    #[test]
    fn glb_loads_like_gltf() {
        let gltf_path = temp_path("same", "gltf");
        std::fs::write(&gltf_path, serde_json::to_vec(&embedded_gltf()).unwrap()).unwrap();
        let glb_path = temp_path("same", "glb");
        let buffer = test_buffer();
        std::fs::write(&glb_path, glb_bytes(&test_document(json!({"byteLength": buffer.len()})), &buffer))
            .unwrap();
        let from_gltf = load_scene_file(&gltf_path).unwrap();
        let from_glb = load_scene_file(&glb_path).unwrap();
        check_test_scene(&from_glb);
        assert_eq!(summary(&from_gltf), summary(&from_glb));
        assert_eq!(from_gltf.materials, from_glb.materials);
        std::fs::remove_file(&gltf_path).ok();
        std::fs::remove_file(&glb_path).ok();
    }

    #[test]
    fn external_buffer_relative_and_percent_decoded() {
        let dir = temp_path("external", "d");
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("scene.gltf");
        let buffer = test_buffer();
        std::fs::write(dir.join("my data.bin"), &buffer).unwrap();
        let doc = test_document(json!({"byteLength": buffer.len(), "uri": "my%20data.bin"}));
        std::fs::write(&path, serde_json::to_vec(&doc).unwrap()).unwrap();
        check_test_scene(&load_scene_file(&path).unwrap());

        std::fs::remove_file(dir.join("my data.bin")).unwrap();
        let err = load_scene_file(&path).unwrap_err();
        assert!(matches!(err, SimError::Io { .. }), "{err}");
        assert!(err.to_string().contains("my data.bin"), "{err}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn corrupt_files_are_errors_not_panics() {
        let buffer = test_buffer();
        let good = glb_bytes(&test_document(json!({"byteLength": buffer.len()})), &buffer);
        let mut header_too_short = good.clone();
        header_too_short[8..12].copy_from_slice(&5u32.to_le_bytes());
        let mut bad_accessor = test_document(json!({"byteLength": buffer.len()}));
        bad_accessor["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(99);
        let mut short_view = test_document(json!({"byteLength": buffer.len()}));
        short_view["accessors"][1]["count"] = json!(400);
        let mut wrong_type = test_document(json!({"byteLength": buffer.len()}));
        wrong_type["accessors"][2]["componentType"] = json!(5126);
        let mut zero_count = test_document(json!({"byteLength": buffer.len()}));
        zero_count["accessors"][2]["count"] = json!(0);
        let mut bad_index = buffer.clone();
        bad_index[86..88].copy_from_slice(&7u16.to_le_bytes());
        let mut cycle = test_document(json!({"byteLength": buffer.len()}));
        cycle["nodes"][1]["children"] = json!([0]);
        let no_triangles = json!({"asset": {"version": "2.0"}, "nodes": [{"name": "empty"}]});

        let cases: Vec<(&str, Vec<u8>)> = vec![
            ("empty", Vec::new()),
            ("magic only", b"glTF".to_vec()),
            ("declared length below header", header_too_short),
            ("truncated", good[..good.len() / 2].to_vec()),
            ("garbage after magic", [b"glTF".as_slice(), &[0xff; 40]].concat()),
            ("accessor out of range", glb_bytes(&bad_accessor, &buffer)),
            ("accessor past its view", glb_bytes(&short_view, &buffer)),
            ("float indices", glb_bytes(&wrong_type, &buffer)),
            ("zero-count accessor", glb_bytes(&zero_count, &buffer)),
            (
                "index beyond vertices",
                glb_bytes(&test_document(json!({"byteLength": buffer.len()})), &bad_index),
            ),
            ("no BIN chunk", glb_bytes(&test_document(json!({"byteLength": 92})), &[])[..].to_vec()),
            ("no triangles", glb_bytes(&no_triangles, &[])),
        ];
        for (what, bytes) in cases {
            let path = temp_path("corrupt", "glb");
            std::fs::write(&path, &bytes).unwrap();
            let err = load_scene_file(&path).unwrap_err();
            assert!(err.to_string().contains(&path.display().to_string()), "{what}: {err}");
            std::fs::remove_file(&path).ok();
        }
        // A cycle in the hierarchy is tolerated (each node visited once), not a stack overflow.
        let path = temp_path("cycle", "glb");
        std::fs::write(&path, glb_bytes(&cycle, &buffer)).unwrap();
        if let Ok(scene) = load_scene_file(&path) {
            assert!(scene.objects.len() <= 3);
        }
        std::fs::remove_file(&path).ok();
    }
}
