//! The slow, obvious reference: the score volume by nested loops in the spatial domain.

use tlo2m_core::LocalGrid;

use crate::config::MatchConfig;
use crate::error::MatchError;
use crate::matcher::{check_map, shift_ranges};
use crate::rotate::rotate_plane;
use crate::volume::ScoreVolume;

/// The coarse score volume of [`crate::Matcher`] computed directly:
/// `S(k, s) = Σ_c w_c Σ_p Q_c(p) · X_kc((p + s) mod n)`, `X_kc` being `reference[c]` resampled
/// by [`rotate_plane`] at `θ_k` and zero-padded to the FFT size `n = size + pad_cells` (the same
/// circular convention as the FFT). Unsearched shifts hold `NEG_INFINITY`. O(R·C·n⁴): for tests
/// and small benches only.
pub fn correlate_direct(
    reference: &[&[f32]],
    query: &[&[f32]],
    weights: &[f32],
    grid: LocalGrid,
    config: &MatchConfig,
) -> Result<ScoreVolume, MatchError> {
    config.validate_for(&grid)?;
    if grid.is_empty() {
        return Err(MatchError::EmptyGrid { width: grid.width, height: grid.height });
    }
    for (channel, &value) in weights.iter().enumerate() {
        if !value.is_finite() {
            return Err(MatchError::NonFiniteWeight { channel, value });
        }
    }
    let mut nonzero = Vec::new();
    check_map(reference, "reference", weights.len(), grid, &mut nonzero)?;
    check_map(query, "query", weights.len(), grid, &mut nonzero)?;
    let (w, h) = (grid.width, grid.height);
    let (nx, nz) = (w + config.pad_cells, h + config.pad_cells);
    let ranges = shift_ranges(nx, nz, config.pad_cells, config.max_translation_m.map(|m| m / grid.cell_m()));
    let mut volume = ScoreVolume::new(config.rotations, nx, nz, grid.cell_m());
    let mut rotated = vec![0.0f32; w * h];
    let (hx, hz) = ((nx / 2) as i32, (nz / 2) as i32);
    let mut acc = vec![0.0f64; nx * nz];
    for k in 0..config.rotations {
        acc.fill(0.0);
        for (c, &wc) in weights.iter().enumerate() {
            rotate_plane(reference[c], w, h, config.rotation_rad(k), &mut rotated);
            for (zi, range) in ranges.iter().enumerate() {
                let Some((lo, hi)) = *range else { continue };
                let sz = zi as i32 - hz;
                for sx in lo..=hi {
                    let mut s = 0.0f64;
                    for r in 0..h {
                        let rr = (r as i32 + sz).rem_euclid(nz as i32) as usize;
                        if rr >= h {
                            continue;
                        }
                        for col in 0..w {
                            let cc = (col as i32 + sx).rem_euclid(nx as i32) as usize;
                            if cc < w {
                                s += query[c][r * w + col] as f64 * rotated[rr * w + cc] as f64;
                            }
                        }
                    }
                    acc[zi * nx + (sx + hx) as usize] += wc as f64 * s;
                }
            }
        }
        let plane = &mut volume.data[k * nx * nz..(k + 1) * nx * nz];
        for (zi, range) in ranges.iter().enumerate() {
            let Some((lo, hi)) = *range else { continue };
            for sx in lo..=hi {
                let i = zi * nx + (sx + hx) as usize;
                plane[i] = acc[i] as f32;
            }
        }
    }
    Ok(volume)
}
