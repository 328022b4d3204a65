//! Walls: the straight segments of a wall element (an arc wall gives several), and their blocks
//! around the openings that doors and windows cut in them, with a floor patch in each doorway.

use super::importer::{Importer, world};
use super::{
    ARC_STEP_RAD, CM_PER_M, DOOR_SILL_MAX_CM, DOORWAY_SIDE_M, EPS_CM, FLOOR_SRGB, MIN_OPENING_ALIGNMENT,
    Sh3dDoorway, WALL_SRGB,
};
use crate::error::Result;
use crate::scene::{MaterialId, ObjectKind, srgb_to_linear};
use glam::{Affine3A, Vec2, Vec3};
use roxmltree::Node;
use std::collections::HashMap;

/// A wall segment in the plan (an arc wall gives several), cm.
pub(super) struct WallSegment {
    id: String,
    start: Vec2,
    end: Vec2,
    /// Lengthening past `start` and `end` (joins), cm.
    extend: [f32; 2],
    thickness: f32,
    /// Height at `start` and at `end`, cm.
    height: [f32; 2],
    color: Option<[f32; 3]>,
}

/// A door or window footprint in the plan, cm.
pub(super) struct Opening {
    /// `Name #index` of the piece.
    pub(super) label: String,
    pub(super) center: Vec2,
    pub(super) angle: f32,
    pub(super) width: f32,
    pub(super) depth: f32,
    pub(super) bottom: f32,
    pub(super) top: f32,
}

impl Importer<'_, '_> {
    /// The straight segments of a wall element (one, or several for an arc wall).
    pub(super) fn wall_segments(
        &self,
        node: Node,
        index: usize,
        default_height: f32,
        thickness_by_id: &HashMap<&str, f32>,
    ) -> Result<Vec<WallSegment>> {
        let a = &self.attrs;
        let start = Vec2::new(a.f32(node, "xStart")?, a.f32(node, "yStart")?);
        let end = Vec2::new(a.f32(node, "xEnd")?, a.f32(node, "yEnd")?);
        let thickness = a.f32(node, "thickness")?;
        if thickness <= 0.0 {
            return Err(a.error(node, format!("thickness {thickness} is not positive")));
        }
        let h0 = a.opt_f32(node, "height")?.unwrap_or(default_height);
        let h1 = a.opt_f32(node, "heightAtEnd")?.unwrap_or(h0);
        let color = match a.color(node, "leftSideColor")? {
            Some(c) => Some(c),
            None => a.color(node, "rightSideColor")?,
        };
        let id = node.attribute("id").map_or_else(|| format!("wall{index}"), str::to_string);
        let arc = a.opt_f32(node, "arcExtent")?.unwrap_or(0.0);
        // The arc is cut into segments of ARC_STEP_RAD: an extent past a full turn has no
        // meaning, and a huge one would ask for more segments than memory holds.
        if arc.abs() > std::f32::consts::TAU + 1e-3 {
            return Err(
                a.error(node, format!("arcExtent {arc} rad: an arc wall turns at most a full circle (±2π)"))
            );
        }
        let chord = end - start;
        if chord.length() < EPS_CM {
            return Ok(Vec::new());
        }
        if arc.abs() < 1e-4 {
            // Joined ends are lengthened by half the joined wall's thickness (module docs).
            let join = |attr: &str| {
                node.attribute(attr).and_then(|w| thickness_by_id.get(w)).map_or(0.0, |t| t / 2.0)
            };
            return Ok(vec![WallSegment {
                id,
                start,
                end,
                extend: [join("wallAtStart"), join("wallAtEnd")],
                thickness,
                height: [h0, h1],
                color,
            }]);
        }
        // The arc's centre is on the chord's bisector, on the side of the chord's left normal
        // (in plan axes) for a positive extent; the arc bulges to the other side.
        let c = chord.length();
        let u = chord / c;
        let normal = Vec2::new(-u.y, u.x);
        let center = (start + end) / 2.0 + normal * (c / 2.0) / (arc / 2.0).tan();
        let a0 = (start - center).to_angle();
        let radius = (start - center).length();
        // Sweep direction: whichever of ±arc lands on `end`.
        let land = |s: f32| center + Vec2::from_angle(a0 + s) * radius;
        let sweep = if land(arc).distance(end) <= land(-arc).distance(end) { arc } else { -arc };
        let steps = (sweep.abs() / ARC_STEP_RAD).ceil().max(1.0) as usize;
        let point = |k: usize| {
            if k == steps { end } else { land(sweep * k as f32 / steps as f32) }
        };
        let height = |k: usize| h0 + (h1 - h0) * k as f32 / steps as f32;
        Ok((0..steps)
            .map(|k| WallSegment {
                id: format!("{id}.{k}"),
                start: point(k),
                end: point(k + 1),
                extend: [0.0, 0.0],
                thickness,
                height: [height(k), height(k + 1)],
                color,
            })
            .collect())
    }

