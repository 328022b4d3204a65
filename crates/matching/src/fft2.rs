//! Real two-dimensional FFTs built from batched rustfft transforms.
//!
//! Rows are transformed two at a time: rows `2m` and `2m + 1` are the real and imaginary parts
//! of one complex row, all such rows go through one batched complex FFT, and the two real
//! spectra are separated by Hermitian symmetry while being written out. Rows known to be zero
//! are skipped. The spectrum is kept *transposed*: `kx`-major, `kz` contiguous
//! (`spectrum[kx * nz + kz]`), so that the column transforms run as one batched rustfft call on
//! contiguous memory and the inverse can start from the same layout without transposing back.
//! Element-wise products of spectra do not care about the layout.

use std::sync::Arc;

use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};

use crate::error::MatchError;
use crate::rotate::Span;

const ZERO: Complex<f32> = Complex { re: 0.0, im: 0.0 };

/// Row pairs handled together when moving between row and transposed layouts: four pairs are
/// eight complex values, one cache line of the transposed spectrum per frequency.
const PAIR_BLOCK: usize = 4;

/// Plans and scratch for `nz × nx` real arrays (row-major, `nx` columns).
pub(crate) struct Fft2 {
    nx: usize,
    nz: usize,
    kx: usize,
    row_fwd: Arc<dyn Fft<f32>>,
    row_inv: Arc<dyn Fft<f32>>,
    col_fwd: Arc<dyn Fft<f32>>,
    col_inv: Arc<dyn Fft<f32>>,
    /// Packed row pairs, `nx` complex values each.
    rows: Vec<Complex<f32>>,
    /// Which row pairs of the last forward transform were packed (non-zero).
    live: Vec<bool>,
    scratch: Vec<Complex<f32>>,
    /// 2-D transforms done (forward and inverse), for [`crate::Matcher::transforms`].
    transforms: u64,
}

impl Fft2 {
    /// Plans transforms of `nz` rows by `nx` columns.
    pub(crate) fn new(nx: usize, nz: usize) -> Self {
        let mut planner = FftPlanner::<f32>::new();
        let row_fwd = planner.plan_fft_forward(nx);
        let row_inv = planner.plan_fft_inverse(nx);
        let col_fwd = planner.plan_fft_forward(nz);
        let col_inv = planner.plan_fft_inverse(nz);
        let kx = nx / 2 + 1;
        let scratch_len = [&row_fwd, &row_inv, &col_fwd, &col_inv]
            .iter()
            .map(|f| f.get_inplace_scratch_len())
            .max()
            .unwrap_or(0);
        let pairs = nz.div_ceil(2);
        Self {
            nx,
            nz,
            kx,
            row_fwd,
            row_inv,
            col_fwd,
            col_inv,
            rows: vec![ZERO; pairs * nx],
            live: vec![false; pairs],
            scratch: vec![ZERO; scratch_len],
            transforms: 0,
        }
    }

    /// 2-D transforms done so far, forward and inverse.
    pub(crate) fn transforms(&self) -> u64 {
        self.transforms
    }

    /// Number of complex values of a spectrum, `(nx/2 + 1) · nz`.
    pub(crate) fn spectrum_len(&self) -> usize {
        self.kx * self.nz
    }

