//! The floor plan: rooms as axis-aligned rectangles, the walls they share and the openings in
//! those walls. Nothing here knows about triangles, so the layout can be checked on its own.
//!
//! Layout: a living room spans the whole depth of one end of the footprint; a hall runs from it
//! along the long axis between two bands of rooms (kitchen first in one band, next to the living
//! room so that it can open onto it; an own dining room, when there is one, first in the other);
//! an optional master bedroom closes the far end across the full depth. Every band room opens
//! onto the hall, which guarantees connectivity; mirroring and transposing the plan give variety.

use super::HouseConfig;
use crate::RoomKind;
use glam::Vec2;
use tlo2m_core::Rng;

/// Coordinates closer than this are the same wall line.
const EPS: f32 = 1e-4;
/// Width of a door casing (trim) on each side of a door opening, metres.
pub(super) const CASING_M: f32 = 0.06;
/// Door leaf thickness, metres.
pub(super) const LEAF_M: f32 = 0.04;
/// Clear wall kept between a door casing and the nearest corner, metres.
const DOOR_CORNER_M: f32 = 0.1;
/// Clear wall kept at each end of an open-plan opening, metres.
const OPEN_CORNER_M: f32 = 0.1;
/// A door this close to a corner of the room its leaf opens into is hinged on that side, metres.
const LEAF_CORNER_M: f32 = 0.6;
/// A leaf is left off a door whose centre is this close to another opening of the same room, metres.
const LEAF_CLEAR_M: f32 = 1.8;
/// Narrowest open-plan opening, metres.
const OPEN_MIN_M: f32 = 1.0;

/// An axis-aligned rectangle of the floor plane: `x` is world X, `y` is world Z.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Rect {
    pub lo: Vec2,
    pub hi: Vec2,
}

impl Rect {
    pub fn new(a: Vec2, b: Vec2) -> Self {
        Self { lo: a.min(b), hi: a.max(b) }
    }

    pub fn size(&self) -> Vec2 {
        self.hi - self.lo
    }

    pub fn area(&self) -> f32 {
        let s = self.size();
        s.x * s.y
    }

    pub fn center(&self) -> Vec2 {
        (self.lo + self.hi) * 0.5
    }

    /// Interiors overlap by more than `eps` on both axes.
    pub fn overlaps(&self, o: &Rect, eps: f32) -> bool {
        self.lo.x < o.hi.x - eps
            && o.lo.x < self.hi.x - eps
            && self.lo.y < o.hi.y - eps
            && o.lo.y < self.hi.y - eps
    }

    /// `o` lies inside `self`, up to `eps`.
    pub fn contains(&self, o: &Rect, eps: f32) -> bool {
        o.lo.x >= self.lo.x - eps
            && o.lo.y >= self.lo.y - eps
            && o.hi.x <= self.hi.x + eps
            && o.hi.y <= self.hi.y + eps
    }

    pub fn intersect(&self, o: &Rect) -> Option<Rect> {
        let lo = self.lo.max(o.lo);
        let hi = self.hi.min(o.hi);
        (lo.x < hi.x && lo.y < hi.y).then_some(Rect { lo, hi })
    }

    /// Euclidean distance from `p` to the rectangle, 0 inside.
    pub fn distance(&self, p: Vec2) -> f32 {
        (self.lo - p).max(p - self.hi).max(Vec2::ZERO).length()
    }
}

/// The coordinate of `p` along a wall that runs along X (`along_x`) or along Z.
pub(super) fn along_of(p: Vec2, along_x: bool) -> f32 {
    if along_x { p.x } else { p.y }
}

/// The coordinate of `p` across such a wall.
pub(super) fn across_of(p: Vec2, along_x: bool) -> f32 {
    if along_x { p.y } else { p.x }
}

/// The plane point at `along` along and `across` across a wall.
pub(super) fn compose(along: f32, across: f32, along_x: bool) -> Vec2 {
    if along_x { Vec2::new(along, across) } else { Vec2::new(across, along) }
}

/// One room of the plan.
#[derive(Clone, Copy, Debug)]
pub(super) struct PlanRoom {
    pub kind: RoomKind,
    /// Between the centre lines of its walls (exterior walls lie outside the footprint).
    pub cell: Rect,
    /// Clear floor between the faces of its walls.
    pub clear: Rect,
}

