//! The refinement around the coarse peak and the pose: `refine_levels` halvings of the yaw step
//! about the best sample, each side's peak found by a hill climb over shifts near where the peak
//! should move (direct sums in the spatial domain), or by the FFT correlation at that yaw when the
//! climb cannot start or settle; then parabola fits across the yaw samples and, below the cell,
//! across the neighbouring shifts.

use tlo2m_core::{Se2, wrap_angle};

use super::coarse::{interleave, mac_conj_interleaved, scan};
use super::peak::{Peak, centred_value, parabola_offset, window_peak};
use super::prepared::PreparedMap;
use super::{MAX_LANES, MatchResult, Matcher};
use crate::error::MatchError;
use crate::rotate::{padded_len, rotate_padded};
use crate::volume::pose_from_shift;

/// Most moves of the refinement's hill climb before it hands over to the FFT path.
const MAX_CLIMB_STEPS: usize = 12;
/// Extra cells of slack of the refinement's search window around the expected peak shift.
const REFINE_WINDOW_SLACK_CELLS: f64 = 2.0;

/// Which of the map was source of the best refinement sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum SampleMap {
    Coarse(usize),
    Fine,
}

#[derive(Clone, Copy, Debug)]
struct Sample {
    yaw: f64,
    peak: Peak,
    map: SampleMap,
}

impl Matcher {
    /// Resamples the active reference planes of `prepared` at `yaw` into `self.rotated` (with
    /// their row spans), for the refinement's FFT and hill-climbing paths alike.
    fn rotate_reference(&mut self, prepared: &PreparedMap, yaw: f64) {
        let (w, h) = (self.grid.width, self.grid.height);
        let plen = padded_len(w, h);
        let n_pairs = self.pairs.len();
        self.rotated.resize(n_pairs * w * h, 0.0);
        self.rotated_spans.resize(n_pairs * h, (0, 0));
        let pairs = &self.pairs;
        let source = |slot: usize| prepared.plane(pairs[slot].0, plen);
        rotate_padded(
            w,
            h,
            yaw,
            n_pairs,
            source,
            &mut self.geometry,
            &mut self.rotated,
            &mut self.rotated_spans,
        );
    }

    /// Fills `self.fine_map` with the (centred, masked) correlation at an arbitrary yaw.
    pub(super) fn fine(&mut self, prepared: &PreparedMap, yaw: f64) -> Result<(), MatchError> {
        let (w, h) = (self.grid.width, self.grid.height);
        let cells = w * h;
        let len = self.len;
        let n_pairs = self.pairs.len();
        self.rotate_reference(prepared, yaw);
        self.a_re.fill(0.0);
        self.a_im.fill(0.0);
        for slot in 0..n_pairs {
            self.fft.forward(
                &self.rotated[slot * cells..(slot + 1) * cells],
                w,
                h,
                Some(&self.rotated_spans[slot * h..(slot + 1) * h]),
                &mut self.spec,
            )?;
            let qo = slot * len;
            mac_conj_interleaved(
                &mut self.a_re,
                &mut self.a_im,
                &self.spec,
                &self.q_re[qo..qo + len],
                &self.q_im[qo..qo + len],
            );
        }
        interleave(&self.a_re, &self.a_im, &mut self.spec);
        self.fft.inverse(&mut self.spec, &mut self.corr)?;
        scan(&self.corr, self.nx, self.nz, false, false, &self.ranges, &mut self.fine_map);
        Ok(())
    }

