//! Electronics on a surface: flat-screen TVs and open laptops.

use super::materials::{jitter, solid, tone, u};
use super::{Obj, at};
use glam::Affine3A;
use tlo2m_core::Rng;

/// A flat-screen TV of width `w` on a foot, standing on a surface (local y = 0 on it).
pub(in crate::house) fn tv(rng: &mut Rng, w: f32, on_stand: bool) -> Obj {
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
pub(in crate::house) fn laptop(rng: &mut Rng) -> Obj {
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
