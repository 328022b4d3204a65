//! Furniture, fixtures and clutter built from boxes, frustums and ellipsoids.
//!
//! A piece is first built as an [`Obj`], a list of primitives that is not yet in the scene, so
//! that the placer can test its world bounds before committing it. Local frame of every piece:
//! x across it (centred on x = 0), y up from the surface it stands on, z from its back (z = 0,
//! the side that goes against a wall) towards its front; tables and rugs are centred on x = z = 0.

use super::plan::Rect;
use crate::{Material, MaterialId, ObjectId, SceneBuilder, Texture};
use glam::{Affine3A, Vec2, Vec3};
use std::f32::consts::FRAC_PI_2;
use tlo2m_core::Rng;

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

/// The floor outline of the slice of `p` between heights `y0` and `y1`, like a navigability
/// grid that clips triangles to the band sees it: a box by its bounds, a round part (upright
/// frustum, ellipsoid) by the widest ring of its tessellation inside the band.
fn band_shape(p: &Part, y0: f32, y1: f32) -> Option<Shape> {
    let (lo, hi) = p.bounds();
    if lo.y >= y1 || hi.y <= y0 {
        return None;
    }
    let rect = Rect::new(Vec2::new(lo.x, lo.z), Vec2::new(hi.x, hi.z));
    let size = rect.size();
    // Round parts are only ever turned about Y and moved, so local heights are world heights
    // less the translation; anything else keeps its (conservative) bounds.
    let ty = p.xf.translation.y;
    let upright = (p.xf.transform_vector3(Vec3::Y) - Vec3::Y).length() < 1e-4;
    if !upright || (size.x - size.y).abs() > 1e-3 {
        return Some(Shape::Rect(rect));
    }
    let (b0, b1) = (y0 - ty, y1 - ty);
    // Widest radius of a piecewise-linear profile (height, radius) inside [b0, b1].
    let widest = |profile: &[(f32, f32)]| -> f32 {
        let mut best: f32 = 0.0;
        for w in profile.windows(2) {
            let ((ya, ra), (yb, rb)) = (w[0], w[1]);
            let (lo, hi) = (ya.min(yb), ya.max(yb));
            let (c0, c1) = (lo.max(b0), hi.min(b1));
            if c0 > c1 {
                continue;
            }
            let at = |y: f32| {
                if (yb - ya).abs() < 1e-6 { ra.max(rb) } else { ra + (rb - ra) * (y - ya) / (yb - ya) }
            };
            best = best.max(at(c0)).max(at(c1));
        }
        best
    };
    let (full, r) = match p.prim {
        Prim::Cuboid { .. } => return Some(Shape::Rect(rect)),
        Prim::Frustum { base, r0, r1, h, .. } => {
            (r0.max(r1), widest(&[(base.y, 0.0), (base.y, r0), (base.y + h, r1), (base.y + h, 0.0)]))
        }
        Prim::Ellipsoid { center, radii } => {
            let rings: Vec<(f32, f32)> = (0..=BLOB_RINGS)
                .map(|k| {
                    let phi = std::f32::consts::PI * k as f32 / BLOB_RINGS as f32;
                    (center.y + radii.y * phi.cos(), radii.x * phi.sin())
                })
                .collect();
            (radii.x, widest(&rings))
        }
    };
    if full <= 0.0 || r <= 0.0 {
        return None;
    }
    Some(Shape::Circle { c: rect.center(), r: size.x * 0.5 * r / full })
}

/// The floor outline of an obstacle.
#[derive(Clone, Copy, Debug)]
pub(super) enum Shape {
    Rect(Rect),
    Circle { c: Vec2, r: f32 },
}

impl Shape {
    /// Distance from `p` to the outline, 0 inside.
    pub fn distance(&self, p: Vec2) -> f32 {
        match *self {
            Shape::Rect(r) => r.distance(p),
            Shape::Circle { c, r } => (p.distance(c) - r).max(0.0),
        }
    }

    pub fn bounds(&self) -> Rect {
        match *self {
            Shape::Rect(r) => r,
            Shape::Circle { c, r } => Rect::new(c - Vec2::splat(r), c + Vec2::splat(r)),
        }
    }
}

/// Materials added to the scene once each.
#[derive(Debug, Default)]
pub(super) struct Mats {
    list: Vec<(Material, MaterialId)>,
}

impl Mats {
    pub fn id(&mut self, b: &mut SceneBuilder, m: Material) -> MaterialId {
        if let Some((_, id)) = self.list.iter().find(|(x, _)| *x == m) {
            return *id;
        }
        let id = b.material(m);
        self.list.push((m, id));
        id
    }
}

// ---------------------------------------------------------------------------------------------
// Colours.

pub(super) fn u(rng: &mut Rng, lo: f32, hi: f32) -> f32 {
    rng.uniform(lo as f64, hi as f64) as f32
}

pub(super) fn pick<T: Copy>(rng: &mut Rng, items: &[T]) -> T {
    items[rng.below(items.len())]
}

/// `rgb` with each channel moved by up to ±`amount`.
pub(super) fn jitter(rng: &mut Rng, rgb: [u8; 3], amount: i32) -> [u8; 3] {
    let j = (rng.range_inclusive(-(amount as i64), amount as i64)) as i32;
    rgb.map(|c| (c as i32 + j + rng.range_inclusive(-2, 2) as i32).clamp(0, 255) as u8)
}

/// A colour from `palette`, jittered, as bytes.
pub(super) fn tone_rgb(rng: &mut Rng, palette: &[[u8; 3]], amount: i32) -> [u8; 3] {
    let c = pick(rng, palette);
    jitter(rng, c, amount)
}

pub(super) fn solid(rgb: [u8; 3]) -> Material {
    Material::solid_srgb(rgb)
}

/// A colour from `palette`, jittered.
pub(super) fn tone(rng: &mut Rng, palette: &[[u8; 3]], amount: i32) -> Material {
    let c = pick(rng, palette);
    solid(jitter(rng, c, amount))
}

pub(super) const WOODS: &[[u8; 3]] =
    &[[196, 160, 112], [160, 115, 70], [110, 75, 50], [222, 196, 150], [90, 60, 40], [180, 140, 95]];
const PAINTED: &[[u8; 3]] =
    &[[235, 235, 230], [40, 40, 42], [200, 205, 210], [120, 130, 140], [225, 215, 195]];
const FABRICS: &[[u8; 3]] = &[
    [70, 90, 130],
    [120, 120, 125],
    [150, 60, 55],
    [60, 110, 80],
    [190, 170, 140],
    [80, 70, 65],
    [200, 120, 60],
    [100, 80, 140],
];
const BEDDING: &[[u8; 3]] =
    &[[235, 235, 240], [170, 190, 220], [220, 190, 190], [190, 210, 180], [230, 220, 170], [140, 150, 170]];
