//! The walkability grid: for every cell centre of a room, the distance to the nearest wall or
//! obstacle, the widest-path search over it, and the checks that keep a room one connected region
//! the agent can walk.

use super::Furnisher;
use crate::house::models::Shape;
use crate::house::plan::Rect;
use glam::Vec2;

/// Placement grid cell, metres: finer than the navigability grid, so that no strip of free
/// floor it could see slips between this grid's cell centres.
const CELL_M: f32 = 0.025;
/// Farthest distance the distance field needs to be exact to, metres (above every threshold).
const DIST_REACH_M: f32 = 0.45;
/// Clearance above the agent radius that counts as surely free on any grid, metres.
const AMBIGUOUS_M: f32 = 0.03;
/// How far (in cells) barely-free floor may lie from surely free floor.
const AMBIGUOUS_REACH_CELLS: usize = 2;
/// No pocket may be cut off at any radius within this of the agent's, metres.
pub(super) const POCKET_MARGIN_M: f32 = 0.05;

/// Distance from each cell centre of a room to the nearest wall or obstacle.
#[derive(Clone, Debug)]
pub(super) struct Grid {
    origin: Vec2,
    nx: usize,
    nz: usize,
    pub(super) dist: Vec<f32>,
}

impl Grid {
    pub(super) fn new(rect: &Rect) -> Self {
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

    pub(super) fn cell_of(&self, p: Vec2) -> usize {
        let q = (p - self.origin) / CELL_M;
        let i = (q.x.round().max(0.0) as usize).min(self.nx - 1);
        let j = (q.y.round().max(0.0) as usize).min(self.nz - 1);
        j * self.nx + i
    }

    /// The distance field with `shapes` added as obstacles. Only cells within
    /// [`DIST_REACH_M`] of a shape are updated: no threshold of the checks is larger.
    pub(super) fn with(&self, shapes: &[Shape]) -> Vec<f32> {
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
    pub(super) fn widest(&self, dist: &[f32], seed: usize, floor: f32, cap: f32, best: &mut Vec<f32>) {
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

impl Furnisher<'_> {
    /// The walkability checks of room `r` with distance field `dist`.
    ///
    /// Rather than flood-filling at a few radii, this computes for every cell the bottleneck
    /// clearance of the best path to the first door approach (a widest-path search). A cell of
    /// clearance `d` that can only be reached through a narrower neck `b < d` is an island for
    /// every radius in (b, d]; the house is rejected if that range meets
    /// [radius − POCKET_MARGIN_M, radius + POCKET_MARGIN_M], so that grids which blur
    /// obstacles by up to that margin still see one connected region.
    pub(super) fn nav_ok(&mut self, r: usize, dist: &[f32]) -> bool {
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
}
