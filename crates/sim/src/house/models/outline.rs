//! Floor outlines of a piece: the shapes, a rectangle or a circle per part, that the placer
//! tests for gaps the way a navigability grid sees the piece's triangles.

use super::{BLOB_RINGS, Part, Prim};
use crate::house::plan::Rect;
use glam::{Vec2, Vec3};

/// The floor outline of the slice of `p` between heights `y0` and `y1`, like a navigability
/// grid that clips triangles to the band sees it: a box by its bounds, a round part (upright
/// frustum, ellipsoid) by the widest ring of its tessellation inside the band.
pub(super) fn band_shape(p: &Part, y0: f32, y1: f32) -> Option<Shape> {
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
pub(in crate::house) enum Shape {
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