const CERAMIC: [u8; 3] = [244, 244, 240];
const STEEL: &[[u8; 3]] = &[[190, 192, 196], [160, 163, 168], [225, 225, 222]];
const DARK_GLASS: [u8; 3] = [25, 28, 35];
const VASES: &[[u8; 3]] = &[
    [30, 60, 140],
    [180, 40, 40],
    [235, 225, 200],
    [40, 130, 120],
    [200, 150, 40],
    [90, 40, 100],
    [20, 20, 25],
];
const LEAVES: &[[u8; 3]] = &[[50, 120, 45], [35, 95, 40], [80, 140, 60], [40, 110, 80]];
const POTS: &[[u8; 3]] = &[[180, 95, 60], [235, 235, 230], [60, 60, 65], [150, 120, 90]];
const BOOKS: &[[u8; 3]] = &[
    [150, 30, 30],
    [30, 60, 120],
    [40, 110, 60],
    [220, 200, 150],
    [60, 50, 45],
    [200, 120, 40],
    [230, 230, 225],
    [90, 40, 90],
];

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

// ---------------------------------------------------------------------------------------------
// The 14 classes.

/// A dining or desk chair facing +z (its back at z = 0).
pub(super) fn chair(rng: &mut Rng) -> Obj {
    let wood = tone(rng, WOODS, 10);
    let seat = if rng.chance(0.5) { wood } else { tone(rng, FABRICS, 10) };
    let w = u(rng, 0.42, 0.48);
    let d = u(rng, 0.42, 0.47);
    let hs = u(rng, 0.44, 0.47);
    let hb = u(rng, 0.84, 0.95);
    let l = 0.035;
    let mut o = Obj::new();
    for (x, z, top) in [
        (-w / 2.0, d - l, hs - 0.04),
        (w / 2.0 - l, d - l, hs - 0.04),
        (-w / 2.0, 0.0, hb),
        (w / 2.0 - l, 0.0, hb),
    ] {
        o.cuboid(wood, [x, 0.0, z], [x + l, top, z + l]);
    }
    o.cuboid(seat, [-w / 2.0, hs - 0.045, 0.0], [w / 2.0, hs, d]);
    if rng.chance(0.5) {
        o.cuboid(seat, [-w / 2.0 + l, hs + 0.12, 0.005], [w / 2.0 - l, hb - 0.02, 0.03]);
    } else {
        for k in 0..2 {
            let y = hb - 0.05 - 0.14 * k as f32;
            o.cuboid(wood, [-w / 2.0 + l, y - 0.07, 0.005], [w / 2.0 - l, y, 0.03]);
        }
    }
    o
}

/// An upholstered armchair facing +z (COCO counts it as a chair).
pub(super) fn armchair(rng: &mut Rng) -> Obj {
    let fabric = tone(rng, FABRICS, 12);
    let (w, d) = (u(rng, 0.75, 0.9), u(rng, 0.75, 0.85));
    couch_like(rng, fabric, w, d, 1)
}

fn couch_like(rng: &mut Rng, fabric: Material, w: f32, d: f32, cushions: usize) -> Obj {
    let legs = tone(rng, &[[40, 30, 25], [150, 110, 70], [180, 180, 185]], 8);
    let cushion = solid(jitter(rng, linear_rgb_bytes(fabric), 6));
    let (hb, ha, hs) = (u(rng, 0.78, 0.9), u(rng, 0.55, 0.65), 0.42);
    let arm = u(rng, 0.12, 0.2);
    let back = u(rng, 0.18, 0.25);
    let mut o = Obj::new();
    let f = 0.04;
    for (x, z) in [
        (-w / 2.0 + 0.03, 0.03),
        (w / 2.0 - 0.03 - f, 0.03),
        (-w / 2.0 + 0.03, d - 0.03 - f),
        (w / 2.0 - 0.03 - f, d - 0.03 - f),
    ] {
        o.cuboid(legs, [x, 0.0, z], [x + f, 0.08, z + f]);
    }
    o.cuboid(fabric, [-w / 2.0, 0.08, 0.0], [w / 2.0, hs - 0.08, d]);
    o.cuboid(fabric, [-w / 2.0, 0.08, 0.0], [w / 2.0, hb, back]);
    o.cuboid(fabric, [-w / 2.0, 0.08, back], [-w / 2.0 + arm, ha, d]);
    o.cuboid(fabric, [w / 2.0 - arm, 0.08, back], [w / 2.0, ha, d]);
    let inner = w - 2.0 * arm;
    let n = cushions.max(1);
    for k in 0..n {
        let x0 = -w / 2.0 + arm + inner * k as f32 / n as f32;
        let x1 = x0 + inner / n as f32 - 0.01;
        o.cuboid(cushion, [x0 + 0.005, hs - 0.08, back], [x1, hs + 0.02, d - 0.01]);
    }
    o
}

fn linear_rgb_bytes(m: Material) -> [u8; 3] {
    crate::linear_to_srgb(m.color)
}

/// A couch (sofa) facing +z: base, back, arms, seat cushions.
pub(super) fn couch(rng: &mut Rng, w: f32) -> Obj {
    let fabric = tone(rng, FABRICS, 12);
    let d = u(rng, 0.85, 0.95);
    let n = if w > 2.0 { 3 } else { 2 };
    couch_like(rng, fabric, w, d, n)
}

/// A dining table centred on the origin, `w` along x, `d` along z: a top on four legs.
pub(super) fn dining_table(rng: &mut Rng, w: f32, d: f32) -> Obj {
    let wood = tone(rng, WOODS, 10);
    let legs = if rng.chance(0.7) { wood } else { tone(rng, PAINTED, 5) };
    let h = u(rng, 0.73, 0.77);
    let mut o = Obj::new();
    o.cuboid(wood, [-w / 2.0, h - 0.04, -d / 2.0], [w / 2.0, h, d / 2.0]);
    let l = 0.06;
    let (x0, z0) = (w / 2.0 - 0.05 - l, d / 2.0 - 0.05 - l);
    for (x, z) in [(-x0 - l, -z0 - l), (x0, -z0 - l), (-x0 - l, z0), (x0, z0)] {
        o.cuboid(legs, [x, 0.0, z], [x + l, h - 0.04, z + l]);
    }
    o.cuboid(wood, [-x0, h - 0.12, -z0], [x0, h - 0.04, z0]);
    o
}