    /// The correlation at yaw `yaw` near `expected` by direct sums in the spatial domain (the
    /// reference resampled once, then one dot product over the query's non-zero row spans per
    /// shift), climbing from the shift nearest `expected` to a local maximum within `radius`
    /// cells of it. Fills `self.fine_map` (centred) with the evaluated shifts, `NEG_INFINITY`
    /// elsewhere, and returns the peak; `None` when the climb cannot start or does not settle
    /// (then the FFT path decides).
    pub(super) fn fine_local(
        &mut self,
        query: &[&[f32]],
        prepared: &PreparedMap,
        yaw: f64,
        expected: [f64; 2],
        radius: f64,
    ) -> Option<Peak> {
        let in_window = |sx: i32, sz: i32| {
            let (dx, dz) = (sx as f64 - expected[0], sz as f64 - expected[1]);
            dx * dx + dz * dz <= radius * radius
        };
        let start = (expected[0].round() as i32, expected[1].round() as i32);
        if !in_window(start.0, start.1) || !self.searched(start.0, start.1) {
            return None;
        }
        self.rotate_reference(prepared, yaw);
        self.visited.clear();
        let mut current = Peak { value: self.shift_score(query, start.0, start.1), sx: start.0, sz: start.1 };
        self.visited.push(current);
        let mut settled = false;
        for _ in 0..MAX_CLIMB_STEPS {
            let mut next = current;
            for dz in -1..=1 {
                for dx in -1..=1 {
                    let (sx, sz) = (current.sx + dx, current.sz + dz);
                    if (dx == 0 && dz == 0) || !in_window(sx, sz) {
                        continue;
                    }
                    let value = match self.visited.iter().find(|p| p.sx == sx && p.sz == sz) {
                        Some(p) => p.value,
                        None => {
                            let value = if self.searched(sx, sz) {
                                self.shift_score(query, sx, sz)
                            } else {
                                f32::NEG_INFINITY
                            };
                            self.visited.push(Peak { value, sx, sz });
                            value
                        }
                    };
                    if value > next.value {
                        next = Peak { value, sx, sz };
                    }
                }
            }
            if next == current {
                settled = true;
                break;
            }
            current = next;
        }
        if !settled {
            return None;
        }
        self.fine_map.fill(f32::NEG_INFINITY);
        let (hx, hz) = ((self.nx / 2) as i32, (self.nz / 2) as i32);
        for p in &self.visited {
            let (ix, iz) = (p.sx + hx, p.sz + hz);
            if ix >= 0 && iz >= 0 && (ix as usize) < self.nx && (iz as usize) < self.nz {
                self.fine_map[iz as usize * self.nx + ix as usize] = p.value;
            }
        }
        Some(current)
    }

    /// Whether shift `(sx, sz)` is in the searched set (the volume's layout and `ranges`).
    fn searched(&self, sx: i32, sz: i32) -> bool {
        let iz = sz + (self.nz / 2) as i32;
        if iz < 0 || iz as usize >= self.nz {
            return false;
        }
        matches!(self.ranges[iz as usize], Some((lo, hi)) if sx >= lo && sx <= hi)
    }

    /// `Σ_pairs Σ_p Q(p) · X((p + s) mod n)` over the resampled planes in `self.rotated`, scaled
    /// like the FFT correlation (the planes carry `w_c / (nx · nz)`).
    fn shift_score(&self, query: &[&[f32]], sx: i32, sz: i32) -> f32 {
        let (w, h) = (self.grid.width, self.grid.height);
        let (nx, nz) = (self.nx as i32, self.nz as i32);
        let cells = w * h;
        let mut total = 0.0f64;
        for (slot, &(_, c)) in self.pairs.iter().enumerate() {
            let q = query[c];
            let x = &self.rotated[slot * cells..(slot + 1) * cells];
            let q_spans = &self.query_spans[slot * h..(slot + 1) * h];
            let x_spans = &self.rotated_spans[slot * h..(slot + 1) * h];
            for (r, &(qlo, qhi)) in q_spans.iter().enumerate() {
                if qlo >= qhi {
                    continue;
                }
                let rr = (r as i32 + sz).rem_euclid(nz) as usize;
                if rr >= h {
                    continue;
                }
                let (xlo, xhi) = x_spans[rr];
                if xlo >= xhi {
                    continue;
                }
                let (q_row, x_row) = (&q[r * w..(r + 1) * w], &x[rr * w..(rr + 1) * w]);
                // Columns col with (col + sx) mod nx in [xlo, xhi): one segment per wrap.
                for t in -1..=1 {
                    let lo = (xlo as i32 - sx + t * nx).max(qlo as i32);
                    let hi = (xhi as i32 - sx + t * nx).min(qhi as i32);
                    if lo < hi {
                        let (lo, hi) = (lo as usize, hi as usize);
                        let off = (lo as i32 + sx - t * nx) as usize;
                        total += dot(&q_row[lo..hi], &x_row[off..off + (hi - lo)]) as f64;
                    }
                }
            }
        }
        (total * (self.nx * self.nz) as f64) as f32
    }

