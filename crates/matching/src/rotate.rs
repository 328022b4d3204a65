//! The rotation resampler shared by the FFT matcher and the direct reference, so that the two
//! compute the same score volume to float tolerance.

/// Zero cells around each padded source plane, on every side: a bilinear sample in a column
/// span (computed in f64 to touch the non-zero box, then widened by up to three columns) reads
/// at most five cells beyond the grid, and offsetting coordinates by this much keeps them at
/// least 2 so that [`floor_magic`] applies.
pub(crate) const PAD: usize = 6;

/// Inclusive box `[x0, x1, z0, z1]` of a plane's non-zero cells.
pub(crate) type Bbox = [usize; 4];

/// Half-open column span `[lo, hi)` of an output row that may hold non-zero values; the row is
/// zero outside it (and entirely when `lo == hi`).
pub(crate) type Span = (u32, u32);

/// Width of a padded plane for a grid `width` cells wide.
pub(crate) fn padded_width(width: usize) -> usize {
    width + 2 * PAD
}

/// Cells of a padded plane.
pub(crate) fn padded_len(width: usize, height: usize) -> usize {
    (width + 2 * PAD) * (height + 2 * PAD)
}

/// Copies `src` (`width × height`) times `scale` into the middle of `dst` (a padded plane,
/// [`padded_len`] cells, zeroed around) and returns the box of its non-zero cells.
pub(crate) fn pad_plane(
    src: &[f32],
    width: usize,
    height: usize,
    scale: f32,
    dst: &mut [f32],
) -> Option<Bbox> {
    let pw = padded_width(width);
    dst.fill(0.0);
    let mut bbox: Option<Bbox> = None;
    for (row, src_row) in src.chunks_exact(width).take(height).enumerate() {
        let o = (row + PAD) * pw + PAD;
        let dst_row = &mut dst[o..o + width];
        let (mut first, mut last) = (usize::MAX, 0);
        for (col, (d, &v)) in dst_row.iter_mut().zip(src_row).enumerate() {
            *d = v * scale;
            if v != 0.0 {
                first = first.min(col);
                last = col;
            }
        }
        if first != usize::MAX {
            bbox = Some(match bbox {
                None => [first, last, row, row],
                Some([x0, x1, z0, _]) => [x0.min(first), x1.max(last), z0, row],
            });
        }
    }
    bbox
}

/// Per-row scratch of [`rotate_padded`]: source index and bilinear weights of each column,
/// computed once and shared by every channel.
#[derive(Clone, Debug, Default)]
pub(crate) struct RowGeometry {
    idx: Vec<u32>,
    ax: Vec<f32>,
    az: Vec<f32>,
}