    /// Forward transform of a `height × width` plane, zero-padded to `nz × nx`, into `out`
    /// (transposed layout, `spectrum_len` values). With `spans`, row `r` is read only within
    /// `spans[r]` and taken as zero elsewhere.
    pub(crate) fn forward(
        &mut self,
        plane: &[f32],
        width: usize,
        height: usize,
        spans: Option<&[Span]>,
        out: &mut [Complex<f32>],
    ) -> Result<(), MatchError> {
        let (nx, nz, kx) = (self.nx, self.nz, self.kx);
        if width > nx || height > nz || plane.len() < width * height || out.len() < kx * nz {
            return Err(MatchError::Internal { reason: "fft size mismatch".into() });
        }
        self.transforms += 1;
        let span = |r: usize| -> (usize, usize) {
            if r >= height {
                return (0, 0);
            }
            match spans.and_then(|s| s.get(r)) {
                Some(&(lo, hi)) => ((lo as usize).min(width), (hi as usize).min(width)),
                None if spans.is_some() => (0, 0),
                None => (0, width),
            }
        };
        // Pairs below this are in full blocks, whose separation reads no zero pair.
        let full_pairs = nz / (2 * PAIR_BLOCK) * PAIR_BLOCK;
        for (m, live) in self.live.iter_mut().enumerate() {
            let (sa, sb) = (span(2 * m), span(2 * m + 1));
            *live = sa.0 < sa.1 || sb.0 < sb.1;
            let buf = &mut self.rows[m * nx..(m + 1) * nx];
            if !*live {
                if m >= full_pairs {
                    buf.fill(ZERO);
                }
                continue;
            }
            let ra = &plane[2 * m * width..];
            let rb = if sb.0 < sb.1 { &plane[(2 * m + 1) * width..] } else { ra };
            if sa == sb {
                // Both rows over the same span (dense rows): one interleaving pass.
                let (lo, hi) = sa;
                buf[..lo].fill(ZERO);
                buf[hi..].fill(ZERO);
                for ((z, &x), &y) in buf[lo..hi].iter_mut().zip(&ra[lo..hi]).zip(&rb[lo..hi]) {
                    *z = Complex::new(x, y);
                }
            } else {
                buf.fill(ZERO);
                for (z, &v) in buf[sa.0..sa.1].iter_mut().zip(&ra[sa.0..sa.1]) {
                    z.re = v;
                }
                for (z, &v) in buf[sb.0..sb.1].iter_mut().zip(&rb[sb.0..sb.1]) {
                    z.im = v;
                }
            }
        }
        // One batched transform per run of live pairs.
        let mut m = 0;
        while m < self.live.len() {
            if !self.live[m] {
                m += 1;
                continue;
            }
            let start = m;
            while m < self.live.len() && self.live[m] {
                m += 1;
            }
            self.row_fwd.process_with_scratch(&mut self.rows[start * nx..m * nx], &mut self.scratch);
        }
        // Separate the pairs into the transposed layout, a block of pairs (one cache line of
        // the output per frequency) at a time:
        // X_a(k) = (Z(k) + conj Z(−k)) / 2, X_b(k) = (Z(k) − conj Z(−k)) / 2i.
        let pairs = self.live.len();
        for m0 in (0..pairs).step_by(PAIR_BLOCK) {
            let m1 = (m0 + PAIR_BLOCK).min(pairs);
            let r0 = 2 * m0;
            let r1 = (2 * m1).min(nz);
            let block = &self.rows[m0 * nx..m1 * nx];
            if r1 - r0 == 2 * PAIR_BLOCK {
                // A full block: the same arithmetic with fixed trip counts, and zeros for a
                // block of zero rows.
                if self.live[m0..m1].iter().all(|&l| !l) {
                    for k in 0..kx {
                        out[k * nz + r0..k * nz + r1].fill(ZERO);
                    }
                    continue;
                }
                let rows: [&[Complex<f32>]; PAIR_BLOCK] =
                    std::array::from_fn(|p| &block[p * nx..(p + 1) * nx]);
                let live: [bool; PAIR_BLOCK] = std::array::from_fn(|p| self.live[m0 + p]);
                for k in 0..kx {
                    let kn = if k == 0 { 0 } else { nx - k };
                    let dst = &mut out[k * nz + r0..k * nz + r0 + 2 * PAIR_BLOCK];
                    for (p, z) in rows.iter().enumerate() {
                        // A zero pair (not zeroed in `rows`) separates into zeros.
                        if !live[p] {
                            (dst[2 * p], dst[2 * p + 1]) = (ZERO, ZERO);
                            continue;
                        }
                        let (p_, q) = (z[k], z[kn]);
                        let x = separate([p_.re, p_.im, q.re, q.im]);
                        dst[2 * p] = Complex::new(x[0], x[1]);
                        dst[2 * p + 1] = Complex::new(x[2], x[3]);
                    }
                }
                continue;
            }
            for k in 0..kx {
                let kn = (nx - k) % nx;
                let dst = &mut out[k * nz + r0..k * nz + r1];
                let mut pairs = dst.chunks_exact_mut(2);
                let mut rows = block.chunks_exact(nx);
                for (d, z) in (&mut pairs).zip(&mut rows) {
                    let (p, q) = (z[k], z[kn]);
                    let x = separate([p.re, p.im, q.re, q.im]);
                    d[0] = Complex::new(x[0], x[1]);
                    d[1] = Complex::new(x[2], x[3]);
                }
                // An odd last row: only its real part.
                if let (Some(d), Some(z)) = (pairs.into_remainder().first_mut(), rows.next()) {
                    let (p, q) = (z[k], z[kn]);
                    let x = separate([p.re, p.im, q.re, q.im]);
                    *d = Complex::new(x[0], x[1]);
                }
            }
        }
        self.col_fwd.process_with_scratch(&mut out[..kx * nz], &mut self.scratch);
        Ok(())
    }

