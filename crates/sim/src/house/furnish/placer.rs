//! The placer: a room's placement state, the surfaces small things stand on, and the tries that
//! put a group of pieces against a wall, free-standing on the floor or on a surface, committing it
//! only when it stays inside the room, clear of the door approaches and of what is already there,
//! and the room stays walkable.

use super::grid::Grid;
use super::{Furnisher, Group, Label};
use crate::house::models::{Obj, frame, u};
use crate::house::plan::Rect;
use crate::{ObjectKind, RoomKind};
use glam::{Affine3A, Vec2, Vec3};
use std::f32::consts::{FRAC_PI_2, PI};

/// Obstacles are what reaches into [BAND_LO_M, agent height] (docs/protocol.md, "Maps").
const BAND_LO_M: f32 = 0.1;
/// Gap between furniture and the wall behind it (clears the baseboard), metres.
pub(super) const WALL_GAP_M: f32 = 0.02;
/// Tolerance of the containment and overlap tests, metres.
const EPS: f32 = 2e-3;

#[derive(Clone, Copy, Debug)]
pub(super) struct Item {
    pub(super) rect: Rect,
    pub(super) y0: f32,
    pub(super) y1: f32,
}

#[derive(Clone, Debug)]
pub(super) struct RoomState {
    pub(super) kind: RoomKind,
    pub(super) rect: Rect,
    pub(super) zones: Vec<Rect>,
    pub(super) anchors: Vec<usize>,
    /// Bottleneck clearance each anchor must keep to the first: the passage width, or less
    /// where the bare room (door leaves) already narrows it.
    pub(super) need: Vec<f32>,
    pub(super) items: Vec<Item>,
    pub(super) grid: Grid,
    pub(super) free0: usize,
    pub(super) exterior: [bool; 4],
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum SurfaceKind {
    Desk,
    Table,
    Cabinet,
    Counter,
    Nightstand,
    Coffee,
}

/// A top that small things (laptop, vase, microwave) can stand on.
#[derive(Clone, Copy, Debug)]
pub(super) struct Surface {
    pub(super) room: usize,
    pub(super) top: Rect,
    pub(super) y: f32,
    pub(super) theta: f32,
    pub(super) kind: SurfaceKind,
}

/// Where a piece went against a wall.
#[derive(Clone, Copy, Debug)]
pub(super) struct Placed {
    pub(super) xf: Affine3A,
    pub(super) side: usize,
    pub(super) along: f32,
}

/// Inward normal angle of room side `side` (0: −Z wall, 1: +Z, 2: −X, 3: +X).
pub(super) fn side_theta(side: usize) -> f32 {
    match side {
        0 => 0.0,
        1 => PI,
        2 => FRAC_PI_2,
        _ => -FRAC_PI_2,
    }
}

pub(super) fn side_range(rect: &Rect, side: usize) -> (f32, f32) {
    if side < 2 { (rect.lo.x, rect.hi.x) } else { (rect.lo.y, rect.hi.y) }
}

/// The frame of a piece standing against side `side` of `rect`, centred at `along`, `gap` off the wall.
fn wall_frame(rect: &Rect, side: usize, along: f32, gap: f32, y: f32) -> Affine3A {
    let p = match side {
        0 => Vec3::new(along, y, rect.lo.y + gap),
        1 => Vec3::new(along, y, rect.hi.y - gap),
        2 => Vec3::new(rect.lo.x + gap, y, along),
        _ => Vec3::new(rect.hi.x - gap, y, along),
    };
    frame(p.x, p.y, p.z, side_theta(side))
}

fn group_bounds(group: &Group) -> (Vec3, Vec3) {
    group.iter().fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(a, b), (o, _)| {
        let (lo, hi) = o.bounds();
        (a.min(lo), b.max(hi))
    })
}

fn moved(group: &Group, xf: &Affine3A) -> Group {
    group.iter().map(|(o, l)| (o.transformed(xf), *l)).collect()
}

pub(super) fn at(x: f32, y: f32, z: f32) -> Affine3A {
    Affine3A::from_translation(Vec3::new(x, y, z))
}