/// [`rotate_plane`] of `n` padded planes at once (plane `a` is `source(a)`: the padded plane
/// and its non-zero box). Output plane `a` is `dst[a·w·h..]`, valid only within its row spans
/// `spans[a·h + row]`, i.e. it is zero outside them (cells there are not written). The sampling
/// geometry of each row is computed once for all planes and, like the values, depends only on
/// the plane and the yaw (not on which other planes are rotated along).
#[allow(clippy::too_many_arguments)]
#[inline(never)]
pub(crate) fn rotate_padded<'a>(
    width: usize,
    height: usize,
    yaw_rad: f64,
    n: usize,
    source: impl Fn(usize) -> (&'a [f32], Option<Bbox>),
    geometry: &mut RowGeometry,
    dst: &mut [f32],
    spans: &mut [Span],
) {
    let (w, h) = (width, height);
    let cells = w * h;
    let pw = padded_width(w);
    let plen = padded_len(w, h);
    if dst.len() < n * cells || spans.len() < n * h {
        return;
    }
    geometry.idx.resize(w, 0);
    geometry.ax.resize(w, 0.0);
    geometry.az.resize(w, 0.0);
    let (s, c) = yaw_rad.sin_cos();
    // Cell (col, row) has body coordinates (col − cx, row − cz) in cells, with cx = width/2 − ½.
    let cx = w as f64 / 2.0 - 0.5;
    let cz = h as f64 / 2.0 - 0.5;
    let pad = PAD as f64;
    let (dx, dz) = (c as f32, -s as f32);
    for row in 0..h {
        let v = row as f64 - cz;
        // Padded source coordinates of column 0 of this row; each column step adds (c, −s).
        let sx0 = -cx * c + v * s + cx + pad;
        let sz0 = cx * s + v * c + cz + pad;
        // Each plane's span, and their union.
        let (mut ulo, mut uhi) = (w, 0);
        for a in 0..n {
            let span = match source(a).1 {
                None => (0, 0),
                Some([x0, x1, z0, z1]) => {
                    // The sample touches the box iff floor(f) ∈ [lo − 1, hi], i.e. f ∈ [lo − 1, hi + 1).
                    let (lx, hx) = column_span(sx0, c, x0 as f64 - 1.0 + pad, x1 as f64 + 1.0 + pad, w);
                    let (lz, hz) = column_span(sz0, -s, z0 as f64 - 1.0 + pad, z1 as f64 + 1.0 + pad, w);
                    let (lo, hi) = (lx.max(lz), hx.min(hz));
                    if lo < hi { (lo, hi) } else { (0, 0) }
                }
            };
            spans[a * h + row] = (span.0 as u32, span.1 as u32);
            if span.0 < span.1 {
                ulo = ulo.min(span.0);
                uhi = uhi.max(span.1);
            }
        }
        if ulo >= uhi {
            continue;
        }
        // Geometry from column 0 (a product, not a running sum, and independent of the span).
        let (gx0, gz0) = (sx0 as f32, sz0 as f32);
        let idx = &mut geometry.idx[ulo..uhi];
        let gax = &mut geometry.ax[ulo..uhi];
        let gaz = &mut geometry.az[ulo..uhi];
        let pw32 = pw as u32;
        for (k, ((i, ax), az)) in idx.iter_mut().zip(gax.iter_mut()).zip(gaz.iter_mut()).enumerate() {
            let col = (ulo + k) as f32;
            let (gx, gz) = (gx0 + col * dx, gz0 + col * dz);
            let ((x, xf), (z, zf)) = (floor_magic(gx), floor_magic(gz));
            *ax = gx - xf;
            *az = gz - zf;
            *i = z.wrapping_mul(pw32).wrapping_add(x);
        }
        for a in 0..n {
            let (lo, hi) = spans[a * h + row];
            if lo >= hi {
                continue;
            }
            let (lo, hi) = (lo as usize, hi as usize);
            let src = source(a).0;
            let src = &src[..plen.min(src.len())];
            // Every index of a span is at most this (see `PAD`); clamping keeps bad input from
            // reading out of bounds without a branch.
            let last = src.len().saturating_sub(pw + 2);
            let out = &mut dst[a * cells + row * w + lo..a * cells + row * w + hi];
            let (idx, gax, gaz) = (&geometry.idx[lo..hi], &geometry.ax[lo..hi], &geometry.az[lo..hi]);
            bilinear_row(src, pw, last, idx, gax, gaz, out);
        }
    }
}

/// Lanes of [`bilinear_row`]'s blocks: the four corner gathers are scalar, the interpolation
/// runs on whole blocks (vectorised).
const LANES: usize = 8;

/// `out[k]` = bilinear sample of the padded plane `src` (row stride `pw`) at top-left index
/// `idx[k]` (clamped to `last`) with weights `ax[k]`, `az[k]`.
#[inline(always)]
fn bilinear_row(src: &[f32], pw: usize, last: usize, idx: &[u32], ax: &[f32], az: &[f32], out: &mut [f32]) {
    let n = out.len().min(idx.len()).min(ax.len()).min(az.len());
    let (idx, ax, az, out) = (&idx[..n], &ax[..n], &az[..n], &mut out[..n]);
    let blocks = n / LANES;
    for blk in 0..blocks {
        let r = blk * LANES..(blk + 1) * LANES;
        let (idx, ax, az) = (&idx[r.clone()], &ax[r.clone()], &az[r.clone()]);
        let (mut a, mut b, mut d, mut e) =
            ([0.0f32; LANES], [0.0f32; LANES], [0.0f32; LANES], [0.0f32; LANES]);
        for l in 0..LANES {
            let i = (idx[l] as usize).min(last);
            let t = &src[i..i + pw + 2];
            (a[l], b[l], d[l], e[l]) = (t[0], t[1], t[pw], t[pw + 1]);
        }
        let o = &mut out[r];
        for l in 0..LANES {
            let top = a[l] + (b[l] - a[l]) * ax[l];
            let bottom = d[l] + (e[l] - d[l]) * ax[l];
            o[l] = top + (bottom - top) * az[l];
        }
    }
    for k in blocks * LANES..n {
        let i = (idx[k] as usize).min(last);
        let t = &src[i..i + pw + 2];
        let top = t[0] + (t[1] - t[0]) * ax[k];
        let bottom = t[pw] + (t[pw + 1] - t[pw]) * ax[k];
        out[k] = top + (bottom - top) * az[k];
    }
}

