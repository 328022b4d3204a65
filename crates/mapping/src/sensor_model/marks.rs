//! What one observation saw per cell ([`Marks`]: free, obstacle return, any return, the classes
//! of its returns) and how it becomes log-odds; the per-return rules (the obstacle band, the
//! floor, the range clip, the margin before an obstacle); and the reference path for any point
//! cloud, every ray traced on its own (Amanatides & Woo).

use super::geometry::Rigid2;
use crate::config::O2mConfig;
use crate::o2m::{NUM_CHANNELS, O2m, accumulated};
use crate::points::PointCloud;
use glam::Vec3;
use tlo2m_core::{LocalGrid, NUM_CLASSES, ObjectClass, Se2};

/// Bits of a cell's mark word: bits `0..NUM_CLASSES` are the classes of its returns, then these.
pub(super) const FREE: u32 = 1 << 16;
pub(super) const OCCUPIED: u32 = 1 << 17;
pub(super) const SEEN: u32 = 1 << 18;

/// What one observation saw in each cell, before it becomes log-odds: one word per cell, 0 where
/// the observation saw nothing (a class bit is only ever set together with [`SEEN`]). Reusable:
/// [`Marks::apply`] leaves every word 0 again.
pub(crate) struct Marks {
    pub(super) cells: Vec<u32>,
}

impl Marks {
    pub(crate) fn new(n: usize) -> Self {
        Self { cells: vec![0; n] }
    }

    /// Makes the marks hold `n` cells, all unmarked (they are after every [`Marks::apply`]).
    pub(super) fn reset(&mut self, n: usize) {
        if self.cells.len() != n {
            self.cells.clear();
            self.cells.resize(n, 0);
        }
        debug_assert!(self.cells.iter().all(|&w| w == 0));
    }

    #[inline]
    pub(super) fn mark(&mut self, i: usize, flag: u32) {
        self.cells[i] |= flag;
    }

    #[inline]
    fn mark_class(&mut self, i: usize, class: ObjectClass) {
        self.cells[i] |= 1 << class.index();
    }

    /// Adds the observation to the map: one update per marked cell and channel, then clears the
    /// marks. Dense: plane by plane over the index range from the first to the last marked cell,
    /// every cell updated with an increment of 0 where unmarked (which leaves it as it is), so
    /// that the loops are branch-free and vectorise.
    pub(crate) fn apply(&mut self, map: &mut O2m) {
        let cfg = *map.config();
        let n = cfg.grid.len();
        debug_assert_eq!(self.cells.len(), n);
        let Some(first) = self.cells.iter().position(|&w| w != 0) else { return };
        let last = self.cells.iter().rposition(|&w| w != 0).unwrap_or(first);
        let words = &self.cells[first..=last];
        let (lo, hi) = (cfg.min_log_odds, cfg.max_log_odds);
        let planes = map.log_odds_mut();
        debug_assert_eq!(planes.len(), NUM_CHANNELS * n);
        let (occupancy, classes) = planes.split_at_mut(n);
        let (occ, free) = (cfg.occupied_log_odds, cfg.free_log_odds);
        for (l, &w) in occupancy[first..=last].iter_mut().zip(words) {
            let inc = if w & OCCUPIED != 0 {
                occ
            } else if w & FREE != 0 {
                free
            } else {
                0.0
            };
            *l = accumulated(*l, inc, lo, hi);
        }
        let (hit, miss) = (cfg.class_hit_log_odds, cfg.class_miss_log_odds);
        for (k, plane) in classes.chunks_exact_mut(n).enumerate().take(NUM_CLASSES) {
            let bit = 1u32 << k;
            for (l, &w) in plane[first..=last].iter_mut().zip(words) {
                let inc = if w & bit != 0 {
                    hit
                } else if w != 0 {
                    miss
                } else {
                    0.0
                };
                *l = accumulated(*l, inc, lo, hi);
            }
        }
        self.cells[first..=last].fill(0);
    }
}

impl Marks {
    /// The log-odds planes (channel-major, as [`O2m::log_odds`]) that [`Marks::apply`] would give
    /// an empty map, written once each instead of zeroed and then updated: a fresh map's cell
    /// takes one of four values (`accumulated(0, inc)` of the four increments) or stays 0, and
    /// every class seen nowhere in this observation gets the same plane, copied. Clears the marks.
    pub(crate) fn fresh_planes(&mut self, cfg: &O2mConfig) -> Vec<f32> {
        let n = cfg.grid.len();
        debug_assert_eq!(self.cells.len(), n);
        let (lo, hi) = (cfg.min_log_odds, cfg.max_log_odds);
        let value = |inc: f32| accumulated(0.0, inc, lo, hi);
        let (occ, free) = (value(cfg.occupied_log_odds), value(cfg.free_log_odds));
        let (hit, miss) = (value(cfg.class_hit_log_odds), value(cfg.class_miss_log_odds));
        let words = &self.cells[..];
        let mut planes = Vec::with_capacity(NUM_CHANNELS * n);
        planes.extend(words.iter().map(|&w| {
            if w & OCCUPIED != 0 {
                occ
            } else if w & FREE != 0 {
                free
            } else {
                0.0
            }
        }));
        let present = words.iter().fold(0u32, |acc, &w| acc | w);
        let mut absent_plane: Option<usize> = None;
        for k in 0..NUM_CLASSES {
            let bit = 1u32 << k;
            if present & bit == 0 {
                if let Some(start) = absent_plane {
                    planes.extend_from_within(start..start + n);
                    continue;
                }
                absent_plane = Some(planes.len());
            }
            planes.extend(words.iter().map(|&w| {
                if w & bit != 0 {
                    hit
                } else if w != 0 {
                    miss
                } else {
                    0.0
                }
            }));
        }
        self.cells.fill(0);
        planes
    }
}