impl Furnisher<'_> {
    /// Adds `group` (world frame) to room `r` if every check passes.
    pub(super) fn try_group(&mut self, r: usize, group: &Group) -> bool {
        let band_hi = self.cfg.agent_height_m;
        let mut obstacles = Vec::new();
        {
            let room = &self.rooms[r];
            for (o, _) in group {
                let (lo, hi) = o.bounds();
                if !lo.is_finite() || !hi.is_finite() {
                    return false;
                }
                let fp = Rect::new(Vec2::new(lo.x, lo.z), Vec2::new(hi.x, hi.z));
                if !room.rect.contains(&fp, EPS) || hi.y > self.plan.ceiling_m - EPS {
                    return false;
                }
                let flat = hi.y <= 0.03;
                if !flat {
                    if room.zones.iter().any(|z| z.overlaps(&fp, EPS)) {
                        return false;
                    }
                    if room
                        .items
                        .iter()
                        .any(|it| it.rect.overlaps(&fp, EPS) && it.y0 < hi.y - EPS && lo.y < it.y1 - EPS)
                    {
                        return false;
                    }
                }
                obstacles.extend(o.band_shapes(BAND_LO_M, band_hi));
            }
        }
        if !obstacles.is_empty() {
            let dist = self.rooms[r].grid.with(&obstacles);
            if !self.nav_ok(r, &dist) {
                return false;
            }
            self.rooms[r].grid.dist = dist;
        }
        for (o, label) in group {
            let (lo, hi) = o.bounds();
            if hi.y > 0.03 {
                let rect = Rect::new(Vec2::new(lo.x, lo.z), Vec2::new(hi.x, hi.z));
                self.rooms[r].items.push(Item { rect, y0: lo.y, y1: hi.y });
            }
            self.commit(o, *label);
        }
        true
    }

    fn commit(&mut self, o: &Obj, label: Label) {
        let (name, class, kind) = match label {
            Label::Class(c) => {
                self.counts[c.index()] += 1;
                (format!("{}_{}", c.name(), self.counts[c.index()]), Some(c), ObjectKind::Furniture)
            }
            Label::Clutter(n) => (format!("{n}_{}", self.bump(n)), None, ObjectKind::Clutter),
            Label::Structure(n) => (format!("{n}_{}", self.bump(n)), None, ObjectKind::Structure),
        };
        let id = self.b.object(name, class, kind);
        o.emit(&mut self.b, &mut self.mats, id);
    }

    fn bump(&mut self, name: &'static str) -> usize {
        if let Some(e) = self.names.iter_mut().find(|(n, _)| *n == name) {
            e.1 += 1;
            e.1
        } else {
            self.names.push((name, 1));
            1
        }
    }

    pub(super) fn shuffled_sides(&mut self) -> [usize; 4] {
        let mut s = [0, 1, 2, 3];
        self.rng.shuffle(&mut s);
        s
    }

    /// Tries `group` (local frame, back on z = 0) against the walls `sides` of room `r`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn try_wall(
        &mut self,
        r: usize,
        group: &Group,
        sides: &[usize],
        tries: usize,
        y: f32,
        gap: f32,
        corner: f64,
    ) -> Option<Placed> {
        if sides.is_empty() {
            return None;
        }
        let (lo, hi) = group_bounds(group);
        let half = lo.x.abs().max(hi.x.abs());
        let rect = self.rooms[r].rect;
        for t in 0..tries {
            let side = sides[t % sides.len()];
            let (a0, a1) = side_range(&rect, side);
            if a1 - a0 < 2.0 * half + 2.0 * EPS {
                continue;
            }
            let (c0, c1) = (a0 + half + EPS, a1 - half - EPS);
            let along = if self.rng.chance(corner) {
                if self.rng.chance(0.5) { c0 } else { c1 }
            } else {
                u(&mut self.rng, c0, c1)
            };
            if let Some(p) = self.try_wall_at(r, group, side, along, y, gap) {
                return Some(p);
            }
        }
        None
    }

    pub(super) fn try_wall_at(
        &mut self,
        r: usize,
        group: &Group,
        side: usize,
        along: f32,
        y: f32,
        gap: f32,
    ) -> Option<Placed> {
        let xf = wall_frame(&self.rooms[r].rect, side, along, gap, y);
        self.try_group(r, &moved(group, &xf)).then_some(Placed { xf, side, along })
    }

    /// Tries `group` (local frame centred on the origin) free-standing in room `r`.
    pub(super) fn try_free(
        &mut self,
        r: usize,
        group: &Group,
        tries: usize,
        thetas: &[f32],
    ) -> Option<Affine3A> {
        let rect = self.rooms[r].rect;
        for t in 0..tries {
            let theta = thetas[t % thetas.len().max(1)];
            let rot = Affine3A::from_rotation_y(theta);
            let (lo, hi) = group_bounds(&moved(group, &rot));
            let (x0, x1) = (rect.lo.x - lo.x + EPS, rect.hi.x - hi.x - EPS);
            let (z0, z1) = (rect.lo.y - lo.z + EPS, rect.hi.y - hi.z - EPS);
            if x0 > x1 || z0 > z1 {
                continue;
            }
            // Half the tries near the middle of the room, where a table belongs.
            let (x, z) = if t % 2 == 0 {
                let (cx, cz) = ((x0 + x1) * 0.5, (z0 + z1) * 0.5);
                let (sx, sz) = ((x1 - x0) * 0.2, (z1 - z0) * 0.2);
                (u(&mut self.rng, cx - sx, cx + sx), u(&mut self.rng, cz - sz, cz + sz))
            } else {
                (u(&mut self.rng, x0, x1), u(&mut self.rng, z0, z1))
            };
            let xf = at(x, 0.0, z) * rot;
            if self.try_group(r, &moved(group, &xf)) {
                return Some(xf);
            }
        }
        None
    }

    /// Tries `group` (local frame centred on the origin, base at y = 0) on top of `surf`.
    pub(super) fn try_on(&mut self, group: &Group, surf: &Surface, tries: usize) -> Option<Affine3A> {
        let rot = Affine3A::from_rotation_y(surf.theta);
        let (lo, hi) = group_bounds(&moved(group, &rot));
        let t = surf.top;
        let (x0, x1) = (t.lo.x - lo.x, t.hi.x - hi.x);
        let (z0, z1) = (t.lo.y - lo.z, t.hi.y - hi.z);
        if x0 > x1 || z0 > z1 {
            return None;
        }
        for _ in 0..tries {
            let xf = at(u(&mut self.rng, x0, x1), surf.y, u(&mut self.rng, z0, z1)) * rot;
            if self.try_group(surf.room, &moved(group, &xf)) {
                return Some(xf);
            }
        }
        None
    }

    pub(super) fn add_surface(&mut self, room: usize, o: &Obj, theta: f32, kind: SurfaceKind, inset: f32) {
        let (lo, hi) = o.bounds();
        let top = Rect::new(Vec2::new(lo.x + inset, lo.z + inset), Vec2::new(hi.x - inset, hi.z - inset));
        if top.lo.x < top.hi.x && top.lo.y < top.hi.y {
            self.surfaces.push(Surface { room, top, y: hi.y, theta, kind });
        }
    }

    pub(super) fn one(o: Obj, l: Label) -> Group {
        vec![(o, l)]
    }
}
