//! The importer's state while one home is read, and the helpers its parts share: the plan-to-world
//! frame, one material per colour, a piece's placement on the plan.

use super::models::{Model, ModelSource};
use super::xml::Attrs;
use super::{CM_PER_M, Sh3dDoorway};
use crate::error::Result;
use crate::import::solid_material;
use crate::scene::{MaterialId, SceneBuilder};
use glam::{Vec2, Vec3};
use roxmltree::Node;
use std::collections::HashMap;

/// The importer's state while one home is read.
pub(super) struct Importer<'a, 'input> {
    pub(super) attrs: Attrs<'a, 'input>,
    pub(super) builder: SceneBuilder,
    pub(super) materials: HashMap<[u32; 3], MaterialId>,
    pub(super) models: ModelSource,
    pub(super) model_cache: HashMap<String, std::result::Result<Model, String>>,
    pub(super) warnings: Vec<String>,
    pub(super) pieces: usize,
    pub(super) doorways: Vec<Sh3dDoorway>,
}

/// World point (metres) of a plan point and an elevation (cm).
pub(super) fn world(p: Vec2, elevation_cm: f32) -> Vec3 {
    Vec3::new(p.x, elevation_cm, p.y) / CM_PER_M
}

impl Importer<'_, '_> {
    /// The material of a linear colour (one per distinct colour).
    pub(super) fn material(&mut self, color: [f32; 3]) -> MaterialId {
        let key = color.map(f32::to_bits);
        let builder = &mut self.builder;
        *self.materials.entry(key).or_insert_with(|| builder.material(solid_material(color)))
    }

    /// A piece's plan centre, angle (rad), size (width, height, depth; cm) and elevation (cm).
    pub(super) fn placement(&self, node: Node) -> Result<(Vec2, f32, Vec3, f32)> {
        let a = &self.attrs;
        let center = Vec2::new(a.f32(node, "x")?, a.f32(node, "y")?);
        let size = Vec3::new(a.f32(node, "width")?, a.f32(node, "height")?, a.f32(node, "depth")?);
        if size.min_element() < 0.0 {
            return Err(a.error(node, format!("negative size {} × {} × {}", size.x, size.y, size.z)));
        }
        let angle = a.opt_f32(node, "angle")?.unwrap_or(0.0);
        let elevation = a.opt_f32(node, "elevation")?.unwrap_or(0.0);
        Ok((center, angle, size, elevation))
    }
}