/// A bed with its headboard at z = 0, `w` wide and `l` long.
pub(super) fn bed(rng: &mut Rng, w: f32, l: f32) -> Obj {
    let wood = if rng.chance(0.3) { tone(rng, FABRICS, 10) } else { tone(rng, WOODS, 10) };
    let sheet = tone(rng, &[[240, 240, 238], [230, 228, 220]], 4);
    let duvet = tone(rng, BEDDING, 10);
    let pillow = tone(rng, &[[245, 245, 245], [230, 230, 235]], 4);
    let mut o = Obj::new();
    let hw = w / 2.0 + 0.03;
    let f = 0.06;
    for (x, z) in [(-hw, 0.06), (hw - f, 0.06), (-hw, l - f), (hw - f, l - f)] {
        o.cuboid(wood, [x, 0.0, z], [x + f, 0.12, z + f]);
    }
    o.cuboid(wood, [-hw, 0.12, 0.06], [hw, 0.3, l]);
    o.cuboid(sheet, [-w / 2.0, 0.3, 0.08], [w / 2.0, 0.52, l - 0.02]);
    o.cuboid(duvet, [-w / 2.0 - 0.02, 0.42, 0.65], [w / 2.0 + 0.02, 0.57, l + 0.01]);
    let pillows = if w > 1.2 { 2 } else { 1 };
    for k in 0..pillows {
        let pw = w / pillows as f32 - 0.1;
        let x0 = -w / 2.0 + 0.05 + k as f32 * (w / pillows as f32);
        o.cuboid(pillow, [x0, 0.52, 0.12], [x0 + pw, 0.64, 0.5]);
    }
    let hh = u(rng, 0.9, 1.15);
    o.cuboid(wood, [-hw - 0.02, 0.0, 0.0], [hw + 0.02, hh, 0.06]);
    o
}

/// A toilet against the wall: tank, elliptic bowl, seat.
pub(super) fn toilet(rng: &mut Rng) -> Obj {
    let white = solid(jitter(rng, CERAMIC, 4));
    let seat = if rng.chance(0.7) { white } else { tone(rng, &[[60, 60, 62], [200, 170, 130]], 6) };
    let mut o = Obj::new();
    o.cuboid(white, [-0.19, 0.4, 0.01], [0.19, 0.78, 0.19]);
    o.cuboid(white, [-0.2, 0.78, 0.0], [0.2, 0.8, 0.2]);
    o.cuboid(white, [-0.11, 0.0, 0.12], [0.11, 0.3, 0.42]);
    let bowl = at(0.0, 0.0, 0.44) * Affine3A::from_scale(Vec3::new(1.0, 1.0, 1.3));
    o.frustum_xf(white, bowl, [0.0, 0.15, 0.0], 0.13, 0.18, 0.23, ROUND_SEGMENTS);
    o.frustum_xf(seat, bowl, [0.0, 0.38, 0.0], 0.185, 0.185, 0.025, ROUND_SEGMENTS);
    o
}

/// A washbasin on a pedestal, against the wall.
pub(super) fn sink_pedestal(rng: &mut Rng) -> Obj {
    let white = solid(jitter(rng, CERAMIC, 4));
    let mut o = Obj::new();
    o.frustum(white, [0.0, 0.0, 0.2], 0.1, 0.07, 0.76, ROUND_SEGMENTS);
    let w = u(rng, 0.5, 0.62);
    o.cuboid(white, [-w / 2.0, 0.74, 0.01], [w / 2.0, 0.87, 0.46]);
    o.merge(basin_fittings(rng, w - 0.12, 0.3, 0.87, 0.08));
    o
}

/// The bowl insert and tap of a basin whose top is at `y`; the bowl `w` × `d`, starting `z0` off the wall.
fn basin_fittings(rng: &mut Rng, w: f32, d: f32, y: f32, z0: f32) -> Obj {
    let steel = tone(rng, STEEL, 6);
    let bowl = solid([150, 155, 160]);
    let mut o = Obj::new();
    o.cuboid(bowl, [-w / 2.0, y, z0], [w / 2.0, y + 0.004, z0 + d]);
    o.frustum(steel, [0.0, y, z0 - 0.04], 0.018, 0.015, 0.16, SMALL_SEGMENTS);
    o.cuboid(steel, [-0.012, y + 0.13, z0 - 0.04], [0.012, y + 0.155, z0 + 0.08]);
    o
}

/// A basin sitting on a cabinet (its local y = 0 on the cabinet top), `w` wide, `d` deep.
pub(super) fn sink_top(rng: &mut Rng, w: f32, d: f32, kitchen: bool) -> Obj {
    let body = if kitchen { tone(rng, STEEL, 6) } else { solid(jitter(rng, CERAMIC, 4)) };
    let mut o = Obj::new();
    o.cuboid(body, [-w / 2.0, 0.0, 0.0], [w / 2.0, 0.07, d]);
    o.merge(basin_fittings(rng, w - 0.14, d - 0.2, 0.07, 0.12));
    o
}

/// A flat-screen TV of width `w` on a foot, standing on a surface (local y = 0 on it).
pub(super) fn tv(rng: &mut Rng, w: f32, on_stand: bool) -> Obj {
    let frame = tone(rng, &[[20, 20, 22], [45, 45, 50], [190, 190, 195]], 4);
    let screen = solid(jitter(rng, [15, 20, 35], 6));
    let h = w * 0.5625 + 0.04;
    let y0 = if on_stand { 0.08 } else { 0.0 };
    let z0 = if on_stand { 0.12 } else { 0.005 };
    let mut o = Obj::new();
    if on_stand {
        o.cuboid(frame, [-0.18, 0.0, 0.05], [0.18, 0.02, 0.25]);
        o.cuboid(frame, [-0.03, 0.02, 0.1], [0.03, y0 + 0.1, 0.13]);
    }
    o.cuboid(frame, [-w / 2.0, y0, z0], [w / 2.0, y0 + h, z0 + 0.045]);
    o.cuboid(screen, [-w / 2.0 + 0.02, y0 + 0.02, z0 + 0.045], [w / 2.0 - 0.02, y0 + h - 0.02, z0 + 0.05]);
    o
}

/// An open laptop facing +z (its hinge at the back), standing on a surface.
pub(super) fn laptop(rng: &mut Rng) -> Obj {
    let body = tone(rng, &[[180, 182, 186], [40, 40, 45], [120, 122, 128]], 6);
    let keys = solid([30, 30, 33]);
    let screen = solid(jitter(rng, [30, 50, 90], 15));
    let (w, d) = (u(rng, 0.3, 0.36), u(rng, 0.21, 0.25));
    let mut o = Obj::new();
    o.cuboid(body, [-w / 2.0, 0.0, 0.0], [w / 2.0, 0.018, d]);
    o.cuboid(keys, [-w / 2.0 + 0.02, 0.018, 0.03], [w / 2.0 - 0.02, 0.02, d * 0.6]);
    let lid = at(0.0, 0.018, 0.01) * Affine3A::from_rotation_x(-u(rng, 0.15, 0.35));
    o.cuboid_xf(body, lid, [-w / 2.0, 0.0, -0.008], [w / 2.0, d, 0.0]);
    o.cuboid_xf(screen, lid, [-w / 2.0 + 0.015, 0.015, 0.0], [w / 2.0 - 0.015, d - 0.015, 0.002]);
    o
}

