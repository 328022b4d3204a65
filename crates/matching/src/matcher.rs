//! The FFT matcher: an executor that keeps FFT plans and scratch buffers (kornia's
//! `DistanceTransformExecutor` pattern), so that matching many maps allocates nothing per call.
//!
//! Work per match, for `A` channels that are non-empty in both maps and `R` rotations:
//! - the reference side (prepared once): `R/4` resampled rotations × `A` forward FFTs on a square
//!   grid with `R` a multiple of 4, because a turn by 90° maps cells onto cells; the other three
//!   quarters are derived exactly from the query side (a 90° turn of the query, and a 180° turn
//!   which, for real maps, is a phase-twisted complex conjugate of the spectrum);
//! - the query side: `A` forward FFTs (2`A` with quarter symmetry), then per rotation one pass of
//!   multiply-accumulate `Σ_c Ŷ_c · conj(Q̂_c)` in the frequency domain and ONE inverse FFT;
//! - the refinement: `2 · refine_levels` extra rotations, each `A` resamplings and FFTs of the
//!   reference and one inverse FFT.

use rustfft::num_complex::Complex;
use tlo2m_core::{LocalGrid, Se2, wrap_angle};

use crate::config::MatchConfig;
use crate::error::MatchError;
use crate::fft2::{Fft2, transpose};
use crate::rotate::{rotate_plane, rotate_quarter_turns};
use crate::volume::{ScoreVolume, pose_from_shift};

/// Width of the manual max-reduction lanes (auto-vectorised).
const MAX_LANES: usize = 8;
/// Extra cells of slack of the refinement's search window around the expected peak shift.
const REFINE_WINDOW_SLACK_CELLS: f64 = 2.0;

/// The outcome of matching a query map against a reference map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MatchResult {
    /// Maps query-map body-frame points (metres) into the reference map's body frame: the
    /// refined arg-max of the score (see the crate docs).
    pub reference_from_query: Se2,
    /// The best score found, `S` at the best sampled rotation and integer shift (coarse or
    /// refinement sample): the paper's `M(o_i, o_j)`. Zero when the maps share no non-empty
    /// channel.
    pub score: f32,
    /// Distinctiveness of the peak in [0, 1]: `1 − max(second, 0) / peak` over the coarse volume,
    /// `second` being the best score at least `confidence_exclusion_m` or
    /// `confidence_exclusion_deg` away from the peak; 0 when the peak is not positive.
    /// Near 1 for a unique, sharp match; near 0 for an ambiguous or unrelated pair.
    pub confidence: f32,
    /// Index of the best coarse rotation (yaw `2π k / rotations`) in the score volume.
    pub rotation_index: usize,
    /// Integer shift `(sx, sz)` of the coarse peak in the score volume, cells.
    pub shift_cells: [i32; 2],
}

/// A reference map with its rotation stack's spectra precomputed by [`Matcher::prepare`], to be
/// matched against many query maps with [`Matcher::match_prepared`]. Only channels with a
/// non-zero weight and a non-zero value are kept (the others contribute exactly nothing).
#[derive(Clone, Debug, Default)]
pub struct PreparedMap {
    grid: Option<LocalGrid>,
    rotations: usize,
    fft: (usize, usize),
    channels: usize,
    active: Vec<usize>,
    /// Active planes scaled by `w_c / (nx · nz)` (the FFT normalisation folded in).
    planes: Vec<f32>,
    /// Spectra of the base rotations: `[j][a][i]`, split real and imaginary planes.
    re: Vec<f32>,
    im: Vec<f32>,
}

impl PreparedMap {
    /// Number of channels of the map it was made from.
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// The channels kept (non-zero weight and content), in increasing order.
    pub fn active_channels(&self) -> &[usize] {
        &self.active
    }