/// `(n, n as f32)` with `n` the floor of `g` or, when `g` is an integer, possibly `g − 1` (then
/// the bilinear weight `g − n` is 1, which interpolates the same value), for `0.5 ≤ g < 2²²`:
/// adding 2²³ − ½ rounds `g − ½` to an integer in the mantissa. Branch-free and vectorisable,
/// unlike a saturating cast.
#[inline(always)]
fn floor_magic(g: f32) -> (u32, f32) {
    const MAGIC: f32 = 8_388_607.5;
    let t = g + MAGIC;
    let n = t.to_bits().wrapping_sub(0x4B00_0000);
    (n, t - 8_388_608.0)
}

#[inline(always)]
/// The columns `col ∈ [lo, hi)` of `0..cols` for which `a + col · d` may lie in `[low, high)`:
/// the exact set widened by one or two columns on each side.
fn column_span(a: f64, d: f64, low: f64, high: f64, cols: usize) -> (usize, usize) {
    if d.abs() < 1e-9 {
        return if a >= low - 1.0 && a < high + 1.0 { (0, cols) } else { (0, 0) };
    }
    let (t0, t1) = ((low - a) / d, (high - a) / d);
    let (t0, t1) = (t0.min(t1), t0.max(t1));
    // Truncation is within a column of floor and ceil (`floor` is a libm call on baseline
    // x86-64), so widen by one more column.
    let c = cols as f64;
    let lo = (t0.clamp(-4.0, c + 4.0) as i64 - 2).clamp(0, cols as i64) as usize;
    let hi = (t1.clamp(-4.0, c + 4.0) as i64 + 3).clamp(0, cols as i64) as usize;
    if hi <= lo { (0, 0) } else { (lo, hi) }
}

/// Resamples `src` (a `width × height` plane on a [`tlo2m_core::LocalGrid`]) rotated by
/// `yaw_rad` about the grid's reference point (the centre corner): `dst(p) = src(R_yaw · p)` for
/// every cell centre `p` in body coordinates, `R_yaw` being [`tlo2m_core::Se2::rotate`]'s
/// rotation (`x' = x cos + z sin`, `z' = −x sin + z cos`). Bilinear interpolation between cell
/// centres; the outside of the grid reads as zero (unknown), so values fade over the last cell.
///
/// In words: `dst` is the map seen from a frame turned by `yaw_rad` (a body point `p` of the new
/// frame is the point `R_yaw p` of the old one).
pub fn rotate_plane(src: &[f32], width: usize, height: usize, yaw_rad: f64, dst: &mut [f32]) {
    let n = width * height;
    if src.len() < n || dst.len() < n || n == 0 {
        return;
    }
    let mut padded = vec![0.0f32; padded_len(width, height)];
    let bbox = pad_plane(&src[..n], width, height, 1.0, &mut padded);
    let mut spans = vec![(0u32, 0u32); height];
    let mut geometry = RowGeometry::default();
    let dst = &mut dst[..n];
    rotate_padded(width, height, yaw_rad, 1, |_| (&padded, bbox), &mut geometry, dst, &mut spans);
    for (row, &(lo, hi)) in dst.chunks_exact_mut(width).zip(&spans) {
        let (lo, hi) = (lo as usize, hi as usize);
        if lo >= hi {
            row.fill(0.0);
        } else {
            row[..lo].fill(0.0);
            row[hi..].fill(0.0);
        }
    }
}