/// A microwave oven standing on a counter, its back to the wall.
pub(super) fn microwave(rng: &mut Rng) -> Obj {
    let body = tone(rng, &[[235, 235, 232], [40, 40, 42], [185, 187, 190]], 5);
    let glass = solid(DARK_GLASS);
    let panel = solid([70, 72, 78]);
    let (w, h, d) = (u(rng, 0.45, 0.52), u(rng, 0.27, 0.31), u(rng, 0.34, 0.4));
    let mut o = Obj::new();
    for x in [-w / 2.0 + 0.03, w / 2.0 - 0.05] {
        o.cuboid(panel, [x, 0.0, 0.05], [x + 0.02, 0.01, d - 0.05]);
    }
    o.cuboid(body, [-w / 2.0, 0.01, 0.02], [w / 2.0, 0.01 + h, d]);
    o.cuboid(glass, [-w / 2.0 + 0.03, 0.05, d], [w / 2.0 - 0.15, h - 0.03, d + 0.005]);
    o.cuboid(panel, [w / 2.0 - 0.12, 0.04, d], [w / 2.0 - 0.03, h - 0.02, d + 0.004]);
    o
}

/// Counter height of the kitchen run (top surface), metres.
pub(super) const COUNTER_H: f32 = 0.9;
/// Depth of the base cabinets of the kitchen run, metres.
pub(super) const COUNTER_D: f32 = 0.6;

/// An oven under a cooktop, fitting a counter run: 0.6 wide, glass door, handle, knobs.
pub(super) fn oven(rng: &mut Rng) -> Obj {
    let body = tone(rng, &[[190, 192, 196], [30, 30, 32], [235, 235, 232]], 5);
    let glass = solid(DARK_GLASS);
    let handle = tone(rng, STEEL, 4);
    let hob = solid([20, 20, 22]);
    let w = 0.6;
    let d = COUNTER_D;
    let mut o = Obj::new();
    o.cuboid(body, [-w / 2.0, 0.0, 0.0], [w / 2.0, COUNTER_H - 0.04, d]);
    o.cuboid(hob, [-w / 2.0, COUNTER_H - 0.04, 0.0], [w / 2.0, COUNTER_H, d + 0.02]);
    o.cuboid(glass, [-0.23, 0.17, d], [0.23, 0.56, d + 0.01]);
    o.cuboid(handle, [-0.22, 0.6, d + 0.01], [0.22, 0.62, d + 0.04]);
    o.cuboid(solid([60, 60, 62]), [-0.28, 0.7, d], [0.28, 0.82, d + 0.005]);
    for k in 0..4 {
        let x = -0.2 + 0.13 * k as f32;
        o.frustum_xf(
            handle,
            at(x, 0.76, d + 0.005) * Affine3A::from_rotation_x(FRAC_PI_2),
            [0.0; 3],
            0.018,
            0.018,
            0.02,
            6,
        );
    }
    o
}

/// A refrigerator against the wall: tall body, two doors, handles.
pub(super) fn refrigerator(rng: &mut Rng) -> Obj {
    let body = tone(rng, &[[238, 238, 236], [190, 192, 196], [40, 40, 44], [215, 225, 230]], 5);
    let handle = tone(rng, &[[160, 163, 168], [60, 60, 62]], 4);
    let (w, h, d) = (u(rng, 0.6, 0.72), u(rng, 1.75, 1.95), u(rng, 0.64, 0.7));
    let split = h * u(rng, 0.6, 0.7);
    let mut o = Obj::new();
    o.cuboid(solid([35, 35, 38]), [-w / 2.0 + 0.03, 0.0, 0.05], [w / 2.0 - 0.03, 0.06, d - 0.05]);
    o.cuboid(body, [-w / 2.0, 0.06, 0.0], [w / 2.0, h, d]);
    o.cuboid(solid([50, 50, 52]), [-w / 2.0, split - 0.008, d], [w / 2.0, split + 0.008, d + 0.004]);
    let x = w / 2.0 - 0.07;
    o.cuboid(handle, [x, split + 0.08, d], [x + 0.025, split + 0.45, d + 0.04]);
    o.cuboid(handle, [x, split - 0.5, d], [x + 0.025, split - 0.08, d + 0.04]);
    o
}

/// A wall clock: a disc on the wall (local z = 0 on the wall, centred at the origin), with hands.
pub(super) fn clock(rng: &mut Rng) -> Obj {
    let rim = tone(rng, &[[30, 30, 32], [150, 110, 70], [190, 160, 60], [200, 200, 205], [160, 30, 30]], 8);
    let face = tone(rng, &[[245, 245, 240], [240, 235, 215], [30, 30, 30]], 4);
    let hand = if linear_rgb_bytes(face)[0] > 128 { solid([15, 15, 15]) } else { solid([240, 240, 240]) };
    let r = u(rng, 0.13, 0.2);
    let facing = Affine3A::from_rotation_x(FRAC_PI_2);
    let mut o = Obj::new();
    o.frustum_xf(rim, facing, [0.0; 3], r, r, 0.035, ROUND_SEGMENTS + 4);
    o.frustum_xf(face, facing, [0.0, 0.035, 0.0], r * 0.88, r * 0.88, 0.006, ROUND_SEGMENTS + 4);
    let a = u(rng, 0.0, std::f32::consts::TAU);
    let b = u(rng, 0.0, std::f32::consts::TAU);
    for (angle, len, wd) in [(a, r * 0.5, 0.014), (b, r * 0.75, 0.008)] {
        let xf = at(0.0, 0.0, 0.041) * Affine3A::from_rotation_z(angle);
        o.cuboid_xf(hand, xf, [-wd / 2.0, -0.01, 0.0], [wd / 2.0, len, 0.004]);
    }
    o
}

