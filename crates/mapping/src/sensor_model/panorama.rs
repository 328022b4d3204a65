//! The inverse sensor model for panoramas: the fast path ([`PanoramaScratch::mark_panorama`]),
//! every column one beam of the textbook inverse range-sensor model, and its slow, obvious
//! reference ([`marks_from_panorama_reference`]), which it equals exactly.

use super::geometry::Rigid2;
use super::marks::{FREE, Marks, contribution};
use super::polar::{PolarCache, PolarFrame, PolarKey};
use crate::config::O2mConfig;
use crate::points::{PanoramaView, is_return};
use glam::Vec3;
use tlo2m_core::Se2;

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
