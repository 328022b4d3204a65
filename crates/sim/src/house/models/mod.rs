//! Furniture, fixtures and clutter built from boxes, frustums and ellipsoids.
//!
//! A piece is first built as an [`Obj`], a list of primitives that is not yet in the scene, so
//! that the placer can test its world bounds before committing it. Local frame of every piece:
//! x across it (centred on x = 0), y up from the surface it stands on, z from its back (z = 0,
//! the side that goes against a wall) towards its front; tables and rugs are centred on x = z = 0.
//!
//! Here live the primitives, the piece they make up ([`Obj`]) and the frames pieces are placed
//! in. The builders, of the 14 classes and of the clutter around them, live beside it by kind:
//! `seating` (chairs, couches, beds), `tables`, `kitchen_bath` (fixtures and appliances of
//! kitchens and bathrooms), `electronics` (TVs, laptops), `storage` (cabinets, wardrobes,
//! bookcases, boxes), `wall_pieces` (clocks, panels, windows) and `decor` (vases, plants, rugs,
//! lamps, stands, bins); `materials` holds the palettes and colour helpers, `outline` the floor
//! outlines the placer tests, `surfaces` the looks of a room's floor, walls and ceiling.

mod decor;
mod electronics;
mod kitchen_bath;
mod materials;
mod outline;
mod seating;
mod storage;
mod surfaces;
mod tables;
#[cfg(test)]
mod tests;
mod wall_pieces;

use self::outline::band_shape;
use crate::{Material, ObjectId, SceneBuilder};
use glam::{Affine3A, Vec3};

pub(super) use self::decor::{bin, ceiling_lamp, coat_stand, floor_lamp, potted_plant, rug, vase};
pub(super) use self::electronics::{laptop, tv};
pub(super) use self::kitchen_bath::{
    COUNTER_D, COUNTER_H, bathtub, microwave, oven, refrigerator, sink_pedestal, sink_top, toilet,
    washing_machine,
};
pub(super) use self::materials::{Mats, WOODS, jitter, solid, tone, tone_rgb, u};
pub(super) use self::outline::Shape;
pub(super) use self::seating::{armchair, bed, chair, couch};
pub(super) use self::storage::{bookcase, boxes, cabinet, furniture_body, wardrobe};
pub(super) use self::surfaces::{RoomLook, room_look};
pub(super) use self::tables::{desk, dining_table, low_table};
pub(super) use self::wall_pieces::{PanelKind, clock, panel, window};

/// Segments of round parts: enough for a 64 × 256 panorama, cheap for the 5 ms budget.
const ROUND_SEGMENTS: u32 = 12;
const SMALL_SEGMENTS: u32 = 8;
const BLOB_SEGMENTS: u32 = 10;
const BLOB_RINGS: u32 = 6;

/// One primitive in its own frame.
#[derive(Clone, Copy, Debug)]
pub(super) enum Prim {
    Cuboid { min: Vec3, max: Vec3 },
    Frustum { base: Vec3, r0: f32, r1: f32, h: f32, seg: u32 },
    Ellipsoid { center: Vec3, radii: Vec3 },
}

impl Prim {
    fn local_bounds(&self) -> (Vec3, Vec3) {
        match *self {
            Prim::Cuboid { min, max } => (min, max),
            Prim::Frustum { base, r0, r1, h, .. } => {
                let r = r0.max(r1);
                (base - Vec3::new(r, 0.0, r), base + Vec3::new(r, h, r))
            }
            Prim::Ellipsoid { center, radii } => (center - radii, center + radii),
        }
    }
}

/// A primitive with its appearance and its transform into the piece's (or the world's) frame.
#[derive(Clone, Copy, Debug)]
pub(super) struct Part {
    prim: Prim,
    mat: Material,
    xf: Affine3A,
}

impl Part {
    fn bounds(&self) -> (Vec3, Vec3) {
        let (lo, hi) = self.prim.local_bounds();
        let mut a = Vec3::splat(f32::INFINITY);
        let mut b = Vec3::splat(f32::NEG_INFINITY);
        for i in 0..8 {
            let c = Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            let p = self.xf.transform_point3(c);
            a = a.min(p);
            b = b.max(p);
        }
        (a, b)
    }
}

/// A piece of furniture not yet in the scene.
#[derive(Clone, Debug, Default)]
pub(super) struct Obj {
    parts: Vec<Part>,
}

fn v3(a: [f32; 3]) -> Vec3 {
    Vec3::from_array(a)
}

impl Obj {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn cuboid(&mut self, mat: Material, min: [f32; 3], max: [f32; 3]) -> &mut Self {
        self.cuboid_xf(mat, Affine3A::IDENTITY, min, max)
    }

    pub fn cuboid_xf(&mut self, mat: Material, xf: Affine3A, min: [f32; 3], max: [f32; 3]) -> &mut Self {
        let (a, b) = (v3(min), v3(max));
        self.parts.push(Part { prim: Prim::Cuboid { min: a.min(b), max: a.max(b) }, mat, xf });
        self
    }

