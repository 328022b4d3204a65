//! Fusing one O2M into another (Algorithm 1's `Integrate(o_c, o(t_k))`: "the addition of two O2M
//! … of grid values of the matched locations"): the other map's log-odds are resampled at this
//! map's cell centres through the relative pose and added.
//!
//! Unknown cells hold log-odds 0, which is not a value to average with: bilinear interpolation
//! over them would pull a known cell at the edge of the seen area towards "unknown" and smear
//! "known" half a cell into unseen space. So each channel is interpolated over its *known*
//! neighbours only (their bilinear weights renormalised), and the sample counts as known only
//! where those neighbours carry at least half the weight; elsewhere nothing is added.

use crate::error::{MappingError, Result};
use crate::o2m::{NUM_CHANNELS, O2m, accumulate};
use crate::sensor_model::Rigid2;
use tlo2m_core::Se2;

/// How [`O2m::integrate_map_with`] samples the other map.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Resampling {
    /// The other map's cell under this cell's centre: keeps one-cell walls crisp, at the price of
    /// aliasing (a rotated wall's cells are duplicated or dropped here and there).
    Nearest,
    /// Bilinear over the known neighbours (see the module docs): smoother, but a one-cell wall
    /// seen at 45° may average with the free space beside it. The default: against integrating
    /// the observation itself at the pose, it keeps the classes better (on a house panorama at
    /// two poses: known cells 98.5 % vs 98.3–98.4 % IoU, occupancy 99.1 % both, likely classes
    /// within a cell 100 % vs 97–98.5 %; `tests/fusion.rs`).
    #[default]
    Bilinear,
}

impl O2m {
    /// Adds `other`, whose reference pose is `self_from_other` in this map's frame, into this map
    /// with [`Resampling::default`]. The maps may have different grids; each keeps its own clamp.
    pub fn integrate_map(&mut self, other: &O2m, self_from_other: Se2) -> Result<()> {
        self.integrate_map_with(other, self_from_other, Resampling::default())
    }

    /// [`O2m::integrate_map`] with a chosen resampling.
    pub fn integrate_map_with(
        &mut self,
        other: &O2m,
        self_from_other: Se2,
        resampling: Resampling,
    ) -> Result<()> {
        if !self_from_other.is_finite() {
            return Err(MappingError::NotFinite { what: "the relative pose of the fused map" });
        }
        let other_from_self = Rigid2::new(&self_from_other.inverse());
        let grid = *self.grid();
        let og = *other.grid();
        let (on, n) = (og.len(), grid.len());
        let (lo, hi) = (self.config().min_log_odds, self.config().max_log_odds);
        let src = other.log_odds();
        let mut taps: Vec<(usize, f64)> = Vec::with_capacity(4);
        let mut samples = [0f32; NUM_CHANNELS];
        for r in 0..grid.height {
            for c in 0..grid.width {
                let (x, z) = grid.center(c, r);
                let p = other_from_self.transform_point([x, z]);
                let (u, v) = og.cell_coords(p[0], p[1]);
                taps.clear();
                match resampling {
                    Resampling::Nearest => {
                        if let Some((oc, or)) = og.cell_of(p[0], p[1]) {
                            taps.push((or * og.width + oc, 1.0));
                        }
                    }
                    Resampling::Bilinear => {
                        let (x, y) = (u - 0.5, v - 0.5);
                        let (x0, y0) = (x.floor(), y.floor());
                        let (fx, fy) = (x - x0, y - y0);
                        for (dx, dy, w) in [
                            (0, 0, (1.0 - fx) * (1.0 - fy)),
                            (1, 0, fx * (1.0 - fy)),
                            (0, 1, (1.0 - fx) * fy),
                            (1, 1, fx * fy),
                        ] {
                            let (cc, rr) = (x0 as i64 + dx, y0 as i64 + dy);
                            if w > 0.0
                                && cc >= 0
                                && rr >= 0
                                && (cc as usize) < og.width
                                && (rr as usize) < og.height
                            {
                                taps.push((rr as usize * og.width + cc as usize, w));
                            }
                        }
                    }
                }
                if taps.is_empty() {
                    continue;
                }
                for (k, s) in samples.iter_mut().enumerate() {
                    let (mut acc, mut wsum) = (0f64, 0f64);
                    for &(i, w) in &taps {
                        let l = src[k * on + i];
                        if l != 0.0 {
                            acc += w * l as f64;
                            wsum += w;
                        }
                    }
                    *s = if wsum >= 0.5 { (acc / wsum) as f32 } else { 0.0 };
                }
                let planes = self.log_odds_mut();
                for (k, &s) in samples.iter().enumerate() {
                    accumulate(&mut planes[k * n + r * grid.width + c], s, lo, hi);
                }
            }
        }
        Ok(())
    }
}
