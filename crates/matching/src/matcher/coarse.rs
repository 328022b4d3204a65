//! The coarse stage: the score volume over every searched shift and every rotation of the
//! stack, by FFTs. Each base rotation's reference spectra (resampled, or copied for the
//! unrotated one) meet the query's spectra and, on a square grid, those of its quarter turn, in
//! one cache-blocked multiply-accumulate ([`mac_chunked`]) that also yields the half turns; one
//! inverse FFT per rotation and [`scan`] read each correlation into the centred, masked volume.

use rustfft::num_complex::Complex;

use super::peak::{Peak, row_max};
use super::prepared::{PreparedMap, check_map};
use super::{MAX_LANES, MatchResult, Matcher};
use crate::error::MatchError;
use crate::rotate::{Bbox, Span, padded_len, padded_width, rotate_padded};

/// How a correlation map computed for a query variant is read into the volume of rotation
/// `θ_j + ψ`: `volume(s) = corr(R_ψ s)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Turn {
    R0,
    R90,
    R180,
    R270,
}

impl Matcher {
    /// Resamples `n` planes of `source` at base rotation `j` into `self.rotated` and
    /// `self.rotated_spans`.
    pub(super) fn rotated_spectra<'a>(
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

    /// [`Matcher::match_prepared`] on a [`PreparedMap`] without spectra: each base rotation's
    /// reference spectra (of the channels non-empty in both maps only) are computed and used
    /// straight away. The same operations in the same order, so bit-identical results.
    pub(super) fn match_fused(
        &mut self,
        query: &[&[f32]],
        prepared: &PreparedMap,
    ) -> Result<MatchResult, MatchError> {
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
    pub(super) fn coarse(&mut self, query: &[&[f32]], prepared: &PreparedMap) -> Result<(), MatchError> {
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

/// Reads a circular correlation map into a centred, masked plane: `dst(s) = src(±sz, ±sx)`
/// (row negated with `neg_row`, column negated with `neg_col`, both mod n). Returns the peak.
#[inline(never)]
pub(super) fn scan(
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

#[inline(never)]
pub(super) fn split(spec: &[Complex<f32>], re: &mut [f32], im: &mut [f32]) {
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
pub(super) fn interleave(re: &[f32], im: &[f32], spec: &mut [Complex<f32>]) {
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
pub(super) fn mac_conj_interleaved(
    a_re: &mut [f32],
    a_im: &mut [f32],
    x: &[Complex<f32>],
    qr: &[f32],
    qi: &[f32],
) {
    let n = a_re.len();
    let (a_im, x, qr, qi) = (&mut a_im[..n], &x[..n], &qr[..n], &qi[..n]);
    for i in 0..n {
        a_re[i] += x[i].re * qr[i] + x[i].im * qi[i];
        a_im[i] += x[i].im * qr[i] - x[i].re * qi[i];
    }
}
