//! The FFT matcher: an executor that keeps FFT plans and scratch buffers (kornia's
//! `DistanceTransformExecutor` pattern), so that matching many maps allocates nothing per call.
//!
//! Work per match, for `A` channels that are non-empty in both maps and `R` rotations:
//! - the reference side (prepared once): `R/4` resampled rotations × `A` forward FFTs on a square
//!   grid with `R` a multiple of 4, because a turn by 90° maps cells onto cells; the other three
//!   quarters are derived exactly from the query side (a 90° turn of the query, whose spectrum is
//!   a permutation of the query's, and a 180° turn which, for real maps, is a phase-twisted
//!   complex conjugate of the spectrum). The resampler shares each row's geometry across the
//!   channels and visits only cells near each channel's non-zero boxes (per band of rows); the
//!   FFTs skip zero rows. [`Matcher::match_maps`] does not store this stack: it computes each base
//!   rotation's spectra (of the channels non-empty in both maps) and uses them at once;
//! - the query side: `A` forward FFTs, then per base rotation one cache-blocked pass of
//!   multiply-accumulate `Σ_c Ŷ_c · conj(Q̂_c)` for both query variants and both half turns, and
//!   one inverse FFT per rotation;
//! - the refinement: `2 · refine_levels` extra rotations, each `A` resamplings of the reference
//!   and a hill climb over shifts near the expected peak, each shift one dot product over the
//!   query's non-zero rows in the spatial domain (the same circular correlation as the FFT; the
//!   FFT path takes over when the climb cannot start or settle).
//!
//! The parts: `prepared` (the reference side kept across matches and the input checks), `coarse`
//! (the coarse FFT stage over the rotation stack), `refine` (the refinement around the coarse peak
//! and the pose) and `peak` (peaks of centred planes and the confidence).

mod coarse;
mod peak;
mod prepared;
mod refine;
#[cfg(test)]
mod tests;

use rustfft::num_complex::Complex;
use tlo2m_core::{LocalGrid, Se2};

use crate::config::MatchConfig;
use crate::error::MatchError;
use crate::fft2::Fft2;
use crate::rotate::{RowGeometry, Span, padded_len};
use crate::volume::ScoreVolume;
use coarse::split;
use peak::Peak;
pub use prepared::PreparedMap;
pub(crate) use prepared::check_map;

/// Width of the manual max-reduction lanes (auto-vectorised).
const MAX_LANES: usize = 8;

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
    /// `exp(−2πi kz (W−1)/nx)` for each `kz`: the phase of the 90° turn of the query.
    turn_phase: Vec<Complex<f32>>,
    /// Searched `sx` range for each row `sz + nz/2`.
    ranges: Vec<Option<(i32, i32)>>,
    spec: Vec<Complex<f32>>,
    /// The accumulated spectra of one base rotation: `[variant][a, b]`, `len` values each.
    outs: Vec<Complex<f32>>,
    offsets: Vec<(usize, [usize; 2])>,
    /// Resampled planes (one per active channel or pair) and their row spans.
    rotated: Vec<f32>,
    rotated_spans: Vec<Span>,
    geometry: RowGeometry,
    /// Row spans of the query planes of each pair (and of the turned plane).
    query_spans: Vec<Span>,
    nonzero: Vec<bool>,
    pairs: Vec<(usize, usize)>,
    q_re: Vec<f32>,
    q_im: Vec<f32>,
    /// The reference spectra of one base rotation (the fused path of [`Matcher::match_maps`]).
    x_spec: Vec<Complex<f32>>,
    a_re: Vec<f32>,
    a_im: Vec<f32>,
    corr: Vec<f32>,
    volume: ScoreVolume,
    rot_best: Vec<Peak>,
    /// Shifts evaluated by the refinement's hill climb.
    visited: Vec<Peak>,
    fine_map: Vec<f32>,
    best_map: Vec<f32>,
    scratch_prepared: PreparedMap,
}

impl Matcher {
    /// A matcher for maps on `grid`, planning its FFTs.
    pub fn new(grid: LocalGrid, config: MatchConfig) -> Result<Self, MatchError> {
        config.validate_for(&grid)?;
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
        let turn_phase = (0..nz)
            .map(|kz| {
                let a = -std::f64::consts::TAU * (kz * (w - 1)) as f64 / nx as f64;
                Complex::new(a.cos() as f32, a.sin() as f32)
            })
            .collect();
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
            turn_phase,
            ranges,
            spec: vec![Complex::new(0.0, 0.0); len],
            outs: vec![Complex::new(0.0, 0.0); 4 * len],
            offsets: Vec::new(),
            rotated: Vec::new(),
            rotated_spans: Vec::new(),
            geometry: RowGeometry::default(),
            query_spans: Vec::new(),
            nonzero: Vec::new(),
            pairs: Vec::new(),
            q_re: Vec::new(),
            q_im: Vec::new(),
            x_spec: Vec::new(),
            a_re: vec![0.0; len],
            a_im: vec![0.0; len],
            corr: vec![0.0; nx * nz],
            volume: ScoreVolume::new(r, nx, nz, grid.cell_m()),
            rot_best: vec![Peak::NONE; r],
            visited: Vec::new(),
            fine_map: vec![f32::NEG_INFINITY; nx * nz],
            best_map: vec![f32::NEG_INFINITY; nx * nz],
            scratch_prepared: PreparedMap::default(),
            config,
        })
    }

    /// Real 2-D FFTs this matcher has done since it was made, forward and inverse, the
    /// refinement's and [`Matcher::prepare`]'s included: the difference across a call is what
    /// the call did. A match of `R` rotations (a multiple of 4, on a square grid) that correlates
    /// `C` channels does `R/4 · C` (the reference's base rotations; none when prepared) + `C`
    /// (the query) + `R` (one inverse per rotation), and the refinement may add some.
    pub fn transforms(&self) -> u64 {
        self.fft.transforms()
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
        self.prepare_planes(reference, weights, out)?;
        let (w, h) = (self.grid.width, self.grid.height);
        let cells = w * h;
        let plen = padded_len(w, h);
        let n_active = out.active.len();
        let total = self.base * n_active * self.len;
        out.re.resize(total, 0.0);
        out.im.resize(total, 0.0);
        for j in 0..self.base {
            let prepared = &*out;
            self.rotated_spectra(j, n_active, |a| prepared.plane(a, plen))?;
            for a in 0..n_active {
                self.fft.forward(
                    &self.rotated[a * cells..(a + 1) * cells],
                    w,
                    h,
                    Some(&self.rotated_spans[a * h..(a + 1) * h]),
                    &mut self.spec,
                )?;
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
        self.finish(query, prepared)
    }

    /// Matches `query` against `reference` from scratch: the same result as [`Matcher::prepare`]
    /// then [`Matcher::match_prepared`], bit for bit, without storing the rotation stack's spectra
    /// (this matcher's internal buffers are reused).
    pub fn match_maps(
        &mut self,
        reference: &[&[f32]],
        query: &[&[f32]],
        weights: &[f32],
    ) -> Result<MatchResult, MatchError> {
        let mut prepared = std::mem::take(&mut self.scratch_prepared);
        prepared.re.clear();
        prepared.im.clear();
        let result = self
            .prepare_planes(reference, weights, &mut prepared)
            .and_then(|()| self.match_fused(query, &prepared));
        self.scratch_prepared = prepared;
        result
    }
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
