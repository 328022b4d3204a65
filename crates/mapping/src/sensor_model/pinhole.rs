//! The inverse sensor model for pinhole images (narrow field of view, z-depth): the panorama
//! path's beam model with the camera's azimuth cut into sectors about one pixel wide.
//!
//! A panorama's columns are beams of one azimuth each. A pinhole's columns are not (a tilted
//! camera's column sweeps azimuth from top to bottom, and even a level one's columns are not
//! evenly spaced), so the azimuth circle is cut into `N` equal sectors, `N` chosen so that a sector
//! is at least as wide as the largest azimuth step between neighbouring pixels (rays within 60° of
//! the horizon): every sector inside the field of view holds rays, and a cell is seen free when
//! its centre lies in a sector and at a horizontal distance inside the union of the free intervals
//! of that sector's pixels. The outer pixels of a row also give their interval to the sector of
//! the image's edge (their beams reach half a pixel beyond their centres), so that views side by
//! side leave no seam of unknown cells between them. Hits are splatted per pixel at the return,
//! as for panoramas, and the per-return rules (obstacle band, floor, range clip, the margin before
//! an obstacle) are the same.
//!
//! Per pixel the fast path ([`PinholeScratch::mark_pinhole`]) reads one depth, one sector and one
//! horizontal scale from tables built once per camera and mount ([`PinholeTables`]), computes its
//! hit cell and free interval in a branch-free pass over the row (`PixelModel::row_pass`, `f32`,
//! which the compiler vectorises), then merges the interval into the running interval of its
//! image column while both stay in one sector and overlap; only where a run breaks is an interval
//! handed to the sector's cells (from the [`PolarCache`], built once per grid, sector count and
//! pose, and only for the cells inside the camera's field of view). Its oracle is
//! [`marks_from_pinhole_reference`], which tests every pixel's interval against every cell and
//! which it equals exactly (both use `PixelModel::row_pass` for the per-pixel arithmetic).

use super::geometry::{fast_atan2, round_to_i64};
use super::marks::{FREE, Marks, OCCUPIED, SEEN, obstacle_margin_m};
use super::polar::{PolarCache, PolarFrame, PolarKey, Wedge};
use crate::config::O2mConfig;
use crate::points::PinholeView;
use tlo2m_core::{ObjectClass, Pinhole, Se2};

/// The camera and mount a [`PinholeTables`] was built for, compared bit for bit.
#[derive(Clone, Copy, PartialEq, Eq)]
struct TablesKey {
    width: usize,
    height: usize,
    intrinsics: [u32; 4],
    mount: [u32; 2],
}

impl TablesKey {
    fn of(view: &PinholeView) -> Self {
        let (c, m) = (view.camera(), view.mount());
        Self {
            width: c.width,
            height: c.height,
            intrinsics: [c.fx.to_bits(), c.fy.to_bits(), c.cx.to_bits(), c.cy.to_bits()],
            mount: [m.height_m.to_bits(), m.pitch_rad.to_bits()],
        }
    }
}

/// The body-frame geometry of every pixel's ray per metre of z-depth. The ray of pixel (i, j) is
/// `(x_i, y_j, z_j)`: a pitch about the body's X axis keeps x per column and mixes y and z per row.
pub(crate) struct PinholeTables {
    key: TablesKey,
    /// Sectors of the azimuth circle.
    sectors: usize,
    /// Per column: body x per metre of z-depth, `(i + ½ − cx) / fx`.
    col_x: Vec<f64>,
    /// Per row: body y and z per metre of z-depth, and `yn²` (`|ray|² = x² + yn² + 1`).
    rows: Vec<RowRay>,
    /// Per pixel: horizontal distance per metre of z-depth, `hypot(x_i, z_j)`.
    horizontal: Vec<f32>,
    /// Per pixel: the sector of its azimuth.
    sector: Vec<u16>,
    /// Per row: the sectors of the image's left and right edges (pixel edges, half a pixel beyond
    /// the outer pixels' centres), which the outer pixels' beams reach.
    edge_sectors: Vec<(u16, u16)>,
    /// The azimuths of all pixels with two sectors' margin, when narrower than a half turn.
    wedge: Option<Wedge>,
}