    /// Inverse transform (unnormalised: the result is `nx · nz` times the true inverse) of a
    /// transposed spectrum, which is destroyed, into `out` (`nz × nx`, row-major).
    pub(crate) fn inverse(
        &mut self,
        spectrum: &mut [Complex<f32>],
        out: &mut [f32],
    ) -> Result<(), MatchError> {
        self.inverse_into(spectrum, out, false)
    }

    /// [`Fft2::inverse`], with `transposed` writing `out` as `nx × nz` (`out[col * nz + row]`).
    pub(crate) fn inverse_into(
        &mut self,
        spectrum: &mut [Complex<f32>],
        out: &mut [f32],
        transposed: bool,
    ) -> Result<(), MatchError> {
        let (nx, nz, kx) = (self.nx, self.nz, self.kx);
        if spectrum.len() < kx * nz || out.len() < nx * nz {
            return Err(MatchError::Internal { reason: "fft size mismatch".into() });
        }
        self.transforms += 1;
        let spectrum = &mut spectrum[..kx * nz];
        self.col_inv.process_with_scratch(spectrum, &mut self.scratch);
        let pairs = nz.div_ceil(2);
        let even = nx.is_multiple_of(2);
        // Row pair (a, b): Z = A + iB over all nx bins, A and B extended by Hermitian symmetry;
        // its inverse is a + ib.
        for m0 in (0..pairs).step_by(PAIR_BLOCK) {
            let m1 = (m0 + PAIR_BLOCK).min(pairs);
            let (r0, r1) = (2 * m0, (2 * m1).min(nz));
            let block = &mut self.rows[m0 * nx..m1 * nx];
            if r1 - r0 == 2 * PAIR_BLOCK {
                // A full block: the same arithmetic with fixed trip counts.
                let (b0, rest) = block.split_at_mut(nx);
                let (b1, rest) = rest.split_at_mut(nx);
                let (b2, b3) = rest.split_at_mut(nx);
                let mut bufs = [b0, b1, b2, b3];
                // The bins that have a mirror and are not real, 1 ≤ k < nx − kx + 1, without
                // branches; then the others.
                let bulk = 1..(nx + 1 - kx).min(kx);
                for k in bulk.clone() {
                    let src = &spectrum[k * nz + r0..k * nz + r0 + 2 * PAIR_BLOCK];
                    let j = nx - k;
                    for (p, buf) in bufs.iter_mut().enumerate() {
                        let (pa, pb) = (src[2 * p], src[2 * p + 1]);
                        let (zk, zj) = unseparate([pa.re, pa.im, pb.re, pb.im]);
                        buf[k] = Complex::new(zk[0], zk[1]);
                        buf[j] = Complex::new(zj[0], zj[1]);
                    }
                }
                for k in (0..kx).filter(|k| !bulk.contains(k)) {
                    let src = &spectrum[k * nz + r0..k * nz + r0 + 2 * PAIR_BLOCK];
                    let real = k == 0 || (even && k == kx - 1);
                    let j = nx - k;
                    let mirror = k > 0 && j >= kx;
                    for (p, buf) in bufs.iter_mut().enumerate() {
                        let (mut pa, mut pb) = (src[2 * p], src[2 * p + 1]);
                        if real {
                            pa.im = 0.0;
                            pb.im = 0.0;
                        }
                        let (zk, zj) = unseparate([pa.re, pa.im, pb.re, pb.im]);
                        buf[k] = Complex::new(zk[0], zk[1]);
                        if mirror {
                            buf[j] = Complex::new(zj[0], zj[1]);
                        }
                    }
                }
                continue;
            }
            for k in 0..kx {
                let src = &spectrum[k * nz + r0..k * nz + r1];
                let real = k == 0 || (even && k == kx - 1);
                let j = nx - k;
                let mirror = k > 0 && j >= kx;
                for (s, buf) in src.chunks(2).zip(block.chunks_exact_mut(nx)) {
                    let mut pa = s[0];
                    let mut pb = s.get(1).copied().unwrap_or(ZERO);
                    // The DC (and, for even lengths, Nyquist) bins of a real row are real; drop
                    // the round-off of the column transforms there.
                    if real {
                        pa.im = 0.0;
                        pb.im = 0.0;
                    }
                    let (zk, zj) = unseparate([pa.re, pa.im, pb.re, pb.im]);
                    buf[k] = Complex::new(zk[0], zk[1]);
                    if mirror {
                        buf[j] = Complex::new(zj[0], zj[1]);
                    }
                }
            }
        }
        self.row_inv.process_with_scratch(&mut self.rows[..pairs * nx], &mut self.scratch);
        if transposed {
            // A block of row pairs at a time: eight consecutive floats per output row.
            for m0 in (0..pairs).step_by(PAIR_BLOCK) {
                let m1 = (m0 + PAIR_BLOCK).min(pairs);
                let (r0, r1) = (2 * m0, (2 * m1).min(nz));
                let block = &self.rows[m0 * nx..m1 * nx];
                if r1 - r0 == 2 * PAIR_BLOCK {
                    let rows: [&[Complex<f32>]; PAIR_BLOCK] =
                        std::array::from_fn(|p| &block[p * nx..(p + 1) * nx]);
                    for c in 0..nx {
                        let dst = &mut out[c * nz + r0..c * nz + r0 + 2 * PAIR_BLOCK];
                        for (p, z) in rows.iter().enumerate() {
                            (dst[2 * p], dst[2 * p + 1]) = (z[c].re, z[c].im);
                        }
                    }
                    continue;
                }
                for c in 0..nx {
                    let dst = &mut out[c * nz + r0..c * nz + r1];
                    let mut pairs = dst.chunks_exact_mut(2);
                    let mut rows = block.chunks_exact(nx);
                    for (d, z) in (&mut pairs).zip(&mut rows) {
                        (d[0], d[1]) = (z[c].re, z[c].im);
                    }
                    if let (Some(d), Some(z)) = (pairs.into_remainder().first_mut(), rows.next()) {
                        *d = z[c].re;
                    }
                }
            }
            return Ok(());
        }
        for (m, z) in self.rows.chunks_exact(nx).take(pairs).enumerate() {
            let (a, b) = (2 * m, 2 * m + 1);
            for (o, v) in out[a * nx..(a + 1) * nx].iter_mut().zip(z) {
                *o = v.re;
            }
            if b < nz {
                for (o, v) in out[b * nx..(b + 1) * nx].iter_mut().zip(z) {
                    *o = v.im;
                }
            }
        }
        Ok(())
    }
}