/// A vase standing on a surface (its base centred on the origin).
pub(super) fn vase(rng: &mut Rng, big: bool) -> Obj {
    let glaze = tone(rng, VASES, 10);
    let s = if big { u(rng, 1.8, 2.4) } else { 1.0 };
    let mut o = Obj::new();
    match rng.below(3) {
        0 => {
            let h = u(rng, 0.2, 0.34) * s;
            o.frustum(glaze, [0.0; 3], 0.05 * s, u(rng, 0.07, 0.1) * s, h, ROUND_SEGMENTS);
        }
        1 => {
            let r = u(rng, 0.07, 0.1) * s;
            o.frustum(glaze, [0.0; 3], r * 0.5, r * 0.8, r * 0.4, ROUND_SEGMENTS);
            o.ellipsoid(glaze, [0.0, r * 1.1, 0.0], [r, r * 0.9, r]);
            o.frustum(glaze, [0.0, r * 1.8, 0.0], r * 0.35, r * 0.45, r * 0.9, ROUND_SEGMENTS);
        }
        _ => {
            let h = u(rng, 0.22, 0.3) * s;
            o.frustum(glaze, [0.0; 3], 0.06 * s, 0.09 * s, h * 0.6, ROUND_SEGMENTS);
            o.frustum(glaze, [0.0, h * 0.6, 0.0], 0.09 * s, 0.04 * s, h * 0.4, ROUND_SEGMENTS);
        }
    }
    if !big && rng.chance(0.4) {
        let leaf = tone(rng, LEAVES, 10);
        let flower = tone(rng, &[[220, 60, 80], [250, 220, 60], [240, 240, 240], [160, 80, 200]], 10);
        let (_, hi) = o.bounds();
        o.frustum(leaf, [0.0, hi.y, 0.0], 0.01, 0.01, 0.12, 6);
        o.ellipsoid(flower, [0.0, hi.y + 0.15, 0.0], [0.07, 0.05, 0.07]);
    }
    o
}

/// A potted plant on the floor: a pot, a stem and one to three blobs of foliage.
pub(super) fn potted_plant(rng: &mut Rng, tall: bool) -> Obj {
    let pot = tone(rng, POTS, 8);
    let leaf = tone(rng, LEAVES, 12);
    let soil = solid([70, 50, 35]);
    let stem = solid([90, 70, 40]);
    let (r, h) = (u(rng, 0.13, 0.2), u(rng, 0.28, 0.42));
    let mut o = Obj::new();
    o.frustum(pot, [0.0; 3], r * 0.75, r, h, ROUND_SEGMENTS);
    o.frustum(soil, [0.0, h, 0.0], r * 0.92, r * 0.92, 0.005, SMALL_SEGMENTS);
    let top = if tall { u(rng, 1.1, 1.6) } else { u(rng, 0.7, 1.0) };
    o.frustum(stem, [0.0, h, 0.0], 0.02, 0.015, top - h - 0.1, 6);
    let fr = (r * 1.6).min(0.3);
    let blobs = 1 + rng.below(3);
    for k in 0..blobs {
        let y = (top - 0.2 - 0.22 * k as f32).max(h + 0.2);
        let dx = if k == 0 { 0.0 } else { u(rng, -0.08, 0.08) };
        let dz = if k == 0 { 0.0 } else { u(rng, -0.08, 0.08) };
        let s = 1.0 - 0.15 * k as f32;
        o.ellipsoid(leaf, [dx, y, dz], [fr * s, 0.22 * s, fr * s]);
    }
    o
}

// ---------------------------------------------------------------------------------------------
// Clutter.

/// A closed cabinet against the wall: plinth, body, top, door seams and knobs.
pub(super) fn cabinet(rng: &mut Rng, w: f32, h: f32, d: f32, body: Material) -> Obj {
    let seam = solid(jitter(rng, linear_rgb_bytes(body), 30).map(|c| c / 2));
    let knob = tone(rng, STEEL, 4);
    let mut o = Obj::new();
    o.cuboid(seam, [-w / 2.0 + 0.03, 0.0, 0.03], [w / 2.0 - 0.03, 0.06, d - 0.03]);
    o.cuboid(body, [-w / 2.0, 0.06, 0.0], [w / 2.0, h, d]);
    let doors = ((w / 0.5).round() as usize).clamp(1, 4);
    for k in 1..doors {
        let x = -w / 2.0 + w * k as f32 / doors as f32;
        o.cuboid(seam, [x - 0.004, 0.09, d], [x + 0.004, h - 0.03, d + 0.003]);
    }
    for k in 0..doors {
        let x = -w / 2.0 + w * (k as f32 + 0.5) / doors as f32;
        o.cuboid(knob, [x - 0.04, h - 0.12, d], [x + 0.04, h - 0.1, d + 0.025]);
    }
    o
}

pub(super) fn furniture_body(rng: &mut Rng) -> Material {
    if rng.chance(0.5) { tone(rng, WOODS, 10) } else { tone(rng, PAINTED, 6) }
}

/// A wardrobe: a tall cabinet.
pub(super) fn wardrobe(rng: &mut Rng, w: f32) -> Obj {
    let body = furniture_body(rng);
    let h = u(rng, 1.9, 2.2);
    let d = u(rng, 0.55, 0.62);
    cabinet(rng, w, h, d, body)
}

/// A bookcase with shelves and rows of books.
pub(super) fn bookcase(rng: &mut Rng, w: f32, h: f32) -> Obj {
    let body = furniture_body(rng);
    let d = u(rng, 0.28, 0.35);
    let t = 0.02;
    let mut o = Obj::new();
    o.cuboid(body, [-w / 2.0, 0.0, 0.0], [-w / 2.0 + t, h, d]);
    o.cuboid(body, [w / 2.0 - t, 0.0, 0.0], [w / 2.0, h, d]);
    o.cuboid(body, [-w / 2.0 + t, 0.0, 0.0], [w / 2.0 - t, h, 0.01]);
    let shelves = ((h / 0.38) as usize).max(2);
    for k in 0..=shelves {
        let y = (h - t) * k as f32 / shelves as f32;
        o.cuboid(body, [-w / 2.0 + t, y, 0.01], [w / 2.0 - t, y + t, d]);
        if k < shelves && rng.chance(0.75) {
            // One or two runs of books per shelf, as boxes of varied widths and heights.
            let mut x = -w / 2.0 + t + u(rng, 0.0, 0.1);
            let end = w / 2.0 - t - 0.02;
            let mut runs = 0;
            while x < end - 0.1 && runs < 2 {
                let bw = u(rng, 0.12, 0.35).min(end - x);
                let bh = u(rng, 0.18, 0.3).min((h - t) / shelves as f32 - 0.04);
                let c = tone(rng, BOOKS, 15);
                o.cuboid(c, [x, y + t, 0.03], [x + bw, y + t + bh, d - u(rng, 0.02, 0.06)]);
                x += bw + u(rng, 0.05, 0.25);
                runs += 1;
            }
        }
    }
    o
}