#[derive(Clone, Copy)]
struct RowRay {
    y: f64,
    z: f64,
    yn_sq: f64,
}

impl PinholeTables {
    fn new(camera: &Pinhole, pitch_rad: f32, key: TablesKey) -> Self {
        let (s, c) = (pitch_rad as f64).sin_cos();
        let col_x: Vec<f64> =
            (0..camera.width).map(|i| (i as f64 + 0.5 - camera.cx as f64) / camera.fx as f64).collect();
        let rows: Vec<RowRay> = (0..camera.height)
            .map(|j| {
                let yn = (j as f64 + 0.5 - camera.cy as f64) / camera.fy as f64;
                // The camera-frame ray (x, −yn, −1) turned by the pitch about X (`PinholeMount`).
                RowRay { y: -yn * c + s, z: -yn * s - c, yn_sq: yn * yn }
            })
            .collect();
        // The sector width: the largest azimuth step between neighbouring pixels of a row, over
        // the rows within 60° of the horizon at the principal column (others are too steep to
        // matter far away); one pixel at the principal point if no row qualifies.
        let azimuth = |x: f64, z: f64| fast_atan2(-x, -z);
        let mut step: f64 = 0.0;
        let sin60 = 60f64.to_radians().sin();
        for r in &rows {
            let n = (r.yn_sq + 1.0).sqrt();
            if r.z >= 0.0 || r.y.abs() > sin60 * n {
                continue;
            }
            for pair in col_x.windows(2) {
                step = step.max((azimuth(pair[1], r.z) - azimuth(pair[0], r.z)).abs());
            }
        }
        if !(step > 0.0 && step.is_finite()) {
            step = 1.0 / camera.fx.max(1e-3) as f64;
        }
        let sectors = ((std::f64::consts::TAU / step).floor() as usize).clamp(1, u16::MAX as usize);
        let per_rad = sectors as f64 / std::f64::consts::TAU;
        let n = camera.width * camera.height;
        let (mut horizontal, mut sector) = (Vec::with_capacity(n), Vec::with_capacity(n));
        // The pixels' azimuths relative to the principal ray's, unwrapped, for the wedge.
        let axis = azimuth(0.0, -(c));
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for r in &rows {
            for &x in &col_x {
                let h = x.hypot(r.z);
                horizontal.push(h as f32);
                let az = azimuth(x, r.z);
                sector.push(round_to_i64(az * per_rad).rem_euclid(sectors as i64) as u16);
                if h > 0.0 {
                    let rel = tlo2m_core::wrap_angle(az - axis);
                    (lo, hi) = (lo.min(rel), hi.max(rel));
                }
            }
        }
        let margin = 2.0 * std::f64::consts::TAU / sectors as f64;
        let wedge = Wedge::new(axis + lo - margin, axis + hi + margin);
        let sector_of =
            |x: f64, z: f64| round_to_i64(azimuth(x, z) * per_rad).rem_euclid(sectors as i64) as u16;
        let (x_left, x_right) = (
            -camera.cx as f64 / camera.fx as f64,
            (camera.width as f64 - camera.cx as f64) / camera.fx as f64,
        );
        let edge_sectors = rows.iter().map(|r| (sector_of(x_left, r.z), sector_of(x_right, r.z))).collect();
        Self { key, sectors, col_x, rows, horizontal, sector, edge_sectors, wedge }
    }
}

/// The per-row constants of the per-pixel arithmetic (config and pose included).
#[derive(Clone, Copy)]
struct RowBand {
    /// Body y per metre of z-depth.
    y: f32,
    /// `|ray|² − x²` per metre of z-depth: `yn² + 1`.
    norm_sq: f32,
    /// The ray is in the obstacle band for horizontal distances in `[ka·h, kb·h]` (h: the pixel's
    /// horizontal scale); `kb ≤ ka` when no pixel of the row can be.
    ka: f32,
    kb: f32,
    /// The row's part of the hit's map cell coordinates per metre of z-depth (see [`ColRay`]).
    u: f32,
    v: f32,
}

/// The per-column constants: `x²`, and the column's part of the hit's map cell coordinates per
/// metre of z-depth. A hit at z-depth `d` lies in the map at continuous cell coordinates
/// `(tu + d·(col.u + row.u), tv + d·(col.v + row.v))`: the body point `(d·x, d·z)` turned and
/// shifted by the pose and scaled to cells, with the pose's rotation and the cell size folded in.
#[derive(Clone, Copy)]
struct ColRay {
    x_sq: f32,
    u: f32,
    v: f32,
}