    /// A vertical frustum (cylinder when `r0 == r1`) standing on `base`.
    pub fn frustum(
        &mut self,
        mat: Material,
        base: [f32; 3],
        r0: f32,
        r1: f32,
        h: f32,
        seg: u32,
    ) -> &mut Self {
        self.frustum_xf(mat, Affine3A::IDENTITY, base, r0, r1, h, seg)
    }

    #[allow(clippy::too_many_arguments)]
    pub fn frustum_xf(
        &mut self,
        mat: Material,
        xf: Affine3A,
        base: [f32; 3],
        r0: f32,
        r1: f32,
        h: f32,
        seg: u32,
    ) -> &mut Self {
        self.parts.push(Part { prim: Prim::Frustum { base: v3(base), r0, r1, h, seg }, mat, xf });
        self
    }

    pub fn ellipsoid(&mut self, mat: Material, center: [f32; 3], radii: [f32; 3]) -> &mut Self {
        self.parts.push(Part {
            prim: Prim::Ellipsoid { center: v3(center), radii: v3(radii) },
            mat,
            xf: Affine3A::IDENTITY,
        });
        self
    }

    /// Appends the parts of `other`.
    pub fn merge(&mut self, other: Obj) -> &mut Self {
        self.parts.extend(other.parts);
        self
    }

    /// The piece moved by `xf` (applied after the parts' own transforms).
    pub fn transformed(&self, xf: &Affine3A) -> Obj {
        Obj { parts: self.parts.iter().map(|p| Part { xf: *xf * p.xf, ..*p }).collect() }
    }

    /// Axis-aligned bounds of all parts.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut a = Vec3::splat(f32::INFINITY);
        let mut b = Vec3::splat(f32::NEG_INFINITY);
        for p in &self.parts {
            let (lo, hi) = p.bounds();
            a = a.min(lo);
            b = b.max(hi);
        }
        (a, b)
    }

    /// Floor outlines of the parts that reach into the height band [y0, y1]: round parts as
    /// circles, everything else as its bounding rectangle, so that the gaps the placer sees are
    /// the gaps a navigability grid rasterising the triangles will see.
    pub fn band_shapes(&self, y0: f32, y1: f32) -> Vec<Shape> {
        self.parts.iter().filter_map(|p| band_shape(p, y0, y1)).collect()
    }

    /// Adds the parts to the scene as triangles of `object`.
    pub fn emit(&self, b: &mut SceneBuilder, mats: &mut Mats, object: ObjectId) {
        for p in &self.parts {
            let m = mats.id(b, p.mat);
            match p.prim {
                Prim::Cuboid { min, max } => {
                    b.add_box(object, m, &p.xf, min, max);
                    if let Some(q) = filler(p, min, max) {
                        b.add_quad(object, m, &p.xf, q);
                    }
                }
                Prim::Frustum { base, r0, r1, h, seg } => {
                    b.add_frustum(object, m, &p.xf, base, r0, r1, h, seg)
                }
                Prim::Ellipsoid { center, radii } => {
                    b.add_ellipsoid(object, m, &p.xf, center, radii, BLOB_SEGMENTS, BLOB_RINGS)
                }
            }
        }
    }
}

/// Height of the hidden slab inside tall closed boxes, metres.
const FILLER_Y_M: f32 = 0.5;

/// A hidden horizontal quad inside a tall closed box (wardrobe, refrigerator) at mid obstacle
/// height. A box is hollow to a navigability test that rasterises triangles or casts rays down
/// from the agent's height: without it the inside of a wardrobe would be an island of "free"
/// floor. Never seen by the camera, which cannot get inside.
fn filler(p: &Part, min: Vec3, max: Vec3) -> Option<[Vec3; 4]> {
    let (lo, hi) = p.bounds();
    if lo.y >= FILLER_Y_M - 0.05 || hi.y <= 0.88 || hi.x - lo.x < 0.25 || hi.z - lo.z < 0.25 {
        return None;
    }
    let y = FILLER_Y_M - p.xf.translation.y;
    let e = 1e-3;
    let q = [
        Vec3::new(min.x + e, y, min.z + e),
        Vec3::new(min.x + e, y, max.z - e),
        Vec3::new(max.x - e, y, max.z - e),
        Vec3::new(max.x - e, y, min.z + e),
    ];
    // Only for boxes turned about Y alone, where local height maps straight to world height.
    let world = p.xf.transform_point3(q[0]);
    ((world.y - FILLER_Y_M).abs() < 1e-3).then_some(q)
}

fn rot_y(theta: f32) -> Affine3A {
    Affine3A::from_rotation_y(theta)
}

fn at(x: f32, y: f32, z: f32) -> Affine3A {
    Affine3A::from_translation(Vec3::new(x, y, z))
}

/// A frame turned about Y by `theta` and moved to `(x, y, z)`.
pub(super) fn frame(x: f32, y: f32, z: f32, theta: f32) -> Affine3A {
    at(x, y, z) * rot_y(theta)
}