/// What one return contributes, before it is placed in the map.
pub(super) struct Contribution {
    /// Horizontal distances from the sensor, metres, between which the segment is in the band.
    pub(super) free: Option<(f64, f64)>,
    /// The body-frame sensor-to-end vector (the end is the return, or the range-clipped point).
    delta: Vec3,
    /// Whether the end is a return (not clipped by the range), and where it lies relative to the band.
    pub(super) hit: Option<HitKind>,
}

#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum HitKind {
    Floor,
    Obstacle,
    Above,
}

/// The horizontal interval `[a, b]` (metres from the sensor) of a segment from height `y0` that
/// changes height by `dy` over horizontal length `len` in which its height lies in `[lo, hi]`;
/// `None` when that part is empty or a single point.
pub(super) fn band_interval(y0: f64, dy: f64, len: f64, lo: f64, hi: f64) -> Option<(f64, f64)> {
    if len <= 0.0 || len.is_nan() {
        return None;
    }
    let (a, b) = if dy == 0.0 {
        if (lo..=hi).contains(&y0) { (0.0, len) } else { return None }
    } else {
        let k = len / dy;
        let s_lo = (lo - y0) * k;
        let s_hi = (hi - y0) * k;
        (s_lo.min(s_hi).max(0.0), s_lo.max(s_hi).min(len))
    };
    (b > a).then_some((a, b))
}

/// How far before an obstacle return free space ends: half a cell's diagonal, metres.
pub(super) fn obstacle_margin_m(cfg: &O2mConfig) -> f64 {
    cfg.grid.cell_m() * std::f64::consts::FRAC_1_SQRT_2
}

/// One return's contribution; `None` for a non-finite or degenerate point.
#[inline]
pub(super) fn contribution(cfg: &O2mConfig, sensor: Vec3, point: Vec3) -> Option<Contribution> {
    let delta = point - sensor;
    if !delta.is_finite() {
        return None;
    }
    let range = delta.length();
    if range <= 0.0 {
        return None;
    }
    let (delta, hit) = if range > cfg.max_range_m {
        (delta * (cfg.max_range_m / range), None)
    } else {
        let y = point.y;
        let kind = if y < cfg.obstacle_min_height_m {
            HitKind::Floor
        } else if y <= cfg.obstacle_max_height_m {
            HitKind::Obstacle
        } else {
            HitKind::Above
        };
        (delta, Some(kind))
    };
    let (y0, dy) = (sensor.y as f64, delta.y as f64);
    let (lo, hi) = (cfg.obstacle_min_height_m as f64, cfg.obstacle_max_height_m as f64);
    // A segment that starts on or above the band and rises, or on or below it and falls, never
    // enters it: `band_interval` would return `None` (it does for these, infinite slopes
    // included); deciding it first spares half a panorama's pixels a square root and a division.
    let free = if (dy > 0.0 && y0 >= hi) || (dy < 0.0 && y0 <= lo) {
        None
    } else {
        let (dx, dz) = (delta.x as f64, delta.z as f64);
        let len = (dx * dx + dz * dz).sqrt();
        band_interval(y0, dy, len, lo, hi).and_then(|(a, b)| {
            // Free space stops short of an obstacle return by half a cell diagonal, so that no
            // cell that could hold the obstacle is seen free (the textbook model's α/2).
            let b = if hit == Some(HitKind::Obstacle) { b.min(len - obstacle_margin_m(cfg)) } else { b };
            (b > a).then_some((a, b))
        })
    };
    Some(Contribution { free, delta, hit })
}

impl Marks {
    /// Marks a return's own cell (map-frame point `p`).
    #[inline]
    pub(super) fn mark_hit(
        &mut self,
        grid: &LocalGrid,
        p: [f64; 2],
        kind: Option<HitKind>,
        class: Option<ObjectClass>,
    ) {
        let Some(kind) = kind else { return };
        let Some(i) = cell_index(grid, p) else { return };
        self.mark(
            i,
            match kind {
                HitKind::Floor => FREE | SEEN,
                HitKind::Obstacle => OCCUPIED | SEEN,
                HitKind::Above => SEEN,
            },
        );
        if let Some(class) = class {
            self.mark_class(i, class);
        }
    }
}

