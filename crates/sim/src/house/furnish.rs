//! Furnishing: room recipes and the placer that keeps every room walkable.
//!
//! Every candidate placement is checked before it is committed: inside the room, clear of the
//! door approaches, no interpenetration with what is already there and, for anything that
//! reaches into the agent's height band, a check on a 5 cm grid of where the agent's centre can
//! be: the door approaches stay connected through passages of the configured width, enough floor
//! stays free, and no pocket of free floor is cut off. The pocket check is run at radii a little
//! below and above the agent's, so that a navigability grid of another resolution sees the same
//! single connected region.

use super::HouseConfig;
use super::models::{self as m, Mats, Obj, PanelKind, Shape, frame, u};
use super::plan::{OpeningKind, Plan, Rect, compose};
use crate::{ObjectKind, RoomKind, SceneBuilder};
use glam::{Affine3A, Vec2, Vec3};
use std::f32::consts::{FRAC_PI_2, PI};
use tlo2m_core::{NUM_CLASSES, ObjectClass, Rng};

/// Obstacles are what reaches into [BAND_LO_M, agent height] (docs/protocol.md, "Maps").
const BAND_LO_M: f32 = 0.1;
/// Placement grid cell, metres: finer than the navigability grid, so that no strip of free
/// floor it could see slips between this grid's cell centres.
const CELL_M: f32 = 0.025;
/// Gap between furniture and the wall behind it (clears the baseboard), metres.
const WALL_GAP_M: f32 = 0.02;
/// Tolerance of the containment and overlap tests, metres.
const EPS: f32 = 2e-3;
/// Depth of the approach kept free in front of an open-plan opening, metres.
const OPEN_CLEARANCE_M: f32 = 0.8;
/// How far a door approach extends beyond the opening along the wall, metres.
const DOOR_SIDE_M: f32 = 0.3;
/// Where, in front of an opening, the connectivity check starts from, metres.
const ANCHOR_DEPTH_M: f32 = 0.5;
/// Farthest distance the distance field needs to be exact to, metres (above every threshold).
const DIST_REACH_M: f32 = 0.45;
/// Clearance above the agent radius that counts as surely free on any grid, metres.
const AMBIGUOUS_M: f32 = 0.03;
/// How far (in cells) barely-free floor may lie from surely free floor.
const AMBIGUOUS_REACH_CELLS: usize = 2;
/// No pocket may be cut off at any radius within this of the agent's, metres.
const POCKET_MARGIN_M: f32 = 0.05;

