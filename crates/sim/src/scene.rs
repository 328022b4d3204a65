//! Triangle-mesh scenes: every triangle belongs to an object (which may carry one of the 14
//! classes) and has a material (a base colour and an optional procedural texture).
//!
//! Scenes are built with [`SceneBuilder`], by the procedural house generator or by the importers,
//! and validated once in [`SceneBuilder::build`], so that the renderer and the navigability code can
//! trust them (finite vertices, valid indices, at least one triangle).

use crate::error::{Result, SimError};
use glam::{Affine3A, Vec3};
use serde::{Deserialize, Serialize};
use tlo2m_core::ObjectClass;

/// Index of an object in [`Scene::objects`].
pub type ObjectId = u32;
/// Index of a material in [`Scene::materials`].
pub type MaterialId = u32;

/// What an object is, beyond its class. Structure bounds the rooms; furniture carries a class;
/// clutter is unlabelled stuff (wardrobes, shelves, boxes) that a detector must not report.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectKind {
    /// Walls, floors, ceilings, door frames.
    Structure,
    /// An object of one of the 14 classes.
    Furniture,
    /// Unlabelled furniture and objects.
    Clutter,
}

/// One object of a scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneObject {
    /// Name (from the file, or given by the generator, e.g. `chair_3`).
    pub name: String,
    /// Its class, if it is one of the 14.
    pub class: Option<ObjectClass>,
    /// Structure, furniture or clutter.
    pub kind: ObjectKind,
}

/// A procedural texture, evaluated at the world hit point on the plane the surface faces most
/// (planar projection along the normal's dominant axis). Colours are linear RGB in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Texture {
    /// The base colour only.
    Solid,
    /// Squares of edge `size_m` alternating between the base colour and `other`.
    Checker {
        /// Square edge, metres.
        size_m: f32,
        /// Second colour.
        other: [f32; 3],
    },
    /// Stripes of period `period_m` along the first in-plane axis; `other` covers `fraction` of it.
    Stripes {
        /// Stripe period, metres.
        period_m: f32,
        /// Fraction of each period in `other`.
        fraction: f32,
        /// Stripe colour.
        other: [f32; 3],
    },
    /// Floorboards: planks `width_m` wide and `length_m` long with staggered joints, each plank's
    /// shade varied by up to `variation`.
    Planks {
        /// Plank width, metres.
        width_m: f32,
        /// Plank length, metres.
        length_m: f32,
        /// Relative shade variation between planks.
        variation: f32,
    },
    /// Square tiles of edge `size_m` separated by grout lines `grout_m` wide.
    Tiles {
        /// Tile edge, metres.
        size_m: f32,
        /// Grout line width, metres.
        grout_m: f32,
        /// Grout colour.
        grout: [f32; 3],
    },
    /// Smooth value noise of feature size `scale_m` modulating the base colour by ±`amplitude`.
    Noise {
        /// Feature size, metres.
        scale_m: f32,
        /// Relative modulation.
        amplitude: f32,
    },
}

/// Surface appearance.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// Base colour, linear RGB in [0, 1].
    pub color: [f32; 3],
    /// Procedural texture on top of the base colour.
    pub texture: Texture,
}

impl Material {
    /// A plain material of an sRGB colour given as bytes.
    pub fn solid_srgb(rgb: [u8; 3]) -> Self {
        Self { color: srgb_to_linear(rgb), texture: Texture::Solid }
    }

    /// A textured material of an sRGB colour given as bytes.
    pub fn textured_srgb(rgb: [u8; 3], texture: Texture) -> Self {
        Self { color: srgb_to_linear(rgb), texture }
    }
}

/// sRGB bytes to linear RGB.
pub fn srgb_to_linear(rgb: [u8; 3]) -> [f32; 3] {
    rgb.map(|c| {
        let c = c as f32 / 255.0;
        if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
    })
}

/// Linear RGB (any range, clamped) to sRGB bytes.
pub fn linear_to_srgb(rgb: [f32; 3]) -> [u8; 3] {
    rgb.map(|c| {
        let c = c.clamp(0.0, 1.0);
        let s = if c <= 0.003_130_8 { c * 12.92 } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 };
        (s * 255.0 + 0.5) as u8
    })
}

/// The kind of a room of a procedural house.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[allow(missing_docs)]
pub enum RoomKind {
    Bedroom,
    Bathroom,
    Kitchen,
    Living,
    Dining,
    Hall,
}

