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

/// Rows of the bands of [`pad_plane`]'s boxes.
const BAND_ROWS: usize = 8;
/// Zero columns that split a band's non-zero columns into two boxes.
const BOX_GAP: usize = 8;

/// Copies `src` (`width × height`) times `scale` into the middle of `dst` (a padded plane,
/// [`padded_len`] cells, zeroed around) and appends to `boxes` boxes covering its non-zero
/// cells: per band of [`BAND_ROWS`] rows, the rows' non-zero column ranges merged where less than
/// [`BOX_GAP`] columns apart (in increasing row, then column, order). Returns how many it
/// appended (0 for a zero plane).
pub(crate) fn pad_plane(
    src: &[f32],
    width: usize,
    height: usize,
    scale: f32,
    dst: &mut [f32],
    boxes: &mut Vec<Bbox>,
) -> usize {
    let pw = padded_width(width);
    // Zero the padding only: every row's middle is written below.
    let (top, bottom) = (PAD * pw, ((height + PAD) * pw).min(dst.len()));
    dst[..top].fill(0.0);
    dst[bottom..].fill(0.0);
    for row in dst[top..bottom].chunks_exact_mut(pw) {
        row[..PAD].fill(0.0);
        row[PAD + width..].fill(0.0);
    }
    let before = boxes.len();
    // Non-zero column range and row of each non-empty row of the current band.
    let mut band: [(usize, usize, usize); BAND_ROWS] = [(0, 0, 0); BAND_ROWS];
    let mut n_band = 0;
    let rows = src.chunks_exact(width).take(height);
    let last_row = height.min(src.len() / width.max(1)).saturating_sub(1);
    for (row, src_row) in rows.enumerate() {
        let o = (row + PAD) * pw + PAD;
        let dst_row = &mut dst[o..o + width];
        for (d, &v) in dst_row.iter_mut().zip(src_row) {
            *d = v * scale;
        }
        // One vectorised pass for whether the row has a non-zero (the bits other than the
        // sign), then its first and last.
        if src_row.iter().fold(0u32, |acc, v| acc | (v.to_bits() << 1)) != 0 {
            let first = src_row.iter().position(|&v| v != 0.0).unwrap_or(0);
            let last = src_row.iter().rposition(|&v| v != 0.0).unwrap_or(first);
            band[n_band] = (first, last, row);
            n_band += 1;
        }
        if (row + 1) % BAND_ROWS == 0 || row == last_row {
            band_boxes(&mut band[..n_band], boxes);
            n_band = 0;
        }
    }
    boxes.len() - before
}

/// Merges the row ranges `(first, last, row)` of one band into boxes appended to `boxes`.
fn band_boxes(band: &mut [(usize, usize, usize)], boxes: &mut Vec<Bbox>) {
    band.sort_unstable_by_key(|r| r.0);
    let mut current: Option<Bbox> = None;
    for &(first, last, row) in band.iter() {
        current = match current {
            Some([x0, x1, z0, z1]) if first <= x1 + BOX_GAP => {
                Some([x0, x1.max(last), z0.min(row), z1.max(row)])
            }
            other => {
                boxes.extend(other);
                Some([first, last, row, row])
            }
        };
    }
    boxes.extend(current);
}

/// Per-row scratch of [`rotate_padded`]: source index and bilinear weights of each column,
/// computed once and shared by every channel.
#[derive(Clone, Debug, Default)]
pub(crate) struct RowGeometry {
    idx: Vec<u32>,
    ax: Vec<f32>,
    az: Vec<f32>,
    /// Output rows `[lo, hi)` that may touch each box of each plane, planes one after another.
    box_rows: Vec<(usize, usize)>,
}