/// A desk against the wall: a top on four legs (or on a drawer block and two legs).
pub(super) fn desk(rng: &mut Rng, w: f32, d: f32) -> (Obj, f32) {
    let body = furniture_body(rng);
    let h = u(rng, 0.72, 0.76);
    let mut o = Obj::new();
    o.cuboid(body, [-w / 2.0, h - 0.03, 0.0], [w / 2.0, h, d]);
    let l = 0.05;
    if rng.chance(0.5) {
        o.cuboid(body, [w / 2.0 - 0.42, 0.0, 0.02], [w / 2.0 - 0.02, h - 0.03, d - 0.04]);
        o.cuboid(body, [-w / 2.0 + 0.02, 0.0, 0.02], [-w / 2.0 + 0.02 + l, h - 0.03, 0.02 + l]);
        o.cuboid(body, [-w / 2.0 + 0.02, 0.0, d - 0.04 - l], [-w / 2.0 + 0.02 + l, h - 0.03, d - 0.04]);
    } else {
        for (x, z) in [
            (-w / 2.0 + 0.02, 0.02),
            (w / 2.0 - 0.02 - l, 0.02),
            (-w / 2.0 + 0.02, d - 0.02 - l),
            (w / 2.0 - 0.02 - l, d - 0.02 - l),
        ] {
            o.cuboid(body, [x, 0.0, z], [x + l, h - 0.03, z + l]);
        }
    }
    (o, h)
}

/// A low table centred on the origin (coffee table, side table).
pub(super) fn low_table(rng: &mut Rng, w: f32, d: f32, h: f32) -> Obj {
    let body = furniture_body(rng);
    let mut o = Obj::new();
    o.cuboid(body, [-w / 2.0, h - 0.04, -d / 2.0], [w / 2.0, h, d / 2.0]);
    let l = 0.05;
    for (x, z) in [
        (-w / 2.0 + 0.03, -d / 2.0 + 0.03),
        (w / 2.0 - 0.03 - l, -d / 2.0 + 0.03),
        (-w / 2.0 + 0.03, d / 2.0 - 0.03 - l),
        (w / 2.0 - 0.03 - l, d / 2.0 - 0.03 - l),
    ] {
        o.cuboid(body, [x, 0.0, z], [x + l, h - 0.04, z + l]);
    }
    if rng.chance(0.5) {
        o.cuboid(body, [-w / 2.0 + 0.05, 0.12, -d / 2.0 + 0.05], [w / 2.0 - 0.05, 0.14, d / 2.0 - 0.05]);
    }
    o
}

/// A flat rug centred on the origin, 1 cm high (never an obstacle).
pub(super) fn rug(rng: &mut Rng, w: f32, d: f32) -> Obj {
    let c = tone(
        rng,
        &[[150, 40, 40], [60, 70, 110], [200, 190, 170], [90, 110, 80], [120, 100, 90], [40, 40, 45]],
        12,
    );
    let border = solid(jitter(rng, linear_rgb_bytes(c), 40));
    let mut o = Obj::new();
    o.cuboid(border, [-w / 2.0, 0.0, -d / 2.0], [w / 2.0, 0.008, d / 2.0]);
    o.cuboid(c, [-w / 2.0 + 0.08, 0.008, -d / 2.0 + 0.08], [w / 2.0 - 0.08, 0.01, d / 2.0 - 0.08]);
    o
}

/// A bathtub against the wall, its length along x.
pub(super) fn bathtub(rng: &mut Rng, l: f32, w: f32) -> Obj {
    let white = solid(jitter(rng, CERAMIC, 4));
    let inner = solid([200, 215, 225]);
    let h = u(rng, 0.5, 0.58);
    let t = 0.07;
    let mut o = Obj::new();
    o.cuboid(white, [-l / 2.0, 0.0, 0.0], [l / 2.0, 0.12, w]);
    o.cuboid(inner, [-l / 2.0 + t, 0.12, t], [l / 2.0 - t, 0.125, w - t]);
    o.cuboid(white, [-l / 2.0, 0.12, 0.0], [l / 2.0, h, t]);
    o.cuboid(white, [-l / 2.0, 0.12, w - t], [l / 2.0, h, w]);
    o.cuboid(white, [-l / 2.0, 0.12, t], [-l / 2.0 + t, h, w - t]);
    o.cuboid(white, [l / 2.0 - t, 0.12, t], [l / 2.0, h, w - t]);
    let steel = tone(rng, STEEL, 4);
    o.frustum(steel, [-l / 2.0 + 0.2, h, 0.03], 0.02, 0.015, 0.15, SMALL_SEGMENTS);
    o
}

/// A washing machine: white box with a round dark door.
pub(super) fn washing_machine(rng: &mut Rng) -> Obj {
    let white = tone(rng, &[[240, 240, 238], [200, 202, 205]], 4);
    let mut o = Obj::new();
    o.cuboid(white, [-0.3, 0.0, 0.0], [0.3, 0.85, 0.58]);
    let facing = at(0.0, 0.42, 0.58) * Affine3A::from_rotation_x(FRAC_PI_2);
    o.frustum_xf(solid([120, 125, 130]), facing, [0.0; 3], 0.2, 0.2, 0.01, ROUND_SEGMENTS);
    o.frustum_xf(solid(DARK_GLASS), facing, [0.0, 0.01, 0.0], 0.15, 0.15, 0.01, ROUND_SEGMENTS);
    o.cuboid(solid([90, 90, 95]), [-0.28, 0.74, 0.58], [0.28, 0.82, 0.585]);
    o
}

/// A flat panel on the wall (picture, mirror, towel): `w` × `h`, centred at the origin.
pub(super) fn panel(rng: &mut Rng, w: f32, h: f32, kind: PanelKind) -> Obj {
    let mut o = Obj::new();
    match kind {
        PanelKind::Picture => {
            let fr = tone(rng, &[[30, 30, 30], [160, 120, 70], [230, 230, 225], [190, 160, 60]], 6);
            o.cuboid(fr, [-w / 2.0, -h / 2.0, 0.0], [w / 2.0, h / 2.0, 0.025]);
            // A few blocks of colour: the picture itself, seen from across the room.
            let n = 1 + rng.below(3);
            for k in 0..n {
                let c = solid([rng.below(256) as u8, rng.below(256) as u8, rng.below(256) as u8]);
                let x0 = -w / 2.0 + 0.04 + (w - 0.08) * k as f32 / n as f32;
                let x1 = -w / 2.0 + 0.04 + (w - 0.08) * (k + 1) as f32 / n as f32;
                o.cuboid(c, [x0, -h / 2.0 + 0.04, 0.025], [x1, h / 2.0 - 0.04, 0.03]);
            }
        }
        PanelKind::Mirror => {
            o.cuboid(tone(rng, STEEL, 4), [-w / 2.0, -h / 2.0, 0.0], [w / 2.0, h / 2.0, 0.015]);
            o.cuboid(
                solid([170, 185, 195]),
                [-w / 2.0 + 0.02, -h / 2.0 + 0.02, 0.015],
                [w / 2.0 - 0.02, h / 2.0 - 0.02, 0.02],
            );
        }
        PanelKind::Towel => {
            let steel = tone(rng, STEEL, 4);
            o.cuboid(steel, [-w / 2.0, h / 2.0 - 0.03, 0.02], [w / 2.0, h / 2.0, 0.05]);
            o.cuboid(
                tone(rng, BEDDING, 20),
                [-w / 2.0 + 0.05, -h / 2.0, 0.03],
                [w / 2.0 - 0.05, h / 2.0 - 0.03, 0.05],
            );
        }
        PanelKind::UpperCabinet => {
            let body = furniture_body(rng);
            o.merge(cabinet(rng, w, h, 0.35, body).transformed(&at(0.0, -h / 2.0, 0.0)));
        }
        PanelKind::Hood => {
            let steel = tone(rng, STEEL, 4);
            o.cuboid(steel, [-w / 2.0, -h / 2.0, 0.0], [w / 2.0, -h / 2.0 + 0.12, 0.5]);
            o.cuboid(steel, [-0.15, -h / 2.0 + 0.12, 0.0], [0.15, h / 2.0, 0.3]);
        }
    }
    o
}

