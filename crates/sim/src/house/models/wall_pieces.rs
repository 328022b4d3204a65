//! Pieces on a wall (local z = 0 on the wall face): clocks, flat panels (pictures, mirrors,
//! towels, upper cabinets, cooker hoods) and windows.

use super::materials::{BEDDING, STEEL, jitter, linear_rgb_bytes, solid, tone, u};
use super::storage::{cabinet, furniture_body};
use super::{Obj, ROUND_SEGMENTS, at};
use glam::Affine3A;
use std::f32::consts::FRAC_PI_2;
use tlo2m_core::Rng;

/// A wall clock: a disc on the wall (local z = 0 on the wall, centred at the origin), with hands.
pub(in crate::house) fn clock(rng: &mut Rng) -> Obj {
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

/// A flat panel on the wall (picture, mirror, towel): `w` × `h`, centred at the origin.
pub(in crate::house) fn panel(rng: &mut Rng, w: f32, h: f32, kind: PanelKind) -> Obj {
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
pub(in crate::house) enum PanelKind {
    Picture,
    Mirror,
    Towel,
    UpperCabinet,
    Hood,
}

/// A window on the wall (local z = 0 on the wall face, bottom at y = 0): frame, glass, mullion.
pub(in crate::house) fn window(rng: &mut Rng, w: f32, h: f32) -> Obj {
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
