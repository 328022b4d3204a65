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

use rustfft::num_complex::Complex;
use tlo2m_core::{LocalGrid, Se2, wrap_angle};

use crate::config::MatchConfig;
use crate::error::MatchError;
use crate::fft2::Fft2;
use crate::rotate::{Bbox, RowGeometry, Span, pad_plane, padded_len, padded_width, rotate_padded};
use crate::volume::{ScoreVolume, pose_from_shift};

/// Width of the manual max-reduction lanes (auto-vectorised).
const MAX_LANES: usize = 8;
/// Most moves of the refinement's hill climb before it hands over to the FFT path.
const MAX_CLIMB_STEPS: usize = 12;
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
    /// Active planes scaled by `w_c / (nx · nz)` (the FFT normalisation folded in), padded
    /// ([`padded_len`] cells each) for the resampler.
    planes: Vec<f32>,
    /// Boxes covering the non-zero cells of the active planes, plane after plane.
    boxes: Vec<Bbox>,
    /// The range of `boxes` of each active plane.
    box_ranges: Vec<(usize, usize)>,
    /// Spectra of the base rotations: `[j][a][i]`, split real and imaginary planes.
    re: Vec<f32>,
    im: Vec<f32>,
}

impl PreparedMap {
    /// Active plane `a` (padded, `plen` cells) and its boxes, for the resampler.
    fn plane(&self, a: usize, plen: usize) -> (&[f32], &[Bbox]) {
        let (b0, b1) = self.box_ranges[a];
        (&self.planes[a * plen..(a + 1) * plen], &self.boxes[b0..b1])
    }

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

    /// The scaled, padded planes of `reference` and their boxes into `out`, without spectra.
    fn prepare_planes(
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
        out.grid = Some(self.grid);
        out.rotations = self.config.rotations;
        out.fft = (self.nx, self.nz);
        out.channels = weights.len();
        out.active.clear();
        out.active.extend((0..weights.len()).filter(|&c| self.nonzero[c] && weights[c] != 0.0));
        let n_active = out.active.len();
        let norm = 1.0 / (self.nx * self.nz) as f32;
        let plen = padded_len(w, h);
        out.planes.resize(n_active * plen, 0.0);
        out.boxes.clear();
        out.box_ranges.clear();
        for (a, &c) in out.active.iter().enumerate() {
            let dst = &mut out.planes[a * plen..(a + 1) * plen];
            let b0 = out.boxes.len();
            pad_plane(reference[c], w, h, weights[c] * norm, dst, &mut out.boxes);
            out.box_ranges.push((b0, out.boxes.len()));
        }
        Ok(())
    }