/// The two real rows' spectra at bin `k`, `(X_a(k), X_b(k))` as four floats, from `s = (Z(k).re,
/// Z(k).im, Z(−k).re, Z(−k).im)` of their packed row `Z = a + ib`: `X_a = (Z(k) + conj Z(−k)) / 2`,
/// `X_b = (Z(k) − conj Z(−k)) / 2i`. Written on four lanes (see [`unseparate`]).
#[inline(always)]
fn separate(s: [f32; 4]) -> [f32; 4] {
    let (x, y) = ([s[0], s[1], s[1], s[2]], [s[2], s[3], s[3], s[0]]);
    [0.5 * (x[0] + y[0]), 0.5 * (x[1] - y[1]), 0.5 * (x[2] + y[2]), 0.5 * (x[3] - y[3])]
}

/// Row pair (a, b) of the inverse at bin `k` from `s = (A.re, A.im, B.re, B.im)` at `k`: `Z(k) =
/// A + iB` and `Z(−k) = conj A + i conj B` (A and B Hermitian). Written on four lanes so that it
/// compiles to a few vector instructions.
#[inline(always)]
fn unseparate(s: [f32; 4]) -> ([f32; 2], [f32; 2]) {
    let (x, y) = ([s[0], s[1], s[0], s[2]], [s[3], s[2], s[3], s[1]]);
    ([x[0] - y[0], x[1] + y[1]], [x[2] + y[2], x[3] - y[3]])
}

