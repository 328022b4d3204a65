//! The inverse sensor model (paper §III-B; docs/protocol.md, "Maps"), in two passes: one observation
//! first marks, per cell, what it saw there ([`Marks`]: free, obstacle return, any return, the
//! classes of its returns), then each touched cell gets one log-odds update per channel. Marking
//! before updating makes an observation count once per cell however many pixels land there, so a
//! near wall hit by thirty pixels is not thirty times as certain as a far one hit by two, and it
//! lets the fast panorama path and the per-pixel reference produce the same map.
//!
//! Per return, with the sensor at S and the return at P (both in the body frame, Y up):
//! - the part of the segment S→P whose height lies in the obstacle band is seen through: its
//!   cells are free (for a camera at the top of the band: from the agent to the return, or to
//!   where the ray drops below the band), ending half a cell diagonal short of an obstacle return;
//!   for panoramas the free part covers the column's azimuth sector, for other clouds the
//!   segment's line (see [`PanoramaScratch::mark_panorama`], [`marks_from_points`]);
//! - a return inside the band marks its cell occupied; a return below it (the floor) marks its
//!   cell free; a return above it (high walls, the ceiling) says nothing about obstacles;
//! - a return with a class marks that class in its cell, at any height (the paper sums the point
//!   cloud over height, so a vase on a table gives the cell both classes);
//! - a return beyond `max_range_m` is not a hit; its ray is traced as free up to that range.
//!
//! Then per touched cell: occupancy rises if any obstacle return fell in it, else falls if it was
//! seen free (an obstacle return wins over free space of the same observation); each class rises
//! if a return of that class fell in it, else falls, for every cell seen at all.
//!
//! Open question, semantics kept for now: free space is decided per ray, not per cell column, so
//! a ray that passes under a table top (inside the band, below the top) sees the cells under the
//! table free although the top above it, in the same cells and in the band, blocks the agent;
//! only an obstacle return of the same observation in the cell (the top's edge, a leg) wins.
//! Under-table cells can therefore read free where the agent cannot go.

mod pinhole;

pub(crate) use pinhole::{PinholeScratch, marks_from_pinhole_reference};

use crate::config::O2mConfig;
use crate::o2m::{NUM_CHANNELS, O2m, accumulated};
use crate::points::{PanoramaView, PointCloud, is_return};
use glam::Vec3;
use tlo2m_core::{LocalGrid, NUM_CLASSES, ObjectClass, Se2};

/// An [`Se2`] with its rotation evaluated once: `Se2::transform_point` takes a `sin_cos` per call,
/// which per pixel and per cell would cost more than the rest of the sensor model.
#[derive(Clone, Copy)]
pub(crate) struct Rigid2 {
    cos: f64,
    sin: f64,
    x: f64,
    z: f64,
}

impl Rigid2 {
    pub(crate) fn new(t: &Se2) -> Self {
        let (sin, cos) = t.yaw.sin_cos();
        Self { cos, sin, x: t.x, z: t.z }
    }

    /// The rotation only, as `Se2::rotate`.
    #[inline]
    fn rotate(&self, v: [f64; 2]) -> [f64; 2] {
        [v[0] * self.cos + v[1] * self.sin, -v[0] * self.sin + v[1] * self.cos]
    }

    /// As `Se2::transform_point`.
    #[inline]
    pub(crate) fn transform_point(&self, p: [f64; 2]) -> [f64; 2] {
        let r = self.rotate(p);
        [r[0] + self.x, r[1] + self.z]
    }
}