/// How a piece is labelled in the scene.
#[derive(Clone, Copy, Debug)]
pub(super) enum Label {
    Class(ObjectClass),
    Clutter(&'static str),
    Structure(&'static str),
}

type Group = Vec<(Obj, Label)>;

#[derive(Clone, Copy, Debug)]
struct Item {
    rect: Rect,
    y0: f32,
    y1: f32,
}

/// Distance from each cell centre of a room to the nearest wall or obstacle.
#[derive(Clone, Debug)]
struct Grid {
    origin: Vec2,
    nx: usize,
    nz: usize,
    dist: Vec<f32>,
}

impl Grid {
    fn new(rect: &Rect) -> Self {
        let s = rect.size();
        let nx = ((s.x / CELL_M).floor() as usize).max(1);
        let nz = ((s.y / CELL_M).floor() as usize).max(1);
        let origin =
            rect.lo + (s - Vec2::new(nx as f32, nz as f32) * CELL_M) * 0.5 + Vec2::splat(CELL_M * 0.5);
        let mut g = Self { origin, nx, nz, dist: vec![0.0; nx * nz] };
        for j in 0..nz {
            for i in 0..nx {
                let p = g.centre(i, j);
                let d = (p.x - rect.lo.x).min(rect.hi.x - p.x).min(p.y - rect.lo.y).min(rect.hi.y - p.y);
                g.dist[j * nx + i] = d.max(0.0);
            }
        }
        g
    }

    fn centre(&self, i: usize, j: usize) -> Vec2 {
        self.origin + Vec2::new(i as f32, j as f32) * CELL_M
    }

    fn cell_of(&self, p: Vec2) -> usize {
        let q = (p - self.origin) / CELL_M;
        let i = (q.x.round().max(0.0) as usize).min(self.nx - 1);
        let j = (q.y.round().max(0.0) as usize).min(self.nz - 1);
        j * self.nx + i
    }

    /// The distance field with `shapes` added as obstacles. Only cells within
    /// [`DIST_REACH_M`] of a shape are updated: no threshold of the checks is larger.
    fn with(&self, shapes: &[Shape]) -> Vec<f32> {
        let mut d = self.dist.clone();
        for s in shapes {
            let b = s.bounds();
            let lo = ((b.lo - Vec2::splat(DIST_REACH_M) - self.origin) / CELL_M).floor().max(Vec2::ZERO);
            let hi = ((b.hi + Vec2::splat(DIST_REACH_M) - self.origin) / CELL_M).ceil();
            let (i0, j0) = (lo.x as usize, lo.y as usize);
            let (i1, j1) =
                ((hi.x.max(0.0) as usize).min(self.nx - 1), (hi.y.max(0.0) as usize).min(self.nz - 1));
            for j in j0..=j1 {
                for i in i0..=i1 {
                    let k = j * self.nx + i;
                    d[k] = d[k].min(s.distance(self.centre(i, j)));
                }
            }
        }
        d
    }

    /// Bottleneck clearance of the widest 4-connected path from `seed` to every cell, capped
    /// at `cap`; cells of clearance below `floor` are neither entered nor crossed (−1).
    fn widest(&self, dist: &[f32], seed: usize, floor: f32, cap: f32, best: &mut Vec<f32>) {
        use std::collections::BinaryHeap;
        best.clear();
        best.resize(dist.len(), -1.0);
        let key = |v: f32| (v.max(0.0) * 1e5) as u32;
        let mut heap = BinaryHeap::new();
        let v0 = dist[seed].min(cap);
        if v0 < floor {
            return;
        }
        best[seed] = v0;
        heap.push((key(v0), seed));
        while let Some((kv, k)) = heap.pop() {
            let v = best[k];
            if kv < key(v) {
                continue;
            }
            let (i, j) = (k % self.nx, k / self.nx);
            let mut visit = |q: usize| {
                let nv = v.min(dist[q]);
                if nv >= floor && nv > best[q] {
                    best[q] = nv;
                    heap.push((key(nv), q));
                }
            };
            if i > 0 {
                visit(k - 1);
            }
            if i + 1 < self.nx {
                visit(k + 1);
            }
            if j > 0 {
                visit(k - self.nx);
            }
            if j + 1 < self.nz {
                visit(k + self.nx);
            }
        }
    }
}

#[derive(Clone, Debug)]
struct RoomState {
    kind: RoomKind,
    rect: Rect,
    zones: Vec<Rect>,
    anchors: Vec<usize>,
    /// Bottleneck clearance each anchor must keep to the first: the passage width, or less
    /// where the bare room (door leaves) already narrows it.
    need: Vec<f32>,
    items: Vec<Item>,
    grid: Grid,
    free0: usize,
    exterior: [bool; 4],
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum SurfaceKind {
    Desk,
    Table,
    Cabinet,
    Counter,
    Nightstand,
    Coffee,
}

/// A top that small things (laptop, vase, microwave) can stand on.
#[derive(Clone, Copy, Debug)]
struct Surface {
    room: usize,
    top: Rect,
    y: f32,
    theta: f32,
    kind: SurfaceKind,
}

/// Where a piece went against a wall.
#[derive(Clone, Copy, Debug)]
struct Placed {
    xf: Affine3A,
    side: usize,
    along: f32,
}

/// Inward normal angle of room side `side` (0: −Z wall, 1: +Z, 2: −X, 3: +X).
fn side_theta(side: usize) -> f32 {
    match side {
        0 => 0.0,
        1 => PI,
        2 => FRAC_PI_2,
        _ => -FRAC_PI_2,
    }
}

fn side_range(rect: &Rect, side: usize) -> (f32, f32) {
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

fn at(x: f32, y: f32, z: f32) -> Affine3A {
    Affine3A::from_translation(Vec3::new(x, y, z))
}

/// Places furniture into the rooms of a plan and adds it to the scene.
pub(super) struct Furnisher<'a> {
    pub b: SceneBuilder,
    pub mats: Mats,
    rng: Rng,
    cfg: &'a HouseConfig,
    plan: &'a Plan,
    rooms: Vec<RoomState>,
    counts: [usize; NUM_CLASSES],
    names: Vec<(&'static str, usize)>,
    surfaces: Vec<Surface>,
    scratch: Vec<f32>,
}

impl<'a> Furnisher<'a> {
    pub fn new(b: SceneBuilder, mats: Mats, rng: Rng, cfg: &'a HouseConfig, plan: &'a Plan) -> Self {
        let mut rooms: Vec<RoomState> = plan
            .rooms
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let grid = Grid::new(&r.clear);
                RoomState {
                    kind: r.kind,
                    rect: r.clear,
                    zones: Vec::new(),
                    anchors: Vec::new(),
                    need: Vec::new(),
                    items: Vec::new(),
                    grid,
                    free0: 0,
                    exterior: [0, 1, 2, 3].map(|s| plan.exterior(i, s)),
                }
            })
            .collect();
        for op in &plan.openings {
            for k in 0..2 {
                let r = op.rooms[k];
                let face = op.face(&plan.rooms, k);
                let sign = super::plan::Opening::into_sign(k);
                let (depth, side) = match op.kind {
                    OpeningKind::Door => {
                        let leaf = op.s1 - op.s0 + 0.1;
                        (cfg.door_clearance_m.max(leaf), DOOR_SIDE_M)
                    }
                    OpeningKind::Open => (OPEN_CLEARANCE_M, 0.15),
                };
                let p = compose(op.s0 - side, face, op.along_x);
                let q = compose(op.s1 + side, face + sign * depth, op.along_x);
                let room = &mut rooms[r];
                if let Some(z) = Rect::new(p, q).intersect(&room.rect) {
                    room.zones.push(z);
                }
                let anchor = compose((op.s0 + op.s1) * 0.5, face + sign * ANCHOR_DEPTH_M, op.along_x);
                let cell = room.grid.cell_of(anchor);
                room.anchors.push(cell);
            }
            if let Some((r, rect)) = op.leaf_rect(&plan.rooms) {
                let room = &mut rooms[r];
                room.items.push(Item { rect, y0: 0.0, y1: op.top_m });
                room.grid.dist = room.grid.with(&[Shape::Rect(rect)]);
            }
        }
        let radius = cfg.agent_radius_m;
        let passage = (cfg.min_passage_m * 0.5).max(radius);
        let mut best = Vec::new();
        for room in &mut rooms {
            room.free0 = room.grid.dist.iter().filter(|&&d| d >= radius).count();
            if let Some(&first) = room.anchors.first() {
                room.grid.widest(&room.grid.dist, first, radius - POCKET_MARGIN_M, passage, &mut best);
                room.need = room.anchors.iter().map(|&a| best[a].min(passage)).collect();
            }
        }
        Self {
            b,
            mats,
            rng,
            cfg,
            plan,
            rooms,
            counts: [0; NUM_CLASSES],
            names: Vec::new(),
            surfaces: Vec::new(),
            scratch: Vec::new(),
        }
    }

    /// Whether every bare room (walls, doors and their leaves) passes the walkability checks;
    /// if one does not, no furniture could ever go into it.
    pub fn bare_rooms_walkable(&mut self) -> bool {
        (0..self.rooms.len()).all(|r| {
            let dist = self.rooms[r].grid.dist.clone();
            self.nav_ok(r, &dist)
        })
    }

    /// Number of pieces of each class placed so far.
    pub fn class_counts(&self) -> [usize; NUM_CLASSES] {
        self.counts
    }

    // -----------------------------------------------------------------------------------------
    // The placer.

    /// The walkability checks of room `r` with distance field `dist`.
    ///
    /// Rather than flood-filling at a few radii, this computes for every cell the bottleneck
    /// clearance of the best path to the first door approach (a widest-path search). A cell of
    /// clearance `d` that can only be reached through a narrower neck `b < d` is an island for
    /// every radius in (b, d]; the house is rejected if that range meets
    /// [radius − POCKET_MARGIN_M, radius + POCKET_MARGIN_M], so that grids which blur
    /// obstacles by up to that margin still see one connected region.
    fn nav_ok(&mut self, r: usize, dist: &[f32]) -> bool {
        let room = &self.rooms[r];
        let Some(&first) = room.anchors.first() else {
            return true;
        };
        let radius = self.cfg.agent_radius_m;
        let passage = (self.cfg.min_passage_m * 0.5).max(radius);
        if room.anchors.iter().zip(&room.need).any(|(&a, &n)| dist[a] < n) {
            return false;
        }
        let free = dist.iter().filter(|&&d| d >= radius).count();
        if (free as f32) < self.cfg.min_free_fraction * room.free0 as f32 {
            return false;
        }
        let (lo, hi) = (radius - POCKET_MARGIN_M, radius + POCKET_MARGIN_M);
        let mut best = std::mem::take(&mut self.scratch);
        room.grid.widest(dist, first, lo, passage.max(hi), &mut best);
        let mut ok = room.anchors.iter().zip(&room.need).all(|(&a, &n)| best[a] >= n - 1e-5)
            && dist.iter().zip(&best).all(|(&d, &b)| d < lo || b >= d.min(hi) - 1e-5);
        if ok {
            // A grid that blurs obstacles by a little can break a long strip of barely-free
            // floor into pieces: every cell free at the agent's radius must lie next to floor
            // that is free, and connected, with a margin to spare.
            let solid = radius + AMBIGUOUS_M;
            let mut near: Vec<bool> = best.iter().map(|&b| b >= solid).collect();
            let g = &room.grid;
            for _ in 0..AMBIGUOUS_REACH_CELLS {
                let prev = near.clone();
                for k in 0..near.len() {
                    if prev[k] {
                        continue;
                    }
                    let (i, j) = (k % g.nx, k / g.nx);
                    near[k] = (i > 0 && prev[k - 1])
                        || (i + 1 < g.nx && prev[k + 1])
                        || (j > 0 && prev[k - g.nx])
                        || (j + 1 < g.nz && prev[k + g.nx]);
                }
            }
            ok = dist.iter().zip(&near).all(|(&d, &n)| d < radius || n);
        }
        self.scratch = best;
        ok
    }

    /// Adds `group` (world frame) to room `r` if every check passes.
    fn try_group(&mut self, r: usize, group: &Group) -> bool {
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

    fn shuffled_sides(&mut self) -> [usize; 4] {
        let mut s = [0, 1, 2, 3];
        self.rng.shuffle(&mut s);
        s
    }

    /// Tries `group` (local frame, back on z = 0) against the walls `sides` of room `r`.
    #[allow(clippy::too_many_arguments)]
    fn try_wall(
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

    fn try_wall_at(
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
    fn try_free(&mut self, r: usize, group: &Group, tries: usize, thetas: &[f32]) -> Option<Affine3A> {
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
    fn try_on(&mut self, group: &Group, surf: &Surface, tries: usize) -> Option<Affine3A> {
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

    fn add_surface(&mut self, room: usize, o: &Obj, theta: f32, kind: SurfaceKind, inset: f32) {
        let (lo, hi) = o.bounds();
        let top = Rect::new(Vec2::new(lo.x + inset, lo.z + inset), Vec2::new(hi.x - inset, hi.z - inset));
        if top.lo.x < top.hi.x && top.lo.y < top.hi.y {
            self.surfaces.push(Surface { room, top, y: hi.y, theta, kind });
        }
    }

    fn one(o: Obj, l: Label) -> Group {
        vec![(o, l)]
    }

    // -----------------------------------------------------------------------------------------
    // Recipes.

    /// Furnishes every room, then places whatever class is still missing wherever it fits.
    pub fn furnish(&mut self) {
        let n = self.rooms.len();
        for r in 0..n {
            self.windows(r);
        }
        let master = (0..n)
            .filter(|&r| self.rooms[r].kind == RoomKind::Bedroom)
            .max_by(|&a, &b| self.rooms[a].rect.area().total_cmp(&self.rooms[b].rect.area()));
        // The rooms that hold mandatory classes first, so that extras never crowd them out.
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&r| match self.rooms[r].kind {
            RoomKind::Kitchen => 0,
            RoomKind::Bathroom => 1,
            RoomKind::Living => 2,
            RoomKind::Bedroom => 3,
            RoomKind::Dining => 4,
            RoomKind::Hall => 5,
        });
        for r in order {
            match self.rooms[r].kind {
                RoomKind::Kitchen => self.kitchen(r),
                RoomKind::Bathroom => self.bathroom(r),
                RoomKind::Living => self.living(r),
                RoomKind::Bedroom => self.bedroom(r, Some(r) == master),
                RoomKind::Dining => self.dining(r),
                RoomKind::Hall => self.hall(r),
            }
        }
        self.fill_missing();
    }

    fn rooms_of(&self, kinds: &[RoomKind]) -> Vec<usize> {
        let mut out = Vec::new();
        for k in kinds {
            out.extend((0..self.rooms.len()).filter(|&r| self.rooms[r].kind == *k));
        }
        out
    }

    fn chance(&mut self, p: f64) -> bool {
        self.rng.chance(p)
    }

    fn windows(&mut self, r: usize) {
        let kind = self.rooms[r].kind;
        for side in 0..4 {
            if !self.rooms[r].exterior[side] {
                continue;
            }
            let (a0, a1) = side_range(&self.rooms[r].rect, side);
            let len = a1 - a0;
            let n = match kind {
                RoomKind::Hall => usize::from(self.chance(0.3)),
                _ => 1 + usize::from(len > 3.5 && self.chance(0.5)),
            };
            for _ in 0..n {
                let (w, sill, h) = if kind == RoomKind::Bathroom {
                    (u(&mut self.rng, 0.5, 0.8), 1.35, 0.6)
                } else {
                    let top = (self.plan.ceiling_m - 0.3).min(2.15);
                    (u(&mut self.rng, 0.8, 1.5), 0.95, top - 0.95)
                };
                if w > len - 0.6 {
                    continue;
                }
                let o = m::window(&mut self.rng, w, h);
                self.try_wall(r, &Self::one(o, Label::Structure("window")), &[side], 8, sill, 0.0, 0.0);
            }
        }
    }

    fn pictures(&mut self, r: usize, n: usize) {
        for _ in 0..n {
            let (w, h) = (u(&mut self.rng, 0.3, 0.9), u(&mut self.rng, 0.3, 0.7));
            let y = u(&mut self.rng, 1.35, 1.65);
            if y + h / 2.0 > self.plan.ceiling_m - 0.2 {
                continue;
            }
            let o = m::panel(&mut self.rng, w, h, PanelKind::Picture);
            let sides = self.shuffled_sides();
            self.try_wall(r, &Self::one(o, Label::Clutter("picture")), &sides, 10, y, 0.0, 0.0);
        }
    }

    fn clock(&mut self, r: usize, tries: usize) -> bool {
        let o = m::clock(&mut self.rng);
        let y = u(&mut self.rng, 1.75, 2.0).min(self.plan.ceiling_m - 0.4);
        let sides = self.shuffled_sides();
        self.try_wall(r, &Self::one(o, Label::Class(ObjectClass::Clock)), &sides, tries, y, 0.0, 0.0)
            .is_some()
    }

    fn plant(&mut self, r: usize, tall: bool, tries: usize) -> bool {
        let o = m::potted_plant(&mut self.rng, tall);
        // Local frame of the pot is centred; stand it off the wall by its radius.
        let (lo, _) = o.bounds();
        let o = o.transformed(&at(0.0, 0.0, -lo.z));
        let sides = self.shuffled_sides();
        self.try_wall(
            r,
            &Self::one(o, Label::Class(ObjectClass::PottedPlant)),
            &sides,
            tries,
            0.0,
            WALL_GAP_M,
            0.7,
        )
        .is_some()
    }

    fn simple_wall(&mut self, r: usize, o: Obj, label: Label, tries: usize, corner: f64) -> Option<Placed> {
        let sides = self.shuffled_sides();
        self.try_wall(r, &Self::one(o, label), &sides, tries, 0.0, WALL_GAP_M, corner)
    }

    /// A cabinet of the given size against a wall; its top becomes a surface.
    #[allow(clippy::too_many_arguments)]
    fn cabinet_surface(
        &mut self,
        r: usize,
        w: f32,
        h: f32,
        d: f32,
        name: &'static str,
        kind: SurfaceKind,
        tries: usize,
    ) -> bool {
        let body = m::furniture_body(&mut self.rng);
        let o = m::cabinet(&mut self.rng, w, h, d, body);
        match self.simple_wall(r, o.clone(), Label::Clutter(name), tries, 0.3) {
            Some(p) => {
                self.add_surface(r, &o.transformed(&p.xf), side_theta(p.side), kind, 0.03);
                true
            }
            None => false,
        }
    }

    /// A vase on a surface of room `r` (any room when `r` is `None`), preferring `kinds` in order.
    fn vase_on(&mut self, r: Option<usize>, kinds: &[SurfaceKind]) -> bool {
        self.small_object_on(r, kinds, ObjectClass::Vase, 8, false, |rng| m::vase(rng, false))
    }

    /// Places an object of `class` made by `make` (a fresh one per surface tried) on a surface of
    /// room `r` (any room for `None`), trying the surface kinds in order, `tries` placements per
    /// surface; `back_to_wall` centres the object's depth on the surface's back edge (local z = 0).
    fn small_object_on(
        &mut self,
        r: Option<usize>,
        kinds: &[SurfaceKind],
        class: ObjectClass,
        tries: usize,
        back_to_wall: bool,
        make: impl Fn(&mut Rng) -> Obj,
    ) -> bool {
        for &k in kinds {
            let cands: Vec<Surface> = self
                .surfaces
                .iter()
                .filter(|s| s.kind == k && r.is_none_or(|r| s.room == r))
                .copied()
                .collect();
            for s in cands {
                let mut o = make(&mut self.rng);
                if back_to_wall {
                    let (lo, hi) = o.bounds();
                    o = o.transformed(&at(0.0, 0.0, -(lo.z + hi.z) / 2.0));
                }
                if self.try_on(&Self::one(o, Label::Class(class)), &s, tries).is_some() {
                    return true;
                }
            }
        }
        false
    }

    fn kitchen(&mut self, r: usize) {
        self.kitchen_run(r);
        if self.plan.dining_in == RoomKind::Kitchen {
            self.dining_set(r, 0);
        }
        if self.chance(0.4) {
            self.clock(r, 20);
        }
        if self.chance(0.35) {
            let o = m::washing_machine(&mut self.rng);
            self.simple_wall(r, o, Label::Clutter("washer"), 15, 0.3);
        }
        if self.chance(0.5) {
            let o = m::bin(&mut self.rng);
            self.simple_wall(r, o, Label::Clutter("bin"), 10, 0.5);
        }
        if self.chance(0.3) {
            self.plant(r, false, 10);
        }
    }

    /// The counter run: fridge, counters, sink and oven side by side against one wall, with the
    /// microwave on a counter and wall cabinets above.
    fn kitchen_run(&mut self, r: usize) {
        #[derive(Clone, Copy)]
        enum Module {
            Counter(f32),
            Sink,
            Oven,
            Fridge,
        }
        let body = m::furniture_body(&mut self.rng);
        let top_mat = m::tone(
            &mut self.rng,
            &[[60, 60, 62], [230, 225, 215], [150, 120, 90], [200, 200, 200], [30, 30, 35]],
            6,
        );
        let fridge_in = self.chance(0.8);
        let fridge_first = self.chance(0.5);
        let reverse = self.chance(0.5);
        let uppers = self.chance(0.75);
        let mut placed_run = None;
        for shrink in 0..4 {
            let a = if shrink == 0 { u(&mut self.rng, 0.6, 1.0) } else { 0.6 };
            let bw = if shrink == 0 { u(&mut self.rng, 0.3, 0.6) } else { 0.3 };
            let c = if shrink == 0 { u(&mut self.rng, 0.3, 0.8) } else { 0.3 };
            let mut mods = if shrink < 3 {
                vec![Module::Counter(a), Module::Sink, Module::Counter(bw), Module::Oven, Module::Counter(c)]
            } else {
                vec![Module::Counter(a), Module::Sink, Module::Oven]
            };
            if reverse {
                mods.reverse();
            }
            if fridge_in && shrink < 2 {
                if fridge_first { mods.insert(0, Module::Fridge) } else { mods.push(Module::Fridge) }
            }
            let widths: Vec<f32> = mods
                .iter()
                .map(|md| match md {
                    Module::Counter(w) => *w,
                    Module::Sink => 0.8,
                    Module::Oven => 0.6,
                    Module::Fridge => 0.74,
                })
                .collect();
            let total: f32 = widths.iter().sum();
            let mut group: Group = Vec::new();
            let mut centres = Vec::new();
            let mut x = -total / 2.0;
            for (md, w) in mods.iter().zip(&widths) {
                let xc = x + w / 2.0;
                centres.push((xc, *w, *md));
                let xf = at(xc, 0.0, 0.0);
                match md {
                    Module::Counter(w) => {
                        let mut o = m::cabinet(&mut self.rng, *w, m::COUNTER_H - 0.04, m::COUNTER_D, body);
                        o.cuboid(
                            top_mat,
                            [-w / 2.0, m::COUNTER_H - 0.04, 0.0],
                            [w / 2.0, m::COUNTER_H, m::COUNTER_D + 0.02],
                        );
                        group.push((o.transformed(&xf), Label::Clutter("counter")));
                    }
                    Module::Sink => {
                        let cab = m::cabinet(&mut self.rng, 0.8, m::COUNTER_H - 0.07, m::COUNTER_D, body);
                        group.push((cab.transformed(&xf), Label::Clutter("base_cabinet")));
                        let s = m::sink_top(&mut self.rng, 0.8, m::COUNTER_D + 0.02, true);
                        group.push((
                            s.transformed(&(xf * at(0.0, m::COUNTER_H - 0.07, 0.0))),
                            Label::Class(ObjectClass::Sink),
                        ));
                    }
                    Module::Oven => {
                        group.push((m::oven(&mut self.rng).transformed(&xf), Label::Class(ObjectClass::Oven)))
                    }
                    Module::Fridge => group.push((
                        m::refrigerator(&mut self.rng).transformed(&xf),
                        Label::Class(ObjectClass::Refrigerator),
                    )),
                }
                x += w;
            }
            let sides = self.shuffled_sides();
            if let Some(p) = self.try_wall(r, &group, &sides, 30, 0.0, WALL_GAP_M, 0.6) {
                placed_run = Some((p, centres));
                break;
            }
        }
        let theta_of = |p: &Placed| side_theta(p.side);
        match placed_run {
            Some((p, centres)) => {
                let theta = theta_of(&p);
                for &(xc, w, md) in &centres {
                    if let Module::Counter(_) = md {
                        let mut top = Obj::new();
                        top.cuboid(
                            m::solid([0, 0, 0]),
                            [-w / 2.0, m::COUNTER_H - 0.04, 0.0],
                            [w / 2.0, m::COUNTER_H, m::COUNTER_D],
                        );
                        let world = top.transformed(&(p.xf * at(xc, 0.0, 0.0)));
                        self.add_surface(r, &world, theta, SurfaceKind::Counter, 0.03);
                    }
                }
                if uppers {
                    let (h, y) = (0.7, 1.5 + 0.35);
                    for &(xc, w, md) in &centres {
                        let (kind, name) = match md {
                            Module::Counter(_) | Module::Sink => (PanelKind::UpperCabinet, "wall_cabinet"),
                            Module::Oven => (PanelKind::Hood, "cooker_hood"),
                            Module::Fridge => continue,
                        };
                        if y + h / 2.0 > self.plan.ceiling_m - 0.05 {
                            continue;
                        }
                        let o = m::panel(&mut self.rng, w, h, kind);
                        let xf = p.xf * at(xc, y, 0.0);
                        self.try_group(r, &Self::one(o.transformed(&xf), Label::Clutter(name)));
                    }
                }
            }
            None => {
                // No wall takes the whole run: the modules one by one.
                let mut cab = m::cabinet(&mut self.rng, 0.8, m::COUNTER_H - 0.07, m::COUNTER_D, body);
                let s = m::sink_top(&mut self.rng, 0.8, m::COUNTER_D + 0.02, true).transformed(&at(
                    0.0,
                    m::COUNTER_H - 0.07,
                    0.0,
                ));
                let sides = self.shuffled_sides();
                let g = vec![
                    (std::mem::take(&mut cab), Label::Clutter("base_cabinet")),
                    (s, Label::Class(ObjectClass::Sink)),
                ];
                self.try_wall(r, &g, &sides, 30, 0.0, WALL_GAP_M, 0.5);
                let o = m::oven(&mut self.rng);
                self.simple_wall(r, o, Label::Class(ObjectClass::Oven), 30, 0.5);
                self.cabinet_surface(r, 0.6, m::COUNTER_H, m::COUNTER_D, "counter", SurfaceKind::Counter, 20);
            }
        }
        if !fridge_in || self.counts[ObjectClass::Refrigerator.index()] == 0 {
            let o = m::refrigerator(&mut self.rng);
            self.simple_wall(r, o, Label::Class(ObjectClass::Refrigerator), 30, 0.6);
        }
        self.microwave(Some(r));
    }

    fn microwave(&mut self, r: Option<usize>) -> bool {
        // Back to the wall: the surface's frame has its back at local z = 0.
        let kinds = [SurfaceKind::Counter, SurfaceKind::Cabinet, SurfaceKind::Table];
        self.small_object_on(r, &kinds, ObjectClass::Microwave, 10, true, m::microwave)
    }

    /// A dining table with chairs around it; `attempt_from` skips the larger sizes.
    fn dining_set(&mut self, r: usize, attempt_from: usize) -> bool {
        for attempt in attempt_from..3 {
            let (w, d) = match attempt {
                0 => (u(&mut self.rng, 1.4, 1.9), u(&mut self.rng, 0.85, 1.0)),
                1 => (u(&mut self.rng, 1.1, 1.3), 0.8),
                _ => (0.8, 0.8),
            };
            let table = m::dining_table(&mut self.rng, w, d);
            let per_side = (((w - 0.1) / 0.62).floor() as usize).clamp(1, 3);
            let ends = attempt == 0 && self.chance(0.4);
            let chair = m::chair(&mut self.rng);
            let mut group: Group = vec![(table.clone(), Label::Class(ObjectClass::DiningTable))];
            let off = 0.33;
            for k in 0..per_side {
                let x = -w / 2.0 + w * (k as f32 + 0.5) / per_side as f32;
                group.push((
                    chair.transformed(&frame(x, 0.0, -d / 2.0 - off, 0.0)),
                    Label::Class(ObjectClass::Chair),
                ));
                group.push((
                    chair.transformed(&frame(x, 0.0, d / 2.0 + off, PI)),
                    Label::Class(ObjectClass::Chair),
                ));
            }
            if ends {
                group.push((
                    chair.transformed(&frame(-w / 2.0 - off, 0.0, 0.0, FRAC_PI_2)),
                    Label::Class(ObjectClass::Chair),
                ));
                group.push((
                    chair.transformed(&frame(w / 2.0 + off, 0.0, 0.0, -FRAC_PI_2)),
                    Label::Class(ObjectClass::Chair),
                ));
            }
            if let Some(xf) = self.try_free(r, &group, 40, &[0.0, FRAC_PI_2]) {
                self.add_surface(r, &table.transformed(&xf), 0.0, SurfaceKind::Table, 0.08);
                if self.chance(0.4) {
                    self.vase_on(Some(r), &[SurfaceKind::Table]);
                }
                return true;
            }
        }
        false
    }

    fn bathroom(&mut self, r: usize) {
        let o = m::toilet(&mut self.rng);
        self.simple_wall(r, o, Label::Class(ObjectClass::Toilet), 40, 0.3);
        self.bath_sink(r);
        let long = self.rooms[r].rect.size().max_element();
        let l = (long - 0.05).min(u(&mut self.rng, 1.5, 1.75));
        if l >= 1.4 && self.chance(0.8) {
            let bw = u(&mut self.rng, 0.68, 0.76);
            let o = m::bathtub(&mut self.rng, l, bw);
            self.simple_wall(r, o, Label::Clutter("bathtub"), 30, 1.0);
        }
        if self.chance(0.3) {
            let o = m::washing_machine(&mut self.rng);
            self.simple_wall(r, o, Label::Clutter("washer"), 15, 0.5);
        }
        if self.chance(0.6) {
            let o = m::panel(&mut self.rng, 0.5, 0.5, PanelKind::Towel);
            let sides = self.shuffled_sides();
            self.try_wall(r, &Self::one(o, Label::Clutter("towel")), &sides, 10, 1.2, 0.0, 0.0);
        }
        if self.chance(0.4) {
            let o = m::bin(&mut self.rng);
            self.simple_wall(r, o, Label::Clutter("bin"), 10, 0.8);
        }
        if self.chance(0.15) {
            self.plant(r, false, 8);
        }
    }

    fn bath_sink(&mut self, r: usize) -> bool {
        let group = if self.chance(0.5) {
            Self::one(m::sink_pedestal(&mut self.rng), Label::Class(ObjectClass::Sink))
        } else {
            let w = u(&mut self.rng, 0.6, 0.9);
            let body = m::furniture_body(&mut self.rng);
            let cab = m::cabinet(&mut self.rng, w, 0.8, 0.46, body);
            let s = m::sink_top(&mut self.rng, w, 0.48, false).transformed(&at(0.0, 0.8, 0.0));
            vec![(cab, Label::Clutter("vanity")), (s, Label::Class(ObjectClass::Sink))]
        };
        let sides = self.shuffled_sides();
        let Some(p) = self.try_wall(r, &group, &sides, 40, 0.0, WALL_GAP_M, 0.3) else {
            return false;
        };
        let mirror = m::panel(&mut self.rng, 0.55, 0.7, PanelKind::Mirror);
        let y = 1.6_f32.min(self.plan.ceiling_m - 0.45);
        self.try_wall_at(r, &Self::one(mirror, Label::Clutter("mirror")), p.side, p.along, y, 0.0);
        true
    }

    fn bed(&mut self, r: usize, widths: &[f32]) -> bool {
        for &w in widths {
            let l = if w < 1.2 { 1.95 } else { u(&mut self.rng, 2.0, 2.1) };
            let o = m::bed(&mut self.rng, w, l);
            let Some(p) = self.simple_wall(r, o, Label::Class(ObjectClass::Bed), 40, 0.3) else {
                continue;
            };
            for sgn in [-1.0f32, 1.0] {
                if self.chance(0.8) {
                    let (nw, nd, nh) = (
                        u(&mut self.rng, 0.4, 0.5),
                        u(&mut self.rng, 0.35, 0.42),
                        u(&mut self.rng, 0.5, 0.6),
                    );
                    let body = m::furniture_body(&mut self.rng);
                    let o = m::cabinet(&mut self.rng, nw, nh, nd, body);
                    let along = p.along + sgn * (w / 2.0 + 0.1 + nw / 2.0);
                    if let Some(q) = self.try_wall_at(
                        r,
                        &Self::one(o.clone(), Label::Clutter("nightstand")),
                        p.side,
                        along,
                        0.0,
                        WALL_GAP_M,
                    ) {
                        self.add_surface(
                            r,
                            &o.transformed(&q.xf),
                            side_theta(q.side),
                            SurfaceKind::Nightstand,
                            0.03,
                        );
                    }
                }
            }
            return true;
        }
        false
    }

    fn desk_set(&mut self, r: usize, tries: usize) -> Option<Surface> {
        let (w, d) = (u(&mut self.rng, 1.0, 1.3), u(&mut self.rng, 0.55, 0.65));
        let (desk, _) = m::desk(&mut self.rng, w, d);
        let chair =
            m::chair(&mut self.rng).transformed(&frame(u(&mut self.rng, -0.2, 0.2), 0.0, d + 0.28, PI));
        let group = vec![(desk.clone(), Label::Clutter("desk")), (chair, Label::Class(ObjectClass::Chair))];
        let sides = self.shuffled_sides();
        let p = self.try_wall(r, &group, &sides, tries, 0.0, WALL_GAP_M, 0.4)?;
        let before = self.surfaces.len();
        self.add_surface(r, &desk.transformed(&p.xf), side_theta(p.side), SurfaceKind::Desk, 0.03);
        self.surfaces.get(before).copied()
    }

    fn laptop_on(&mut self, r: Option<usize>, kinds: &[SurfaceKind]) -> bool {
        self.small_object_on(r, kinds, ObjectClass::Laptop, 10, true, m::laptop)
    }

    fn bedroom(&mut self, r: usize, master: bool) {
        let widths: Vec<f32> = if master {
            vec![u(&mut self.rng, 1.4, 1.8), 1.4, 1.2, 0.9]
        } else {
            vec![u(&mut self.rng, 1.2, 1.6), 0.9]
        };
        self.bed(r, &widths);
        if master || self.chance(0.85) {
            let w = u(&mut self.rng, 1.0, 1.8);
            let o = m::wardrobe(&mut self.rng, w);
            if self.simple_wall(r, o, Label::Clutter("wardrobe"), 30, 0.5).is_none() {
                let o = m::wardrobe(&mut self.rng, 0.9);
                self.simple_wall(r, o, Label::Clutter("wardrobe"), 15, 0.5);
            }
        }
        if (master || self.chance(0.5)) && self.desk_set(r, 30).is_some() && (master || self.chance(0.5)) {
            self.laptop_on(Some(r), &[SurfaceKind::Desk]);
        }
        if master || self.chance(0.3) {
            self.clock(r, 40);
        }
        if self.chance(0.4) {
            let tall = self.rng.chance(0.5);
            self.plant(r, tall, 10);
        }
        if self.chance(0.3) {
            let (w, h) = (u(&mut self.rng, 0.6, 1.0), u(&mut self.rng, 1.2, 2.0));
            let o = m::bookcase(&mut self.rng, w, h);
            self.simple_wall(r, o, Label::Clutter("bookcase"), 15, 0.4);
        }
        if self.chance(0.3) {
            let o = m::boxes(&mut self.rng);
            self.simple_wall(r, o, Label::Clutter("boxes"), 10, 0.7);
        }
        if self.chance(0.15) {
            let w = u(&mut self.rng, 0.9, 1.3);
            if self.cabinet_surface(r, w, 0.8, 0.45, "dresser", SurfaceKind::Cabinet, 15) {
                self.tv_on_last_surface();
            }
        }
        if self.chance(0.4) {
            let (w, d) = (u(&mut self.rng, 1.2, 2.0), u(&mut self.rng, 0.8, 1.4));
            let o = m::rug(&mut self.rng, w, d);
            self.try_free(r, &Self::one(o, Label::Clutter("rug")), 6, &[0.0, FRAC_PI_2]);
        }
        if self.chance(0.2) {
            let o = m::floor_lamp(&mut self.rng);
            self.simple_wall(r, o, Label::Clutter("floor_lamp"), 10, 0.8);
        }
        let n = self.rng.below(3);
        self.pictures(r, n);
    }

    fn tv_on_last_surface(&mut self) -> bool {
        let Some(s) = self.surfaces.last().copied() else {
            return false;
        };
        let w = u(&mut self.rng, 0.6, 0.9).min(s.top.size().max_element());
        let o = m::tv(&mut self.rng, w, true);
        let (lo, hi) = o.bounds();
        let o = o.transformed(&at(0.0, 0.0, -(lo.z + hi.z) / 2.0));
        self.try_on(&Self::one(o, Label::Class(ObjectClass::Tv)), &s, 6).is_some()
    }

    /// A TV on a low cabinet, against side `side` near `along` when given.
    fn tv_set(&mut self, r: usize, hint: Option<(usize, f32)>) -> bool {
        for attempt in 0..2 {
            let sw = if attempt == 0 { u(&mut self.rng, 1.2, 1.8) } else { 1.0 };
            let sh = u(&mut self.rng, 0.42, 0.55);
            let body = m::furniture_body(&mut self.rng);
            let stand = m::cabinet(&mut self.rng, sw, sh, 0.42, body);
            let tw = u(&mut self.rng, 0.9, 1.4).min(sw);
            let tv = m::tv(&mut self.rng, tw, true).transformed(&at(0.0, sh, 0.0));
            let group = vec![(stand, Label::Clutter("tvstand")), (tv, Label::Class(ObjectClass::Tv))];
            if let Some((side, along)) = hint {
                for _ in 0..10 {
                    let a = along + self.rng.normal(0.0, 0.4) as f32;
                    if self.try_wall_at(r, &group, side, a, 0.0, WALL_GAP_M).is_some() {
                        return true;
                    }
                }
            }
            let sides = self.shuffled_sides();
            if self.try_wall(r, &group, &sides, 30, 0.0, WALL_GAP_M, 0.2).is_some() {
                return true;
            }
        }
        false
    }

    fn wall_tv(&mut self, r: usize) -> bool {
        let w = u(&mut self.rng, 0.8, 1.3);
        let o = m::tv(&mut self.rng, w, false);
        let y = 1.05;
        let sides = self.shuffled_sides();
        self.try_wall(r, &Self::one(o, Label::Class(ObjectClass::Tv)), &sides, 30, y, 0.0, 0.0).is_some()
    }

    fn couch_set(&mut self, r: usize, widths: &[f32]) -> Option<Placed> {
        for &w in widths {
            let o = m::couch(&mut self.rng, w);
            let (_, hi) = o.bounds();
            let d = hi.z;
            let Some(p) = self.simple_wall(r, o, Label::Class(ObjectClass::Couch), 40, 0.2) else {
                continue;
            };
            let (ct_w, ct_d) = (u(&mut self.rng, 0.8, 1.2).min(w - 0.3), u(&mut self.rng, 0.45, 0.6));
            let xf = p.xf * at(0.0, 0.0, d + 0.42 + ct_d / 2.0);
            if self.chance(0.6) {
                let (rw, rd) = (ct_w + u(&mut self.rng, 0.6, 1.0), ct_d + u(&mut self.rng, 0.6, 1.0));
                let rug = m::rug(&mut self.rng, rw, rd);
                self.try_group(r, &Self::one(rug.transformed(&xf), Label::Clutter("rug")));
            }
            if self.chance(0.8) {
                let h = u(&mut self.rng, 0.38, 0.45);
                let ct = m::low_table(&mut self.rng, ct_w, ct_d, h).transformed(&xf);
                if self.try_group(r, &Self::one(ct.clone(), Label::Clutter("coffee_table"))) {
                    self.add_surface(r, &ct, side_theta(p.side), SurfaceKind::Coffee, 0.05);
                }
            }
            return Some(p);
        }
        None
    }

    fn living(&mut self, r: usize) {
        let w0 = u(&mut self.rng, 1.9, 2.4);
        let couch = self.couch_set(r, &[w0, 1.7, 1.4]);
        let hint = couch.map(|p| (p.side ^ 1, p.along));
        if !self.tv_set(r, hint) {
            self.wall_tv(r);
        }
        if self.plan.dining_in == RoomKind::Living {
            self.dining_set(r, 0);
        }
        self.plant(r, true, 30);
        let w = u(&mut self.rng, 1.0, 1.6);
        let h = u(&mut self.rng, 0.75, 0.9);
        if self.cabinet_surface(r, w, h, 0.45, "sideboard", SurfaceKind::Cabinet, 30) {
            self.vase_on(Some(r), &[SurfaceKind::Cabinet]);
        }
        if self.counts[ObjectClass::Vase.index()] == 0 {
            self.vase_on(Some(r), &[SurfaceKind::Coffee]);
        }
        if self.chance(0.35) {
            let o = m::armchair(&mut self.rng);
            self.simple_wall(r, o, Label::Class(ObjectClass::Chair), 20, 0.3);
        }
        if self.chance(0.6) {
            let (w, h) = (u(&mut self.rng, 0.7, 1.2), u(&mut self.rng, 1.6, 2.0));
            let o = m::bookcase(&mut self.rng, w, h);
            self.simple_wall(r, o, Label::Clutter("bookcase"), 20, 0.4);
        }
        if self.chance(0.4) {
            let o = m::floor_lamp(&mut self.rng);
            self.simple_wall(r, o, Label::Clutter("floor_lamp"), 10, 0.8);
        }
        if self.chance(0.4) {
            self.clock(r, 20);
        }
        if self.chance(0.3) {
            self.plant(r, false, 10);
        }
        let n = 1 + self.rng.below(3);
        self.pictures(r, n);
    }

    fn dining(&mut self, r: usize) {
        self.dining_set(r, 0);
        if self.chance(0.7) {
            let w = u(&mut self.rng, 1.0, 1.6);
            let h = u(&mut self.rng, 0.75, 0.9);
            if self.cabinet_surface(r, w, h, 0.45, "sideboard", SurfaceKind::Cabinet, 20) {
                self.vase_on(Some(r), &[SurfaceKind::Cabinet]);
            }
        }
        if self.chance(0.5) {
            let tall = self.rng.chance(0.5);
            self.plant(r, tall, 15);
        }
        if self.chance(0.5) {
            self.clock(r, 20);
        }
        if self.chance(0.3) {
            let (w, h) = (u(&mut self.rng, 0.7, 1.0), u(&mut self.rng, 1.6, 2.0));
            let o = m::bookcase(&mut self.rng, w, h);
            self.simple_wall(r, o, Label::Clutter("bookcase"), 15, 0.4);
        }
        let n = 1 + self.rng.below(2);
        self.pictures(r, n);
    }

    fn hall(&mut self, r: usize) {
        if self.chance(0.6) {
            let w = u(&mut self.rng, 0.8, 1.2);
            let h = u(&mut self.rng, 0.8, 0.95);
            if self.cabinet_surface(r, w, h, 0.32, "console", SurfaceKind::Cabinet, 20) && self.chance(0.5) {
                self.vase_on(Some(r), &[SurfaceKind::Cabinet]);
            }
        }
        if self.chance(0.3) {
            let o = m::coat_stand(&mut self.rng);
            self.simple_wall(r, o, Label::Clutter("coat_stand"), 10, 0.8);
        }
        if self.chance(0.3) {
            self.plant(r, false, 10);
        }
        let n = 1 + self.rng.below(3);
        self.pictures(r, n);
    }

    /// Places every class still missing wherever it fits, widening the search room by room.
    fn fill_missing(&mut self) {
        use RoomKind::*;
        use SurfaceKind as S;
        let all = [Living, Dining, Kitchen, Bedroom, Hall, Bathroom];
        for class in ObjectClass::ALL {
            if self.counts[class.index()] > 0 {
                continue;
            }
            match class {
                ObjectClass::Chair => {
                    for r in self.rooms_of(&[Dining, Living, Bedroom, Kitchen, Hall]) {
                        let o = m::chair(&mut self.rng);
                        if self.simple_wall(r, o, Label::Class(class), 20, 0.3).is_some() {
                            break;
                        }
                    }
                }
                ObjectClass::Couch => {
                    for r in self.rooms_of(&[Living, Bedroom, Dining]) {
                        if self.couch_set(r, &[1.6, 1.3]).is_some() {
                            break;
                        }
                    }
                }
                ObjectClass::PottedPlant => {
                    for r in self.rooms_of(&all) {
                        if self.plant(r, false, 20) {
                            break;
                        }
                    }
                }
                ObjectClass::Bed => {
                    for r in self.rooms_of(&[Bedroom, Living]) {
                        if self.bed(r, &[0.9]) {
                            break;
                        }
                    }
                }
                ObjectClass::DiningTable => {
                    let first = self.plan.dining_in;
                    for r in self.rooms_of(&[first, Dining, Living, Kitchen, Bedroom, Hall]) {
                        if self.dining_set(r, 1) {
                            break;
                        }
                    }
                }
                ObjectClass::Toilet => {
                    for r in self.rooms_of(&[Bathroom]) {
                        let o = m::toilet(&mut self.rng);
                        if self.simple_wall(r, o, Label::Class(class), 40, 0.5).is_some() {
                            break;
                        }
                    }
                }
                ObjectClass::Tv => {
                    for r in self.rooms_of(&[Living, Bedroom, Dining, Kitchen]) {
                        if self.wall_tv(r) {
                            break;
                        }
                    }
                }
                ObjectClass::Laptop => {
                    if !self.laptop_on(
                        None,
                        &[S::Desk, S::Table, S::Coffee, S::Cabinet, S::Nightstand, S::Counter],
                    ) {
                        for r in self.rooms_of(&[Bedroom, Living, Dining]) {
                            if self.desk_set(r, 20).is_some() && self.laptop_on(Some(r), &[S::Desk]) {
                                break;
                            }
                        }
                    }
                }
                ObjectClass::Microwave => {
                    if !self.microwave(None) {
                        for r in self.rooms_of(&[Kitchen, Dining, Living]) {
                            if self.cabinet_surface(r, 0.6, 0.9, 0.45, "cabinet", S::Cabinet, 20)
                                && self.microwave(Some(r))
                            {
                                break;
                            }
                        }
                    }
                }
                ObjectClass::Oven => {
                    for r in self.rooms_of(&[Kitchen, Dining, Living]) {
                        let o = m::oven(&mut self.rng);
                        if self.simple_wall(r, o, Label::Class(class), 30, 0.5).is_some() {
                            break;
                        }
                    }
                }
                ObjectClass::Sink => {
                    for r in self.rooms_of(&[Bathroom, Kitchen]) {
                        if self.bath_sink(r) {
                            break;
                        }
                    }
                }
                ObjectClass::Refrigerator => {
                    for r in self.rooms_of(&[Kitchen, Dining, Hall, Living]) {
                        let o = m::refrigerator(&mut self.rng);
                        if self.simple_wall(r, o, Label::Class(class), 30, 0.5).is_some() {
                            break;
                        }
                    }
                }
                ObjectClass::Clock => {
                    for r in self.rooms_of(&all) {
                        if self.clock(r, 30) {
                            break;
                        }
                    }
                }
                ObjectClass::Vase => {
                    if !self
                        .vase_on(None, &[S::Cabinet, S::Table, S::Coffee, S::Nightstand, S::Desk, S::Counter])
                    {
                        for r in self.rooms_of(&all) {
                            let o = m::vase(&mut self.rng, true);
                            let (lo, _) = o.bounds();
                            let o = o.transformed(&at(0.0, 0.0, -lo.z));
                            if self.simple_wall(r, o, Label::Class(class), 20, 0.7).is_some() {
                                break;
                            }
                        }
                    }
                }
            }
        }
    }
}