    /// Adds a wall segment's blocks around the openings that cut it; returns (blocks, openings).
    pub(super) fn add_wall(&mut self, seg: &WallSegment, openings: &[Opening]) -> (usize, usize) {
        let len = seg.start.distance(seg.end);
        let u = (seg.end - seg.start) / len;
        let n = Vec2::new(-u.y, u.x);
        let ht = seg.thickness / 2.0;
        let (s_min, s_max) = (-seg.extend[0], len + seg.extend[1]);
        let top_at = |s: f32| seg.height[0] + (seg.height[1] - seg.height[0]) * (s / len).clamp(0.0, 1.0);

        // Openings along the wall: [s0, s1] × [bottom, top].
        let mut cuts: Vec<[f32; 4]> = Vec::new();
        let mut doorways = Vec::new();
        for o in openings {
            let along = Vec2::from_angle(o.angle);
            let across = along.perp();
            let align = along.dot(u).abs();
            if align < MIN_OPENING_ALIGNMENT {
                continue;
            }
            let rel = o.center - seg.start;
            let (s, d) = (rel.dot(u), rel.dot(n));
            let half_u = align * o.width / 2.0 + across.dot(u).abs() * o.depth / 2.0;
            let half_n = along.dot(n).abs() * o.width / 2.0 + across.dot(n).abs() * o.depth / 2.0;
            if d.abs() >= ht + half_n {
                continue;
            }
            let (s0, s1) = ((s - half_u).max(s_min), (s + half_u).min(s_max));
            let (y0, y1) = (o.bottom.max(0.0), o.top);
            if s1 - s0 > EPS_CM && y1 - y0 > EPS_CM && y0 < top_at(s) {
                cuts.push([s0, s1, y0, y1]);
                if y0 < DOOR_SILL_MAX_CM {
                    let mid = seg.start + u * (s0 + s1) / 2.0;
                    let side = |k: f32| {
                        let p = mid + n * k * (ht + DOORWAY_SIDE_M * CM_PER_M);
                        [p.x / CM_PER_M, p.y / CM_PER_M]
                    };
                    doorways.push(Sh3dDoorway {
                        door: o.label.clone(),
                        center: [mid.x / CM_PER_M, mid.y / CM_PER_M],
                        width_m: (s1 - s0) / CM_PER_M,
                        sides: [side(-1.0), side(1.0)],
                    });
                }
            }
        }

        let color = seg.color.unwrap_or_else(|| srgb_to_linear(WALL_SRGB));
        let material = self.material(color);
        let object = self.builder.object(format!("wall {}", seg.id), None, ObjectKind::Structure);
        let mut breaks: Vec<f32> = vec![s_min, s_max];
        breaks.extend(cuts.iter().flat_map(|c| [c[0], c[1]]));
        breaks.sort_by(f32::total_cmp);
        breaks.dedup_by(|a, b| (*a - *b).abs() < EPS_CM);
        let mut blocks = 0;
        for w in breaks.windows(2) {
            let (a, b) = (w[0], w[1]);
            if b - a < EPS_CM {
                continue;
            }
            let mid = (a + b) / 2.0;
            let mut holes: Vec<[f32; 2]> =
                cuts.iter().filter(|c| c[0] <= mid && c[1] >= mid).map(|c| [c[2], c[3]]).collect();
            holes.sort_by(|x, y| x[0].total_cmp(&y[0]));
            // Solid spans between the holes; `None` as the top means the wall's (sloped) top.
            let mut bottom = 0.0f32;
            let mut spans: Vec<(f32, Option<f32>)> = Vec::new();
            for h in &holes {
                if h[0] > bottom + EPS_CM {
                    spans.push((bottom, Some(h[0])));
                }
                bottom = bottom.max(h[1]);
            }
            if bottom + EPS_CM < top_at(a).min(top_at(b)) {
                spans.push((bottom, None));
            }
            for (lo, hi) in spans {
                let corner = |i: u32| {
                    let s = if i & 1 == 0 { a } else { b };
                    let y = if i & 2 == 0 { lo } else { hi.unwrap_or_else(|| top_at(s)).min(top_at(s)) };
                    let across = if i & 4 == 0 { -ht } else { ht };
                    world(seg.start + u * s + n * across, y)
                };
                self.add_hexahedron(object, material, std::array::from_fn(|i| corner(i as u32)));
                blocks += 1;
            }
            // A floor patch under a door, so that the doorway is walkable.
            if holes.first().is_some_and(|h| h[0] < DOOR_SILL_MAX_CM) {
                let floor = self.material(srgb_to_linear(FLOOR_SRGB));
                let q = [(a, -ht), (a, ht), (b, ht), (b, -ht)]
                    .map(|(s, d)| world(seg.start + u * s + n * d, 0.0));
                self.add_upward_quad(object, floor, q);
            }
        }
        self.doorways.extend(doorways);
        (blocks, cuts.len())
    }

    /// Adds a six-faced block from its corners (bit 0: along, bit 1: up, bit 2: across, the
    /// three forming a right-handed frame), faces outwards as in [`SceneBuilder::add_box`].
    ///
    /// [`SceneBuilder::add_box`]: crate::SceneBuilder::add_box
    fn add_hexahedron(&mut self, object: u32, material: MaterialId, corners: [Vec3; 8]) {
        const FACES: [[u32; 4]; 6] =
            [[0, 4, 6, 2], [1, 3, 7, 5], [0, 1, 5, 4], [2, 6, 7, 3], [0, 2, 3, 1], [4, 5, 7, 6]];
        let tris: Vec<[u32; 3]> =
            FACES.iter().flat_map(|f| [[f[0], f[1], f[2]], [f[0], f[2], f[3]]]).collect();
        self.builder.add_mesh(object, material, &Affine3A::IDENTITY, &corners, &tris);
    }

    /// Adds a horizontal quad facing up, whatever the order of its corners.
    fn add_upward_quad(&mut self, object: u32, material: MaterialId, q: [Vec3; 4]) {
        let up = (q[1] - q[0]).cross(q[2] - q[0]).y >= 0.0;
        let tris: [[u32; 3]; 2] = if up { [[0, 1, 2], [0, 2, 3]] } else { [[0, 2, 1], [0, 3, 2]] };
        self.builder.add_mesh(object, material, &Affine3A::IDENTITY, &q, &tris);
    }
}