/// `atan2(y, x)` to within 1e-7 rad (Abramowitz & Stegun 4.4.49 on [0, 1], by octant), for the
/// per-cell sector lookup: a column is 2.5e-2 rad wide, and the fast path and its reference use
/// this same function, so the approximation cannot make them disagree.
#[inline]
pub(crate) fn fast_atan2(y: f64, x: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, PI};
    let (ax, ay) = (x.abs(), y.abs());
    let (lo, hi) = if ax < ay { (ax, ay) } else { (ay, ax) };
    if hi == 0.0 {
        return 0.0;
    }
    let a = lo / hi;
    let s = a * a;
    let mut r = ((((((((0.0028662257 * s - 0.0161657367) * s + 0.0429096138) * s - 0.0752896400) * s
        + 0.1065626393)
        * s
        - 0.1420889944)
        * s
        + 0.1999355085)
        * s
        - 0.3333314528)
        * s
        + 1.0)
        * a;
    if ay > ax {
        r = FRAC_PI_2 - r;
    }
    if x < 0.0 {
        r = PI - r;
    }
    if y < 0.0 { -r } else { r }
}

/// Bits of a cell's mark word: bits `0..NUM_CLASSES` are the classes of its returns, then these.
const FREE: u32 = 1 << 16;
const OCCUPIED: u32 = 1 << 17;
const SEEN: u32 = 1 << 18;

/// What one observation saw in each cell, before it becomes log-odds: one word per cell, 0 where
/// the observation saw nothing (a class bit is only ever set together with [`SEEN`]). Reusable:
/// [`Marks::apply`] leaves every word 0 again.
pub(crate) struct Marks {
    cells: Vec<u32>,
}

impl Marks {
    pub(crate) fn new(n: usize) -> Self {
        Self { cells: vec![0; n] }
    }

    /// Makes the marks hold `n` cells, all unmarked (they are after every [`Marks::apply`]).
    fn reset(&mut self, n: usize) {
        if self.cells.len() != n {
            self.cells.clear();
            self.cells.resize(n, 0);
        }
        debug_assert!(self.cells.iter().all(|&w| w == 0));
    }