/// A wall line shared by two rooms: room `a` on its low side, `b` on its high side.
#[derive(Clone, Copy, Debug)]
pub(super) struct Shared {
    pub a: usize,
    pub b: usize,
    /// The wall runs along X (it is the line z = `c`); otherwise along Z (x = `c`).
    pub along_x: bool,
    pub c: f32,
    /// Extent along the wall, between the centre lines of the walls at its ends.
    pub s0: f32,
    pub s1: f32,
}

/// A framed doorway or a wide open-plan opening.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum OpeningKind {
    Door,
    Open,
}

/// An open door leaf, standing at right angles to its wall at one jamb.
#[derive(Clone, Copy, Debug)]
pub(super) struct Leaf {
    /// 0: it swings into `rooms[0]` (the low side); 1: into `rooms[1]`.
    pub into: usize,
    /// Hinged at the `s0` jamb (else at `s1`).
    pub at_s0: bool,
}

/// An opening in a shared wall.
#[derive(Clone, Copy, Debug)]
pub(super) struct Opening {
    pub rooms: [usize; 2],
    pub along_x: bool,
    pub c: f32,
    /// Extent of the opening along the wall.
    pub s0: f32,
    pub s1: f32,
    pub kind: OpeningKind,
    /// Height of the top of the opening (the lintel's underside), metres.
    pub top_m: f32,
    pub leaf: Option<Leaf>,
}

impl Opening {
    /// Clear width: the opening less the leaf standing in it.
    pub fn clear_width(&self) -> f32 {
        let w = self.s1 - self.s0;
        if self.leaf.is_some() { w - LEAF_M - 0.005 } else { w }
    }

    /// The wall face of room `rooms[k]` at this opening (its across coordinate).
    pub fn face(&self, rooms: &[PlanRoom], k: usize) -> f32 {
        let clear = &rooms[self.rooms[k]].clear;
        if k == 0 { across_of(clear.hi, self.along_x) } else { across_of(clear.lo, self.along_x) }
    }

    /// Direction from the wall into room `rooms[k]` along the across axis.
    pub fn into_sign(k: usize) -> f32 {
        if k == 0 { -1.0 } else { 1.0 }
    }

    /// The floor footprint of the open leaf and the room it stands in.
    pub fn leaf_rect(&self, rooms: &[PlanRoom]) -> Option<(usize, Rect)> {
        let leaf = self.leaf?;
        let face = self.face(rooms, leaf.into);
        let sign = Self::into_sign(leaf.into);
        let width = self.s1 - self.s0 - LEAF_M - 0.005;
        let (a0, a1) = if leaf.at_s0 {
            (self.s0 + 0.002, self.s0 + 0.002 + LEAF_M)
        } else {
            (self.s1 - 0.002 - LEAF_M, self.s1 - 0.002)
        };
        let p = compose(a0, face, self.along_x);
        let q = compose(a1, face + sign * width, self.along_x);
        Some((self.rooms[leaf.into], Rect::new(p, q)))
    }
}

/// A floor plan.
#[derive(Clone, Debug)]
pub(super) struct Plan {
    pub rooms: Vec<PlanRoom>,
    pub walls: Vec<Shared>,
    pub openings: Vec<Opening>,
    /// Footprint (x, z): it spans [0, size] between the inner faces of the exterior walls.
    pub size: Vec2,
    pub ceiling_m: f32,
    /// Where the dining table goes: the dining room, or the kitchen or living room it is merged into.
    pub dining_in: RoomKind,
}