/// The bare rustfft transforms of one real 2-D FFT of a [`crate::Matcher`]'s size, laid out as
/// the matcher lays them out: the complex row transforms that carry two real rows each, then the
/// column transforms of the half spectrum, each batch one rustfft call on data that stays in
/// cache, with none of the packing, separating and transposing around them: the floor of one
/// dense transform. An inverse transform (its output is dense) costs at least this; a forward
/// transform of a sparse plane skips its zero row pairs, never the column transforms, so it costs
/// at least about half. `tlo2m perf` and the matching bench report a match against its
/// transforms ([`crate::Matcher::transforms`]) times this.
///
/// The buffers hold zeros, so that repeated runs in place stay finite; on x86-64 and AArch64 the
/// transforms' speed does not depend on the values (no subnormals arise).
pub struct FftFloor {
    /// The matcher's own plans and row buffer (zeros: no transform of it runs).
    fft: Fft2,
    /// The half spectrum's columns, transposed layout.
    cols: Vec<Complex<f32>>,
}

impl FftFloor {
    /// The floor of a matcher on `grid` with `config` (its FFT size: the grid plus
    /// [`crate::MatchConfig::pad_cells`] on each axis).
    pub fn new(grid: tlo2m_core::LocalGrid, config: &crate::MatchConfig) -> Self {
        let fft = Fft2::new(grid.width + config.pad_cells, grid.height + config.pad_cells);
        let cols = vec![ZERO; fft.spectrum_len()];
        Self { fft, cols }
    }

    /// One real 2-D transform's row and column transforms, with [`crate::Matcher`]'s plans.
    pub fn run(&mut self) {
        let f = &mut self.fft;
        f.row_fwd.process_with_scratch(&mut f.rows, &mut f.scratch);
        f.col_fwd.process_with_scratch(&mut self.cols, &mut f.scratch);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tlo2m_core::Rng;

    #[test]
    fn round_trip_and_dft_oracle() {
        let mut rng = Rng::new(11);
        for &(w, h, nx, nz) in &[(6usize, 5usize, 8usize, 6usize), (7, 7, 7, 9), (16, 16, 16, 16)] {
            let plane: Vec<f32> = (0..w * h).map(|_| rng.uniform(-1.0, 1.0) as f32).collect();
            let mut f = Fft2::new(nx, nz);
            let mut spec = vec![Complex::new(0.0, 0.0); f.spectrum_len()];
            f.forward(&plane, w, h, None, &mut spec).unwrap();
            // Against the textbook DFT.
            for kx in 0..nx / 2 + 1 {
                for kz in 0..nz {
                    let mut acc = Complex::new(0.0f64, 0.0);
                    for r in 0..h {
                        for c in 0..w {
                            let ph = -std::f64::consts::TAU
                                * ((kx * c) as f64 / nx as f64 + (kz * r) as f64 / nz as f64);
                            acc += Complex::new(ph.cos(), ph.sin()) * plane[r * w + c] as f64;
                        }
                    }
                    let got = spec[kx * nz + kz];
                    assert!((got.re as f64 - acc.re).abs() < 1e-4 && (got.im as f64 - acc.im).abs() < 1e-4);
                }
            }
            let mut out = vec![0.0f32; nx * nz];
            f.inverse(&mut spec, &mut out).unwrap();
            let n = (nx * nz) as f32;
            for r in 0..nz {
                for c in 0..nx {
                    let want = if r < h && c < w { plane[r * w + c] } else { 0.0 };
                    assert!((out[r * nx + c] / n - want).abs() < 1e-5);
                }
            }
        }
    }
}