    /// Confidence, refinement and the pose from a filled volume.
    pub(super) fn finish(
        &mut self,
        query: &[&[f32]],
        prepared: &PreparedMap,
    ) -> Result<MatchResult, MatchError> {
        let r = self.config.rotations;
        let (k_best, peak) = self
            .rot_best
            .iter()
            .enumerate()
            .fold((0, Peak::NONE), |acc, (k, p)| if p.value > acc.1.value { (k, *p) } else { acc });
        if self.pairs.is_empty() || !peak.value.is_finite() {
            return Ok(MatchResult {
                reference_from_query: Se2::IDENTITY,
                score: if peak.value.is_finite() { peak.value } else { 0.0 },
                confidence: 0.0,
                rotation_index: k_best,
                shift_cells: [peak.sx, peak.sz],
            });
        }
        let confidence = self.confidence(k_best, peak);
        let step = std::f64::consts::TAU / r as f64;
        let n = self.nx * self.nz;
        let mut best = Sample { yaw: self.config.rotation_rad(k_best), peak, map: SampleMap::Coarse(k_best) };
        // Values at (centre − h, centre, centre + h) of the last refinement level.
        let (mut centre_yaw, mut h, mut triple) =
            (best.yaw, step, [f32::NEG_INFINITY, peak.value, f32::NEG_INFINITY]);
        if self.config.refine_levels == 0 {
            if r >= 3 {
                for (side, dk) in [(0usize, r - 1), (2, 1)] {
                    let k = (k_best + dk) % r;
                    let expected = self.expected_shift(&best, self.config.rotation_rad(k));
                    let radius = self.window_radius(step);
                    let map = &self.volume.data[k * n..(k + 1) * n];
                    triple[side] = window_peak(map, self.nx, self.nz, expected, radius).value;
                }
            }
        } else {
            h = step / 2.0;
            for _ in 0..self.config.refine_levels {
                h /= 2.0;
                let centre = best;
                centre_yaw = centre.yaw;
                triple = [f32::NEG_INFINITY, centre.peak.value, f32::NEG_INFINITY];
                for (side, sign) in [(0usize, -1.0), (2, 1.0)] {
                    let yaw = centre.yaw + sign * h;
                    let expected = self.expected_shift(&centre, yaw);
                    let radius = self.window_radius(h);
                    let p = match self.fine_local(query, prepared, yaw, expected, radius) {
                        Some(p) => p,
                        None => {
                            self.fine(prepared, yaw)?;
                            window_peak(&self.fine_map, self.nx, self.nz, expected, radius)
                        }
                    };
                    triple[side] = p.value;
                    if p.value > best.peak.value {
                        best = Sample { yaw, peak: p, map: SampleMap::Fine };
                        std::mem::swap(&mut self.fine_map, &mut self.best_map);
                    }
                }
            }
        }
        let yaw_offset = parabola_offset(triple[0], triple[1], triple[2]).clamp(-1.0, 1.0) * h;
        let yaw = centre_yaw + yaw_offset;
        let map: &[f32] = match best.map {
            SampleMap::Coarse(k) => &self.volume.data[k * n..(k + 1) * n],
            SampleMap::Fine => &self.best_map,
        };
        let mut s = [best.peak.sx as f64, best.peak.sz as f64];
        if self.config.subcell {
            let at =
                |dx: i32, dz: i32| centred_value(map, self.nx, self.nz, best.peak.sx + dx, best.peak.sz + dz);
            let v0 = best.peak.value;
            s[0] += parabola_offset(at(-1, 0), v0, at(1, 0)).clamp(-0.5, 0.5);
            s[1] += parabola_offset(at(0, -1), v0, at(0, 1)).clamp(-0.5, 0.5);
        }
        // The translation belongs to the sampled yaw; only the yaw is interpolated.
        let t = pose_from_shift(best.yaw, s, self.grid.cell_m());
        Ok(MatchResult {
            reference_from_query: Se2::new(t.x, t.z, wrap_angle(yaw)),
            score: best.peak.value,
            confidence,
            rotation_index: k_best,
            shift_cells: [peak.sx, peak.sz],
        })
    }

    /// Where the peak of `sample` should appear at `yaw`: the same reference-frame translation.
    fn expected_shift(&self, sample: &Sample, yaw: f64) -> [f64; 2] {
        let t = Se2::new(0.0, 0.0, sample.yaw).rotate([sample.peak.sx as f64, sample.peak.sz as f64]);
        Se2::new(0.0, 0.0, -yaw).rotate(t)
    }

    /// How far (cells) a peak can move when the yaw changes by `dyaw`: the grid's half diagonal
    /// times the angle, plus slack.
    fn window_radius(&self, dyaw: f64) -> f64 {
        let half_diag = 0.5 * (self.grid.width as f64).hypot(self.grid.height as f64);
        half_diag * dyaw.abs() * 2.0 + REFINE_WINDOW_SLACK_CELLS
    }
}

/// Dot product of two slices (the shorter length), in lanes so that it vectorises.
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut lanes = [0.0f32; MAX_LANES];
    let (ca, cb) = (a.chunks_exact(MAX_LANES), b.chunks_exact(MAX_LANES));
    let tail: f32 = ca.remainder().iter().zip(cb.remainder()).map(|(x, y)| x * y).sum();
    for (x, y) in ca.zip(cb) {
        for l in 0..MAX_LANES {
            lanes[l] += x[l] * y[l];
        }
    }
    lanes.iter().sum::<f32>() + tail
}
