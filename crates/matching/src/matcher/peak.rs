//! Peaks of centred planes (shift `(0, 0)` at `(nx/2, nz/2)`, `NEG_INFINITY` where not searched):
//! [`Peak`], the best value within a disc and outside one, the parabola vertex the refinement
//! interpolates with, and [`Matcher`]'s confidence, the peak's distinctiveness over the coarse
//! volume.

use tlo2m_core::{Se2, wrap_angle};

use super::{MAX_LANES, Matcher};

/// A score and its integer shift `(sx, sz)`, cells.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Peak {
    pub(super) value: f32,
    pub(super) sx: i32,
    pub(super) sz: i32,
}

impl Peak {
    pub(super) const NONE: Peak = Peak { value: f32::NEG_INFINITY, sx: 0, sz: 0 };
}

impl Matcher {
    #[inline(never)]
    pub(super) fn confidence(&self, k_best: usize, peak: Peak) -> f32 {
        if peak.value <= 0.0 {
            return 0.0;
        }
        let excl_rad = self.config.confidence_exclusion_deg.to_radians();
        let excl_cells = self.config.confidence_exclusion_m / self.grid.cell_m();
        let yaw_best = self.config.rotation_rad(k_best);
        let t = Se2::new(0.0, 0.0, yaw_best).rotate([peak.sx as f64, peak.sz as f64]);
        let n = self.nx * self.nz;
        let mut second = f32::NEG_INFINITY;
        for k in 0..self.config.rotations {
            let yaw = self.config.rotation_rad(k);
            if wrap_angle(yaw - yaw_best).abs() > excl_rad + 1e-9 {
                second = second.max(self.rot_best[k].value);
                continue;
            }
            let centre = Se2::new(0.0, 0.0, -yaw).rotate(t);
            let map = &self.volume.data[k * n..(k + 1) * n];
            second = second.max(peak_outside(map, self.nx, self.nz, centre, excl_cells));
        }
        (1.0 - second.max(0.0) / peak.value).clamp(0.0, 1.0)
    }
}

/// Maximum of a slice, written so that it vectorises (NaN-free input).
pub(super) fn row_max(v: &[f32]) -> f32 {
    let mut lanes = [f32::NEG_INFINITY; MAX_LANES];
    let chunks = v.chunks_exact(MAX_LANES);
    let tail = chunks.remainder();
    for c in chunks {
        for (l, &x) in lanes.iter_mut().zip(c) {
            *l = if x > *l { x } else { *l };
        }
    }
    tail.iter().chain(lanes.iter()).copied().fold(f32::NEG_INFINITY, f32::max)
}

/// The value of a centred plane at shift `(sx, sz)`, `NEG_INFINITY` outside.
pub(super) fn centred_value(map: &[f32], nx: usize, nz: usize, sx: i32, sz: i32) -> f32 {
    let (ix, iz) = (sx + (nx / 2) as i32, sz + (nz / 2) as i32);
    if ix < 0 || iz < 0 || ix as usize >= nx || iz as usize >= nz {
        return f32::NEG_INFINITY;
    }
    map[iz as usize * nx + ix as usize]
}

/// The peak of a centred plane within `radius` cells of `centre`.
pub(super) fn window_peak(map: &[f32], nx: usize, nz: usize, centre: [f64; 2], radius: f64) -> Peak {
    let mut best = Peak::NONE;
    let r = radius.max(0.0);
    let (z0, z1) = ((centre[1] - r).floor() as i32, (centre[1] + r).ceil() as i32);
    let (x0, x1) = ((centre[0] - r).floor() as i32, (centre[0] + r).ceil() as i32);
    for sz in z0..=z1 {
        for sx in x0..=x1 {
            let (dx, dz) = (sx as f64 - centre[0], sz as f64 - centre[1]);
            if dx * dx + dz * dz > r * r {
                continue;
            }
            let v = centred_value(map, nx, nz, sx, sz);
            if v > best.value {
                best = Peak { value: v, sx, sz };
            }
        }
    }
    best
}

/// The largest value of a centred plane farther than `radius` cells from `centre`.
fn peak_outside(map: &[f32], nx: usize, nz: usize, centre: [f64; 2], radius: f64) -> f32 {
    let (hx, hz) = ((nx / 2) as i32, (nz / 2) as i32);
    let mut best = f32::NEG_INFINITY;
    for (zi, row) in map.chunks_exact(nx).enumerate() {
        let dz = (zi as i32 - hz) as f64 - centre[1];
        let rem = radius * radius - dz * dz;
        if rem < 0.0 {
            best = best.max(row_max(row));
            continue;
        }
        // Columns inside the excluded disc on this row.
        let half = rem.sqrt();
        let lo = ((centre[0] - half).ceil() as i32 + hx).clamp(0, nx as i32) as usize;
        let hi = ((centre[0] + half).floor() as i32 + hx + 1).clamp(0, nx as i32) as usize;
        best = best.max(row_max(&row[..lo.min(hi)])).max(row_max(&row[hi.max(lo)..]));
    }
    best
}

/// Offset in [−1, 1] steps of the vertex of the parabola through (−1, a), (0, b), (1, c);
/// 0 when the three points do not bend down or a side is missing.
pub(super) fn parabola_offset(a: f32, b: f32, c: f32) -> f64 {
    if !(a.is_finite() && b.is_finite() && c.is_finite()) {
        return 0.0;
    }
    let (a, b, c) = (a as f64, b as f64, c as f64);
    let denom = a - 2.0 * b + c;
    if denom >= 0.0 {
        return 0.0;
    }
    0.5 * (a - c) / denom
}