impl RoomKind {
    /// Snake-case name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Bedroom => "bedroom",
            Self::Bathroom => "bathroom",
            Self::Kitchen => "kitchen",
            Self::Living => "living",
            Self::Dining => "dining",
            Self::Hall => "hall",
        }
    }
}

/// An axis-aligned room footprint (procedural houses record theirs; imported scenes have none).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Room {
    /// Kind of room.
    pub kind: RoomKind,
    /// Lower corner (x, z) of the floor, metres.
    pub min: [f32; 2],
    /// Upper corner (x, z) of the floor, metres.
    pub max: [f32; 2],
}

/// A validated triangle-mesh scene.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Name (a built-in scene name or the file path).
    pub name: String,
    /// Vertex positions, world frame, metres.
    pub positions: Vec<Vec3>,
    /// Triangles as vertex indices.
    pub triangles: Vec<[u32; 3]>,
    /// The object of each triangle.
    pub triangle_object: Vec<ObjectId>,
    /// The material of each triangle.
    pub triangle_material: Vec<MaterialId>,
    /// Objects.
    pub objects: Vec<SceneObject>,
    /// Materials.
    pub materials: Vec<Material>,
    /// Room footprints, when known.
    pub rooms: Vec<Room>,
    /// Floors outside the home (terraces, balconies), as (x, z) polygons, metres: the agent may
    /// walk there, but no episode starts or ends there (see [`crate::NavGrid::episode_cells`]).
    pub outdoor: Vec<Vec<[f32; 2]>>,
    /// What the importer skipped or could not read (a furniture model that is missing, a door
    /// that cuts no wall), one line each; empty for the built-in houses.
    pub warnings: Vec<String>,
}

impl Scene {
    /// Axis-aligned bounds of all vertices (min, max).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for p in &self.positions {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        (lo, hi)
    }

    /// The three vertices of triangle `t`.
    pub fn triangle(&self, t: usize) -> [Vec3; 3] {
        self.triangles[t].map(|i| self.positions[i as usize])
    }

    /// The class of the object that triangle `t` belongs to.
    pub fn triangle_class(&self, t: usize) -> Option<ObjectClass> {
        self.objects[self.triangle_object[t] as usize].class
    }
}

/// The eight corners of the box `[min, max]`: corner `i` takes `max` on x, y, z where bits 0, 1,
/// 2 of `i` are set.
pub(crate) fn box_corners(min: Vec3, max: Vec3) -> [Vec3; 8] {
    std::array::from_fn(|i| {
        Vec3::new(
            if i & 1 == 0 { min.x } else { max.x },
            if i & 2 == 0 { min.y } else { max.y },
            if i & 4 == 0 { min.z } else { max.z },
        )
    })
}

/// Builds a [`Scene`] from objects, materials and primitives.
#[derive(Clone, Debug, Default)]
pub struct SceneBuilder {
    scene_name: String,
    positions: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    triangle_object: Vec<ObjectId>,
    triangle_material: Vec<MaterialId>,
    objects: Vec<SceneObject>,
    materials: Vec<Material>,
    rooms: Vec<Room>,
    outdoor: Vec<Vec<[f32; 2]>>,
}

impl SceneBuilder {
    /// An empty builder for a scene called `name`.
    pub fn new(name: impl Into<String>) -> Self {
        Self { scene_name: name.into(), ..Default::default() }
    }

    /// Adds a material.
    pub fn material(&mut self, material: Material) -> MaterialId {
        self.materials.push(material);
        (self.materials.len() - 1) as MaterialId
    }

    /// Adds an object.
    pub fn object(
        &mut self,
        name: impl Into<String>,
        class: Option<ObjectClass>,
        kind: ObjectKind,
    ) -> ObjectId {
        self.objects.push(SceneObject { name: name.into(), class, kind });
        (self.objects.len() - 1) as ObjectId
    }

    /// Records a room footprint.
    pub fn room(&mut self, room: Room) {
        self.rooms.push(room);
    }

    /// Records a floor outside the home, an (x, z) polygon in metres (see [`Scene::outdoor`]).
    pub fn outdoor_floor(&mut self, polygon: Vec<[f32; 2]>) {
        self.outdoor.push(polygon);
    }