/// Exact rotation of a square `n × n` plane by a multiple of 90° (`quarter_turns · π/2`), the
/// same map as [`rotate_plane`] at that angle but without interpolation: cells land on cells.
#[cfg(test)]
pub(crate) fn rotate_quarter_turns(src: &[f32], n: usize, quarter_turns: usize, dst: &mut [f32]) {
    // dst(p) = src(R p); with R(90°)(u, v) = (v, −u) in body cells, dst(col, row) =
    // src(row, n−1−col) for one quarter turn.
    for row in 0..n {
        for col in 0..n {
            let (sc, sr) = match quarter_turns % 4 {
                0 => (col, row),
                1 => (row, n - 1 - col),
                2 => (n - 1 - col, n - 1 - row),
                _ => (n - 1 - row, col),
            };
            dst[row * n + col] = src[sr * n + sc];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tlo2m_core::Rng;

    /// Textbook bilinear sampling with zero outside, every cell through the checked path.
    fn naive(src: &[f32], w: usize, h: usize, yaw: f64) -> Vec<f32> {
        let (s, c) = yaw.sin_cos();
        let (cx, cz) = (w as f64 / 2.0 - 0.5, h as f64 / 2.0 - 0.5);
        let at = |x: i64, z: i64| {
            if x >= 0 && z >= 0 && (x as usize) < w && (z as usize) < h {
                src[z as usize * w + x as usize]
            } else {
                0.0
            }
        };
        let mut out = vec![0.0; w * h];
        for r in 0..h {
            for col in 0..w {
                let (u, v) = (col as f64 - cx, r as f64 - cz);
                let (fx, fz) = (u * c + v * s + cx, -u * s + v * c + cz);
                let (x0, z0) = (fx.floor(), fz.floor());
                let (ax, az) = ((fx - x0) as f32, (fz - z0) as f32);
                let (x0, z0) = (x0 as i64, z0 as i64);
                let top = at(x0, z0) * (1.0 - ax) + at(x0 + 1, z0) * ax;
                let bottom = at(x0, z0 + 1) * (1.0 - ax) + at(x0 + 1, z0 + 1) * ax;
                out[r * w + col] = top * (1.0 - az) + bottom * az;
            }
        }
        out
    }

    #[test]
    fn fast_paths_equal_the_textbook_resampler() {
        let mut rng = Rng::new(21);
        for &(w, h) in &[(16usize, 16usize), (21, 13), (9, 30), (64, 64)] {
            let src: Vec<f32> = (0..w * h).map(|_| rng.uniform(-1.0, 1.0) as f32).collect();
            let mut dst = vec![0.0; w * h];
            for _ in 0..40 {
                let yaw = rng.uniform(-7.0, 7.0);
                rotate_plane(&src, w, h, yaw, &mut dst);
                for (i, (a, b)) in dst.iter().zip(naive(&src, w, h, yaw)).enumerate() {
                    assert!((a - b).abs() < 1e-4, "{w}×{h} yaw {yaw} cell {i}: {a} vs {b}");
                }
            }
        }
    }

    #[test]
    fn quarter_turns_agree_with_the_resampler() {
        let mut rng = Rng::new(5);
        let n = 10;
        let src: Vec<f32> = (0..n * n).map(|_| rng.uniform(-1.0, 1.0) as f32).collect();
        let (mut a, mut b) = (vec![0.0; n * n], vec![0.0; n * n]);
        for q in 0..4 {
            rotate_plane(&src, n, n, q as f64 * std::f64::consts::FRAC_PI_2, &mut a);
            rotate_quarter_turns(&src, n, q, &mut b);
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).abs() < 1e-5, "{q}: {x} vs {y}");
            }
        }
    }

    #[test]
    fn identity_is_exact_and_rotation_moves_a_point_the_se2_way() {
        let n = 8;
        let mut src = vec![0.0f32; n * n];
        // Body cell (u, v) = (2.5, −1.5) cells: col = 2.5 + 3.5 = 6, row = −1.5 + 3.5 = 2.
        src[2 * n + 6] = 1.0;
        let mut dst = vec![0.0; n * n];
        rotate_plane(&src, n, n, 0.0, &mut dst);
        assert_eq!(src, dst);
        // dst(p) = src(R p): the bright cell appears at p = R⁻¹ (2.5, −1.5).
        let yaw = std::f64::consts::FRAC_PI_2;
        rotate_plane(&src, n, n, yaw, &mut dst);
        let p = tlo2m_core::Se2::new(0.0, 0.0, -yaw).rotate([2.5, -1.5]);
        let (col, row) = ((p[0] + 3.5).round() as usize, (p[1] + 3.5).round() as usize);
        assert!((dst[row * n + col] - 1.0).abs() < 1e-6);
    }
}