/// The per-call constants of the per-pixel arithmetic, in `f32` (four pixels per SSE register;
/// cell coordinates below 2¹⁶ keep a resolution far below a millimetre).
struct PixelModel {
    y0: f32,
    lo: f32,
    hi: f32,
    max_range: f32,
    max_range_sq: f32,
    margin: f32,
    /// The pose's translation in cell coordinates.
    tu: f32,
    tv: f32,
    grid_w: f32,
    grid_h: f32,
    /// The pose's rotation scaled to cells per metre: (cos, sin) / cell.
    rot: (f64, f64),
    /// Per class id: its mark bit (0 for 0 and ids above 14).
    class_bits: [u32; 256],
}

/// What pass A leaves for each pixel of a row: its hit cell's column (`u32::MAX`: no hit) and
/// row with its bits (without the class), and its free interval (`b = −∞`: none). The flat index
/// is taken in pass B: SSE2 has no 32-bit vector multiply.
#[derive(Default)]
struct RowMarks {
    cell_col: Vec<u32>,
    cell_row: Vec<u32>,
    bits: Vec<u32>,
    a: Vec<f32>,
    b: Vec<f32>,
}

impl RowMarks {
    fn resize(&mut self, width: usize) {
        self.cell_col.resize(width, u32::MAX);
        self.cell_row.resize(width, 0);
        self.bits.resize(width, 0);
        self.a.resize(width, 0.0);
        self.b.resize(width, f32::NEG_INFINITY);
    }
}

#[inline(always)]
fn min_f32(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}

/// Largest grid side the fast path marks cells on: [`floor_small`]'s range.
const MAX_GRID_SIDE: usize = 1 << 22;

/// `⌊x⌋` as an integer for `0 ≤ x < 2²²`, anything for other `x` (no panic), in float operations
/// only: `x + 2²³` rounds `x` to an integer exactly, one is taken off where that rounded up, and
/// the integer is read from the mantissa. Rust's saturating `as` casts do not vectorise on x86-64;
/// this does.
#[inline(always)]
fn floor_small(x: f32) -> u32 {
    const MAGIC: f32 = 8_388_608.0; // 2²³
    let r = (x + MAGIC) - MAGIC;
    let f = if r > x { r - 1.0 } else { r };
    (f + MAGIC).to_bits().wrapping_sub(MAGIC.to_bits())
}

impl PixelModel {
    fn new(cfg: &O2mConfig, view: &PinholeView, map_from_body: &Se2) -> Self {
        let grid = cfg.grid;
        let inv = 1000.0 / grid.cell_mm as f64;
        let mut class_bits = [0u32; 256];
        for c in ObjectClass::ALL {
            class_bits[c.id() as usize] = 1 << c.index();
        }
        let (s, c) = map_from_body.yaw.sin_cos();
        Self {
            y0: view.mount().height_m,
            lo: cfg.obstacle_min_height_m,
            hi: cfg.obstacle_max_height_m,
            max_range: cfg.max_range_m,
            max_range_sq: cfg.max_range_m * cfg.max_range_m,
            margin: obstacle_margin_m(cfg) as f32,
            tu: (map_from_body.x * inv + grid.width as f64 / 2.0) as f32,
            tv: (map_from_body.z * inv + grid.height as f64 / 2.0) as f32,
            grid_w: grid.width.min(MAX_GRID_SIDE) as f32,
            grid_h: grid.height.min(MAX_GRID_SIDE) as f32,
            rot: (c * inv, s * inv),
            class_bits,
        }
    }

    fn row(&self, ray: RowRay) -> RowBand {
        let (y0, lo, hi) = (self.y0 as f64, self.lo as f64, self.hi as f64);
        let (ka, kb) = if ray.y == 0.0 {
            if (lo..=hi).contains(&y0) { (0.0, f64::INFINITY) } else { (1.0, -1.0) }
        } else {
            let k_lo = (lo - y0) / ray.y;
            let k_hi = (hi - y0) / ray.y;
            (k_lo.min(k_hi).max(0.0), k_lo.max(k_hi))
        };
        let (c, s) = self.rot;
        // `Se2::rotate` of (0, z): (z·sin, z·cos).
        RowBand {
            y: ray.y as f32,
            norm_sq: (ray.yn_sq + 1.0) as f32,
            ka: ka as f32,
            kb: kb as f32,
            u: (ray.z * s) as f32,
            v: (ray.z * c) as f32,
        }
    }

