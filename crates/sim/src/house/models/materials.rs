//! Materials of the pieces: each added to the scene once ([`Mats`]), drawn at random from the
//! palettes here with a little jitter, so that no two pieces of a class look quite alike.

use crate::{Material, MaterialId, SceneBuilder};
use tlo2m_core::Rng;

/// Materials added to the scene once each.
#[derive(Debug, Default)]
pub(in crate::house) struct Mats {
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

pub(in crate::house) fn u(rng: &mut Rng, lo: f32, hi: f32) -> f32 {
    rng.uniform(lo as f64, hi as f64) as f32
}

pub(super) fn pick<T: Copy>(rng: &mut Rng, items: &[T]) -> T {
    items[rng.below(items.len())]
}

/// `rgb` with each channel moved by up to ±`amount`.
pub(in crate::house) fn jitter(rng: &mut Rng, rgb: [u8; 3], amount: i32) -> [u8; 3] {
    let j = (rng.range_inclusive(-(amount as i64), amount as i64)) as i32;
    rgb.map(|c| (c as i32 + j + rng.range_inclusive(-2, 2) as i32).clamp(0, 255) as u8)
}

/// A colour from `palette`, jittered, as bytes.
pub(in crate::house) fn tone_rgb(rng: &mut Rng, palette: &[[u8; 3]], amount: i32) -> [u8; 3] {
    let c = pick(rng, palette);
    jitter(rng, c, amount)
}

pub(in crate::house) fn solid(rgb: [u8; 3]) -> Material {
    Material::solid_srgb(rgb)
}

/// A colour from `palette`, jittered.
pub(in crate::house) fn tone(rng: &mut Rng, palette: &[[u8; 3]], amount: i32) -> Material {
    let c = pick(rng, palette);
    solid(jitter(rng, c, amount))
}

pub(in crate::house) const WOODS: &[[u8; 3]] =
    &[[196, 160, 112], [160, 115, 70], [110, 75, 50], [222, 196, 150], [90, 60, 40], [180, 140, 95]];
pub(super) const PAINTED: &[[u8; 3]] =
    &[[235, 235, 230], [40, 40, 42], [200, 205, 210], [120, 130, 140], [225, 215, 195]];
pub(super) const FABRICS: &[[u8; 3]] = &[
    [70, 90, 130],
    [120, 120, 125],
    [150, 60, 55],
    [60, 110, 80],
    [190, 170, 140],
    [80, 70, 65],
    [200, 120, 60],
    [100, 80, 140],
];
pub(super) const BEDDING: &[[u8; 3]] =
    &[[235, 235, 240], [170, 190, 220], [220, 190, 190], [190, 210, 180], [230, 220, 170], [140, 150, 170]];
pub(super) const CERAMIC: [u8; 3] = [244, 244, 240];
pub(super) const STEEL: &[[u8; 3]] = &[[190, 192, 196], [160, 163, 168], [225, 225, 222]];
pub(super) const DARK_GLASS: [u8; 3] = [25, 28, 35];
pub(super) const VASES: &[[u8; 3]] = &[
    [30, 60, 140],
    [180, 40, 40],
    [235, 225, 200],
    [40, 130, 120],
    [200, 150, 40],
    [90, 40, 100],
    [20, 20, 25],
];
pub(super) const LEAVES: &[[u8; 3]] = &[[50, 120, 45], [35, 95, 40], [80, 140, 60], [40, 110, 80]];
pub(super) const POTS: &[[u8; 3]] = &[[180, 95, 60], [235, 235, 230], [60, 60, 65], [150, 120, 90]];
pub(super) const BOOKS: &[[u8; 3]] = &[
    [150, 30, 30],
    [30, 60, 120],
    [40, 110, 60],
    [220, 200, 150],
    [60, 50, 45],
    [200, 120, 40],
    [230, 230, 225],
    [90, 40, 90],
];

pub(super) fn linear_rgb_bytes(m: Material) -> [u8; 3] {
    crate::linear_to_srgb(m.color)
}