    #[inline]
    fn mark(&mut self, i: usize, flag: u32) {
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
struct Contribution {
    /// Horizontal distances from the sensor, metres, between which the segment is in the band.
    free: Option<(f64, f64)>,
    /// The body-frame sensor-to-end vector (the end is the return, or the range-clipped point).
    delta: Vec3,
    /// Whether the end is a return (not clipped by the range), and where it lies relative to the band.
    hit: Option<HitKind>,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum HitKind {
    Floor,
    Obstacle,
    Above,
}

/// The horizontal interval `[a, b]` (metres from the sensor) of a segment from height `y0` that
/// changes height by `dy` over horizontal length `len` in which its height lies in `[lo, hi]`;
/// `None` when that part is empty or a single point.
fn band_interval(y0: f64, dy: f64, len: f64, lo: f64, hi: f64) -> Option<(f64, f64)> {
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
fn obstacle_margin_m(cfg: &O2mConfig) -> f64 {
    cfg.grid.cell_m() * std::f64::consts::FRAC_1_SQRT_2
}

/// One return's contribution; `None` for a non-finite or degenerate point.
#[inline]
fn contribution(cfg: &O2mConfig, sensor: Vec3, point: Vec3) -> Option<Contribution> {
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
    fn mark_hit(&mut self, grid: &LocalGrid, p: [f64; 2], kind: Option<HitKind>, class: Option<ObjectClass>) {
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

/// `y.round() as i64` (halves away from zero) without the libm call, exact for `|y| < 2⁵²`
/// (`y − trunc(y)` is exact there); NaN gives 0, as the cast does.
#[inline]
fn round_to_i64(y: f64) -> i64 {
    let t = y as i64;
    let f = y - t as f64;
    t + i64::from(f >= 0.5) - i64::from(f <= -0.5)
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

/// Where a cell's centre lies as the panorama sees it: the column whose azimuth sector holds it
/// and its horizontal distance from the sensor, metres. Shared by the fast path and its reference,
/// so that both decide every cell with the same arithmetic.
struct PolarFrame {
    body_from_map: Rigid2,
    sensor: [f64; 2],
    cols_per_rad: f64,
    width: i64,
}

impl PolarFrame {
    /// The frame of a sensor whose azimuth is cut into `width` equal sectors (a panorama's
    /// columns, or the sectors of a pinhole camera).
    fn new(width: usize, sensor: Vec3, map_from_body: &Se2) -> Self {
        Self {
            body_from_map: Rigid2::new(&map_from_body.inverse()),
            sensor: [sensor.x as f64, sensor.z as f64],
            cols_per_rad: width as f64 / std::f64::consts::TAU,
            width: width as i64,
        }
    }

    /// The squared horizontal distance of a map-frame point from the sensor, and its (body) offset.
    #[inline]
    fn distance_sq(&self, p_in_map: (f64, f64)) -> (f64, [f64; 2]) {
        let p = self.body_from_map.transform_point([p_in_map.0, p_in_map.1]);
        let d = [p[0] - self.sensor[0], p[1] - self.sensor[1]];
        (d[0] * d[0] + d[1] * d[1], d)
    }

    /// The column whose sector `[u − ½, u + ½)` holds a body-frame offset (the convention of
    /// `Equirect::pixel_of`: azimuth to the left of ahead).
    #[inline]
    fn column(&self, d: [f64; 2]) -> usize {
        let az = fast_atan2(-d[0], -d[1]);
        round_to_i64(az * self.cols_per_rad).rem_euclid(self.width) as usize
    }
}

/// One column's returns: hits splatted into `marks`, free intervals passed to `free`. `azimuth`
/// is the column's `(sin, cos)` and `rows` every row's, as [`CameraTables`] holds them.
#[inline]
#[allow(clippy::too_many_arguments)]
fn column_returns(
    cfg: &O2mConfig,
    view: &PanoramaView,
    map_from_body: &Rigid2,
    u: usize,
    azimuth: (f32, f32),
    rows: &[(f32, f32)],
    marks: &mut Marks,
    mut free: impl FnMut((f64, f64)),
) {
    let cam = view.camera();
    let sensor = view.sensor_in_body();
    let depth = view.depth_m();
    // The same f32 operations as `Equirect::ray_in_camera`, so that points are bit-identical to
    // `points_from_panorama`'s.
    let (sa, ca) = azimuth;
    for (v, &(se, ce)) in rows.iter().enumerate() {
        let i = v * cam.width + u;
        let d = depth[i];
        if !is_return(d) {
            continue;
        }
        let point = Vec3::new(-sa * ce, se, -ca * ce) * d + sensor;
        let Some(con) = contribution(cfg, sensor, point) else { continue };
        if let Some(iv) = con.free {
            free(iv);
        }
        if con.hit.is_some() {
            let q = map_from_body.transform_point([point.x as f64, point.z as f64]);
            marks.mark_hit(&cfg.grid, q, con.hit, view.class_at(i));
        }
    }
}

/// The `sin_cos` of every column's azimuth and every row's elevation of one camera.
struct CameraTables {
    key: CameraKey,
    azimuth: Vec<(f32, f32)>,
    elevation: Vec<(f32, f32)>,
}

/// A camera, compared bit for bit (a NaN angle never matches, so it is never cached wrongly).
#[derive(Clone, Copy, PartialEq, Eq)]
struct CameraKey {
    width: usize,
    height: usize,
    top: u32,
    bottom: u32,
}

impl CameraKey {
    fn of(cam: &tlo2m_core::Equirect) -> Self {
        Self {
            width: cam.width,
            height: cam.height,
            top: cam.elev_top_rad.to_bits(),
            bottom: cam.elev_bottom_rad.to_bits(),
        }
    }
}

impl CameraTables {
    fn new(cam: &tlo2m_core::Equirect) -> Self {
        Self {
            key: CameraKey::of(cam),
            azimuth: (0..cam.width).map(|u| cam.azimuth_of(u as f32).sin_cos()).collect(),
            elevation: (0..cam.height).map(|v| cam.elevation_of(v as f32).sin_cos()).collect(),
        }
    }
}

/// Every grid cell as one panorama sees it (see [`PolarFrame`]), bucketed by column: the cells
/// of column `u` are `cells[starts[u]..starts[u + 1]]` at horizontal distances `dist[..]` (the
/// same range) from the sensor. It depends only on the grid, the camera's width, the sensor's
/// horizontal position and the pose, so a map built at the same pose (every `from_panorama`)
/// reuses it and the per-cell `atan2` and `sqrt` become a table walk.
struct PolarCache {
    key: PolarKey,
    starts: Vec<u32>,
    cells: Vec<u32>,
    dist: Vec<f64>,
}

/// What a [`PolarCache`] depends on, compared bit for bit.
#[derive(Clone, Copy, PartialEq, Eq)]
struct PolarKey {
    grid: LocalGrid,
    width: usize,
    sensor: [u64; 2],
    pose: [u64; 3],
    wedge: Option<[u64; 2]>,
}

impl PolarKey {
    fn of(grid: &LocalGrid, width: usize, sensor: Vec3, pose: &Se2, wedge: Option<Wedge>) -> Self {
        Self {
            grid: *grid,
            width,
            sensor: [(sensor.x as f64).to_bits(), (sensor.z as f64).to_bits()],
            pose: [pose.x.to_bits(), pose.z.to_bits(), pose.yaw.to_bits()],
            wedge: wedge.map(|w| [w.mid_rad.to_bits(), w.cos_sq.to_bits()]),
        }
    }
}

/// A sector of the sensor's azimuth, narrower than a half turn, that holds all its rays (a
/// pinhole camera's field of view with a margin): a [`PolarCache`] then keeps only the cells whose
/// centre lies in it, which spares the others their `atan2` and `sqrt`.
#[derive(Clone, Copy, PartialEq, Debug)]
pub(crate) struct Wedge {
    /// The middle azimuth, radians (to the left of ahead, as columns count).
    mid_rad: f64,
    /// Its direction in the body frame, `(−sin, −cos)` of the middle azimuth.
    mid_dir: [f64; 2],
    /// `cos²` of half its width (below a quarter turn).
    cos_sq: f64,
}

impl Wedge {
    /// The wedge `[lo, hi]` (radians, `hi − lo < π`); `None` when it is a half turn or wider.
    pub(crate) fn new(lo_rad: f64, hi_rad: f64) -> Option<Self> {
        let half = (hi_rad - lo_rad) / 2.0;
        (half.is_finite() && (0.0..std::f64::consts::FRAC_PI_2).contains(&half)).then(|| {
            let mid_rad = (lo_rad + hi_rad) / 2.0;
            let (s, c) = mid_rad.sin_cos();
            Self { mid_rad, mid_dir: [-s, -c], cos_sq: half.cos().powi(2) }
        })
    }

    /// Whether the body-frame offset `d` (squared length `s_sq`) points into the wedge.
    #[inline]
    fn holds(&self, d: [f64; 2], s_sq: f64) -> bool {
        // The direction of azimuth `a` is (−sin a, −cos a) (see `PolarFrame::column`).
        let dot = d[0] * self.mid_dir[0] + d[1] * self.mid_dir[1];
        dot >= 0.0 && dot * dot >= s_sq * self.cos_sq
    }
}

impl PolarCache {
    /// The cells of `grid` bucketed into `width` sectors; only those in `wedge`, when given.
    fn new(grid: &LocalGrid, width: usize, sensor: Vec3, map_from_body: &Se2, wedge: Option<Wedge>) -> Self {
        let polar = PolarFrame::new(width, sensor, map_from_body);
        let n = grid.len();
        let mut polar_cells: Vec<(u32, usize, f64)> = Vec::with_capacity(n);
        // Row by row (no division per cell), in index order.
        for r in 0..grid.height {
            for c in 0..grid.width {
                let (s_sq, d) = polar.distance_sq(grid.center(c, r));
                if wedge.is_some_and(|w| !w.holds(d, s_sq)) {
                    continue;
                }
                polar_cells.push(((r * grid.width + c) as u32, polar.column(d), s_sq.sqrt()));
            }
        }
        // A counting sort by column; cells keep their index order within a column.
        let mut starts = vec![0u32; width + 1];
        for &(_, u, _) in &polar_cells {
            starts[u + 1] += 1;
        }
        for u in 0..width {
            starts[u + 1] += starts[u];
        }
        let mut next = starts.clone();
        let mut cells = vec![0u32; polar_cells.len()];
        let mut dist = vec![0f64; polar_cells.len()];
        for &(i, u, s) in &polar_cells {
            let k = next[u] as usize;
            next[u] += 1;
            cells[k] = i;
            dist[k] = s;
        }
        Self { key: PolarKey::of(grid, width, sensor, map_from_body, wedge), starts, cells, dist }
    }

    /// Column `u`'s cells and their distances.
    #[inline]
    fn column(&self, u: usize) -> (&[u32], &[f64]) {
        let range = self.starts[u] as usize..self.starts[u + 1] as usize;
        (&self.cells[range.clone()], &self.dist[range])
    }
}

/// Reusable state of the fast panorama path: the marks, the camera's and the grid's geometry
/// tables, and the per-call interval buffers, so that a warm call allocates nothing and evaluates
/// no trigonometry per cell.
pub(crate) struct PanoramaScratch {
    pub(crate) marks: Marks,
    tables: Option<CameraTables>,
    polar: Option<PolarCache>,
    merged: Vec<(f64, f64)>,
    starts: Vec<usize>,
    column: Vec<(f64, f64)>,
}

impl PanoramaScratch {
    pub(crate) fn new() -> Self {
        Self {
            marks: Marks::new(0),
            tables: None,
            polar: None,
            merged: Vec::new(),
            starts: Vec::new(),
            column: Vec::new(),
        }
    }

    /// The fast path for panoramas, marking into `self.marks`. Every pixel of a column shares the
    /// column's azimuth, so a column is one beam of the textbook inverse range-sensor model
    /// (Thrun, Burgard & Fox, *Probabilistic Robotics*, Table 9.2), with the beam width of one
    /// column: a cell is seen free by column `u` when its centre lies in `u`'s azimuth sector and
    /// at a horizontal distance inside the union of the free intervals of `u`'s pixels. Marking
    /// the sector, not only the line of the column's centre, matters: beyond 1.2 m the 256
    /// columns are farther apart than a 5-cm cell, and lines would leave stripes of unknown
    /// between them. Hits are splatted per pixel at the return.
    ///
    /// Cost: one pass over the pixels, a merge of ≤ H intervals per column (a sort only when
    /// they do not all start at the same distance), and one distance test per cell of a column
    /// with free space, walking the cached [`PolarCache`] (built once per grid, camera and pose).
    pub(crate) fn mark_panorama(&mut self, cfg: &O2mConfig, view: &PanoramaView, map_from_body: &Se2) {
        let grid = cfg.grid;
        let cam = *view.camera();
        self.marks.reset(grid.len());
        if self.tables.as_ref().is_none_or(|t| t.key != CameraKey::of(&cam)) {
            self.tables = Some(CameraTables::new(&cam));
        }
        let Some(tables) = self.tables.as_ref() else { return };
        let rigid = Rigid2::new(map_from_body);
        // Merged intervals of column u: merged[starts[u]..starts[u + 1]], sorted and disjoint.
        let (merged, starts, column) = (&mut self.merged, &mut self.starts, &mut self.column);
        merged.clear();
        starts.clear();
        for (u, &azimuth) in tables.azimuth.iter().enumerate() {
            starts.push(merged.len());
            column.clear();
            let (mut a_min, mut a_max, mut b_max) = (f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
            column_returns(cfg, view, &rigid, u, azimuth, &tables.elevation, &mut self.marks, |iv| {
                column.push(iv);
                a_min = a_min.min(iv.0);
                a_max = a_max.max(iv.0);
                b_max = b_max.max(iv.1);
            });
            if column.is_empty() {
                continue;
            }
            if a_min == a_max {
                // The common case (a camera at the top of the band: every free part starts at
                // the agent): the union is one interval.
                merged.push((a_min, b_max));
                continue;
            }
            column.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
            let (mut a, mut b) = column[0];
            for &(x, y) in &column[1..] {
                if x <= b {
                    b = b.max(y);
                } else {
                    merged.push((a, b));
                    (a, b) = (x, y);
                }
            }
            merged.push((a, b));
        }
        starts.push(merged.len());
        if merged.is_empty() {
            return;
        }
        let sensor = view.sensor_in_body();
        let key = PolarKey::of(&grid, cam.width, sensor, map_from_body, None);
        if self.polar.as_ref().is_none_or(|p| p.key != key) {
            self.polar = Some(PolarCache::new(&grid, cam.width, sensor, map_from_body, None));
        }
        let Some(polar) = self.polar.as_ref() else { return };
        let words = &mut self.marks.cells;
        for u in 0..cam.width {
            let ivs = &merged[starts[u]..starts[u + 1]];
            let (cells, dist) = polar.column(u);
            match *ivs {
                [] => {}
                [(a, b)] => {
                    for (&i, &s) in cells.iter().zip(dist) {
                        words[i as usize] |= FREE * u32::from(a <= s && s <= b);
                    }
                }
                _ => {
                    for (&i, &s) in cells.iter().zip(dist) {
                        if ivs.iter().any(|&(a, b)| a <= s && s <= b) {
                            words[i as usize] |= FREE;
                        }
                    }
                }
            }
        }
    }
}

/// The slow, obvious reference of [`PanoramaScratch::mark_panorama`]: every pixel's free interval
/// tested against every cell of the grid on its own (no merging, no cache).
pub(crate) fn marks_from_panorama_reference(
    cfg: &O2mConfig,
    view: &PanoramaView,
    map_from_body: &Se2,
) -> Marks {
    let grid = cfg.grid;
    let cam = *view.camera();
    let mut marks = Marks::new(grid.len());
    let tables = CameraTables::new(&cam);
    let polar = PolarFrame::new(cam.width, view.sensor_in_body(), map_from_body);
    let cells: Vec<(usize, f64)> = (0..grid.len())
        .map(|i| {
            let (s_sq, d) = polar.distance_sq(grid.center(i % grid.width, i / grid.width));
            (polar.column(d), s_sq.sqrt())
        })
        .collect();
    let mut pixel_intervals = Vec::new();
    let rigid = Rigid2::new(map_from_body);
    for u in 0..cam.width {
        pixel_intervals.clear();
        column_returns(cfg, view, &rigid, u, tables.azimuth[u], &tables.elevation, &mut marks, |iv| {
            pixel_intervals.push(iv)
        });
        for &(a, b) in &pixel_intervals {
            for (i, &(cu, s)) in cells.iter().enumerate() {
                if cu == u && a <= s && s <= b {
                    marks.mark(i, FREE);
                }
            }
        }
    }
    marks
}

#[cfg(test)]
mod tests {
    use super::*;
    use tlo2m_core::Rng;

    /// The obvious reference of `trace_segment`: sample the segment finely and collect cells,
    /// which must all be among the traced ones (the trace may add corner cells the samples skip).
    #[test]
    fn seeded_trace_covers_dense_samples_and_stays_on_the_segment() {
        let grid = LocalGrid::new(40, 30, 0.05);
        let mut rng = Rng::new(5);
        for _ in 0..500 {
            let origin = [rng.uniform(-1.5, 1.5), rng.uniform(-1.2, 1.2)];
            let a = rng.uniform(-3.2, 3.2);
            let dir = [a.cos(), a.sin()];
            let (t0, t1) = (rng.uniform(0.0, 0.5), rng.uniform(0.5, 3.0));
            let mut traced = Vec::new();
            trace_segment(&grid, origin, dir, t0, t1, |i| traced.push(i));
            let mut sorted = traced.clone();
            sorted.sort_unstable();
            sorted.dedup();
            assert_eq!(sorted.len(), traced.len(), "a cell visited twice");
            let steps = 4000;
            for k in 0..=steps {
                let t = t0 + (t1 - t0) * k as f64 / steps as f64;
                if let Some((c, r)) = grid.cell_of(origin[0] + dir[0] * t, origin[1] + dir[1] * t) {
                    assert!(
                        traced.contains(&(r * grid.width + c)),
                        "sample {t} of {origin:?} {dir:?} missed"
                    );
                }
            }
            // Each traced cell comes within a float epsilon of the segment.
            for &i in &traced {
                let (c, r) = (i % grid.width, i / grid.width);
                let (cx, cz) = grid.center(c, r);
                let half = grid.cell_m() / 2.0 + 1e-9;
                // Distance from the cell's box to the segment, by sampling the segment.
                let near = (0..=steps).any(|k| {
                    let t = t0 + (t1 - t0) * k as f64 / steps as f64;
                    let (x, z) = (origin[0] + dir[0] * t, origin[1] + dir[1] * t);
                    (x - cx).abs() <= half + 1e-3 && (z - cz).abs() <= half + 1e-3
                });
                assert!(near, "cell {c},{r} is off the segment");
            }
        }
    }

    #[test]
    fn trace_outside_the_grid_and_degenerate_inputs() {
        let grid = LocalGrid::new(10, 10, 0.1);
        let mut n = 0;
        // Starts outside, enters, leaves.
        trace_segment(&grid, [-2.0, 0.05], [1.0, 0.0], 0.0, 4.0, |_| n += 1);
        assert_eq!(n, 10);
        n = 0;
        trace_segment(&grid, [-2.0, 0.05], [-1.0, 0.0], 0.0, 4.0, |_| n += 1);
        assert_eq!(n, 0);
        trace_segment(&grid, [0.0, 0.0], [f64::NAN, 0.0], 0.0, 1.0, |_| n += 1);
        trace_segment(&grid, [0.0, 0.0], [0.0, 0.0], 0.0, 1.0, |_| n += 1);
        trace_segment(&grid, [f64::INFINITY, 0.0], [1.0, 0.0], 0.0, 1.0, |_| n += 1);
        assert_eq!(n, 0);
        // An unbounded segment stops at the grid's edge.
        trace_segment(&grid, [0.0, 0.0], [1.0, 0.0], 0.0, f64::INFINITY, |_| n += 1);
        assert_eq!(n, 5);
    }

    #[test]
    fn seeded_fast_atan2_is_within_1e7() {
        let mut rng = Rng::new(6);
        for _ in 0..100_000 {
            let (y, x) = (rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0));
            assert!((fast_atan2(y, x) - y.atan2(x)).abs() < 1e-7, "{y} {x}");
        }
        for (y, x) in [(0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0), (1.0, 1.0), (-1.0, -1.0)] {
            assert!((fast_atan2(y, x) - f64::atan2(y, x)).abs() < 1e-7);
        }
        assert_eq!(fast_atan2(0.0, 0.0), 0.0);
    }

    #[test]
    fn seeded_round_to_i64_is_round() {
        let mut rng = Rng::new(7);
        let edges = [0.5, -0.5, 1.5, -1.5, 2.5, 0.49999999999999994, -0.49999999999999994, 0.0, -0.0, 127.5];
        let randoms = (0..100_000).map(|_| rng.uniform(-200.0, 200.0));
        for y in edges.into_iter().chain(randoms) {
            assert_eq!(round_to_i64(y), y.round() as i64, "{y}");
        }
        assert_eq!(round_to_i64(f64::NAN), 0);
    }

    /// The early exit of `contribution` (a segment leaving the band's side it starts on) is one
    /// that `band_interval` agrees with, steep, flat and degenerate slopes included.
    #[test]
    fn seeded_segments_leaving_the_band_have_no_interval() {
        let mut rng = Rng::new(8);
        let (lo, hi) = (0.1, 0.88);
        for k in 0..200_000 {
            let y0 = match k % 4 {
                0 => hi,
                1 => lo,
                _ => rng.uniform(-0.5, 1.5),
            };
            let dy = match k % 5 {
                0 => rng.uniform(-1e-300, 1e-300),
                _ => rng.uniform(-3.0, 3.0),
            };
            let len = if k % 7 == 0 { 0.0 } else { rng.uniform(0.0, 5.0) };
            if (dy > 0.0 && y0 >= hi) || (dy < 0.0 && y0 <= lo) {
                assert_eq!(band_interval(y0, dy, len, lo, hi), None, "{y0} {dy} {len}");
            }
        }
    }

    #[test]
    fn band_interval_cases() {
        // Camera at the band's top looking down at the floor 2 m away: in band for 2·(0.78/0.88).
        let (a, b) = band_interval(0.88, -0.88, 2.0, 0.1, 0.88).unwrap();
        assert!(a == 0.0 && (b - 2.0 * 0.78 / 0.88).abs() < 1e-12);
        // Looking up from the band's top: nothing.
        assert_eq!(band_interval(0.88, 0.5, 2.0, 0.1, 0.88), None);
        // A low camera looking up through the band.
        let (a, b) = band_interval(0.0, 2.0, 2.0, 0.1, 0.88).unwrap();
        assert!((a - 0.1).abs() < 1e-12 && (b - 0.88).abs() < 1e-12);
        assert_eq!(band_interval(0.5, 0.0, 1.0, 0.1, 0.88), Some((0.0, 1.0)));
        assert_eq!(band_interval(0.5, 0.0, 0.0, 0.1, 0.88), None);
    }
}

#[cfg(test)]
mod timing {
    use super::*;
    use std::time::{Duration, Instant};

    /// The fastest of `n` runs of `f`: its own duration when it returns one (to time a part).
    fn fastest<R: Timed>(n: usize, mut f: impl FnMut() -> R) -> Duration {
        (0..n)
            .map(|_| {
                let t = Instant::now();
                f().or(t.elapsed())
            })
            .min()
            .unwrap()
    }

    trait Timed {
        fn or(self, whole: Duration) -> Duration;
    }
    impl Timed for () {
        fn or(self, whole: Duration) -> Duration {
            whole
        }
    }
    impl Timed for Duration {
        fn or(self, _: Duration) -> Duration {
            self
        }
    }

    /// `cargo test --release -p tlo2m-mapping --lib stage_timing -- --ignored --nocapture`
    #[test]
    #[ignore]
    fn stage_timing() {
        let cam = tlo2m_core::Equirect::default();
        let mut depth = vec![0f32; cam.width * cam.height];
        for v in 0..cam.height {
            for u in 0..cam.width {
                let d = cam.ray_at_pixel(u, v);
                let t = (2.5 / d.x.hypot(d.z)).min(if d.y < 0.0 { 0.88 / -d.y } else { 1.62 / d.y });
                depth[v * cam.width + u] = t;
            }
        }
        let view = PanoramaView::new(&depth, &[], cam, 0.88).unwrap();
        let cfg = O2mConfig::default();
        let n = 500;
        let mut scratch = PanoramaScratch::new();
        let mut map = O2m::new(cfg).unwrap();
        let marks = fastest(n, || {
            scratch.mark_panorama(&cfg, &view, &Se2::IDENTITY);
            scratch.marks.cells.fill(0);
        });
        let apply = fastest(n, || {
            scratch.mark_panorama(&cfg, &view, &Se2::IDENTITY);
            let t = Instant::now();
            scratch.marks.apply(&mut map);
            std::hint::black_box(&map);
            t.elapsed()
        });
        let cold = fastest(20, || {
            let mut fresh = PanoramaScratch::new();
            fresh.mark_panorama(&cfg, &view, &Se2::IDENTITY);
            std::hint::black_box(&fresh.marks.cells);
        });
        let total = fastest(n, || {
            std::hint::black_box(O2m::from_panorama(cfg, &view).unwrap());
        });
        eprintln!(
            "fastest of {n}: marks {marks:?}, apply {apply:?}, marks with a cold cache {cold:?}, whole O2M {total:?}"
        );
    }
}