/// [`rotate_plane`] of `n` padded planes at once (plane `a` is `source(a)`: the padded plane
/// and the boxes covering its non-zero cells, see [`pad_plane`]). Output plane `a` is
/// `dst[a·w·h..]`, valid only within its row spans `spans[a·h + row]`, i.e. it is zero outside
/// them (cells there are not written); a row's span is the hull of its boxes' spans. The sampling
/// geometry of each row is computed once for all planes and, like the values, depends only on
/// the plane and the yaw (not on which other planes are rotated along).
#[allow(clippy::too_many_arguments)]
#[inline(never)]
pub(crate) fn rotate_padded<'a>(
    width: usize,
    height: usize,
    yaw_rad: f64,
    n: usize,
    source: impl Fn(usize) -> (&'a [f32], &'a [Bbox]),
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
    // Column steps' reciprocals for [`column_span`] (infinite for a step of zero).
    let inverse = |d: f64| if d.abs() < 1e-9 { f64::INFINITY } else { 1.0 / d };
    let (inv_x, inv_z) = (inverse(c), inverse(-s));
    // Output row of body point (X, Z) (unpadded source cells): v + cz with v = s (X − cx) +
    // c (Z − cz); a sample touches box [x0, x1, z0, z1] only if its source point lies in
    // [x0 − 1, x1 + 1] × [z0 − 1, z1 + 1] (see below), widened by two rows for round-off.
    geometry.box_rows.clear();
    for a in 0..n {
        for &[x0, x1, z0, z1] in source(a).1 {
            let (xl, xh) = (x0 as f64 - 1.0 - cx, x1 as f64 + 1.0 - cx);
            let (zl, zh) = (z0 as f64 - 1.0 - cz, z1 as f64 + 1.0 - cz);
            let v = [s * xl + c * zl, s * xl + c * zh, s * xh + c * zl, s * xh + c * zh];
            let (vmin, vmax) =
                v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, u), &x| (l.min(x), u.max(x)));
            let lo = ((vmin + cz).clamp(-4.0, h as f64 + 4.0) as i64 - 2).clamp(0, h as i64) as usize;
            let hi = ((vmax + cz).clamp(-4.0, h as f64 + 4.0) as i64 + 3).clamp(0, h as i64) as usize;
            geometry.box_rows.push((lo, hi));
        }
    }
    for row in 0..h {
        let v = row as f64 - cz;
        // Padded source coordinates of column 0 of this row; each column step adds (c, −s).
        let sx0 = -cx * c + v * s + cx + pad;
        let sz0 = cx * s + v * c + cz + pad;
        // Each plane's span, and their union.
        let (mut ulo, mut uhi) = (w, 0);
        let mut b = 0;
        for a in 0..n {
            let boxes = source(a).1;
            let rows = &geometry.box_rows[b..b + boxes.len()];
            b += boxes.len();
            // The hull of the plane's boxes' spans on this row.
            let (mut plo, mut phi) = (w, 0);
            for (&[x0, x1, z0, z1], &(rlo, rhi)) in boxes.iter().zip(rows) {
                if row < rlo || row >= rhi {
                    continue;
                }
                // The sample touches the box iff floor(f) ∈ [lo − 1, hi], i.e. f ∈ [lo − 1, hi + 1).
                let (lx, hx) = column_span(sx0, inv_x, x0 as f64 - 1.0 + pad, x1 as f64 + 1.0 + pad, w);
                let (lz, hz) = column_span(sz0, inv_z, z0 as f64 - 1.0 + pad, z1 as f64 + 1.0 + pad, w);
                let (lo, hi) = (lx.max(lz), hx.min(hz));
                if lo < hi {
                    plo = plo.min(lo);
                    phi = phi.max(hi);
                }
            }
            let span = if plo < phi { (plo, phi) } else { (0, 0) };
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
            // Columns are far below 2³¹ (see `floor_magic`), so the i32 conversion is exact; it is
            // one vector instruction, where usize → f32 is a branchy sequence on x86-64.
            let col = (ulo + k) as i32 as f32;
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

/// The columns `col ∈ [lo, hi)` of `0..cols` for which `a + col · d` may lie in `[low, high)`,
/// `inv_d` being `1 / d` (infinite for a step of zero): the exact set widened by one or two
/// columns on each side.
#[inline(always)]
fn column_span(a: f64, inv_d: f64, low: f64, high: f64, cols: usize) -> (usize, usize) {
    if inv_d.is_infinite() {
        return if a >= low - 1.0 && a < high + 1.0 { (0, cols) } else { (0, 0) };
    }
    let (t0, t1) = ((low - a) * inv_d, (high - a) * inv_d);
    let (t0, t1) = (t0.min(t1), t0.max(t1));
    // Truncation (`floor` is a libm call on baseline x86-64) and the rounding of the reciprocal
    // are within a column of the exact bounds, so widen by one more column. The casts saturate
    // (NaN to 0), so clamping an i64 gives what a usize cast and `min` would, with a cheaper
    // conversion.
    let cols_i = cols as i64;
    let lo = ((t0 - 2.0) as i64).clamp(0, cols_i) as usize;
    let hi = ((t1 + 3.0) as i64).clamp(0, cols_i) as usize;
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
    let mut boxes = Vec::new();
    pad_plane(&src[..n], width, height, 1.0, &mut padded, &mut boxes);
    let mut spans = vec![(0u32, 0u32); height];
    let mut geometry = RowGeometry::default();
    let dst = &mut dst[..n];
    rotate_padded(width, height, yaw_rad, 1, |_| (&padded, &boxes), &mut geometry, dst, &mut spans);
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
    fn sparse_planes_equal_the_textbook_resampler() {
        // Scattered cells and blobs: several boxes per band, empty bands between them.
        let mut rng = Rng::new(23);
        for &(w, h) in &[(40usize, 40usize), (33, 21)] {
            for _ in 0..10 {
                let mut src = vec![0.0f32; w * h];
                for _ in 0..4 {
                    let (bx, bz, s) = (rng.below(w), rng.below(h), 1 + rng.below(4));
                    for r in bz..(bz + s).min(h) {
                        for c in bx..(bx + s).min(w) {
                            src[r * w + c] = rng.uniform(-1.0, 2.0) as f32;
                        }
                    }
                }
                let mut boxes = Vec::new();
                let mut padded = vec![0.0; padded_len(w, h)];
                pad_plane(&src, w, h, 1.0, &mut padded, &mut boxes);
                for (i, &v) in src.iter().enumerate() {
                    let (c, r) = (i % w, i / w);
                    let inside = boxes
                        .iter()
                        .any(|&[x0, x1, z0, z1]| (x0..=x1).contains(&c) && (z0..=z1).contains(&r));
                    assert!(v == 0.0 || inside, "cell {c},{r} outside the boxes");
                }
                let mut dst = vec![0.0; w * h];
                for _ in 0..8 {
                    let yaw = rng.uniform(-7.0, 7.0);
                    rotate_plane(&src, w, h, yaw, &mut dst);
                    for (i, (a, b)) in dst.iter().zip(naive(&src, w, h, yaw)).enumerate() {
                        assert!((a - b).abs() < 1e-4, "{w}×{h} yaw {yaw} cell {i}: {a} vs {b}");
                    }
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