/// The flat index of the cell holding map-frame point `p` (as `LocalGrid::cell_of`, with the
/// division by the cell size done as a multiplication by its inverse). `floor(v) ∈ [0, w)` is
/// tested as `v ∈ [0, w)` and taken by truncation, which is the same for an integer `w` and
/// keeps `floor` (a libm call without SSE4.1) out of the per-pixel loop.
#[inline]
fn cell_index(grid: &LocalGrid, p: [f64; 2]) -> Option<usize> {
    let inv = 1000.0 / grid.cell_mm as f64;
    let c = p[0] * inv + grid.width as f64 / 2.0;
    let r = p[1] * inv + grid.height as f64 / 2.0;
    // Through `i64`: the saturating `f64 as usize` costs a dozen instructions more per pixel.
    (c >= 0.0 && r >= 0.0 && c < grid.width as f64 && r < grid.height as f64)
        .then(|| (r as i64 as usize) * grid.width + c as i64 as usize)
}

/// Visits every cell of `grid` whose closed extent meets the segment `origin + t·dir`,
/// `t ∈ [t0, t1]` metres (map frame, `dir` a unit vector in (x, z)), in order (Amanatides & Woo
/// 1987; a segment through a cell corner also visits one of the two cells beside it).
pub(crate) fn trace_segment(
    grid: &LocalGrid,
    origin: [f64; 2],
    dir: [f64; 2],
    t0: f64,
    t1: f64,
    mut visit: impl FnMut(usize),
) {
    if !(dir[0].is_finite() && dir[1].is_finite() && origin[0].is_finite() && origin[1].is_finite())
        || (dir[0] == 0.0 && dir[1] == 0.0)
        || grid.is_empty()
    {
        return;
    }
    let inv = 1.0 / grid.cell_m();
    let (w, h) = (grid.width as f64, grid.height as f64);
    let (ox, oz) = grid.cell_coords(origin[0], origin[1]);
    let (mut lo, mut hi) = (t0 * inv, t1 * inv);
    for (o, d, size) in [(ox, dir[0], w), (oz, dir[1], h)] {
        if d == 0.0 {
            if !(0.0..size).contains(&o) {
                return;
            }
        } else {
            let a = -o / d;
            let b = (size - o) / d;
            lo = lo.max(a.min(b));
            hi = hi.min(a.max(b));
        }
    }
    if lo.is_nan() || !hi.is_finite() || lo > hi {
        return;
    }
    let (wi, hi_rows) = (grid.width as i64, grid.height as i64);
    let mut c = ((ox + dir[0] * lo).floor() as i64).clamp(0, wi - 1);
    let mut r = ((oz + dir[1] * lo).floor() as i64).clamp(0, hi_rows - 1);
    let axis = |d: f64, cell: i64, o: f64| -> (i64, f64, f64) {
        if d > 0.0 {
            (1, (cell as f64 + 1.0 - o) / d, 1.0 / d)
        } else if d < 0.0 {
            (-1, (cell as f64 - o) / d, -1.0 / d)
        } else {
            (0, f64::INFINITY, f64::INFINITY)
        }
    };
    let (step_c, mut next_c, delta_c) = axis(dir[0], c, ox);
    let (step_r, mut next_r, delta_r) = axis(dir[1], r, oz);
    loop {
        visit((r * wi + c) as usize);
        if next_c < next_r {
            if next_c > hi {
                break;
            }
            c += step_c;
            if c < 0 || c >= wi {
                break;
            }
            next_c += delta_c;
        } else {
            if next_r > hi {
                break;
            }
            r += step_r;
            if r < 0 || r >= hi_rows {
                break;
            }
            next_r += delta_r;
        }
    }
}

/// The reference path: every point traced on its own.
pub(crate) fn marks_from_points(cfg: &O2mConfig, cloud: &PointCloud, map_from_body: &Se2) -> Marks {
    let grid = cfg.grid;
    let mut marks = Marks::new(grid.len());
    let s = cloud.sensor_in_body;
    let map_from_body = Rigid2::new(map_from_body);
    let origin = map_from_body.transform_point([s.x as f64, s.z as f64]);
    for p in &cloud.points {
        let Some(con) = contribution(cfg, s, p.position_in_body) else { continue };
        if let Some((a, b)) = con.free {
            let d = map_from_body.rotate([con.delta.x as f64, con.delta.z as f64]);
            let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
            trace_segment(&grid, origin, [d[0] / len, d[1] / len], a, b, |i| marks.mark(i, FREE));
        }
        let end = s + con.delta;
        let q = map_from_body.transform_point([end.x as f64, end.z as f64]);
        marks.mark_hit(&grid, q, con.hit, p.class);
    }
    marks
}
