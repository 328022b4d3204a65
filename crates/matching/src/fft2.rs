//! Real two-dimensional FFTs built from realfft row transforms and rustfft column transforms.
//!
//! The spectrum is kept *transposed*: `kx`-major, `kz` contiguous (`spectrum[kx * nz + kz]`), so
//! that the column transforms run as one batched rustfft call on contiguous memory and the
//! inverse can start from the same layout without transposing back. Element-wise products of
//! spectra do not care about the layout.

use std::sync::Arc;

use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};

use crate::error::MatchError;

/// Edge of the square tiles of the blocked transpose: 16 complex values are two cache lines,
/// and a 16 × 16 tile of source and destination stays in L1.
const TRANSPOSE_TILE: usize = 16;

/// Plans and scratch for `nz × nx` real arrays (row-major, `nx` columns).
pub(crate) struct Fft2 {
    nx: usize,
    nz: usize,
    kx: usize,
    r2c: Arc<dyn RealToComplex<f32>>,
    c2r: Arc<dyn ComplexToReal<f32>>,
    col_fwd: Arc<dyn Fft<f32>>,
    col_inv: Arc<dyn Fft<f32>>,
    row_in: Vec<f32>,
    rows: Vec<Complex<f32>>,
    row_scratch: Vec<Complex<f32>>,
    col_scratch: Vec<Complex<f32>>,
}

impl Fft2 {
    /// Plans transforms of `nz` rows by `nx` columns.
    pub(crate) fn new(nx: usize, nz: usize) -> Self {
        let mut real_planner = RealFftPlanner::<f32>::new();
        let r2c = real_planner.plan_fft_forward(nx);
        let c2r = real_planner.plan_fft_inverse(nx);
        let mut planner = FftPlanner::<f32>::new();
        let col_fwd = planner.plan_fft_forward(nz);
        let col_inv = planner.plan_fft_inverse(nz);
        let kx = nx / 2 + 1;
        let row_scratch_len = r2c.get_scratch_len().max(c2r.get_scratch_len());
        let col_scratch_len = col_fwd.get_inplace_scratch_len().max(col_inv.get_inplace_scratch_len());
        Self {
            nx,
            nz,
            kx,
            r2c,
            c2r,
            col_fwd,
            col_inv,
            row_in: vec![0.0; nx],
            rows: vec![Complex::new(0.0, 0.0); kx * nz],
            row_scratch: vec![Complex::new(0.0, 0.0); row_scratch_len],
            col_scratch: vec![Complex::new(0.0, 0.0); col_scratch_len],
        }
    }

    /// Number of complex values of a spectrum, `(nx/2 + 1) · nz`.
    pub(crate) fn spectrum_len(&self) -> usize {
        self.kx * self.nz
    }

    /// Forward transform of a `height × width` plane, zero-padded to `nz × nx`, into `out`
    /// (transposed layout, `spectrum_len` values).
    pub(crate) fn forward(
        &mut self,
        plane: &[f32],
        width: usize,
        height: usize,
        out: &mut [Complex<f32>],
    ) -> Result<(), MatchError> {
        let kx = self.kx;
        for (r, row_out) in self.rows.chunks_exact_mut(kx).enumerate() {
            if r < height {
                let src = &plane[r * width..(r + 1) * width];
                self.row_in[..width].copy_from_slice(src);
                self.row_in[width..].fill(0.0);
                self.r2c
                    .process_with_scratch(&mut self.row_in, row_out, &mut self.row_scratch)
                    .map_err(fft_error)?;
            } else {
                row_out.fill(Complex::new(0.0, 0.0));
            }
        }
        transpose(&self.rows, self.nz, kx, out);
        self.col_fwd.process_with_scratch(out, &mut self.col_scratch);
        Ok(())
    }

    /// Inverse transform (unnormalised: the result is `nx · nz` times the true inverse) of a
    /// transposed spectrum, which is destroyed, into `out` (`nz × nx`, row-major).
    pub(crate) fn inverse(
        &mut self,
        spectrum: &mut [Complex<f32>],
        out: &mut [f32],
    ) -> Result<(), MatchError> {
        let kx = self.kx;
        self.col_inv.process_with_scratch(spectrum, &mut self.col_scratch);
        transpose(spectrum, kx, self.nz, &mut self.rows);
        let even = self.nx.is_multiple_of(2);
        for (row_spec, row_out) in self.rows.chunks_exact_mut(kx).zip(out.chunks_exact_mut(self.nx)) {
            // The DC (and, for even lengths, Nyquist) bins of a real row are real; round-off of
            // the column transforms leaves a tiny imaginary part there that realfft would reject.
            row_spec[0].im = 0.0;
            if even {
                row_spec[kx - 1].im = 0.0;
            }
            self.c2r.process_with_scratch(row_spec, row_out, &mut self.row_scratch).map_err(fft_error)?;
        }
        Ok(())
    }
}

fn fft_error(e: realfft::FftError) -> MatchError {
    MatchError::Internal { reason: format!("realfft: {e}") }
}

/// Blocked transpose of a `rows × cols` row-major array into `cols × rows`.
pub(crate) fn transpose<T: Copy>(src: &[T], rows: usize, cols: usize, dst: &mut [T]) {
    debug_assert!(src.len() >= rows * cols && dst.len() >= rows * cols);
    for r0 in (0..rows).step_by(TRANSPOSE_TILE) {
        let r1 = (r0 + TRANSPOSE_TILE).min(rows);
        for c0 in (0..cols).step_by(TRANSPOSE_TILE) {
            let c1 = (c0 + TRANSPOSE_TILE).min(cols);
            for r in r0..r1 {
                let src_row = &src[r * cols + c0..r * cols + c1];
                for (c, &v) in (c0..c1).zip(src_row) {
                    dst[c * rows + r] = v;
                }
            }
        }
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
            f.forward(&plane, w, h, &mut spec).unwrap();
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

#[cfg(test)]
mod timing {
    use super::*;
    use std::time::Instant;

    #[test]
    #[ignore]
    fn fft_and_rotate_timing() {
        let n = 128;
        let plane: Vec<f32> = (0..n * n).map(|i| ((i * 7919) % 13) as f32).collect();
        let mut f = Fft2::new(n, n);
        let mut spec = vec![Complex::new(0.0, 0.0); f.spectrum_len()];
        let mut out = vec![0.0; n * n];
        let reps = 2000;
        let t = Instant::now();
        for _ in 0..reps {
            f.forward(&plane, n, n, &mut spec).unwrap();
        }
        println!("forward {:.1} µs", t.elapsed().as_secs_f64() * 1e6 / reps as f64);
        let t = Instant::now();
        for _ in 0..reps {
            f.inverse(&mut spec, &mut out).unwrap();
        }
        println!("inverse {:.1} µs", t.elapsed().as_secs_f64() * 1e6 / reps as f64);
        let t = Instant::now();
        for _ in 0..reps {
            crate::rotate::rotate_plane(&plane, n, n, 0.3, &mut out);
        }
        println!("rotate {:.1} µs", t.elapsed().as_secs_f64() * 1e6 / reps as f64);
        let mut tr = vec![Complex::new(0.0, 0.0); f.spectrum_len()];
        let t = Instant::now();
        for _ in 0..reps {
            transpose(&spec, n, n / 2 + 1, &mut tr);
        }
        println!("transpose {:.1} µs", t.elapsed().as_secs_f64() * 1e6 / reps as f64);
    }
}