    /// Bytes held by the precomputed spectra and planes.
    pub fn bytes(&self) -> usize {
        (self.planes.len() + self.re.len() + self.im.len()) * std::mem::size_of::<f32>()
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Peak {
    value: f32,
    sx: i32,
    sz: i32,
}

impl Peak {
    const NONE: Peak = Peak { value: f32::NEG_INFINITY, sx: 0, sz: 0 };
}

/// How a correlation map computed for a query variant is read into the volume of rotation
/// `θ_j + ψ`: `volume(s) = corr(R_ψ s)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Turn {
    R0,
    R90,
    R180,
    R270,
}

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

/// Reusable FFT matcher for maps on one [`LocalGrid`]. See the crate docs for the score and pose.
pub struct Matcher {
    grid: LocalGrid,
    config: MatchConfig,
    nx: usize,
    nz: usize,
    len: usize,
    /// 1, 2 or 4: how many exact turns (0°, 180°, ±90°) split the rotation stack.
    turns: usize,
    base: usize,
    fft: Fft2,
    /// conj(φ) of the 180° turn, transposed spectrum layout.
    phase_re: Vec<f32>,
    phase_im: Vec<f32>,
    /// Searched `sx` range for each row `sz + nz/2`.
    ranges: Vec<Option<(i32, i32)>>,
    spec: Vec<Complex<f32>>,
    spec_b: Vec<Complex<f32>>,
    offsets: Vec<(usize, usize)>,
    plane: Vec<f32>,
    plane_turned: Vec<f32>,
    nonzero: Vec<bool>,
    pairs: Vec<(usize, usize)>,
    q_re: Vec<f32>,
    q_im: Vec<f32>,
    a_re: Vec<f32>,
    a_im: Vec<f32>,
    corr: Vec<f32>,
    corr_t: Vec<f32>,
    volume: ScoreVolume,
    rot_best: Vec<Peak>,
    fine_map: Vec<f32>,
    best_map: Vec<f32>,
    scratch_prepared: PreparedMap,
}

impl Matcher {
    /// A matcher for maps on `grid`, planning its FFTs.
    pub fn new(grid: LocalGrid, config: MatchConfig) -> Result<Self, MatchError> {
        config.validate()?;
        if grid.is_empty() {
            return Err(MatchError::EmptyGrid { width: grid.width, height: grid.height });
        }
        let (w, h) = (grid.width, grid.height);
        let (nx, nz) = (w + config.pad_cells, h + config.pad_cells);
        let r = config.rotations;
        let turns = if w == h && r.is_multiple_of(4) {
            4
        } else if r.is_multiple_of(2) {
            2
        } else {
            1
        };
        let fft = Fft2::new(nx, nz);
        let len = fft.spectrum_len();
        let kx_len = nx / 2 + 1;
        let (mut phase_re, mut phase_im) = (vec![0.0; len], vec![0.0; len]);
        for kx in 0..kx_len {
            for kz in 0..nz {
                // φ(k) = exp(−2πi (kx (W−1)/nx + kz (H−1)/nz)); we store conj(φ).
                let a = std::f64::consts::TAU
                    * ((kx * (w - 1)) as f64 / nx as f64 + (kz * (h - 1)) as f64 / nz as f64);
                phase_re[kx * nz + kz] = a.cos() as f32;
                phase_im[kx * nz + kz] = a.sin() as f32;
            }
        }
        let ranges =
            shift_ranges(nx, nz, config.pad_cells, config.max_translation_m.map(|m| m / grid.cell_m()));
        Ok(Self {
            grid,
            nx,
            nz,
            len,
            turns,
            base: r / turns,
            fft,
            phase_re,
            phase_im,
            ranges,
            spec: vec![Complex::new(0.0, 0.0); len],
            spec_b: vec![Complex::new(0.0, 0.0); len],
            offsets: Vec::new(),
            plane: vec![0.0; w * h],
            plane_turned: vec![0.0; w * h],
            nonzero: Vec::new(),
            pairs: Vec::new(),
            q_re: Vec::new(),
            q_im: Vec::new(),
            a_re: vec![0.0; len],
            a_im: vec![0.0; len],
            corr: vec![0.0; nx * nz],
            corr_t: vec![0.0; nx * nz],
            volume: ScoreVolume::new(r, nx, nz, grid.cell_m()),
            rot_best: vec![Peak::NONE; r],
            fine_map: vec![f32::NEG_INFINITY; nx * nz],
            best_map: vec![f32::NEG_INFINITY; nx * nz],
            scratch_prepared: PreparedMap::default(),
            config,
        })
    }

    /// The grid this matcher works on.
    pub fn grid(&self) -> LocalGrid {
        self.grid
    }