    fn col(&self, x: f64) -> ColRay {
        let (c, s) = self.rot;
        // `Se2::rotate` of (x, 0): (x·cos, −x·sin).
        ColRay { x_sq: (x * x) as f32, u: (x * c) as f32, v: (-x * s) as f32 }
    }

    /// Pass A of one row: for every pixel with z-depth `d` and horizontal scale `h`, the rules of
    /// `contribution` for a return in the per-row form (range `d·|ray|`, height `y0 + d·ray.y`,
    /// horizontal length `d·h`): its hit cell and bits, and its free interval. Without branches,
    /// so that it vectorises; depths that are not returns (0, negative, NaN, infinite) get neither.
    #[inline(always)]
    fn row_pass(
        &self,
        row: &RowBand,
        cols: &[ColRay],
        depth: &[f32],
        horizontal: &[f32],
        out: &mut RowMarks,
    ) {
        let cells = out.cell_col.iter_mut().zip(out.cell_row.iter_mut());
        let outs = cells.zip(out.bits.iter_mut()).zip(out.a.iter_mut().zip(out.b.iter_mut()));
        let ins = depth.iter().zip(horizontal).zip(cols);
        for (((&d, &h), col), (((cell_col, cell_row), bits), (a_out, b_out))) in ins.zip(outs) {
            let valid = (d > 0.0) & (d < f32::INFINITY);
            let norm_sq = col.x_sq + row.norm_sq;
            let clipped = d * d * norm_sq > self.max_range_sq;
            let y = self.y0 + d * row.y;
            let floor = y < self.lo;
            let obstacle = !floor & (y <= self.hi);
            let u = self.tu + d * (col.u + row.u);
            let v = self.tv + d * (col.v + row.v);
            // `floor(u) ∈ [0, W)` tested as `u ∈ [0, W)` and taken by truncation (`cell_index`).
            let inside = (u >= 0.0) & (v >= 0.0) & (u < self.grid_w) & (v < self.grid_h);
            *cell_col = if valid & !clipped & inside { floor_small(u) } else { u32::MAX };
            *cell_row = floor_small(v);
            *bits = SEEN | (FREE * u32::from(floor)) | (OCCUPIED * u32::from(obstacle));
            let len = if clipped { self.max_range * h / norm_sq.sqrt() } else { d * h };
            let a = row.ka * h;
            let b = min_f32(row.kb * h, len);
            let b = if obstacle & !clipped { min_f32(b, len - self.margin) } else { b };
            *a_out = a;
            *b_out = if valid & (h > 0.0) & (b > a) { b } else { f32::NEG_INFINITY };
        }
    }
}

/// Reusable state of the pinhole fast path: the marks, the camera tables, the grid's polar cache
/// and the per-column runs.
pub(crate) struct PinholeScratch {
    pub(crate) marks: Marks,
    tables: Option<PinholeTables>,
    polar: Option<PolarCache>,
    /// Per image column: the sector of its running interval (`u32::MAX`: none) and the interval.
    run_sector: Vec<u32>,
    run: Vec<(f32, f32)>,
    /// Intervals handed to sectors: (sector, a, b).
    flushed: Vec<(u32, f32, f32)>,
    cols: Vec<ColRay>,
    row: RowMarks,
}

impl PinholeScratch {
    pub(crate) fn new() -> Self {
        Self {
            marks: Marks::new(0),
            tables: None,
            polar: None,
            run_sector: Vec::new(),
            run: Vec::new(),
            flushed: Vec::new(),
            cols: Vec::new(),
            row: RowMarks::default(),
        }
    }