/// Which flat wall panel [`panel`] builds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum PanelKind {
    Picture,
    Mirror,
    Towel,
    UpperCabinet,
    Hood,
}

/// A window on the wall (local z = 0 on the wall face, bottom at y = 0): frame, glass, mullion.
pub(super) fn window(rng: &mut Rng, w: f32, h: f32) -> Obj {
    let frame = tone(rng, &[[240, 240, 238], [90, 70, 50], [60, 62, 66]], 4);
    let glass = solid(jitter(rng, [165, 200, 230], 10));
    let t = 0.05;
    let mut o = Obj::new();
    o.cuboid(glass, [-w / 2.0 + t, t, 0.0], [w / 2.0 - t, h - t, 0.01]);
    o.cuboid(frame, [-w / 2.0, 0.0, 0.0], [w / 2.0, t, 0.04]);
    o.cuboid(frame, [-w / 2.0, h - t, 0.0], [w / 2.0, h, 0.04]);
    o.cuboid(frame, [-w / 2.0, t, 0.0], [-w / 2.0 + t, h - t, 0.04]);
    o.cuboid(frame, [w / 2.0 - t, t, 0.0], [w / 2.0, h - t, 0.04]);
    if w > 0.9 {
        o.cuboid(frame, [-0.02, t, 0.0], [0.02, h - t, 0.03]);
    }
    o
}

/// Cardboard boxes stacked against the wall.
pub(super) fn boxes(rng: &mut Rng) -> Obj {
    let mut o = Obj::new();
    let mut y = 0.0;
    let n = 1 + rng.below(3);
    let w0 = u(rng, 0.4, 0.6);
    for k in 0..n {
        let s = 1.0 - 0.15 * k as f32;
        let (w, h, d) = (w0 * s, u(rng, 0.25, 0.4) * s, u(rng, 0.3, 0.45) * s);
        let c = tone(rng, &[[190, 150, 100], [170, 130, 85], [210, 180, 130]], 8);
        let dx = u(rng, -0.04, 0.04);
        o.cuboid(c, [dx - w / 2.0, y, 0.0], [dx + w / 2.0, y + h, d]);
        y += h;
    }
    o
}

/// A coat stand: heavy base, pole, hooks.
pub(super) fn coat_stand(rng: &mut Rng) -> Obj {
    let c = tone(rng, &[[40, 40, 40], [150, 110, 70]], 6);
    let mut o = Obj::new();
    o.frustum(c, [0.0, 0.0, 0.2], 0.18, 0.16, 0.03, SMALL_SEGMENTS);
    o.frustum(c, [0.0, 0.03, 0.2], 0.02, 0.02, 1.72, SMALL_SEGMENTS);
    o.cuboid(c, [-0.16, 1.6, 0.19], [0.16, 1.62, 0.21]);
    o.cuboid(tone(rng, FABRICS, 20), [-0.16, 1.0, 0.1], [0.0, 1.6, 0.3]);
    o
}

/// A floor lamp: base, pole, shade.
pub(super) fn floor_lamp(rng: &mut Rng) -> Obj {
    let c = tone(rng, &[[40, 40, 40], [190, 160, 60], [200, 200, 205]], 6);
    let shade = tone(rng, &[[245, 235, 210], [240, 240, 240], [200, 180, 150]], 6);
    let mut o = Obj::new();
    o.frustum(c, [0.0, 0.0, 0.2], 0.16, 0.14, 0.03, SMALL_SEGMENTS);
    o.frustum(c, [0.0, 0.03, 0.2], 0.015, 0.015, 1.4, SMALL_SEGMENTS);
    o.frustum(shade, [0.0, 1.35, 0.2], 0.2, 0.13, 0.25, ROUND_SEGMENTS);
    o
}

/// A round ceiling lamp (local y = 0 at the ceiling, hanging down).
pub(super) fn ceiling_lamp(rng: &mut Rng) -> Obj {
    let c = tone(rng, &[[250, 245, 225], [240, 240, 240], [250, 235, 200]], 4);
    let r = u(rng, 0.16, 0.26);
    let mut o = Obj::new();
    o.frustum(c, [0.0, -0.07, 0.0], r * 0.8, r, 0.07, ROUND_SEGMENTS);
    o
}

/// A waste bin on the floor.
pub(super) fn bin(rng: &mut Rng) -> Obj {
    let c = tone(rng, &[[190, 192, 196], [40, 40, 42], [230, 230, 228], [60, 120, 190]], 6);
    let mut o = Obj::new();
    o.frustum(c, [0.0, 0.0, 0.18], 0.13, 0.15, u(rng, 0.4, 0.6), ROUND_SEGMENTS);
    o
}

/// Materials of the floor, walls and ceiling of a room.
#[derive(Clone, Copy, Debug)]
pub(super) struct RoomLook {
    pub floor: Material,
    pub wall: Material,
    pub ceiling: Material,
}