    /// The configuration.
    pub fn config(&self) -> &MatchConfig {
        &self.config
    }

    /// The coarse score volume of the last successful match (all rotations, all searched
    /// shifts); empty of meaning before the first.
    pub fn score_volume(&self) -> &ScoreVolume {
        &self.volume
    }

    /// Precomputes the rotation stack of `reference` (C channel planes on the grid) with
    /// per-channel `weights` (C values).
    pub fn prepare(&mut self, reference: &[&[f32]], weights: &[f32]) -> Result<PreparedMap, MatchError> {
        let mut out = PreparedMap::default();
        self.prepare_into(reference, weights, &mut out)?;
        Ok(out)
    }

    /// [`Matcher::prepare`] into an existing [`PreparedMap`], reusing its buffers.
    pub fn prepare_into(
        &mut self,
        reference: &[&[f32]],
        weights: &[f32],
        out: &mut PreparedMap,
    ) -> Result<(), MatchError> {
        for (channel, &value) in weights.iter().enumerate() {
            if !value.is_finite() {
                return Err(MatchError::NonFiniteWeight { channel, value });
            }
        }
        check_map(reference, "reference", weights.len(), self.grid, &mut self.nonzero)?;
        let (w, h) = (self.grid.width, self.grid.height);
        let cells = w * h;
        out.grid = Some(self.grid);
        out.rotations = self.config.rotations;
        out.fft = (self.nx, self.nz);
        out.channels = weights.len();
        out.active.clear();
        out.active.extend((0..weights.len()).filter(|&c| self.nonzero[c] && weights[c] != 0.0));
        let n_active = out.active.len();
        let norm = 1.0 / (self.nx * self.nz) as f32;
        out.planes.clear();
        for &c in &out.active {
            let scale = weights[c] * norm;
            out.planes.extend(reference[c].iter().map(|&v| v * scale));
        }
        let total = self.base * n_active * self.len;
        out.re.resize(total, 0.0);
        out.im.resize(total, 0.0);
        for j in 0..self.base {
            let yaw = self.config.rotation_rad(j);
            for a in 0..n_active {
                let src = &out.planes[a * cells..(a + 1) * cells];
                if j == 0 {
                    self.plane.copy_from_slice(src);
                } else {
                    rotate_plane(src, w, h, yaw, &mut self.plane);
                }
                self.fft.forward(&self.plane, w, h, &mut self.spec)?;
                let o = (j * n_active + a) * self.len;
                split(&self.spec, &mut out.re[o..o + self.len], &mut out.im[o..o + self.len]);
            }
        }
        Ok(())
    }

    /// Matches `query` (C planes, C = the prepared map's channel count) against a prepared
    /// reference. Fills [`Matcher::score_volume`].
    pub fn match_prepared(
        &mut self,
        query: &[&[f32]],
        prepared: &PreparedMap,
    ) -> Result<MatchResult, MatchError> {
        if prepared.grid != Some(self.grid)
            || prepared.rotations != self.config.rotations
            || prepared.fft != (self.nx, self.nz)
        {
            return Err(MatchError::IncompatiblePrepared {
                prepared_grid: prepared.grid.unwrap_or(LocalGrid { width: 0, height: 0, cell_mm: 0 }),
                prepared_rotations: prepared.rotations,
                prepared_fft: prepared.fft,
                grid: self.grid,
                rotations: self.config.rotations,
                fft: (self.nx, self.nz),
            });
        }
        check_map(query, "query", prepared.channels, self.grid, &mut self.nonzero)?;
        self.coarse(query, prepared)?;
        self.finish(prepared)
    }

    /// Matches `query` against `reference` from scratch (prepare + match, reusing this
    /// matcher's internal prepared buffers).
    pub fn match_maps(
        &mut self,
        reference: &[&[f32]],
        query: &[&[f32]],
        weights: &[f32],
    ) -> Result<MatchResult, MatchError> {
        let mut prepared = std::mem::take(&mut self.scratch_prepared);
        let result = self
            .prepare_into(reference, weights, &mut prepared)
            .and_then(|()| self.match_prepared(query, &prepared));
        self.scratch_prepared = prepared;
        result
    }