    /// The fast path, marking into `self.marks` (see the module docs).
    pub(crate) fn mark_pinhole(&mut self, cfg: &O2mConfig, view: &PinholeView, map_from_body: &Se2) {
        let grid = cfg.grid;
        self.marks.reset(grid.len());
        let model = PixelModel::new(cfg, view, map_from_body);
        let width = view.camera().width;
        let key = TablesKey::of(view);
        if self.tables.as_ref().is_none_or(|t| t.key != key) {
            self.tables = Some(PinholeTables::new(view.camera(), view.mount().pitch_rad, key));
        }
        let Some(tables) = self.tables.as_ref() else { return };
        let (run_sector, run, flushed, cols, out) =
            (&mut self.run_sector, &mut self.run, &mut self.flushed, &mut self.cols, &mut self.row);
        run_sector.clear();
        run_sector.resize(width, u32::MAX);
        run.clear();
        run.resize(width, (0.0, 0.0));
        flushed.clear();
        cols.clear();
        cols.extend(tables.col_x.iter().map(|&x| model.col(x)));
        out.resize(width);
        let depth = view.depth_m();
        let semantic = view.semantic();
        let words = &mut self.marks.cells;
        for (j, &ray) in tables.rows.iter().enumerate() {
            let row = model.row(ray);
            let range = j * width..(j + 1) * width;
            model.row_pass(&row, cols, &depth[range.clone()], &tables.horizontal[range.clone()], out);
            // Pass B: hits into the marks, free intervals into the runs of their columns.
            let classes = semantic.get(range.clone());
            for (i, (&c, &r)) in out.cell_col.iter().zip(&out.cell_row).enumerate() {
                if c != u32::MAX {
                    let class = classes.map_or(0, |cl| model.class_bits[cl[i] as usize]);
                    words[r as usize * grid.width + c as usize] |= out.bits[i] | class;
                }
            }
            if row.kb <= row.ka {
                continue; // no pixel of this row passes through the band
            }
            let sectors = &tables.sector[range];
            for (i, (&a, &b)) in out.a.iter().zip(&out.b).enumerate() {
                if b == f32::NEG_INFINITY {
                    continue;
                }
                let sec = sectors[i] as u32;
                if i == 0 || i + 1 == width {
                    // An outer pixel's beam also reaches the image edge's sector.
                    let (left, right) = tables.edge_sectors[j];
                    let edge = if i == 0 { left } else { right } as u32;
                    if edge != sec {
                        flushed.push((edge, a, b));
                    }
                }
                let (ra, rb) = run[i];
                if run_sector[i] == sec && a <= rb && ra <= b {
                    run[i] = (min_f32(ra, a), if rb < b { b } else { rb });
                } else {
                    if run_sector[i] != u32::MAX {
                        flushed.push((run_sector[i], ra, rb));
                    }
                    run_sector[i] = sec;
                    run[i] = (a, b);
                }
            }
        }
        for (&sec, &(a, b)) in run_sector.iter().zip(run.iter()) {
            if sec != u32::MAX {
                flushed.push((sec, a, b));
            }
        }
        if flushed.is_empty() {
            return;
        }
        let sensor = view.sensor_in_body();
        let key = PolarKey::of(&grid, tables.sectors, sensor, map_from_body, tables.wedge);
        if self.polar.as_ref().is_none_or(|p| p.key != key) {
            self.polar = Some(PolarCache::new(&grid, tables.sectors, sensor, map_from_body, tables.wedge));
        }
        let Some(polar) = self.polar.as_ref() else { return };
        for &(sec, a, b) in flushed.iter() {
            let (a, b) = (a as f64, b as f64);
            let (cells, dist) = polar.column(sec as usize);
            for (&i, &s) in cells.iter().zip(dist) {
                words[i as usize] |= FREE * u32::from(a <= s && s <= b);
            }
        }
    }
}