impl Plan {
    /// Whether side `side` (0: −Z, 1: +Z, 2: −X, 3: +X) of room `r` is an exterior wall.
    pub fn exterior(&self, r: usize, side: usize) -> bool {
        let c = &self.rooms[r].cell;
        match side {
            0 => c.lo.y.abs() < EPS,
            1 => (c.hi.y - self.size.y).abs() < EPS,
            2 => c.lo.x.abs() < EPS,
            _ => (c.hi.x - self.size.x).abs() < EPS,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Dining {
    Own,
    InLiving,
    InKitchen,
}

fn u(rng: &mut Rng, lo: f32, hi: f32) -> f32 {
    rng.uniform(lo as f64, hi as f64) as f32
}

/// Draws a floor plan, retrying until one meets the configured footprint; `None` if none does.
pub(super) fn make_plan(rng: &mut Rng, cfg: &HouseConfig) -> Option<Plan> {
    (0..200).find_map(|_| try_plan(rng, cfg))
}

fn try_plan(rng: &mut Rng, cfg: &HouseConfig) -> Option<Plan> {
    let hall_w = u(rng, 1.3, 1.65);
    let ds = u(rng, 3.0, 4.4);
    let dn = u(rng, 3.0, 4.4);
    let depth = ds + hall_w + dn;
    let dining = match rng.below(10) {
        0..=3 => Dining::Own,
        4..=6 => Dining::InLiving,
        _ => Dining::InKitchen,
    };
    let living_w = if dining == Dining::InLiving { u(rng, 4.6, 6.0) } else { u(rng, 3.8, 5.4) };
    let far = rng.chance(0.45);
    let far_w = u(rng, 3.2, 4.2);
    let n_bed = rng.range_inclusive(1, 3) as usize;
    let n_bath = if rng.chance(0.3) { 2 } else { 1 };

    let kitchen_w = if dining == Dining::InKitchen { u(rng, 3.4, 4.4) } else { u(rng, 2.6, 3.4) };
    let mut south = vec![(RoomKind::Kitchen, kitchen_w)];
    let mut north = Vec::new();
    if dining == Dining::Own {
        north.push((RoomKind::Dining, u(rng, 2.8, 3.6)));
    }
    let mut rest = Vec::new();
    for _ in 0..n_bath {
        rest.push((RoomKind::Bathroom, u(rng, 1.9, 2.5)));
    }
    for _ in 0..n_bed.saturating_sub(usize::from(far)) {
        rest.push((RoomKind::Bedroom, u(rng, 2.9, 3.8)));
    }
    if !far && !rest.iter().any(|r| r.0 == RoomKind::Bedroom) {
        rest.push((RoomKind::Bedroom, u(rng, 2.9, 3.8)));
    }
    rng.shuffle(&mut rest);
    for room in rest {
        let sum = |band: &Vec<(RoomKind, f32)>| band.iter().map(|r| r.1).sum::<f32>();
        let (s, n) = (sum(&south), sum(&north));
        if s < n || (s == n && rng.chance(0.5)) { south.push(room) } else { north.push(room) }
    }
    if north.is_empty() {
        north.push((RoomKind::Bedroom, u(rng, 2.9, 3.8)));
    }
    let fixed_s = 1;
    let fixed_n = usize::from(dining == Dining::Own);
    rng.shuffle(&mut south[fixed_s..]);
    if north.len() > fixed_n {
        rng.shuffle(&mut north[fixed_n..]);
    }
    // Both bands must end at the same x: widen the rooms of the shorter band (bathrooms only when
    // nothing else can take it) and reject plans that would need a huge room.
    let sum_s: f32 = south.iter().map(|r| r.1).sum();
    let sum_n: f32 = north.iter().map(|r| r.1).sum();
    let band_len = sum_s.max(sum_n);
    for band in [&mut south, &mut north] {
        let sum: f32 = band.iter().map(|r| r.1).sum();
        let diff = band_len - sum;
        if diff <= 0.0 {
            continue;
        }
        let stretchable: f32 = band.iter().filter(|r| r.0 != RoomKind::Bathroom).map(|r| r.1).sum();
        let all = stretchable <= 0.0;
        let base = if all { sum } else { stretchable };
        for r in band.iter_mut() {
            if all || r.0 != RoomKind::Bathroom {
                r.1 += diff * r.1 / base;
            }
        }
    }
    let too_big = south.iter().chain(&north).any(|r| match r.0 {
        RoomKind::Bathroom => r.1 > 3.2,
        RoomKind::Kitchen => r.1 > 5.2,
        _ => r.1 > 5.0,
    });
    let n_rooms = 2 + south.len() + north.len() + usize::from(far);
    if too_big || !(5..=9).contains(&n_rooms) {
        return None;
    }
    let width = living_w + band_len + if far { far_w } else { 0.0 };
    let area = width * depth;
    if !(cfg.min_footprint_m2..=cfg.max_footprint_m2).contains(&area) {
        return None;
    }

    let mut cells: Vec<(RoomKind, Rect)> = Vec::new();
    let rect = |x0: f32, z0: f32, x1: f32, z1: f32| Rect::new(Vec2::new(x0, z0), Vec2::new(x1, z1));
    cells.push((RoomKind::Living, rect(0.0, 0.0, living_w, depth)));
    let hall_end = living_w + band_len;
    cells.push((RoomKind::Hall, rect(living_w, ds, hall_end, ds + hall_w)));
    let mut x = living_w;
    for (i, (kind, w)) in south.iter().enumerate() {
        // The last room of a band ends exactly where the hall does (no round-off slivers).
        let x1 = if i + 1 == south.len() { hall_end } else { x + w };
        cells.push((*kind, rect(x, 0.0, x1, ds)));
        x = x1;
    }
    let mut x = living_w;
    for (i, (kind, w)) in north.iter().enumerate() {
        let x1 = if i + 1 == north.len() { hall_end } else { x + w };
        cells.push((*kind, rect(x, ds + hall_w, x1, depth)));
        x = x1;
    }
    if far {
        cells.push((RoomKind::Bedroom, rect(hall_end, 0.0, width, depth)));
    }

    // Variety without new code paths: mirror and transpose the whole plan.
    let mut size = Vec2::new(width, depth);
    let (mx, mz, tr) = (rng.chance(0.5), rng.chance(0.5), rng.chance(0.5));
    for (_, c) in cells.iter_mut() {
        let mut r = *c;
        if mx {
            r = Rect::new(Vec2::new(size.x - r.hi.x, r.lo.y), Vec2::new(size.x - r.lo.x, r.hi.y));
        }
        if mz {
            r = Rect::new(Vec2::new(r.lo.x, size.y - r.hi.y), Vec2::new(r.hi.x, size.y - r.lo.y));
        }
        if tr {
            r = Rect::new(Vec2::new(r.lo.y, r.lo.x), Vec2::new(r.hi.y, r.hi.x));
        }
        *c = r;
    }
    if tr {
        size = Vec2::new(size.y, size.x);
    }

    let half = cfg.interior_wall_m * 0.5;
    let rooms: Vec<PlanRoom> = cells
        .iter()
        .map(|&(kind, cell)| {
            let inset = |v: f32, edge: f32| if (v - edge).abs() < EPS { 0.0 } else { half };
            let lo = Vec2::new(cell.lo.x + inset(cell.lo.x, 0.0), cell.lo.y + inset(cell.lo.y, 0.0));
            let hi = Vec2::new(cell.hi.x - inset(cell.hi.x, size.x), cell.hi.y - inset(cell.hi.y, size.y));
            PlanRoom { kind, cell, clear: Rect { lo, hi } }
        })
        .collect();
    let walls = shared_walls(&rooms);
    let ceiling_m = u(rng, cfg.ceiling_min_m, cfg.ceiling_max_m.max(cfg.ceiling_min_m));
    let mut openings = choose_openings(rng, cfg, &rooms, &walls, ceiling_m)?;
    drop_crowded_leaves(&mut openings);
    let dining_in = match dining {
        Dining::Own => RoomKind::Dining,
        Dining::InLiving => RoomKind::Living,
        Dining::InKitchen => RoomKind::Kitchen,
    };
    let plan = Plan { rooms, walls, openings, size, ceiling_m, dining_in };
    connected(&plan).then_some(plan)
}

/// Every pair of rooms that share a wall line, each pair once (the room on the low side first).
fn shared_walls(rooms: &[PlanRoom]) -> Vec<Shared> {
    let mut out = Vec::new();
    for (i, a) in rooms.iter().enumerate() {
        for (j, b) in rooms.iter().enumerate() {
            if i == j {
                continue;
            }
            if (a.cell.hi.x - b.cell.lo.x).abs() < EPS {
                let (s0, s1) = (a.cell.lo.y.max(b.cell.lo.y), a.cell.hi.y.min(b.cell.hi.y));
                if s1 - s0 > EPS {
                    out.push(Shared { a: i, b: j, along_x: false, c: a.cell.hi.x, s0, s1 });
                }
            }
            if (a.cell.hi.y - b.cell.lo.y).abs() < EPS {
                let (s0, s1) = (a.cell.lo.x.max(b.cell.lo.x), a.cell.hi.x.min(b.cell.hi.x));
                if s1 - s0 > EPS {
                    out.push(Shared { a: i, b: j, along_x: true, c: a.cell.hi.y, s0, s1 });
                }
            }
        }
    }
    out
}

fn choose_openings(
    rng: &mut Rng,
    cfg: &HouseConfig,
    rooms: &[PlanRoom],
    walls: &[Shared],
    ceiling_m: f32,
) -> Option<Vec<Opening>> {
    use RoomKind::*;
    let kitchen_open = rng.chance(0.55);
    let kitchen_hall = !kitchen_open || rng.chance(0.5);
    let dining_open = rng.chance(0.6);
    let dining_hall = !dining_open || rng.chance(0.4);
    let hall_open = rng.chance(0.7);
    let mut out = Vec::new();
    for w in walls {
        let (ka, kb) = (rooms[w.a].kind, rooms[w.b].kind);
        let pair = |x: RoomKind, y: RoomKind| (ka == x && kb == y) || (ka == y && kb == x);
        let kind = if pair(Living, Hall) {
            Some(if hall_open { OpeningKind::Open } else { OpeningKind::Door })
        } else if pair(Kitchen, Living) {
            Some(if kitchen_open { OpeningKind::Open } else { OpeningKind::Door })
        } else if pair(Dining, Living) {
            Some(if dining_open { OpeningKind::Open } else { OpeningKind::Door })
        } else if pair(Kitchen, Hall) {
            kitchen_hall.then_some(OpeningKind::Door)
        } else if pair(Dining, Hall) {
            dining_hall.then_some(OpeningKind::Door)
        } else if ka == Hall || kb == Hall {
            Some(OpeningKind::Door)
        } else {
            None
        };
        let Some(kind) = kind else { continue };
        if let Some(op) = place_opening(rng, cfg, rooms, w, kind, ceiling_m) {
            out.push(op);
        } else if kind == OpeningKind::Open {
            // Too short for an open plan: a door may still fit.
            if let Some(op) = place_opening(rng, cfg, rooms, w, OpeningKind::Door, ceiling_m) {
                out.push(op);
            }
        }
    }
    Some(out)
}

fn place_opening(
    rng: &mut Rng,
    cfg: &HouseConfig,
    rooms: &[PlanRoom],
    w: &Shared,
    kind: OpeningKind,
    ceiling_m: f32,
) -> Option<Opening> {
    let (a, b) = (&rooms[w.a], &rooms[w.b]);
    let lo = along_of(a.clear.lo, w.along_x).max(along_of(b.clear.lo, w.along_x));
    let hi = along_of(a.clear.hi, w.along_x).min(along_of(b.clear.hi, w.along_x));
    let rooms_ab = [w.a, w.b];
    match kind {
        OpeningKind::Door => {
            let has_leaf = cfg.door_leaves && rng.chance(0.75);
            let extra = if has_leaf { LEAF_M + 0.01 } else { 0.0 };
            let margin = CASING_M + DOOR_CORNER_M;
            let wmin = cfg.door_width_min_m + extra;
            let mut width =
                u(rng, cfg.door_width_min_m, cfg.door_width_max_m.max(cfg.door_width_min_m)) + extra;
            if hi - lo < width + 2.0 * margin {
                width = wmin;
            }
            if hi - lo < width + 2.0 * margin {
                return None;
            }
            let (s_min, s_max) = (lo + margin, hi - margin - width);
            let s0 = if rng.chance(0.65) {
                if rng.chance(0.5) { s_min } else { s_max }
            } else {
                u(rng, s_min, s_max)
            };
            let leaf = has_leaf.then(|| {
                let hall = |r: usize| rooms[r].kind == RoomKind::Hall;
                let into = if hall(w.a) {
                    1
                } else if hall(w.b) {
                    0
                } else {
                    rng.below(2)
                };
                // Hinged on the side of a nearby corner, as real doors are, so that the leaf
                // stands against that wall instead of walling off a pocket of floor.
                let r = &rooms[[w.a, w.b][into]];
                let (r_lo, r_hi) = (along_of(r.clear.lo, w.along_x), along_of(r.clear.hi, w.along_x));
                let (to_lo, to_hi) = (s0 - r_lo, r_hi - (s0 + width));
                let at_s0 = if to_lo.min(to_hi) < LEAF_CORNER_M { to_lo <= to_hi } else { rng.chance(0.5) };
                Leaf { into, at_s0 }
            });
            Some(Opening {
                rooms: rooms_ab,
                along_x: w.along_x,
                c: w.c,
                s0,
                s1: s0 + width,
                kind,
                top_m: cfg.door_height_m.min(ceiling_m - 0.1),
                leaf,
            })
        }
        OpeningKind::Open => {
            let avail = hi - lo - 2.0 * OPEN_CORNER_M;
            if avail < OPEN_MIN_M {
                return None;
            }
            let width = if avail <= 2.8 && rng.chance(0.5) {
                avail
            } else {
                u(rng, OPEN_MIN_M.max(1.4), 2.8).min(avail)
            };
            let s0 = u(rng, lo + OPEN_CORNER_M, hi - OPEN_CORNER_M - width);
            let top_m = if rng.chance(0.3) {
                ceiling_m
            } else {
                (cfg.door_height_m + u(rng, 0.1, 0.3)).min(ceiling_m)
            };
            Some(Opening {
                rooms: rooms_ab,
                along_x: w.along_x,
                c: w.c,
                s0,
                s1: s0 + width,
                kind,
                top_m,
                leaf: None,
            })
        }
    }
}

/// Removes the leaves of doors next to another opening of the room they open into, where the
/// leaf would stand in that opening's approach or close off the corner between them.
fn drop_crowded_leaves(openings: &mut [Opening]) {
    let centre = |op: &Opening| compose((op.s0 + op.s1) * 0.5, op.c, op.along_x);
    for i in 0..openings.len() {
        let Some(leaf) = openings[i].leaf else {
            continue;
        };
        let room = openings[i].rooms[leaf.into];
        let c = centre(&openings[i]);
        let crowded = openings
            .iter()
            .enumerate()
            .any(|(j, o)| j != i && o.rooms.contains(&room) && centre(o).distance(c) < LEAF_CLEAR_M);
        if crowded {
            openings[i].leaf = None;
        }
    }
}

/// Every room reachable from the first through openings.
fn connected(plan: &Plan) -> bool {
    let n = plan.rooms.len();
    let mut seen = vec![false; n];
    let mut stack = vec![0usize];
    seen[0] = true;
    while let Some(r) = stack.pop() {
        for op in &plan.openings {
            for k in 0..2 {
                if op.rooms[k] == r && !seen[op.rooms[1 - k]] {
                    seen[op.rooms[1 - k]] = true;
                    stack.push(op.rooms[1 - k]);
                }
            }
        }
    }
    seen.iter().all(|&s| s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plans_tile_the_footprint_and_connect() {
        let cfg = HouseConfig::default();
        for seed in 0..64 {
            let mut rng = Rng::new(seed);
            let plan = make_plan(&mut rng, &cfg).expect("a plan");
            let cells: f32 = plan.rooms.iter().map(|r| r.cell.area()).sum();
            let fp = plan.size.x * plan.size.y;
            assert!((cells - fp).abs() < 1e-2, "seed {seed}: rooms {cells} vs footprint {fp}");
            for (i, a) in plan.rooms.iter().enumerate() {
                for b in &plan.rooms[i + 1..] {
                    assert!(!a.cell.overlaps(&b.cell, 1e-3), "seed {seed}: rooms overlap");
                }
            }
            assert!(connected(&plan));
            for op in &plan.openings {
                assert!(op.clear_width() >= cfg.door_width_min_m - 1e-4, "seed {seed}: narrow opening");
            }
        }
    }
}
