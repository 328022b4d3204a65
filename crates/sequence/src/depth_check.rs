//! Whether a recording's depth is in metres at all: a wrong depth scale (a TUM folder read with
//! the wrong `depth_factor`, a sequence written in centimetres) decodes without error into
//! ranges off by a constant factor, and the maps built from it are silently empty or squashed.
//! [`DepthScaleCheck`] gathers the valid depths of the frames as they are read and refuses a
//! recording whose median depth is not that of rooms seen by a robot.

use std::path::Path;

use crate::error::{Result, SequenceError};

pub use crate::depth_bounds::{MAX_MEDIAN_DEPTH_M, MIN_MEDIAN_DEPTH_M};

/// Bins per octave of the depth histogram: a bin is 4.4 % wide, so the median it gives is within
/// 2.2 % of the true one.
const BINS_PER_OCTAVE: f32 = 16.0;
/// Octaves below 1 m that the histogram covers (depths below 2⁻²⁰ m land in its first bin).
const OCTAVES_BELOW: f32 = 20.0;
/// Bins: 20 octaves below 1 m and 20 above (depths above 2²⁰ m land in the last bin).
const BINS: usize = (2.0 * OCTAVES_BELOW * BINS_PER_OCTAVE) as usize;

/// Running statistics of the valid depths (finite and > 0) of a recording's frames: feed every
/// frame's depth with [`DepthScaleCheck::add`], then ask [`DepthScaleCheck::check`].
///
/// ```
/// use tlo2m_sequence::DepthScaleCheck;
/// let mut check = DepthScaleCheck::default();
/// check.add(&[0.0, 1.2, 2.5, 3.1]);
/// assert!(check.check("walk".as_ref(), "").is_ok());
/// let mut wrong = DepthScaleCheck::default();
/// wrong.add(&[0.0, 1200.0, 2500.0, 3100.0]); // millimetres read as metres
/// assert!(wrong.check("walk".as_ref(), "").is_err());
/// ```
#[derive(Clone, Debug)]
pub struct DepthScaleCheck {
    bins: Vec<u64>,
    valid: u64,
    frames: usize,
}

impl Default for DepthScaleCheck {
    fn default() -> Self {
        Self { bins: vec![0; BINS], valid: 0, frames: 0 }
    }
}

impl DepthScaleCheck {
    /// Adds one frame's depth image, metres (0 or any non-finite value: no return).
    pub fn add(&mut self, depth_m: &[f32]) {
        self.frames += 1;
        for &d in depth_m {
            if d.is_finite() && d > 0.0 {
                let b = ((d.log2() + OCTAVES_BELOW) * BINS_PER_OCTAVE).clamp(0.0, (BINS - 1) as f32);
                self.bins[b as usize] += 1;
                self.valid += 1;
            }
        }
    }

    /// Frames added so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// The median of the valid depths added, metres (the geometric centre of its histogram bin),
    /// or `None` when no frame had a valid pixel.
    pub fn median_m(&self) -> Option<f32> {
        if self.valid == 0 {
            return None;
        }
        let half = self.valid.div_ceil(2);
        let mut seen = 0;
        let bin = self.bins.iter().position(|&n| {
            seen += n;
            seen >= half
        })?;
        Some(((bin as f32 + 0.5) / BINS_PER_OCTAVE - OCTAVES_BELOW).exp2())
    }

    /// `Ok` when the median depth lies within [`MIN_MEDIAN_DEPTH_M`]..=[`MAX_MEDIAN_DEPTH_M`];
    /// otherwise an error that names `source` (the recording) and ends with `hint` (how its depth
    /// scale was chosen, e.g. the depth factor and where it came from).
    pub fn check(&self, source: &Path, hint: &str) -> Result<()> {
        let path = source.to_path_buf();
        let Some(median_m) = self.median_m() else {
            return Err(SequenceError::NoDepth { path, frames: self.frames });
        };
        if (MIN_MEDIAN_DEPTH_M..=MAX_MEDIAN_DEPTH_M).contains(&median_m) {
            return Ok(());
        }
        Err(SequenceError::ImplausibleDepth { path, median_m, frames: self.frames, hint: hint.to_string() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_of(depths: &[f32]) -> DepthScaleCheck {
        let mut c = DepthScaleCheck::default();
        c.add(depths);
        c
    }

    #[test]
    fn the_median_is_within_a_bin() {
        let depths: Vec<f32> = (1..=999).map(|i| i as f32 * 0.005).collect(); // 5 mm … 4.995 m
        let m = check_of(&depths).median_m().unwrap();
        assert!((m / 2.5 - 1.0).abs() < 0.045, "{m}");
        for d in [1e-9f32, 0.01, 0.3, 1.0, 7.9, 100.0, 1e9] {
            let m = check_of(&[d]).median_m().unwrap();
            let expected = d.clamp(2f32.powf(-OCTAVES_BELOW), 2f32.powf(OCTAVES_BELOW));
            assert!((m / expected).log2().abs() <= 1.0 / BINS_PER_OCTAVE, "{d}: {m}");
        }
    }

    #[test]
    fn rooms_pass_and_wrong_scales_do_not() {
        // A room: ranges of 0.5–4 m, a third of the pixels without return.
        let room: Vec<f32> =
            (0..3000).map(|i| if i % 3 == 0 { 0.0 } else { 0.5 + (i % 350) as f32 * 0.01 }).collect();
        let source = Path::new("walk");
        assert!(check_of(&room).check(source, "").is_ok());
        for scale in [1e-3f32, 0.1, 5.0, 1000.0] {
            let scaled: Vec<f32> = room.iter().map(|d| d * scale).collect();
            let e = check_of(&scaled).check(source, "(depth factor 1)").unwrap_err();
            assert!(matches!(e, SequenceError::ImplausibleDepth { frames: 1, .. }), "{scale}: {e}");
            let text = e.to_string();
            assert!(text.starts_with("walk: ") && text.ends_with("(depth factor 1)"), "{text}");
        }
        // Nothing valid at all, NaNs and infinities included.
        let e = check_of(&[0.0, f32::NAN, f32::INFINITY, -1.0]).check(source, "").unwrap_err();
        assert!(matches!(e, SequenceError::NoDepth { frames: 1, .. }), "{e}");
        assert!(matches!(
            DepthScaleCheck::default().check(source, ""),
            Err(SequenceError::NoDepth { frames: 0, .. })
        ));
    }
}
