//! Seating and beds: chairs, armchairs and couches facing +z, and beds with their headboard
//! against the wall.

use super::Obj;
use super::materials::{BEDDING, FABRICS, WOODS, jitter, linear_rgb_bytes, solid, tone, u};
use crate::Material;
use tlo2m_core::Rng;

/// A dining or desk chair facing +z (its back at z = 0).
pub(in crate::house) fn chair(rng: &mut Rng) -> Obj {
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
pub(in crate::house) fn armchair(rng: &mut Rng) -> Obj {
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

/// A couch (sofa) facing +z: base, back, arms, seat cushions.
pub(in crate::house) fn couch(rng: &mut Rng, w: f32) -> Obj {
    let fabric = tone(rng, FABRICS, 12);
    let d = u(rng, 0.85, 0.95);
    let n = if w > 2.0 { 3 } else { 2 };
    couch_like(rng, fabric, w, d, n)
}

/// A bed with its headboard at z = 0, `w` wide and `l` long.
pub(in crate::house) fn bed(rng: &mut Rng, w: f32, l: f32) -> Obj {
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
