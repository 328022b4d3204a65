//! The grid as a sensor sees it, shared by the panorama and the pinhole paths: each cell's column
//! (azimuth sector) and horizontal distance from the sensor ([`PolarFrame`]), cached per grid,
//! sector count and pose ([`PolarCache`]), optionally only inside a [`Wedge`] of azimuth.

use super::geometry::{Rigid2, fast_atan2, round_to_i64};
use glam::Vec3;
use tlo2m_core::{LocalGrid, Se2};

/// Where a cell's centre lies as the panorama sees it: the column whose azimuth sector holds it
/// and its horizontal distance from the sensor, metres. Shared by the fast path and its reference,
/// so that both decide every cell with the same arithmetic.
pub(super) struct PolarFrame {
    body_from_map: Rigid2,
    sensor: [f64; 2],
    cols_per_rad: f64,
    width: i64,
}

impl PolarFrame {
    /// The frame of a sensor whose azimuth is cut into `width` equal sectors (a panorama's
    /// columns, or the sectors of a pinhole camera).
    pub(super) fn new(width: usize, sensor: Vec3, map_from_body: &Se2) -> Self {
        Self {
            body_from_map: Rigid2::new(&map_from_body.inverse()),
            sensor: [sensor.x as f64, sensor.z as f64],
            cols_per_rad: width as f64 / std::f64::consts::TAU,
            width: width as i64,
        }
    }

    /// The squared horizontal distance of a map-frame point from the sensor, and its (body) offset.
    #[inline]
    pub(super) fn distance_sq(&self, p_in_map: (f64, f64)) -> (f64, [f64; 2]) {
        let p = self.body_from_map.transform_point([p_in_map.0, p_in_map.1]);
        let d = [p[0] - self.sensor[0], p[1] - self.sensor[1]];
        (d[0] * d[0] + d[1] * d[1], d)
    }

    /// The column whose sector `[u − ½, u + ½)` holds a body-frame offset (the convention of
    /// `Equirect::pixel_of`: azimuth to the left of ahead).
    #[inline]
    pub(super) fn column(&self, d: [f64; 2]) -> usize {
        let az = fast_atan2(-d[0], -d[1]);
        round_to_i64(az * self.cols_per_rad).rem_euclid(self.width) as usize
    }
}

/// Every grid cell as one panorama sees it (see [`PolarFrame`]), bucketed by column: the cells
/// of column `u` are `cells[starts[u]..starts[u + 1]]` at horizontal distances `dist[..]` (the
/// same range) from the sensor. It depends only on the grid, the camera's width, the sensor's
/// horizontal position and the pose, so a map built at the same pose (every `from_panorama`)
/// reuses it and the per-cell `atan2` and `sqrt` become a table walk.
pub(super) struct PolarCache {
    pub(super) key: PolarKey,
    starts: Vec<u32>,
    cells: Vec<u32>,
    dist: Vec<f64>,
}

/// What a [`PolarCache`] depends on, compared bit for bit.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) struct PolarKey {
    grid: LocalGrid,
    width: usize,
    sensor: [u64; 2],
    pose: [u64; 3],
    wedge: Option<[u64; 2]>,
}

impl PolarKey {
    pub(super) fn of(grid: &LocalGrid, width: usize, sensor: Vec3, pose: &Se2, wedge: Option<Wedge>) -> Self {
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
    pub(super) fn new(
        grid: &LocalGrid,
        width: usize,
        sensor: Vec3,
        map_from_body: &Se2,
        wedge: Option<Wedge>,
    ) -> Self {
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
    pub(super) fn column(&self, u: usize) -> (&[u32], &[f64]) {
        let range = self.starts[u] as usize..self.starts[u + 1] as usize;
        (&self.cells[range.clone()], &self.dist[range])
    }
}
