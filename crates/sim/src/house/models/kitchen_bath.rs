//! Fixtures and appliances of kitchens and bathrooms: toilets, basins, bathtubs, washing
//! machines, microwaves, ovens and refrigerators, and the counter run's height and depth.

use super::materials::{CERAMIC, DARK_GLASS, STEEL, jitter, solid, tone, u};
use super::{Obj, ROUND_SEGMENTS, SMALL_SEGMENTS, at};
use glam::{Affine3A, Vec3};
use std::f32::consts::FRAC_PI_2;
use tlo2m_core::Rng;

/// A toilet against the wall: tank, elliptic bowl, seat.
pub(in crate::house) fn toilet(rng: &mut Rng) -> Obj {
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
pub(in crate::house) fn sink_pedestal(rng: &mut Rng) -> Obj {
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
pub(in crate::house) fn sink_top(rng: &mut Rng, w: f32, d: f32, kitchen: bool) -> Obj {
    let body = if kitchen { tone(rng, STEEL, 6) } else { solid(jitter(rng, CERAMIC, 4)) };
    let mut o = Obj::new();
    o.cuboid(body, [-w / 2.0, 0.0, 0.0], [w / 2.0, 0.07, d]);
    o.merge(basin_fittings(rng, w - 0.14, d - 0.2, 0.07, 0.12));
    o
}

/// A microwave oven standing on a counter, its back to the wall.
pub(in crate::house) fn microwave(rng: &mut Rng) -> Obj {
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
pub(in crate::house) const COUNTER_H: f32 = 0.9;
/// Depth of the base cabinets of the kitchen run, metres.
pub(in crate::house) const COUNTER_D: f32 = 0.6;

/// An oven under a cooktop, fitting a counter run: 0.6 wide, glass door, handle, knobs.
pub(in crate::house) fn oven(rng: &mut Rng) -> Obj {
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
pub(in crate::house) fn refrigerator(rng: &mut Rng) -> Obj {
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

/// A bathtub against the wall, its length along x.
pub(in crate::house) fn bathtub(rng: &mut Rng, l: f32, w: f32) -> Obj {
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
pub(in crate::house) fn washing_machine(rng: &mut Rng) -> Obj {
    let white = tone(rng, &[[240, 240, 238], [200, 202, 205]], 4);
    let mut o = Obj::new();
    o.cuboid(white, [-0.3, 0.0, 0.0], [0.3, 0.85, 0.58]);
    let facing = at(0.0, 0.42, 0.58) * Affine3A::from_rotation_x(FRAC_PI_2);
    o.frustum_xf(solid([120, 125, 130]), facing, [0.0; 3], 0.2, 0.2, 0.01, ROUND_SEGMENTS);
    o.frustum_xf(solid(DARK_GLASS), facing, [0.0, 0.01, 0.0], 0.15, 0.15, 0.01, ROUND_SEGMENTS);
    o.cuboid(solid([90, 90, 95]), [-0.28, 0.74, 0.58], [0.28, 0.82, 0.585]);
    o
}