    /// Query spectra, then the whole coarse volume.
    fn coarse(&mut self, query: &[&[f32]], prepared: &PreparedMap) -> Result<(), MatchError> {
        let (w, h) = (self.grid.width, self.grid.height);
        let len = self.len;
        self.pairs.clear();
        for (a, &c) in prepared.active.iter().enumerate() {
            if self.nonzero[c] {
                self.pairs.push((a, c));
            }
        }
        let n_pairs = self.pairs.len();
        let variants = if self.turns == 4 { 2 } else { 1 };
        self.q_re.resize(variants * n_pairs * len, 0.0);
        self.q_im.resize(variants * n_pairs * len, 0.0);
        for v in 0..variants {
            for (slot, &(_, c)) in self.pairs.iter().enumerate() {
                let plane: &[f32] = if v == 0 {
                    query[c]
                } else {
                    // Q^(90°)(p) = Q(R(−90°) p): the query turned so that the stored rotation j
                    // scores rotation j + R/4.
                    rotate_quarter_turns(query[c], w, 3, &mut self.plane_turned);
                    &self.plane_turned
                };
                self.fft.forward(plane, w, h, &mut self.spec)?;
                let o = (v * n_pairs + slot) * len;
                split(&self.spec, &mut self.q_re[o..o + len], &mut self.q_im[o..o + len]);
            }
        }
        let n_active = prepared.active.len();
        for j in 0..self.base {
            for v in 0..variants {
                self.offsets.clear();
                for (slot, &(a, _)) in self.pairs.iter().enumerate() {
                    self.offsets.push(((j * n_active + a) * len, (v * n_pairs + slot) * len));
                }
                let with_b = self.turns >= 2;
                mac_fused(
                    Spectra { re: &prepared.re, im: &prepared.im },
                    Spectra { re: &self.q_re, im: &self.q_im },
                    &self.offsets,
                    len,
                    with_b.then_some(Spectra { re: &self.phase_re, im: &self.phase_im }),
                    &mut self.spec,
                    &mut self.spec_b,
                );
                let (k_a, turn_a, k_b, turn_b) = match (self.turns, v) {
                    (4, 0) => (j, Turn::R0, j + 2 * self.base, Turn::R180),
                    (4, _) => (j + self.base, Turn::R90, j + 3 * self.base, Turn::R270),
                    _ => (j, Turn::R0, j + self.base, Turn::R180),
                };
                self.correlation_into_volume(k_a, turn_a, false)?;
                if with_b {
                    self.correlation_into_volume(k_b, turn_b, true)?;
                }
            }
        }
        Ok(())
    }

    /// Inverse FFT of `self.spec` and read into rotation `k` of the volume.
    fn correlation_into_volume(&mut self, k: usize, turn: Turn, from_b: bool) -> Result<(), MatchError> {
        let spec = if from_b { &mut self.spec_b } else { &mut self.spec };
        self.fft.inverse(spec, &mut self.corr)?;
        let n = self.nx * self.nz;
        let dst = &mut self.volume.data[k * n..(k + 1) * n];
        let peak = match turn {
            Turn::R0 => scan(&self.corr, self.nx, self.nz, false, false, &self.ranges, dst),
            Turn::R180 => scan(&self.corr, self.nx, self.nz, true, true, &self.ranges, dst),
            Turn::R90 | Turn::R270 => {
                transpose(&self.corr, self.nz, self.nx, &mut self.corr_t);
                scan(&self.corr_t, self.nx, self.nz, turn == Turn::R270, turn == Turn::R90, &self.ranges, dst)
            }
        };
        self.rot_best[k] = peak;
        Ok(())
    }

