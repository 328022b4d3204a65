//! Storage against the wall: cabinets, wardrobes, bookcases with their books, stacked boxes, and
//! the body colour they share.

use super::Obj;
use super::materials::{BOOKS, PAINTED, STEEL, WOODS, jitter, linear_rgb_bytes, solid, tone, u};
use crate::Material;
use tlo2m_core::Rng;

/// A closed cabinet against the wall: plinth, body, top, door seams and knobs.
pub(in crate::house) fn cabinet(rng: &mut Rng, w: f32, h: f32, d: f32, body: Material) -> Obj {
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

pub(in crate::house) fn furniture_body(rng: &mut Rng) -> Material {
    if rng.chance(0.5) { tone(rng, WOODS, 10) } else { tone(rng, PAINTED, 6) }
}

/// A wardrobe: a tall cabinet.
pub(in crate::house) fn wardrobe(rng: &mut Rng, w: f32) -> Obj {
    let body = furniture_body(rng);
    let h = u(rng, 1.9, 2.2);
    let d = u(rng, 0.55, 0.62);
    cabinet(rng, w, h, d, body)
}

/// A bookcase with shelves and rows of books.
pub(in crate::house) fn bookcase(rng: &mut Rng, w: f32, h: f32) -> Obj {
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

/// Cardboard boxes stacked against the wall.
pub(in crate::house) fn boxes(rng: &mut Rng) -> Obj {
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
