//! Network inputs from observations: 4 planes (sRGB, range) in [−1, 1], pooled.

use tlo2m_sequence::Observation;

use crate::error::{LearnError, Result};

/// Input channels: red, green, blue, range.
pub const INPUT_CHANNELS: usize = 4;
/// Ranges are clipped at this many metres (and "no return" reads as this far).
pub const DEPTH_CLIP_M: f32 = 5.0;

/// The input planes of `obs` (`INPUT_CHANNELS × h × w`, row-major, `h = height / pool`,
/// `w = width / pool`): each channel averaged over `pool × pool` blocks, colour as
/// `2·v/255 − 1`, range as `2·min(d, 5 m)/5 m − 1` with no return counted as 5 m. Column 0 stays
/// straight ahead, so a yaw roll of the panorama is a column roll of the planes.
pub fn input_planes(obs: &Observation, pool: usize) -> Result<Vec<f32>> {
    let (w, h) = (obs.width, obs.height);
    if pool == 0 || !w.is_multiple_of(pool) || !h.is_multiple_of(pool) || w == 0 || h == 0 {
        return Err(LearnError::Input(format!("a {w} × {h} panorama cannot be pooled by {pool}")));
    }
    let n = w * h;
    if obs.rgb.len() != 3 * n || obs.depth_m.len() != n {
        return Err(LearnError::Input(format!(
            "observation of {w} × {h} pixels with {} colour bytes and {} ranges",
            obs.rgb.len(),
            obs.depth_m.len()
        )));
    }
    let (ow, oh) = (w / pool, h / pool);
    let mut out = vec![0.0f32; INPUT_CHANNELS * ow * oh];
    let scale = 1.0 / (pool * pool) as f32;
    for y in 0..h {
        let oy = y / pool;
        for x in 0..w {
            let o = oy * ow + x / pool;
            let p = y * w + x;
            for c in 0..3 {
                out[c * ow * oh + o] += scale * (2.0 * obs.rgb[3 * p + c] as f32 / 255.0 - 1.0);
            }
            let d = obs.depth_m[p];
            let d = if d.is_finite() && d > 0.0 { d.min(DEPTH_CLIP_M) } else { DEPTH_CLIP_M };
            out[3 * ow * oh + o] += scale * (2.0 * d / DEPTH_CLIP_M - 1.0);
        }
    }
    Ok(out)
}

/// Rolls planes (`channels × h × w`) by `shift` columns to the right, in place: a yaw turn.
pub fn roll_columns(planes: &mut [f32], w: usize, shift: usize) {
    if w == 0 {
        return;
    }
    let shift = shift % w;
    if shift == 0 {
        return;
    }
    for row in planes.chunks_exact_mut(w) {
        row.rotate_right(shift);
    }
}
