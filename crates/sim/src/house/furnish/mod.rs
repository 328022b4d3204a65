//! Furnishing: room recipes and the placer that keeps every room walkable.
//!
//! Every candidate placement is checked before it is committed: inside the room, clear of the
//! door approaches, no interpenetration with what is already there and, for anything that
//! reaches into the agent's height band, a check on a 2.5 cm grid of where the agent's centre can
//! be: the door approaches stay connected through passages of the configured width, enough floor
//! stays free, and no pocket of free floor is cut off. The pocket check is run at radii a little
//! below and above the agent's, so that a navigability grid of another resolution sees the same
//! single connected region.

mod grid;
mod placer;
mod recipes;

use super::HouseConfig;
use super::models::{Mats, Obj, Shape};
use super::plan::{OpeningKind, Plan, Rect, compose};
use crate::{RoomKind, SceneBuilder};
use grid::{Grid, POCKET_MARGIN_M};
use placer::{Item, RoomState, Surface};
use tlo2m_core::{NUM_CLASSES, ObjectClass, Rng};

/// Depth of the approach kept free in front of an open-plan opening, metres.
const OPEN_CLEARANCE_M: f32 = 0.8;
/// How far a door approach extends beyond the opening along the wall, metres.
const DOOR_SIDE_M: f32 = 0.3;
/// Where, in front of an opening, the connectivity check starts from, metres.
const ANCHOR_DEPTH_M: f32 = 0.5;

/// How a piece is labelled in the scene.
#[derive(Clone, Copy, Debug)]
pub(super) enum Label {
    Class(ObjectClass),
    Clutter(&'static str),
    Structure(&'static str),
}

type Group = Vec<(Obj, Label)>;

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
}
