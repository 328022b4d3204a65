//! The surfaces of a room: floor, wall and ceiling materials by room kind.

use super::materials::{WOODS, jitter, pick, solid, tone, tone_rgb, u};
use crate::{Material, Texture};
use tlo2m_core::Rng;

/// Materials of the floor, walls and ceiling of a room.
#[derive(Clone, Copy, Debug)]
pub(in crate::house) struct RoomLook {
    pub floor: Material,
    pub wall: Material,
    pub ceiling: Material,
}

/// Room-kind specific surfaces, so that RGB alone tells a bathroom from a bedroom.
pub(in crate::house) fn room_look(rng: &mut Rng, kind: crate::RoomKind) -> RoomLook {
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
