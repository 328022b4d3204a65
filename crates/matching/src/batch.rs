//! Peak scores only, one map against many: the fast path for the paper's eq. 1, which needs
//! `M(o_k, o_j)` for thousands of pairs and neither the pose nor its refinement.
//!
//! [`BatchScorer::rotated`] resamples one map (the *reference* of the crate docs, the `o_k` of
//! eq. 1) at every coarse rotation and keeps the spectra of its weighted planes;
//! [`BatchScorer::spectrum`] transforms a map once, unrotated (a *query*, an `o_j`), so that a
//! dataset's maps are transformed once and scored against every reference that draws them.
//! [`BatchScorer::peak_scores`] then costs, per pair, one multiply-accumulate over the channels
//! non-empty in both maps and **one** inverse FFT per rotation (the channels are summed in the
//! frequency domain), then a scan of the searched shifts.
//!
//! The score is exactly the peak of [`crate::correlate_direct`]'s volume (and of the coarse
//! [`crate::ScoreVolume`] of [`crate::Matcher`]) for the same grid, rotation count and padding:
//! `max_{k,s} Σ_c w_c Σ_p Q_c(p) · X_kc((p + s) mod n)`, up to float round-off; no refinement
//! below the rotation step or the cell. Unlike the matcher, which derives three quarters of the
//! stack from exact 90° turns, every rotation here is resampled by [`crate::rotate_plane`], as
//! in `correlate_direct`.

use rustfft::num_complex::Complex;
use tlo2m_core::LocalGrid;

use crate::config::MatchConfig;
use crate::error::MatchError;
use crate::fft2::Fft2;
use crate::matcher::{check_map, shift_ranges};
use crate::rotate::rotate_plane;

const ZERO: Complex<f32> = Complex { re: 0.0, im: 0.0 };

/// A map's unrotated spectra for [`BatchScorer::peak_scores`] (the query side), with its
/// weighted energy.
#[derive(Clone, Debug, Default)]
pub struct MapSpectrum {
    /// Channels with content, increasing.
    active: Vec<usize>,
    /// One spectrum per active channel (the FFT's transposed layout).
    spectra: Vec<Complex<f32>>,
    energy: f32,
}

impl MapSpectrum {
    /// `Σ_c w_c Σ_p x_c(p)²` with the weights given to [`BatchScorer::spectrum`]: the score of
    /// the map against itself at zero rotation and shift, the natural scale for normalising
    /// (`M(a, b) / √(E_a E_b)` is at most about 1 by Cauchy–Schwarz for non-negative weights).
    pub fn energy(&self) -> f32 {
        self.energy
    }

    /// The channels with content.
    pub fn active_channels(&self) -> &[usize] {
        &self.active
    }

    /// Bytes held.
    pub fn bytes(&self) -> usize {
        self.spectra.len() * std::mem::size_of::<Complex<f32>>()
    }
}

/// A map resampled at every coarse rotation, its planes weighted, as spectra (the reference
/// side of [`BatchScorer::peak_scores`]).
#[derive(Clone, Debug, Default)]
pub struct RotatedSpectra {
    active: Vec<usize>,
    /// `[rotation][active channel]` spectra.
    spectra: Vec<Complex<f32>>,
    /// For each channel index, its position in `active`.
    slot: Vec<Option<usize>>,
}

/// Plans and scratch for peak scores on one grid (see the module docs).
pub struct BatchScorer {
    grid: LocalGrid,
    rotations: usize,
    nx: usize,
    nz: usize,
    len: usize,
    fft: Fft2,
    /// Searched shifts: `sz` from `-pz..=pz` and `sx` from `-px..=px`.
    ranges: Vec<Option<(i32, i32)>>,
    acc: Vec<Complex<f32>>,
    corr: Vec<f32>,
    rotated: Vec<f32>,
    weighted: Vec<f32>,
    nonzero: Vec<bool>,
}

impl BatchScorer {
    /// A scorer for maps on `grid`, with `config.rotations` coarse rotations, `config.pad_cells`
    /// of zero padding and `config.max_translation_m` as in [`crate::Matcher`]; the refinement
    /// settings are not used.
    pub fn new(grid: LocalGrid, config: &MatchConfig) -> Result<Self, MatchError> {
        config.validate_for(&grid)?;
        if grid.is_empty() {
            return Err(MatchError::EmptyGrid { width: grid.width, height: grid.height });
        }
        let (nx, nz) = (grid.width + config.pad_cells, grid.height + config.pad_cells);
        let fft = Fft2::new(nx, nz);
        let len = fft.spectrum_len();
        let ranges =
            shift_ranges(nx, nz, config.pad_cells, config.max_translation_m.map(|m| m / grid.cell_m()));
        Ok(Self {
            grid,
            rotations: config.rotations,
            nx,
            nz,
            len,
            fft,
            ranges,
            acc: vec![ZERO; len],
            corr: vec![0.0; nx * nz],
            rotated: vec![0.0; grid.len()],
            weighted: vec![0.0; grid.len()],
            nonzero: Vec::new(),
        })
    }

    /// The grid.
    pub fn grid(&self) -> LocalGrid {
        self.grid
    }