    /// Number of triangles so far.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Adds a mesh: `positions` transformed by `world_from_local`, triangles indexing into them.
    pub fn add_mesh(
        &mut self,
        object: ObjectId,
        material: MaterialId,
        world_from_local: &Affine3A,
        positions: &[Vec3],
        triangles: &[[u32; 3]],
    ) {
        let base = self.positions.len() as u32;
        self.positions.extend(positions.iter().map(|p| world_from_local.transform_point3(*p)));
        for t in triangles {
            self.triangles.push([t[0] + base, t[1] + base, t[2] + base]);
            self.triangle_object.push(object);
            self.triangle_material.push(material);
        }
    }

    /// Adds one triangle in world coordinates.
    pub fn add_triangle(&mut self, object: ObjectId, material: MaterialId, v: [Vec3; 3]) {
        self.add_mesh(object, material, &Affine3A::IDENTITY, &v, &[[0, 1, 2]]);
    }

    /// Adds a planar quad `a b c d` (in order around its edge) as two triangles.
    pub fn add_quad(&mut self, object: ObjectId, material: MaterialId, xf: &Affine3A, q: [Vec3; 4]) {
        self.add_mesh(object, material, xf, &q, &[[0, 1, 2], [0, 2, 3]]);
    }

    /// Adds the six faces of the box `[min, max]` (local frame) transformed by `xf`.
    pub fn add_box(&mut self, object: ObjectId, material: MaterialId, xf: &Affine3A, min: Vec3, max: Vec3) {
        let corners = box_corners(min, max);
        // Outward-facing quads (counter-clockwise seen from outside).
        const FACES: [[u32; 4]; 6] =
            [[0, 4, 6, 2], [1, 3, 7, 5], [0, 1, 5, 4], [2, 6, 7, 3], [0, 2, 3, 1], [4, 5, 7, 6]];
        let tris: Vec<[u32; 3]> =
            FACES.iter().flat_map(|f| [[f[0], f[1], f[2]], [f[0], f[2], f[3]]]).collect();
        self.add_mesh(object, material, xf, &corners, &tris);
    }

    /// Adds a closed vertical cylinder (local frame: axis +Y, base at `base`), `segments` around.
    #[allow(clippy::too_many_arguments)]
    pub fn add_cylinder(
        &mut self,
        object: ObjectId,
        material: MaterialId,
        xf: &Affine3A,
        base: Vec3,
        radius: f32,
        height: f32,
        segments: u32,
    ) {
        self.add_frustum(object, material, xf, base, radius, radius, height, segments);
    }

    /// Adds a closed vertical frustum (a cylinder whose top radius differs from its bottom's).
    #[allow(clippy::too_many_arguments)]
    pub fn add_frustum(
        &mut self,
        object: ObjectId,
        material: MaterialId,
        xf: &Affine3A,
        base: Vec3,
        radius_bottom: f32,
        radius_top: f32,
        height: f32,
        segments: u32,
    ) {
        let n = segments.max(3);
        let mut pos = Vec::with_capacity(2 * n as usize + 2);
        for i in 0..n {
            let a = std::f32::consts::TAU * i as f32 / n as f32;
            let (s, c) = a.sin_cos();
            pos.push(base + Vec3::new(radius_bottom * c, 0.0, radius_bottom * s));
            pos.push(base + Vec3::new(radius_top * c, height, radius_top * s));
        }
        pos.push(base);
        pos.push(base + Vec3::new(0.0, height, 0.0));
        let (cb, ct) = (2 * n, 2 * n + 1);
        let mut tris = Vec::with_capacity(4 * n as usize);
        for i in 0..n {
            let j = (i + 1) % n;
            let (b0, t0, b1, t1) = (2 * i, 2 * i + 1, 2 * j, 2 * j + 1);
            tris.push([b0, t0, t1]);
            tris.push([b0, t1, b1]);
            tris.push([cb, b0, b1]);
            tris.push([ct, t1, t0]);
        }
        self.add_mesh(object, material, xf, &pos, &tris);
    }

    /// Adds a UV sphere of `radius` centred at `center` (local frame), scaled per axis by `scale`.
    #[allow(clippy::too_many_arguments)]
    pub fn add_ellipsoid(
        &mut self,
        object: ObjectId,
        material: MaterialId,
        xf: &Affine3A,
        center: Vec3,
        radii: Vec3,
        segments: u32,
        rings: u32,
    ) {
        let (n, m) = (segments.max(3), rings.max(2));
        let mut pos = Vec::new();
        for r in 0..=m {
            let phi = std::f32::consts::PI * r as f32 / m as f32;
            let (sp, cp) = phi.sin_cos();
            for i in 0..n {
                let a = std::f32::consts::TAU * i as f32 / n as f32;
                let (s, c) = a.sin_cos();
                pos.push(center + radii * Vec3::new(sp * c, cp, sp * s));
            }
        }
        let mut tris = Vec::new();
        for r in 0..m {
            for i in 0..n {
                let j = (i + 1) % n;
                let (a, b, c, d) = (r * n + i, r * n + j, (r + 1) * n + i, (r + 1) * n + j);
                if r > 0 {
                    tris.push([a, b, c]);
                }
                if r + 1 < m {
                    tris.push([b, d, c]);
                }
            }
        }
        self.add_mesh(object, material, xf, &pos, &tris);
    }