/// Room-kind specific surfaces, so that RGB alone tells a bathroom from a bedroom.
pub(super) fn room_look(rng: &mut Rng, kind: crate::RoomKind) -> RoomLook {
    use crate::RoomKind::*;
    let ceiling = tone(rng, &[[245, 245, 242], [240, 238, 230], [235, 240, 245]], 3);
    let pastel: &[[u8; 3]] = &[
        [235, 230, 215],
        [215, 225, 210],
        [210, 220, 232],
        [240, 225, 200],
        [225, 210, 215],
        [200, 200, 200],
        [245, 240, 230],
        [190, 205, 190],
        [230, 215, 170],
    ];
    let grout = |rng: &mut Rng| crate::srgb_to_linear(jitter(rng, [190, 190, 185], 15));
    let planks = |rng: &mut Rng| {
        let c = pick(rng, WOODS);
        Material::textured_srgb(
            jitter(rng, c, 10),
            Texture::Planks {
                width_m: u(rng, 0.12, 0.22),
                length_m: u(rng, 0.9, 2.0),
                variation: u(rng, 0.08, 0.2),
            },
        )
    };
    let (floor, wall) = match kind {
        Bathroom => (
            Material::textured_srgb(
                tone_rgb(rng, &[[200, 200, 200], [215, 205, 185], [150, 165, 180], [80, 85, 95]], 8),
                Texture::Tiles { size_m: u(rng, 0.2, 0.33), grout_m: 0.006, grout: grout(rng) },
            ),
            Material::textured_srgb(
                tone_rgb(rng, &[[245, 245, 245], [200, 225, 235], [210, 235, 220], [235, 230, 220]], 6),
                Texture::Tiles { size_m: u(rng, 0.12, 0.25), grout_m: 0.004, grout: grout(rng) },
            ),
        ),
        Kitchen => {
            let floor = if rng.chance(0.5) {
                let (a, b) = pick(
                    rng,
                    &[
                        ([235, 235, 230], [40, 40, 45]),
                        ([200, 120, 80], [235, 220, 190]),
                        ([180, 180, 180], [120, 120, 120]),
                    ],
                );
                Material::textured_srgb(
                    a,
                    Texture::Checker { size_m: u(rng, 0.25, 0.4), other: crate::srgb_to_linear(b) },
                )
            } else {
                Material::textured_srgb(
                    tone_rgb(rng, &[[190, 170, 140], [140, 140, 140], [220, 210, 190]], 8),
                    Texture::Tiles { size_m: u(rng, 0.3, 0.45), grout_m: 0.006, grout: grout(rng) },
                )
            };
            let wall = solid(tone_rgb(
                rng,
                &[[245, 235, 190], [220, 235, 215], [245, 245, 240], [240, 215, 195]],
                8,
            ));
            (floor, wall)
        }
        Bedroom => {
            let floor = if rng.chance(0.5) {
                planks(rng)
            } else {
                Material::textured_srgb(
                    tone_rgb(rng, &[[190, 175, 150], [110, 120, 150], [150, 150, 150], [170, 130, 120]], 10),
                    Texture::Noise { scale_m: u(rng, 0.04, 0.1), amplitude: u(rng, 0.08, 0.18) },
                )
            };
            let base = tone_rgb(rng, pastel, 10);
            let wall = if rng.chance(0.35) {
                let other = jitter(rng, base, 25);
                Material::textured_srgb(
                    base,
                    Texture::Stripes {
                        period_m: u(rng, 0.08, 0.3),
                        fraction: u(rng, 0.2, 0.5),
                        other: crate::srgb_to_linear(other),
                    },
                )
            } else {
                solid(base)
            };
            (floor, wall)
        }
        Living => {
            let wall = if rng.chance(0.3) {
                Material::textured_srgb(
                    tone_rgb(rng, pastel, 10),
                    Texture::Noise { scale_m: 0.3, amplitude: 0.05 },
                )
            } else {
                solid(tone_rgb(rng, pastel, 10))
            };
            (planks(rng), wall)
        }
        Dining => {
            let floor = if rng.chance(0.6) {
                planks(rng)
            } else {
                Material::textured_srgb(
                    tone_rgb(rng, &[[200, 190, 170], [160, 110, 90]], 8),
                    Texture::Tiles { size_m: u(rng, 0.4, 0.6), grout_m: 0.005, grout: grout(rng) },
                )
            };
            let wall = solid(tone_rgb(
                rng,
                &[[215, 160, 130], [240, 225, 170], [200, 215, 200], [225, 225, 235]],
                10,
            ));
            (floor, wall)
        }
        Hall => {
            let floor = if rng.chance(0.5) {
                Material::textured_srgb(
                    tone_rgb(rng, &[[170, 160, 150], [215, 210, 200], [110, 100, 95]], 8),
                    Texture::Tiles { size_m: u(rng, 0.35, 0.5), grout_m: 0.005, grout: grout(rng) },
                )
            } else {
                planks(rng)
            };
            let base = tone_rgb(rng, pastel, 10);
            let wall = Material::textured_srgb(
                base,
                Texture::Stripes {
                    period_m: u(rng, 0.1, 0.3),
                    fraction: u(rng, 0.25, 0.5),
                    other: crate::srgb_to_linear(tone_rgb(rng, pastel, 30)),
                },
            );
            (floor, wall)
        }
    };
    RoomLook { floor, wall, ceiling }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_stand_on_their_base_and_face_forward() {
        let mut rng = Rng::new(3);
        for o in [
            chair(&mut rng),
            couch(&mut rng, 2.0),
            bed(&mut rng, 1.6, 2.0),
            toilet(&mut rng),
            refrigerator(&mut rng),
        ] {
            let (lo, hi) = o.bounds();
            assert!(lo.y.abs() < 1e-4, "{lo}");
            assert!(lo.z > -1e-3 && hi.z > 0.3, "{lo} {hi}");
            assert!((lo.x + hi.x).abs() < 0.1, "{lo} {hi}");
        }
        let (lo, hi) = clock(&mut rng).bounds();
        assert!(lo.z > -1e-3 && hi.z < 0.06, "clock sits on the wall: {lo} {hi}");
        let t = dining_table(&mut rng, 1.6, 0.9);
        let shapes = t.band_shapes(0.1, 0.88);
        let x0 = shapes.iter().map(|s| s.bounds().lo.x).fold(f32::INFINITY, f32::min);
        let x1 = shapes.iter().map(|s| s.bounds().hi.x).fold(f32::NEG_INFINITY, f32::max);
        assert!((x1 - x0 - 1.6).abs() < 1e-3);
        assert!(rug(&mut rng, 2.0, 1.5).band_shapes(0.1, 0.88).is_empty());
        let pot = potted_plant(&mut rng, false).band_shapes(0.1, 0.88);
        assert!(pot.iter().all(|s| matches!(s, Shape::Circle { .. })));
        // A blob of foliage reaching only its lower cap into the band is a small circle there.
        let mut o = Obj::new();
        o.ellipsoid(solid([0, 0, 0]), [0.0, 1.2, 0.0], [0.3, 0.4, 0.3]);
        match o.band_shapes(0.1, 0.88).as_slice() {
            [Shape::Circle { r, .. }] => assert!(*r > 0.0 && *r < 0.2, "{r}"),
            other => panic!("{other:?}"),
        }
    }
}