    /// The query-side spectra of `map` (C planes on the grid). `weights` (C values) only enter
    /// the energy: the score applies the reference's weights.
    pub fn spectrum(&mut self, map: &[&[f32]], weights: &[f32]) -> Result<MapSpectrum, MatchError> {
        check_weights(weights)?;
        check_map(map, "query", weights.len(), self.grid, &mut self.nonzero)?;
        let (w, h) = (self.grid.width, self.grid.height);
        let active: Vec<usize> = (0..weights.len()).filter(|&c| self.nonzero[c]).collect();
        let mut spectra = vec![ZERO; active.len() * self.len];
        let mut energy = 0.0f64;
        for (a, &c) in active.iter().enumerate() {
            self.fft.forward(map[c], w, h, None, &mut spectra[a * self.len..(a + 1) * self.len])?;
            energy += weights[c] as f64 * map[c].iter().map(|&v| (v as f64) * (v as f64)).sum::<f64>();
        }
        Ok(MapSpectrum { active, spectra, energy: energy as f32 })
    }

    /// The reference-side spectra of `map`: every coarse rotation of every non-empty channel
    /// with a non-zero weight, the weight and the inverse FFT's `1/(nx·nz)` folded in.
    pub fn rotated(&mut self, map: &[&[f32]], weights: &[f32]) -> Result<RotatedSpectra, MatchError> {
        check_weights(weights)?;
        check_map(map, "reference", weights.len(), self.grid, &mut self.nonzero)?;
        let (w, h) = (self.grid.width, self.grid.height);
        let active: Vec<usize> =
            (0..weights.len()).filter(|&c| self.nonzero[c] && weights[c] != 0.0).collect();
        let mut slot = vec![None; weights.len()];
        for (a, &c) in active.iter().enumerate() {
            slot[c] = Some(a);
        }
        let n_active = active.len();
        let mut spectra = vec![ZERO; self.rotations * n_active * self.len];
        let norm = 1.0 / (self.nx * self.nz) as f32;
        let step = std::f64::consts::TAU / self.rotations as f64;
        for k in 0..self.rotations {
            for (a, &c) in active.iter().enumerate() {
                let scale = weights[c] * norm;
                for (d, &s) in self.weighted.iter_mut().zip(map[c]) {
                    *d = s * scale;
                }
                rotate_plane(&self.weighted, w, h, step * k as f64, &mut self.rotated);
                let o = (k * n_active + a) * self.len;
                self.fft.forward(&self.rotated, w, h, None, &mut spectra[o..o + self.len])?;
            }
        }
        Ok(RotatedSpectra { active, spectra, slot })
    }

    /// The peak score of `reference` against each of `queries` into `out` (one per query):
    /// the maximum over rotations and searched shifts, 0 for a pair without a channel non-empty
    /// in both.
    pub fn peak_scores(
        &mut self,
        reference: &RotatedSpectra,
        queries: &[&MapSpectrum],
        out: &mut [f32],
    ) -> Result<(), MatchError> {
        if out.len() != queries.len() {
            return Err(MatchError::Internal { reason: "one output per query expected".into() });
        }
        let n_active = reference.active.len();
        let len = self.len;
        for (q, o) in queries.iter().zip(out.iter_mut()) {
            let pairs: Vec<(usize, usize)> = q
                .active
                .iter()
                .enumerate()
                .filter_map(|(qa, &c)| reference.slot.get(c).copied().flatten().map(|ra| (ra, qa)))
                .collect();
            if pairs.is_empty() {
                *o = 0.0;
                continue;
            }
            let mut best = f32::NEG_INFINITY;
            for k in 0..self.rotations {
                self.acc.fill(ZERO);
                for &(ra, qa) in &pairs {
                    let x = &reference.spectra[(k * n_active + ra) * len..(k * n_active + ra + 1) * len];
                    let y = &q.spectra[qa * len..(qa + 1) * len];
                    for ((acc, xv), yv) in self.acc.iter_mut().zip(x).zip(y) {
                        // acc += x · conj(y)
                        acc.re += xv.re * yv.re + xv.im * yv.im;
                        acc.im += xv.im * yv.re - xv.re * yv.im;
                    }
                }
                self.fft.inverse(&mut self.acc, &mut self.corr)?;
                best = best.max(self.scan_max());
            }
            *o = best;
        }
        Ok(())
    }

    /// The largest correlation over the searched shifts.
    fn scan_max(&self) -> f32 {
        let (nx, nz) = (self.nx as i32, self.nz as i32);
        let hz = nz / 2;
        let mut best = f32::NEG_INFINITY;
        for (zi, range) in self.ranges.iter().enumerate() {
            let Some((lo, hi)) = *range else { continue };
            let sz = zi as i32 - hz;
            let row = sz.rem_euclid(nz) as usize * self.nx;
            for sx in lo..=hi {
                best = best.max(self.corr[row + sx.rem_euclid(nx) as usize]);
            }
        }
        best
    }
}

fn check_weights(weights: &[f32]) -> Result<(), MatchError> {
    for (channel, &value) in weights.iter().enumerate() {
        if !value.is_finite() {
            return Err(MatchError::NonFiniteWeight { channel, value });
        }
    }
    Ok(())
}