    /// Validates and returns the scene: at least one triangle, finite vertices, indices in range,
    /// every triangle's object and material defined. Degenerate (zero-area) triangles are dropped.
    pub fn build(self) -> Result<Scene> {
        let invalid = |message: String| SimError::InvalidScene { scene: self.scene_name.clone(), message };
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(invalid(format!("vertex {i} is not finite ({})", self.positions[i])));
        }
        let nv = self.positions.len() as u32;
        let mut keep = Vec::with_capacity(self.triangles.len());
        for (t, tri) in self.triangles.iter().enumerate() {
            if tri.iter().any(|&i| i >= nv) {
                return Err(invalid(format!("triangle {t} indexes a vertex beyond the {nv} there are")));
            }
            if self.triangle_object[t] as usize >= self.objects.len()
                || self.triangle_material[t] as usize >= self.materials.len()
            {
                return Err(invalid(format!("triangle {t} refers to an undefined object or material")));
            }
            let [a, b, c] = tri.map(|i| self.positions[i as usize]);
            if (b - a).cross(c - a).length_squared() > 1e-14 {
                keep.push(t);
            }
        }
        if keep.is_empty() {
            return Err(invalid("no triangles (an empty scene or only degenerate faces)".into()));
        }
        let triangles = keep.iter().map(|&t| self.triangles[t]).collect();
        let triangle_object = keep.iter().map(|&t| self.triangle_object[t]).collect();
        let triangle_material = keep.iter().map(|&t| self.triangle_material[t]).collect();
        Ok(Scene {
            name: self.scene_name,
            positions: self.positions,
            triangles,
            triangle_object,
            triangle_material,
            objects: self.objects,
            materials: self.materials,
            rooms: self.rooms,
            outdoor: self.outdoor,
            warnings: Vec::new(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builder_validates() {
        let mut b = SceneBuilder::new("t");
        let m = b.material(Material::solid_srgb([200, 10, 10]));
        let o = b.object("chair_1", Some(ObjectClass::Chair), ObjectKind::Furniture);
        b.add_box(o, m, &Affine3A::IDENTITY, Vec3::ZERO, Vec3::ONE);
        let s = b.build().unwrap();
        assert_eq!(s.triangles.len(), 12);
        assert_eq!(s.triangle_class(0), Some(ObjectClass::Chair));
        assert_eq!(s.bounds(), (Vec3::ZERO, Vec3::ONE));

        let empty = SceneBuilder::new("empty").build().unwrap_err().to_string();
        assert!(empty.contains("empty") && empty.contains("no triangles"), "{empty}");

        let mut b = SceneBuilder::new("nan");
        let m = b.material(Material::solid_srgb([1, 2, 3]));
        let o = b.object("x", None, ObjectKind::Clutter);
        b.add_triangle(o, m, [Vec3::ZERO, Vec3::X, Vec3::new(f32::NAN, 0.0, 1.0)]);
        assert!(b.build().unwrap_err().to_string().contains("not finite"));
    }

    #[test]
    fn box_faces_point_outwards() {
        let mut b = SceneBuilder::new("t");
        let m = b.material(Material::solid_srgb([1, 2, 3]));
        let o = b.object("b", None, ObjectKind::Clutter);
        b.add_box(o, m, &Affine3A::IDENTITY, Vec3::splat(-1.0), Vec3::splat(1.0));
        let s = b.build().unwrap();
        for t in 0..s.triangles.len() {
            let [a, bb, c] = s.triangle(t);
            let n = (bb - a).cross(c - a);
            let centroid = (a + bb + c) / 3.0;
            assert!(n.dot(centroid) > 0.0, "face {t} points inwards");
        }
    }

    #[test]
    fn srgb_round_trip() {
        for v in 0..=255u8 {
            assert_eq!(linear_to_srgb(srgb_to_linear([v, v, v])), [v, v, v]);
        }
    }
}
