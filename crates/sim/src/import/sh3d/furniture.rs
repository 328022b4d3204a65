//! Pieces: a piece of furniture, a light, a door or a window placed from its model, and open
//! doors, whose leaves are left out so that the doorway is clear.

use super::importer::Importer;
use super::keywords::{class_from_sh3d, is_moving_part};
use super::xml::{Attrs, line_of};
use super::{CM_PER_M, DOOR_SILL_MAX_CM};
use crate::error::Result;
use crate::import::DEFAULT_COLOR;
use crate::import::obj::ObjPart;
use crate::scene::ObjectKind;
use glam::{Affine3A, Mat3, Vec2, Vec3};
use roxmltree::Node;
use std::collections::HashMap;

/// Whether a world point (metres) lies in the middle of a door's opening: within a quarter of
/// its width of its centre along it, within half its depth across, and between a quarter and
/// three quarters of its height; where a frame has nothing and a closed leaf has everything.
fn in_door_middle(p: Vec3, center: Vec2, angle: f32, size: Vec3, elevation: f32) -> bool {
    let rel = Vec2::new(p.x, p.z) * CM_PER_M - center;
    let along = Vec2::from_angle(angle);
    let (s, d) = (rel.dot(along), rel.dot(along.perp()));
    let h = p.y * CM_PER_M - elevation;
    s.abs() <= size.x / 4.0 && d.abs() <= size.z / 2.0 && h >= size.y / 4.0 && h <= 0.75 * size.y
}

impl Importer<'_, '_> {
    /// Adds a piece of furniture, a light, a door or a window.
    pub(super) fn add_piece(&mut self, node: Node, index: usize) -> Result<()> {
        let (center, angle, size, elevation) = self.placement(node)?;
        let is_opening = node.has_tag_name("doorOrWindow");
        let is_door = is_opening && elevation < DOOR_SILL_MAX_CM;
        let name = node.attribute("name").unwrap_or("piece").to_string();
        let line = line_of(self.attrs.doc, node);
        let Some(model_attr) = node.attribute("model") else {
            self.warnings.push(format!("piece {name:?} (line {line}): no model attribute, skipped"));
            return Ok(());
        };
        let model = match self.model(model_attr) {
            Ok(m) => m,
            Err(e) => {
                self.warnings.push(format!(
                    "piece {} (line {line}): {}, skipped",
                    tlo2m_sequence::excerpt(&name),
                    tlo2m_sequence::one_line(e)
                ));
                return Ok(());
            }
        };
        let a = &self.attrs;
        let rotation = match node.attribute("modelRotation") {
            None => Mat3::IDENTITY,
            Some(v) => {
                let m: Vec<f32> = v.split_whitespace().filter_map(|x| x.parse().ok()).collect();
                if m.len() != 9 || m.iter().any(|x| !x.is_finite()) {
                    return Err(a.error(node, format!("modelRotation={v:?} is not 9 numbers")));
                }
                // Row-major in the file; glam is column-major.
                Mat3::from_cols_array(&[m[0], m[3], m[6], m[1], m[4], m[7], m[2], m[5], m[8]])
            }
        };
        let pitch = a.opt_f32(node, "pitch")?.unwrap_or(0.0);
        let roll = a.opt_f32(node, "roll")?.unwrap_or(0.0);
        let mirrored = Attrs::flag(node, "modelMirrored", false);
        let piece_color = a.color(node, "color")?;
        let mut overrides: HashMap<&str, [f32; 3]> = HashMap::new();
        for m in node.children().filter(|n| n.has_tag_name("material")) {
            if let (Some(n), Some(c)) = (m.attribute("name"), a.color(m, "color")?) {
                overrides.insert(n, c);
            }
        }

        // Bounds of the rotated model, which Sweet Home 3D scales to the piece's size.
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for p in model.iter().flat_map(|part| &part.positions) {
            let q = rotation * *p;
            lo = lo.min(q);
            hi = hi.max(q);
        }
        let extent = hi - lo;
        if !extent.is_finite() {
            self.warnings.push(format!("piece {name:?} (line {line}): model has no vertices, skipped"));
            return Ok(());
        }
        let scale = Vec3::select(extent.cmpgt(Vec3::splat(1e-9)), size / extent, Vec3::ZERO);
        let mirror = if mirrored { Vec3::new(-1.0, 1.0, 1.0) } else { Vec3::ONE };
        // Plan angles turn clockwise on the plan (Y down), which is a turn by −angle about +Y.
        let world_from_model = Affine3A::from_scale(Vec3::splat(1.0 / CM_PER_M))
            * Affine3A::from_translation(Vec3::new(center.x, elevation + size.y / 2.0, center.y))
            * Affine3A::from_rotation_y(-angle)
            * Affine3A::from_rotation_x(pitch)
            * Affine3A::from_rotation_z(roll)
            * Affine3A::from_scale(mirror * scale)
            * Affine3A::from_translation(-(lo + hi) / 2.0)
            * Affine3A::from_mat3(rotation);

        let catalog = node.attribute("catalogId");
        let (class, kind) = if is_opening {
            (None, ObjectKind::Structure)
        } else {
            let class = class_from_sh3d(&name, catalog, node.attribute("category"));
            (class, if class.is_some() { ObjectKind::Furniture } else { ObjectKind::Clutter })
        };
        // A door is open: its leaves are left out, its frame stays (module docs).
        let parts: Vec<&ObjPart> = if is_door {
            let fixed: Vec<&ObjPart> = model.iter().filter(|p| !is_moving_part(&p.name)).collect();
            let has_leaves = fixed.len() < model.len();
            let stands_in_opening = || {
                model.iter().any(|part| {
                    part.triangles.iter().any(|t| {
                        let c =
                            t.iter().map(|&i| world_from_model.transform_point3(part.positions[i as usize]));
                        let c = c.fold(Vec3::ZERO, |a, b| a + b) / 3.0;
                        in_door_middle(c, center, angle, size, elevation)
                    })
                })
            };
            if !has_leaves && stands_in_opening() {
                return Ok(()); // a closed door whose leaf cannot be told from its frame
            }
            fixed
        } else {
            model.iter().collect()
        };
        let object = self.builder.object(format!("{name} #{index}"), class, kind);
        for part in parts {
            let color = piece_color
                .or_else(|| part.material_name.as_deref().and_then(|m| overrides.get(m).copied()))
                .or(part.color)
                .unwrap_or(DEFAULT_COLOR);
            let material = self.material(color);
            self.builder.add_mesh(object, material, &world_from_model, &part.positions, &part.triangles);
        }
        self.pieces += 1;
        Ok(())
    }
}