/// The slow, obvious reference of [`PinholeScratch::mark_pinhole`]: every pixel's free interval
/// tested against every cell of the grid on its own (no runs, no cache).
pub(crate) fn marks_from_pinhole_reference(
    cfg: &O2mConfig,
    view: &PinholeView,
    map_from_body: &Se2,
) -> Marks {
    let grid = cfg.grid;
    let mut marks = Marks::new(grid.len());
    let tables = PinholeTables::new(view.camera(), view.mount().pitch_rad, TablesKey::of(view));
    let model = PixelModel::new(cfg, view, map_from_body);
    let polar = PolarFrame::new(tables.sectors, view.sensor_in_body(), map_from_body);
    let cells: Vec<(usize, f64)> = (0..grid.len())
        .map(|i| {
            let (s_sq, d) = polar.distance_sq(grid.center(i % grid.width, i / grid.width));
            (polar.column(d), s_sq.sqrt())
        })
        .collect();
    let width = view.camera().width;
    let cols: Vec<ColRay> = tables.col_x.iter().map(|&x| model.col(x)).collect();
    let mut out = RowMarks::default();
    out.resize(width);
    for (j, &ray) in tables.rows.iter().enumerate() {
        let row = model.row(ray);
        let range = j * width..(j + 1) * width;
        model.row_pass(
            &row,
            &cols,
            &view.depth_m()[range.clone()],
            &tables.horizontal[range.clone()],
            &mut out,
        );
        for i in 0..width {
            let k = j * width + i;
            if out.cell_col[i] != u32::MAX {
                let class = model.class_bits[view.semantic().get(k).copied().unwrap_or(0) as usize];
                let cell = out.cell_row[i] as usize * grid.width + out.cell_col[i] as usize;
                marks.cells[cell] |= out.bits[i] | class;
            }
            let (a, b) = (out.a[i] as f64, out.b[i] as f64);
            if b == f64::NEG_INFINITY {
                continue;
            }
            let sec = tables.sector[k] as usize;
            let (left, right) = tables.edge_sectors[j];
            let edge = if i == 0 {
                left as usize
            } else if i + 1 == width {
                right as usize
            } else {
                sec
            };
            for (c, &(cu, s)) in cells.iter().enumerate() {
                if (cu == sec || cu == edge) && a <= s && s <= b {
                    marks.mark(c, FREE);
                }
            }
        }
    }
    marks
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::points::PinholeMount;

    #[test]
    fn seeded_floor_small_is_floor() {
        let mut rng = tlo2m_core::Rng::new(75);
        let edges = [0.0f32, 0.5, 0.999_999_94, 1.0, 1.5, 2.5, 127.0, 127.999_99, 4_194_303.5];
        for x in edges.into_iter().chain((0..100_000).map(|_| rng.uniform(0.0, 300.0) as f32)) {
            assert_eq!(floor_small(x), x.floor() as u32, "{x}");
        }
        // Anything outside the range gives some number, never a panic.
        for x in [-1.0f32, f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 1e30] {
            let _ = floor_small(x);
        }
    }

    #[test]
    fn sectors_are_about_a_pixel_wide_and_every_one_in_view_holds_rays() {
        let cam = Pinhole { width: 640, height: 480, fx: 525.0, fy: 525.0, cx: 319.5, cy: 239.5 };
        for pitch in [0.0f32, -0.4, 0.3] {
            let depth = vec![1.0f32; cam.width * cam.height];
            let view =
                PinholeView::new(&depth, &[], cam, PinholeMount { height_m: 1.0, pitch_rad: pitch }).unwrap();
            let t = PinholeTables::new(&cam, pitch, TablesKey::of(&view));
            // About 2π · fx sectors for a level camera, fewer when tilted.
            let level = (std::f64::consts::TAU * 525.0) as usize;
            assert!(
                t.sectors <= level + 2 && t.sectors as f64 >= 0.7 * level as f64,
                "{pitch}: {}",
                t.sectors
            );
            // Every sector between the extreme azimuths of the middle row holds a pixel (sectors
            // counted from straight ahead, negative to the right).
            let n = t.sectors as i64;
            let signed = |s: u16| if s as i64 > n / 2 { s as i64 - n } else { s as i64 };
            let mid: Vec<i64> = t.sector[240 * 640..241 * 640].iter().map(|&s| signed(s)).collect();
            let (lo, hi) = (*mid.iter().min().unwrap(), *mid.iter().max().unwrap());
            assert!(hi > 0 && lo < 0 && hi - lo < n / 2, "{pitch}: {lo}..{hi}");
            let mut seen = vec![false; t.sectors];
            t.sector.iter().for_each(|&s| seen[s as usize] = true);
            assert!((lo..=hi).all(|s| seen[s.rem_euclid(n) as usize]), "{pitch}: a sector without rays");
        }
    }
}
