//! The rotation resampler shared by the FFT matcher and the direct reference, so that the two
//! compute the same score volume to float tolerance.

/// Source cells of slack around the grid when deciding which output columns are all zero.
const OUTER_MARGIN_CELLS: f64 = 4.0;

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
    let (src, dst) = (&src[..n], &mut dst[..n]);
    let (s, c) = yaw_rad.sin_cos();
    // Cell (col, row) has body coordinates (col − cx, row − cz) in cells, with cx = width/2 − ½.
    let cx = width as f64 / 2.0 - 0.5;
    let cz = height as f64 / 2.0 - 0.5;
    // `floor` is a libm call on baseline x86-64; shifting by a positive offset first makes the
    // truncating cast a floor for every coordinate that can occur here.
    let offset = (width + height + 2) as f64;
    let (w, h) = (width as i64, height as i64);
    for (row, dst_row) in dst.chunks_exact_mut(width).enumerate() {
        let v = row as f64 - cz;
        // Source coordinates of column 0 of this row; each column step adds (c, −s).
        let sx0 = -cx * c + v * s + cx;
        let sz0 = cx * s + v * c + cz;
        // Columns whose four bilinear neighbours are all inside, shrunk by a cell against
        // round-off; the others take the checked path below.
        let (lo_x, hi_x) = inside_interval(sx0, c, (width - 1) as f64, width);
        let (lo_z, hi_z) = inside_interval(sz0, -s, (height - 1) as f64, width);
        let (lo, hi) = (lo_x.max(lo_z), hi_x.min(hi_z));
        let slow = |col: usize| -> f32 {
            let fx = sx0 + col as f64 * c;
            let fz = sz0 - col as f64 * s;
            let (x0, z0) = ((fx + offset) as i64 - offset as i64, (fz + offset) as i64 - offset as i64);
            if x0 + 1 < 0 || z0 + 1 < 0 || x0 >= w || z0 >= h {
                return 0.0;
            }
            let (ax, az) = ((fx - x0 as f64) as f32, (fz - z0 as f64) as f32);
            let at = |x: i64, z: i64| -> f32 {
                if x >= 0 && z >= 0 && x < w && z < h { src[z as usize * width + x as usize] } else { 0.0 }
            };
            let (a, b) = (at(x0, z0), at(x0 + 1, z0));
            let (d, e) = (at(x0, z0 + 1), at(x0 + 1, z0 + 1));
            let top = a + (b - a) * ax;
            let bottom = d + (e - d) * ax;
            top + (bottom - top) * az
        };
        let hi = hi.max(lo);
        // Columns that can read the grid at all: sources in [−1, size) touch it; the interval
        // below covers [−4, size + 4) less up to two columns of shrink on each side, i.e. at
        // least [−2, size + 2). Beyond it the output is zero.
        let margin = OUTER_MARGIN_CELLS;
        let (olo_x, ohi_x) = inside_interval(sx0 + margin, c, width as f64 + 2.0 * margin, width);
        let (olo_z, ohi_z) = inside_interval(sz0 + margin, -s, height as f64 + 2.0 * margin, width);
        let (olo, ohi) = (olo_x.max(olo_z).min(lo), ohi_x.min(ohi_z).max(hi));
        let (head, rest) = dst_row.split_at_mut(lo.min(width));
        let (body, tail) = rest.split_at_mut(hi - lo.min(width));
        for (col, out) in head.iter_mut().enumerate() {
            *out = if col >= olo { slow(col) } else { 0.0 };
        }
        for (col, out) in tail.iter_mut().enumerate() {
            *out = if hi + col < ohi { slow(hi + col) } else { 0.0 };
        }
        // f32 from the interval's first column (a product, not a running sum, so the error
        // stays at an ulp).
        let (fx0, fz0) = ((sx0 + lo as f64 * c) as f32, (sz0 - lo as f64 * s) as f32);
        let (dx, dz) = (c as f32, -s as f32);
        for (k, out) in body.iter_mut().enumerate() {
            let (gx, gz) = (fx0 + k as f32 * dx, fz0 + k as f32 * dz);
            // Inside the interval both are ≥ 1, so truncation is the floor.
            let (x0, z0) = (gx as u32 as usize, gz as u32 as usize);
            let (ax, az) = (gx - x0 as f32, gz - z0 as f32);
            let i = z0 * width + x0;
            let (Some(top_row), Some(bottom_row)) = (src.get(i..i + 2), src.get(i + width..i + width + 2))
            else {
                *out = 0.0;
                continue;
            };
            let top = top_row[0] + (top_row[1] - top_row[0]) * ax;
            let bottom = bottom_row[0] + (bottom_row[1] - bottom_row[0]) * ax;
            *out = top + (bottom - top) * az;
        }
    }
}

/// The columns `col ∈ [lo, hi)` of `0..cols` for which `a + col · d` lies safely inside
/// `[0, limit)`, i.e. at least one column away from both ends.
fn inside_interval(a: f64, d: f64, limit: f64, cols: usize) -> (usize, usize) {
    if d.abs() < 1e-9 {
        return if a >= 1e-6 && a < limit - 1e-6 { (0, cols) } else { (0, 0) };
    }
    let (t0, t1) = ((0.0 - a) / d, (limit - a) / d);
    let (t0, t1) = (t0.min(t1), t0.max(t1));
    let lo = (t0 + 1.0).max(0.0).ceil();
    let hi = (t1 - 1.0).min(cols as f64).floor();
    if hi <= lo { (0, 0) } else { (lo as usize, hi as usize) }
}

/// Exact rotation of a square `n × n` plane by a multiple of 90° (`quarter_turns · π/2`), the
/// same map as [`rotate_plane`] at that angle but without interpolation: cells land on cells.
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
