//! Rooms: a room's floor and ceiling triangles, and its outline as outdoor floor when its name
//! says it lies outside the home.

use super::importer::{Importer, world};
use super::xml::{Attrs, line_of, room_points};
use super::{CEILING_SRGB, EPS_CM, FLOOR_SRGB, OUTDOOR_ROOM_KEYWORDS};
use crate::error::Result;
use crate::import::polygon::{polygon_area, triangulate};
use crate::scene::{Material, ObjectKind, Texture, srgb_to_linear};
use glam::{Affine3A, Vec3};
use roxmltree::Node;

impl Importer<'_, '_> {
    /// Adds a room's floor and ceiling; `false` (with a warning) for a degenerate polygon.
    pub(super) fn add_room(&mut self, room: Node, index: usize, ceiling_cm: f32) -> Result<bool> {
        let points = room_points(&self.attrs, room)?;
        let name = room.attribute("name").map_or_else(|| format!("room {index}"), str::to_string);
        if points.len() < 3 || polygon_area(&points).abs() < EPS_CM {
            self.warnings.push(format!(
                "room {name:?} (line {}): fewer than 3 points or no area, skipped",
                line_of(self.attrs.doc, room)
            ));
            return Ok(false);
        }
        let lower = name.to_lowercase();
        if OUTDOOR_ROOM_KEYWORDS.iter().any(|k| lower.contains(k)) {
            self.builder.outdoor_floor(
                points
                    .iter()
                    .map(|&p| {
                        let w = world(p, 0.0);
                        [w.x, w.z]
                    })
                    .collect(),
            );
        }
        let tris = triangulate(&points);
        let object = self.builder.object(format!("floor {name}"), None, ObjectKind::Structure);
        // `triangulate` orders triangles counter-clockwise in (x, y) taken as right-handed axes;
        // mapped to world (x, z) they face down (−Y), so floors reverse them and ceilings keep them.
        if Attrs::flag(room, "floorVisible", true) {
            let color = self.attrs.color(room, "floorColor")?;
            let material = match color {
                Some(c) => self.material(c),
                None => self.builder.material(Material::textured_srgb(
                    FLOOR_SRGB,
                    Texture::Planks { width_m: 0.14, length_m: 1.2, variation: 0.12 },
                )),
            };
            let pos: Vec<Vec3> = points.iter().map(|&p| world(p, 0.0)).collect();
            let t: Vec<[u32; 3]> = tris.iter().map(|t| [t[0] as u32, t[2] as u32, t[1] as u32]).collect();
            self.builder.add_mesh(object, material, &Affine3A::IDENTITY, &pos, &t);
        }
        if Attrs::flag(room, "ceilingVisible", true) {
            let color =
                self.attrs.color(room, "ceilingColor")?.unwrap_or_else(|| srgb_to_linear(CEILING_SRGB));
            let material = self.material(color);
            let ceiling = self.builder.object(format!("ceiling {name}"), None, ObjectKind::Structure);
            let pos: Vec<Vec3> = points.iter().map(|&p| world(p, ceiling_cm)).collect();
            let t: Vec<[u32; 3]> = tris.iter().map(|t| [t[0] as u32, t[1] as u32, t[2] as u32]).collect();
            self.builder.add_mesh(ceiling, material, &Affine3A::IDENTITY, &pos, &t);
        }
        Ok(true)
    }
}
