//! Tables: dining tables and low tables centred on the origin, desks against the wall.

use super::Obj;
use super::materials::{PAINTED, WOODS, tone, u};
use super::storage::furniture_body;
use tlo2m_core::Rng;

/// A dining table centred on the origin, `w` along x, `d` along z: a top on four legs.
pub(in crate::house) fn dining_table(rng: &mut Rng, w: f32, d: f32) -> Obj {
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

/// A desk against the wall: a top on four legs (or on a drawer block and two legs).
pub(in crate::house) fn desk(rng: &mut Rng, w: f32, d: f32) -> (Obj, f32) {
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
pub(in crate::house) fn low_table(rng: &mut Rng, w: f32, d: f32, h: f32) -> Obj {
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
