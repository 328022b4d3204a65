//! Decor and small things: vases, potted plants, rugs, coat stands, floor and ceiling lamps, and
//! waste bins.

use super::materials::{FABRICS, LEAVES, POTS, VASES, jitter, linear_rgb_bytes, solid, tone, u};
use super::{Obj, ROUND_SEGMENTS, SMALL_SEGMENTS};
use tlo2m_core::Rng;

/// A vase standing on a surface (its base centred on the origin).
pub(in crate::house) fn vase(rng: &mut Rng, big: bool) -> Obj {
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
pub(in crate::house) fn potted_plant(rng: &mut Rng, tall: bool) -> Obj {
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

/// A flat rug centred on the origin, 1 cm high (never an obstacle).
pub(in crate::house) fn rug(rng: &mut Rng, w: f32, d: f32) -> Obj {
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

/// A coat stand: heavy base, pole, hooks.
pub(in crate::house) fn coat_stand(rng: &mut Rng) -> Obj {
    let c = tone(rng, &[[40, 40, 40], [150, 110, 70]], 6);
    let mut o = Obj::new();
    o.frustum(c, [0.0, 0.0, 0.2], 0.18, 0.16, 0.03, SMALL_SEGMENTS);
    o.frustum(c, [0.0, 0.03, 0.2], 0.02, 0.02, 1.72, SMALL_SEGMENTS);
    o.cuboid(c, [-0.16, 1.6, 0.19], [0.16, 1.62, 0.21]);
    o.cuboid(tone(rng, FABRICS, 20), [-0.16, 1.0, 0.1], [0.0, 1.6, 0.3]);
    o
}

/// A floor lamp: base, pole, shade.
pub(in crate::house) fn floor_lamp(rng: &mut Rng) -> Obj {
    let c = tone(rng, &[[40, 40, 40], [190, 160, 60], [200, 200, 205]], 6);
    let shade = tone(rng, &[[245, 235, 210], [240, 240, 240], [200, 180, 150]], 6);
    let mut o = Obj::new();
    o.frustum(c, [0.0, 0.0, 0.2], 0.16, 0.14, 0.03, SMALL_SEGMENTS);
    o.frustum(c, [0.0, 0.03, 0.2], 0.015, 0.015, 1.4, SMALL_SEGMENTS);
    o.frustum(shade, [0.0, 1.35, 0.2], 0.2, 0.13, 0.25, ROUND_SEGMENTS);
    o
}

/// A round ceiling lamp (local y = 0 at the ceiling, hanging down).
pub(in crate::house) fn ceiling_lamp(rng: &mut Rng) -> Obj {
    let c = tone(rng, &[[250, 245, 225], [240, 240, 240], [250, 235, 200]], 4);
    let r = u(rng, 0.16, 0.26);
    let mut o = Obj::new();
    o.frustum(c, [0.0, -0.07, 0.0], r * 0.8, r, 0.07, ROUND_SEGMENTS);
    o
}

/// A waste bin on the floor.
pub(in crate::house) fn bin(rng: &mut Rng) -> Obj {
    let c = tone(rng, &[[190, 192, 196], [40, 40, 42], [230, 230, 228], [60, 120, 190]], 6);
    let mut o = Obj::new();
    o.frustum(c, [0.0, 0.0, 0.18], 0.13, 0.15, u(rng, 0.4, 0.6), ROUND_SEGMENTS);
    o
}