    /// Fills `self.fine_map` with the (centred, masked) correlation at an arbitrary yaw.
    fn fine(&mut self, prepared: &PreparedMap, yaw: f64) -> Result<(), MatchError> {
        let (w, h) = (self.grid.width, self.grid.height);
        let cells = w * h;
        let len = self.len;
        self.a_re.fill(0.0);
        self.a_im.fill(0.0);
        for (slot, &(a, _)) in self.pairs.iter().enumerate() {
            rotate_plane(&prepared.planes[a * cells..(a + 1) * cells], w, h, yaw, &mut self.plane);
            self.fft.forward(&self.plane, w, h, &mut self.spec)?;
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

    /// Confidence, refinement and the pose from a filled volume.
    fn finish(&mut self, prepared: &PreparedMap) -> Result<MatchResult, MatchError> {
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
                    self.fine(prepared, yaw)?;
                    let expected = self.expected_shift(&centre, yaw);
                    let p = window_peak(&self.fine_map, self.nx, self.nz, expected, self.window_radius(h));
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

    fn confidence(&self, k_best: usize, peak: Peak) -> f32 {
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

/// Checks channel count, plane sizes and finiteness; records which channels are non-zero.
pub(crate) fn check_map(
    map: &[&[f32]],
    name: &'static str,
    channels: usize,
    grid: LocalGrid,
    nonzero: &mut Vec<bool>,
) -> Result<(), MatchError> {
    if map.len() != channels {
        return Err(MatchError::ChannelCount { map: name, expected: channels, found: map.len() });
    }
    nonzero.clear();
    for (channel, plane) in map.iter().enumerate() {
        if plane.len() != grid.len() {
            return Err(MatchError::PlaneSize {
                map: name,
                channel,
                expected: grid.len(),
                found: plane.len(),
                width: grid.width,
                height: grid.height,
            });
        }
        // One pass for both questions: a non-finite value makes the sum non-finite.
        let (mut any, mut sum) = (false, 0.0f32);
        for &v in plane.iter() {
            any |= v != 0.0;
            sum += v * 0.0;
        }
        // `sum` is 0 unless some value is NaN or infinite.
        if sum != 0.0
            && let Some(i) = plane.iter().position(|v| !v.is_finite())
        {
            return Err(MatchError::NonFinite {
                map: name,
                channel,
                col: i % grid.width,
                row: i / grid.width,
                value: plane[i],
            });
        }
        nonzero.push(any);
    }
    Ok(())
}

/// For each row `sz + nz/2`, the searched `sx` range.
pub(crate) fn shift_ranges(
    nx: usize,
    nz: usize,
    pad: usize,
    radius_cells: Option<f64>,
) -> Vec<Option<(i32, i32)>> {
    let (hx, hz) = ((nx / 2) as i32, (nz / 2) as i32);
    let (mut lo_x, mut hi_x) = (-hx, nx as i32 - hx - 1);
    let (mut lo_z, mut hi_z) = (-hz, nz as i32 - hz - 1);
    if pad > 0 {
        let p = pad as i32;
        (lo_x, hi_x, lo_z, hi_z) = (lo_x.max(-p), hi_x.min(p), lo_z.max(-p), hi_z.min(p));
    }
    (0..nz as i32)
        .map(|zi| {
            let sz = zi - hz;
            if sz < lo_z || sz > hi_z {
                return None;
            }
            let (mut lo, mut hi) = (lo_x, hi_x);
            if let Some(r) = radius_cells {
                let rem = r * r - (sz as f64) * (sz as f64);
                if rem < 0.0 {
                    return None;
                }
                let half = (rem.sqrt() + 1e-9).floor() as i32;
                (lo, hi) = (lo.max(-half), hi.min(half));
            }
            (lo <= hi).then_some((lo, hi))
        })
        .collect()
}

/// Reads a circular correlation map into a centred, masked plane: `dst(s) = src(±sz, ±sx)`
/// (row negated with `neg_row`, column negated with `neg_col`, both mod n). Returns the peak.
fn scan(
    src: &[f32],
    nx: usize,
    nz: usize,
    neg_row: bool,
    neg_col: bool,
    ranges: &[Option<(i32, i32)>],
    dst: &mut [f32],
) -> Peak {
    let (hx, hz) = ((nx / 2) as i32, (nz / 2) as i32);
    let mut best = Peak::NONE;
    for (zi, (dst_row, range)) in dst.chunks_exact_mut(nx).zip(ranges).enumerate() {
        dst_row.fill(f32::NEG_INFINITY);
        let Some((lo, hi)) = *range else { continue };
        let sz = zi as i32 - hz;
        let row = if neg_row { -sz } else { sz }.rem_euclid(nz as i32) as usize;
        let src_row = &src[row * nx..(row + 1) * nx];
        let n = nx as i32;
        if !neg_col {
            // sx in [lo, min(hi, −1)] reads columns sx + n; sx in [max(lo, 0), hi] reads sx.
            if lo < 0 {
                let e = hi.min(-1);
                dst_row[(lo + hx) as usize..=(e + hx) as usize]
                    .copy_from_slice(&src_row[(lo + n) as usize..=(e + n) as usize]);
            }
            if hi >= 0 {
                let b = lo.max(0);
                dst_row[(b + hx) as usize..=(hi + hx) as usize]
                    .copy_from_slice(&src_row[b as usize..=hi as usize]);
            }
        } else {
            // column (−sx) mod n: sx in [lo, min(hi, 0)] reads −sx; sx in [max(lo, 1), hi] reads n − sx.
            if lo <= 0 {
                let e = hi.min(0);
                let d = &mut dst_row[(lo + hx) as usize..=(e + hx) as usize];
                for (o, &v) in d.iter_mut().zip(src_row[(-e) as usize..=(-lo) as usize].iter().rev()) {
                    *o = v;
                }
            }
            if hi >= 1 {
                let b = lo.max(1);
                let d = &mut dst_row[(b + hx) as usize..=(hi + hx) as usize];
                for (o, &v) in d.iter_mut().zip(src_row[(n - hi) as usize..=(n - b) as usize].iter().rev()) {
                    *o = v;
                }
            }
        }
        let seg = &dst_row[(lo + hx) as usize..=(hi + hx) as usize];
        if row_max(seg) > best.value {
            for (i, &v) in seg.iter().enumerate() {
                if v > best.value {
                    best = Peak { value: v, sx: lo + i as i32, sz };
                }
            }
        }
    }
    best
}

/// Maximum of a slice, written so that it vectorises (NaN-free input).
fn row_max(v: &[f32]) -> f32 {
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
fn centred_value(map: &[f32], nx: usize, nz: usize, sx: i32, sz: i32) -> f32 {
    let (ix, iz) = (sx + (nx / 2) as i32, sz + (nz / 2) as i32);
    if ix < 0 || iz < 0 || ix as usize >= nx || iz as usize >= nz {
        return f32::NEG_INFINITY;
    }
    map[iz as usize * nx + ix as usize]
}

/// The peak of a centred plane within `radius` cells of `centre`.
fn window_peak(map: &[f32], nx: usize, nz: usize, centre: [f64; 2], radius: f64) -> Peak {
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
fn parabola_offset(a: f32, b: f32, c: f32) -> f64 {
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

fn split(spec: &[Complex<f32>], re: &mut [f32], im: &mut [f32]) {
    for ((z, r), i) in spec.iter().zip(re.iter_mut()).zip(im.iter_mut()) {
        *r = z.re;
        *i = z.im;
    }
}

fn interleave(re: &[f32], im: &[f32], spec: &mut [Complex<f32>]) {
    for ((z, &r), &i) in spec.iter_mut().zip(re).zip(im) {
        *z = Complex::new(r, i);
    }
}

/// Split real and imaginary planes of one or more spectra.
#[derive(Clone, Copy)]
struct Spectra<'a> {
    re: &'a [f32],
    im: &'a [f32],
}

/// Elements per block of [`mac_fused`]: four accumulators of 8 lanes stay in SSE registers.
const MAC_BLOCK: usize = 8;

/// The frequency-domain accumulation of one base rotation and query variant, blocked so that
/// the accumulators stay in registers while the channels stream past:
/// `a = Σ_pairs x · conj(q)` and, with a phase table, `b = conj(φ) · Σ_pairs x · q` (the 180°
/// turn of the query), `offsets` holding each pair's `(x, q)` start.
fn mac_fused(
    x: Spectra<'_>,
    q: Spectra<'_>,
    offsets: &[(usize, usize)],
    len: usize,
    phase: Option<Spectra<'_>>,
    out_a: &mut [Complex<f32>],
    out_b: &mut [Complex<f32>],
) {
    let blocks = len / MAC_BLOCK;
    for block in 0..blocks {
        let i0 = block * MAC_BLOCK;
        let (mut ar, mut ai, mut br, mut bi) =
            ([0.0f32; MAC_BLOCK], [0.0f32; MAC_BLOCK], [0.0f32; MAC_BLOCK], [0.0f32; MAC_BLOCK]);
        for &(xo, qo) in offsets {
            let r = |s: &[f32], o: usize| -> [f32; MAC_BLOCK] {
                let mut v = [0.0f32; MAC_BLOCK];
                if let Some(src) = s.get(o + i0..o + i0 + MAC_BLOCK) {
                    v.copy_from_slice(src);
                }
                v
            };
            let (xr, xi, qr, qi) = (r(x.re, xo), r(x.im, xo), r(q.re, qo), r(q.im, qo));
            for l in 0..MAC_BLOCK {
                let (rr, ii, ir, ri) = (xr[l] * qr[l], xi[l] * qi[l], xi[l] * qr[l], xr[l] * qi[l]);
                ar[l] += rr + ii;
                ai[l] += ir - ri;
                br[l] += rr - ii;
                bi[l] += ir + ri;
            }
        }
        write_block(&mut out_a[i0..i0 + MAC_BLOCK], &ar, &ai, None, i0);
        if let Some(p) = phase {
            write_block(&mut out_b[i0..i0 + MAC_BLOCK], &br, &bi, Some(p), i0);
        }
    }
    // The tail (lengths that are not a multiple of the block), element by element.
    for i in blocks * MAC_BLOCK..len {
        let (mut a, mut b) = (Complex::new(0.0f32, 0.0), Complex::new(0.0f32, 0.0));
        for &(xo, qo) in offsets {
            let xv = Complex::new(x.re[xo + i], x.im[xo + i]);
            let qv = Complex::new(q.re[qo + i], q.im[qo + i]);
            a += xv * qv.conj();
            b += xv * qv;
        }
        out_a[i] = a;
        if let Some(p) = phase {
            out_b[i] = b * Complex::new(p.re[i], p.im[i]);
        }
    }
}

/// Stores a block of accumulators, optionally multiplied by the phase table at `i0`.
fn write_block(out: &mut [Complex<f32>], re: &[f32], im: &[f32], phase: Option<Spectra<'_>>, i0: usize) {
    match phase {
        None => {
            for ((o, &r), &i) in out.iter_mut().zip(re).zip(im) {
                *o = Complex::new(r, i);
            }
        }
        Some(p) => {
            let (pr, pi) = (&p.re[i0..i0 + out.len()], &p.im[i0..i0 + out.len()]);
            for ((((o, &r), &i), &c), &s) in out.iter_mut().zip(re).zip(im).zip(pr).zip(pi) {
                *o = Complex::new(r * c - i * s, r * s + i * c);
            }
        }
    }
}

/// `a += x · conj(q)` with `x` interleaved.
fn mac_conj_interleaved(a_re: &mut [f32], a_im: &mut [f32], x: &[Complex<f32>], qr: &[f32], qi: &[f32]) {
    let n = a_re.len();
    let (a_im, x, qr, qi) = (&mut a_im[..n], &x[..n], &qr[..n], &qi[..n]);
    for i in 0..n {
        a_re[i] += x[i].re * qr[i] + x[i].im * qi[i];
        a_im[i] += x[i].im * qr[i] - x[i].re * qi[i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_respect_radius_and_padding() {
        let r = shift_ranges(8, 8, 0, None);
        assert!(r.iter().all(|x| *x == Some((-4, 3))));
        let r = shift_ranges(12, 12, 2, None);
        assert_eq!(r.iter().filter(|x| x.is_some()).count(), 5);
        assert_eq!(r[6], Some((-2, 2)));
        let r = shift_ranges(16, 16, 0, Some(2.5));
        assert_eq!(r[8], Some((-2, 2)));
        assert_eq!(r[8 + 2], Some((-1, 1)));
        assert_eq!(r[8 + 3], None);
    }

    #[test]
    fn parabola_vertex() {
        // y = −(x − 0.3)²
        let f = |x: f64| -((x - 0.3) * (x - 0.3)) as f32;
        assert!((parabola_offset(f(-1.0), f(0.0), f(1.0)) - 0.3).abs() < 1e-5);
        assert_eq!(parabola_offset(1.0, 0.0, 1.0), 0.0);
    }
}