    /// Resamples `n` planes of `source` at base rotation `j` into `self.rotated` and
    /// `self.rotated_spans`.
    fn rotated_spectra<'a>(
        &mut self,
        j: usize,
        n: usize,
        source: impl Fn(usize) -> (&'a [f32], &'a [Bbox]),
    ) -> Result<(), MatchError> {
        let (w, h) = (self.grid.width, self.grid.height);
        self.rotated.resize(n * w * h, 0.0);
        self.rotated_spans.resize(n * h, (0, 0));
        if j == 0 {
            unrotated(w, h, n, source, &mut self.rotated, &mut self.rotated_spans);
        } else {
            let yaw = self.config.rotation_rad(j);
            rotate_padded(
                w,
                h,
                yaw,
                n,
                source,
                &mut self.geometry,
                &mut self.rotated,
                &mut self.rotated_spans,
            );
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

    /// [`Matcher::match_prepared`] on a [`PreparedMap`] without spectra: each base rotation's
    /// reference spectra (of the channels non-empty in both maps only) are computed and used
    /// straight away. The same operations in the same order, so bit-identical results.
    fn match_fused(&mut self, query: &[&[f32]], prepared: &PreparedMap) -> Result<MatchResult, MatchError> {
        check_map(query, "query", prepared.channels, self.grid, &mut self.nonzero)?;
        self.query_spectra(query, prepared)?;
        let (w, h) = (self.grid.width, self.grid.height);
        let (cells, len, plen) = (w * h, self.len, padded_len(w, h));
        let n_pairs = self.pairs.len();
        let mut x = std::mem::take(&mut self.x_spec);
        x.resize(n_pairs * len, Complex::new(0.0, 0.0));
        let mut pairs = std::mem::take(&mut self.pairs);
        let mut run = || -> Result<(), MatchError> {
            for j in 0..self.base {
                let source = |slot: usize| prepared.plane(pairs[slot].0, plen);
                self.rotated_spectra(j, n_pairs, source)?;
                for slot in 0..n_pairs {
                    self.fft.forward(
                        &self.rotated[slot * cells..(slot + 1) * cells],
                        w,
                        h,
                        Some(&self.rotated_spans[slot * h..(slot + 1) * h]),
                        &mut x[slot * len..(slot + 1) * len],
                    )?;
                }
                self.offsets.clear();
                self.offsets
                    .extend((0..n_pairs).map(|slot| (slot * len, [slot * len, (n_pairs + slot) * len])));
                self.base_rotation(j, XSpectra::Interleaved(&x))?;
            }
            Ok(())
        };
        let result = run();
        std::mem::swap(&mut self.pairs, &mut pairs);
        self.x_spec = x;
        result?;
        self.finish(query, prepared)
    }

    /// The channels non-empty in both maps (`self.pairs`) and their query spectra.
    fn query_spectra(&mut self, query: &[&[f32]], prepared: &PreparedMap) -> Result<(), MatchError> {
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
        self.query_spans.resize(n_pairs * h, (0, 0));
        for (slot, &(_, c)) in self.pairs.iter().enumerate() {
            let spans = &mut self.query_spans[slot * h..(slot + 1) * h];
            row_spans(query[c], w, spans);
            self.fft.forward(query[c], w, h, Some(spans), &mut self.spec)?;
            let o = slot * len;
            split(&self.spec, &mut self.q_re[o..o + len], &mut self.q_im[o..o + len]);
            if variants == 2 {
                // Q^(90°)(p) = Q(R(−90°) p): the query turned so that the stored rotation j
                // scores rotation j + R/4, its spectrum permuted out of this one.
                let o = (n_pairs + slot) * len;
                turned_spectrum(
                    &self.spec,
                    self.nx,
                    &self.turn_phase,
                    &mut self.q_re[o..o + len],
                    &mut self.q_im[o..o + len],
                );
            }
        }
        Ok(())
    }

    /// Query spectra, then the whole coarse volume.
    fn coarse(&mut self, query: &[&[f32]], prepared: &PreparedMap) -> Result<(), MatchError> {
        self.query_spectra(query, prepared)?;
        let n_active = prepared.active.len();
        let len = self.len;
        let n_pairs = self.pairs.len();
        for j in 0..self.base {
            self.offsets.clear();
            for (slot, &(a, _)) in self.pairs.iter().enumerate() {
                self.offsets.push(((j * n_active + a) * len, [slot * len, (n_pairs + slot) * len]));
            }
            self.base_rotation(j, XSpectra::Split(Spectra { re: &prepared.re, im: &prepared.im }))?;
        }
        Ok(())
    }

    /// Accumulation of base rotation `j` over `self.offsets` (into `x` and the query spectra),
    /// inverse FFTs and the read into the volume.
    fn base_rotation(&mut self, j: usize, x: XSpectra<'_>) -> Result<(), MatchError> {
        let variants = if self.turns == 4 { 2 } else { 1 };
        let with_b = self.turns >= 2;
        mac_chunked(
            x,
            Spectra { re: &self.q_re, im: &self.q_im },
            &self.offsets,
            variants,
            self.len,
            with_b.then_some(Spectra { re: &self.phase_re, im: &self.phase_im }),
            &mut self.outs,
        );
        for v in 0..variants {
            let (k_a, turn_a, k_b, turn_b) = match (self.turns, v) {
                (4, 0) => (j, Turn::R0, j + 2 * self.base, Turn::R180),
                (4, _) => (j + self.base, Turn::R90, j + 3 * self.base, Turn::R270),
                _ => (j, Turn::R0, j + self.base, Turn::R180),
            };
            self.correlation_into_volume(k_a, turn_a, 2 * v)?;
            if with_b {
                self.correlation_into_volume(k_b, turn_b, 2 * v + 1)?;
            }
        }
        Ok(())
    }

    /// Inverse FFT of accumulated spectrum `out` of `self.outs` and read into rotation `k` of
    /// the volume.
    fn correlation_into_volume(&mut self, k: usize, turn: Turn, out: usize) -> Result<(), MatchError> {
        let spec = &mut self.outs[out * self.len..(out + 1) * self.len];
        let quarter = matches!(turn, Turn::R90 | Turn::R270);
        self.fft.inverse_into(spec, &mut self.corr, quarter)?;
        let n = self.nx * self.nz;
        let dst = &mut self.volume.data[k * n..(k + 1) * n];
        let peak = match turn {
            Turn::R0 => scan(&self.corr, self.nx, self.nz, false, false, &self.ranges, dst),
            Turn::R180 => scan(&self.corr, self.nx, self.nz, true, true, &self.ranges, dst),
            Turn::R90 | Turn::R270 => {
                scan(&self.corr, self.nx, self.nz, turn == Turn::R270, turn == Turn::R90, &self.ranges, dst)
            }
        };
        self.rot_best[k] = peak;
        Ok(())
    }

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
    fn fine(&mut self, prepared: &PreparedMap, yaw: f64) -> Result<(), MatchError> {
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
    fn fine_local(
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
    fn finish(&mut self, query: &[&[f32]], prepared: &PreparedMap) -> Result<MatchResult, MatchError> {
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

    #[inline(never)]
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
#[inline(never)]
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
        // One vectorised pass for both questions, on the magnitude bits `m` (all but the sign):
        // a value is non-zero when `m` is, and non-finite when its exponent is all ones, i.e.
        // `m ≥ 0x7F80_0000`, which is when `m + 0x0080_0000` (at most 0x807F_FFFF, no
        // overflow) has its top bit set. Two ORs and an add per value.
        const MAGNITUDE: u32 = 0x7FFF_FFFF;
        const TO_TOP_BIT: u32 = 0x0080_0000;
        let (mut nz, mut bad) = ([0u32; MAX_LANES], [0u32; MAX_LANES]);
        let chunks = plane.chunks_exact(MAX_LANES);
        let tail = chunks.remainder();
        for c in chunks {
            for l in 0..MAX_LANES {
                let m = c[l].to_bits() & MAGNITUDE;
                nz[l] |= m;
                bad[l] |= m + TO_TOP_BIT;
            }
        }
        for &v in tail {
            let m = v.to_bits() & MAGNITUDE;
            nz[0] |= m;
            bad[0] |= m + TO_TOP_BIT;
        }
        let any = nz.iter().any(|&x| x != 0);
        if bad.iter().any(|&x| x & !MAGNITUDE != 0)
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

/// The spectrum (split planes, transposed layout) of the query turned by a quarter,
/// `Q'(col, row) = Q(row, W−1−col)` on a square FFT of size `n` (the grid in its top-left
/// corner), out of the query's spectrum `spec`: `Q̂'(kx, kz) = φ(kz) · Q̂(−kz, kx)`, read through
/// Hermitian symmetry `Q̂(a, b) = conj Q̂(−a, −b)` where `−kz` is not a stored column frequency.
#[inline(never)]
fn turned_spectrum(spec: &[Complex<f32>], n: usize, phase: &[Complex<f32>], re: &mut [f32], im: &mut [f32]) {
    let kx_len = n / 2 + 1;
    for kx in 0..kx_len {
        let (re_row, im_row) = (&mut re[kx * n..(kx + 1) * n], &mut im[kx * n..(kx + 1) * n]);
        let neg_kx = (n - kx) % n;
        for kz in 0..n {
            let a = if kz == 0 { 0 } else { n - kz };
            let v = if a < kx_len { spec[a * n + kx] } else { spec[kz * n + neg_kx].conj() };
            let z = phase[kz] * v;
            re_row[kz] = z.re;
            im_row[kz] = z.im;
        }
    }
}

/// The unrotated planes in the layout of [`rotate_padded`]'s output: plane `a` copied out of its
/// padded source, spans from its non-zero boxes.
#[inline(never)]
fn unrotated<'a>(
    w: usize,
    h: usize,
    n: usize,
    source: impl Fn(usize) -> (&'a [f32], &'a [Bbox]),
    dst: &mut [f32],
    spans: &mut [Span],
) {
    let (pw, pad) = (padded_width(w), crate::rotate::PAD);
    for a in 0..n {
        let (src, boxes) = source(a);
        let spans = &mut spans[a * h..(a + 1) * h];
        spans.fill((0, 0));
        // Each row's hull of the boxes on it.
        for &[x0, x1, z0, z1] in boxes {
            for span in spans.iter_mut().take(z1 + 1).skip(z0) {
                *span = if span.0 < span.1 {
                    (span.0.min(x0 as u32), span.1.max(x1 as u32 + 1))
                } else {
                    (x0 as u32, x1 as u32 + 1)
                };
            }
        }
        for (row, &(lo, hi)) in spans.iter().enumerate() {
            let (lo, hi) = (lo as usize, hi as usize);
            if lo < hi {
                let s = (row + pad) * pw + pad;
                let d = a * w * h + row * w;
                dst[d + lo..d + hi].copy_from_slice(&src[s + lo..s + hi]);
            }
        }
    }
}

/// The non-zero column span of each row of a `width`-wide plane, to a block of
/// [`MAX_LANES`] columns (the columns outside it are zero).
#[inline(never)]
fn row_spans(plane: &[f32], width: usize, spans: &mut [Span]) {
    let nonzero = |c: &[f32]| c.iter().fold(0u32, |acc, v| acc | (v.to_bits() << 1)) != 0;
    for (row, span) in plane.chunks_exact(width).zip(spans.iter_mut()) {
        let blocks = width.div_ceil(MAX_LANES);
        let block = |b: usize| &row[b * MAX_LANES..((b + 1) * MAX_LANES).min(width)];
        *span = match (0..blocks).find(|&b| nonzero(block(b))) {
            None => (0, 0),
            Some(lo) => {
                let hi = (lo..blocks).rev().find(|&b| nonzero(block(b))).unwrap_or(lo);
                ((lo * MAX_LANES) as u32, ((hi + 1) * MAX_LANES).min(width) as u32)
            }
        };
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

/// Reads a circular correlation map into a centred, masked plane: `dst(s) = src(±sz, ±sx)`
/// (row negated with `neg_row`, column negated with `neg_col`, both mod n). Returns the peak.
#[inline(never)]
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
    // The largest row maximum so far, its row and the row's first searched shift.
    let mut best_row = (f32::NEG_INFINITY, 0usize, 0i32);
    for (zi, (dst_row, range)) in dst.chunks_exact_mut(nx).zip(ranges).enumerate() {
        let Some((lo, hi)) = *range else {
            dst_row.fill(f32::NEG_INFINITY);
            continue;
        };
        // Only the shifts outside the range; those in it are written below.
        dst_row[..(lo + hx) as usize].fill(f32::NEG_INFINITY);
        dst_row[(hi + hx + 1) as usize..].fill(f32::NEG_INFINITY);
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
        let m = row_max(seg);
        if m > best_row.0 {
            best_row = (m, zi, lo);
        }
    }
    // The first maximum in row-major order: the first cell of the first row to reach it.
    let (value, zi, lo) = best_row;
    if value > f32::NEG_INFINITY {
        let row = &dst[zi * nx..(zi + 1) * nx];
        let seg = &row[(lo + hx) as usize..];
        if let Some(i) = seg.iter().position(|&v| v == value) {
            best = Peak { value: seg[i], sx: lo + i as i32, sz: zi as i32 - hz };
        }
    }
    best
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

#[inline(never)]
fn split(spec: &[Complex<f32>], re: &mut [f32], im: &mut [f32]) {
    let n = spec.len().min(re.len()).min(im.len());
    let (spec, re, im) = (&spec[..n], &mut re[..n], &mut im[..n]);
    let (cs, cr, ci) =
        (spec.chunks_exact(MAX_LANES), re.chunks_exact_mut(MAX_LANES), im.chunks_exact_mut(MAX_LANES));
    for ((z, r), i) in cs.zip(cr).zip(ci) {
        for l in 0..MAX_LANES {
            r[l] = z[l].re;
            i[l] = z[l].im;
        }
    }
    for k in n - n % MAX_LANES..n {
        re[k] = spec[k].re;
        im[k] = spec[k].im;
    }
}

#[inline(never)]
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

/// The reference side of [`mac_chunked`]: split planes, or interleaved spectra (deinterleaved a
/// chunk at a time, the same values).
#[derive(Clone, Copy)]
enum XSpectra<'a> {
    Split(Spectra<'a>),
    Interleaved(&'a [Complex<f32>]),
}

/// `x[o..o + n]` of `x` as split planes, through `buf` for interleaved spectra.
#[inline(always)]
fn x_chunk<'b>(
    x: XSpectra<'b>,
    o: usize,
    n: usize,
    buf: &'b mut [[f32; MAC_CHUNK]; 2],
) -> (&'b [f32], &'b [f32]) {
    match x {
        XSpectra::Split(sp) => (&sp.re[o..o + n], &sp.im[o..o + n]),
        XSpectra::Interleaved(z) => {
            let [br, bi] = buf;
            for ((r, i), v) in br[..n].iter_mut().zip(bi[..n].iter_mut()).zip(&z[o..o + n]) {
                (*r, *i) = (v.re, v.im);
            }
            (&br[..n], &bi[..n])
        }
    }
}

/// Elements per chunk of [`mac_chunked`]: the accumulators of a chunk (up to 8 planes) stay in
/// L1 while every pair's inputs stream past once.
const MAC_CHUNK: usize = 256;

/// The frequency-domain accumulation of one base rotation for `variants` (1 or 2) query
/// variants: `a_v = Σ_pairs x · conj(q_v)` and, with a phase table, `b_v = conj(φ) · Σ_pairs
/// x · q_v` (the 180° turn of the query), `offsets` holding each pair's `x` start and its `q`
/// start per variant. Writes `out[(2v) · len..]` (a) and `out[(2v + 1) · len..]` (b).
#[inline(never)]
fn mac_chunked(
    x: XSpectra<'_>,
    q: Spectra<'_>,
    offsets: &[(usize, [usize; 2])],
    variants: usize,
    len: usize,
    phase: Option<Spectra<'_>>,
    out: &mut [Complex<f32>],
) {
    let variants = variants.clamp(1, 2);
    let zero = [0.0f32; MAC_CHUNK];
    // [variant][ar, ai, br, bi]
    let mut acc = [[zero; 4]; 2];
    let (mut x_buf, mut y_buf) = ([zero; 2], [zero; 2]);
    let mut i0 = 0;
    while i0 < len {
        let n = MAC_CHUNK.min(len - i0);
        for acc_v in acc.iter_mut().take(variants) {
            for a in acc_v.iter_mut() {
                a[..n].fill(0.0);
            }
        }
        // Pairs two at a time: half the accumulator traffic.
        for group in offsets.chunks(2) {
            let (xo, qos) = group[0];
            let (xr, xi) = x_chunk(x, xo + i0, n, &mut x_buf);
            let second = group.get(1).map(|&(yo, qos2)| (x_chunk(x, yo + i0, n, &mut y_buf), qos2));
            for (v, acc_v) in acc.iter_mut().enumerate().take(variants) {
                let qo = qos[v];
                let (qr, qi) = (&q.re[qo + i0..qo + i0 + n], &q.im[qo + i0..qo + i0 + n]);
                let [ar, ai, br, bi] = acc_v;
                let (ar, ai, br, bi) = (&mut ar[..n], &mut ai[..n], &mut br[..n], &mut bi[..n]);
                match (second, phase.is_some()) {
                    (Some(((yr, yi), qos2)), true) => {
                        let qo2 = qos2[v];
                        let (sr, si) = (&q.re[qo2 + i0..qo2 + i0 + n], &q.im[qo2 + i0..qo2 + i0 + n]);
                        for i in 0..n {
                            let (rr, ii, ir, ri) =
                                (xr[i] * qr[i], xi[i] * qi[i], xi[i] * qr[i], xr[i] * qi[i]);
                            let (rr2, ii2, ir2, ri2) =
                                (yr[i] * sr[i], yi[i] * si[i], yi[i] * sr[i], yr[i] * si[i]);
                            ar[i] += (rr + ii) + (rr2 + ii2);
                            ai[i] += (ir - ri) + (ir2 - ri2);
                            br[i] += (rr - ii) + (rr2 - ii2);
                            bi[i] += (ir + ri) + (ir2 + ri2);
                        }
                    }
                    (None, true) => {
                        for i in 0..n {
                            let (rr, ii, ir, ri) =
                                (xr[i] * qr[i], xi[i] * qi[i], xi[i] * qr[i], xr[i] * qi[i]);
                            ar[i] += rr + ii;
                            ai[i] += ir - ri;
                            br[i] += rr - ii;
                            bi[i] += ir + ri;
                        }
                    }
                    (Some(((yr, yi), qos2)), false) => {
                        let qo2 = qos2[v];
                        let (sr, si) = (&q.re[qo2 + i0..qo2 + i0 + n], &q.im[qo2 + i0..qo2 + i0 + n]);
                        for i in 0..n {
                            ar[i] += (xr[i] * qr[i] + xi[i] * qi[i]) + (yr[i] * sr[i] + yi[i] * si[i]);
                            ai[i] += (xi[i] * qr[i] - xr[i] * qi[i]) + (yi[i] * sr[i] - yr[i] * si[i]);
                        }
                    }
                    (None, false) => {
                        for i in 0..n {
                            ar[i] += xr[i] * qr[i] + xi[i] * qi[i];
                            ai[i] += xi[i] * qr[i] - xr[i] * qi[i];
                        }
                    }
                }
            }
        }
        for (v, acc_v) in acc.iter().enumerate().take(variants) {
            let [ar, ai, br, bi] = acc_v;
            let oa = &mut out[2 * v * len + i0..2 * v * len + i0 + n];
            for ((o, &r), &i) in oa.iter_mut().zip(&ar[..n]).zip(&ai[..n]) {
                *o = Complex::new(r, i);
            }
            if let Some(p) = phase {
                let ob = &mut out[(2 * v + 1) * len + i0..(2 * v + 1) * len + i0 + n];
                let (pr, pi) = (&p.re[i0..i0 + n], &p.im[i0..i0 + n]);
                for ((((o, &r), &i), &c), &s) in ob.iter_mut().zip(&br[..n]).zip(&bi[..n]).zip(pr).zip(pi) {
                    *o = Complex::new(r * c - i * s, r * s + i * c);
                }
            }
        }
        i0 += n;
    }
}

/// `a += x · conj(q)` with `x` interleaved.
#[inline(never)]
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
    fn check_map_sorts_values_at_the_edges_of_finite_and_zero() {
        let grid = LocalGrid { width: 9, height: 3, cell_mm: 50 };
        let mut nonzero = Vec::new();
        let finite = [0.0, -0.0, f32::MIN_POSITIVE, -f32::MIN_POSITIVE / 4.0, f32::MAX, f32::MIN, 1.0];
        // Every position of a 27-cell plane: the 8-lane blocks and the tail.
        for at in [0, 7, 8, 15, 24, 26] {
            for &v in &finite {
                let mut plane = vec![0.0f32; grid.len()];
                plane[at] = v;
                check_map(&[&plane], "q", 1, grid, &mut nonzero).unwrap();
                assert_eq!(nonzero, [v != 0.0], "{v} at {at}");
            }
            for v in [f32::INFINITY, f32::NEG_INFINITY, f32::NAN, -f32::NAN] {
                let mut plane = vec![-0.0f32; grid.len()];
                plane[at] = v;
                let e = check_map(&[&plane], "q", 1, grid, &mut nonzero).unwrap_err();
                assert!(
                    matches!(e, MatchError::NonFinite { col, row, .. } if row * 9 + col == at),
                    "{v} at {at}: {e}"
                );
            }
        }
    }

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
    fn spatial_refinement_equals_the_fft_correlation() {
        use tlo2m_core::Rng;
        let mut rng = Rng::new(17);
        for (size, pad) in [(24usize, 0usize), (20, 3)] {
            let grid = LocalGrid::new(size, size, 0.05);
            let plane = |rng: &mut Rng, keep: f64| -> Vec<f32> {
                (0..grid.len())
                    .map(|_| if rng.chance(keep) { rng.uniform(-1.0, 1.0) as f32 } else { 0.0 })
                    .collect()
            };
            let reference = [plane(&mut rng, 0.8), plane(&mut rng, 0.1)];
            let query = [plane(&mut rng, 0.8), plane(&mut rng, 0.1)];
            let (r, q): (Vec<&[f32]>, Vec<&[f32]>) = (
                reference.iter().map(|p| p.as_slice()).collect(),
                query.iter().map(|p| p.as_slice()).collect(),
            );
            let config = MatchConfig { rotations: 8, pad_cells: pad, ..MatchConfig::default() };
            let mut m = Matcher::new(grid, config).unwrap();
            let prepared = m.prepare(&r, &[1.0, 0.5]).unwrap();
            m.match_prepared(&q, &prepared).unwrap();
            let yaw = 0.37;
            let local = m.fine_local(&q, &prepared, yaw, [1.2, -0.6], 30.0);
            assert!(local.is_some());
            let local_map = m.fine_map.clone();
            m.fine(&prepared, yaw).unwrap();
            let scale = m.fine_map.iter().filter(|v| v.is_finite()).fold(0.0f32, |a, v| a.max(v.abs()));
            let mut compared = 0;
            for (i, (&a, &b)) in local_map.iter().zip(&m.fine_map).enumerate() {
                if a.is_finite() {
                    compared += 1;
                    assert!((a - b).abs() <= 1e-4 * scale, "{size} {pad} shift {i}: {a} vs {b}");
                }
            }
            assert!(compared >= 9);
        }
    }

    #[test]
    fn parabola_vertex() {
        // y = −(x − 0.3)²
        let f = |x: f64| -((x - 0.3) * (x - 0.3)) as f32;
        assert!((parabola_offset(f(-1.0), f(0.0), f(1.0)) - 0.3).abs() < 1e-5);
        assert_eq!(parabola_offset(1.0, 0.0, 1.0), 0.0);
    }
}
