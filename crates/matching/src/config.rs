//! Matching parameters.

use serde::{Deserialize, Serialize};

use crate::error::MatchError;

/// Default number of rotations of the coarse stack: 10° steps.
pub const DEFAULT_ROTATIONS: usize = 36;
/// Default number of bisection levels of the rotation refinement (5° → 2.5° → 1.25° around the
/// coarse peak with 10° steps), followed by a parabolic fit.
pub const DEFAULT_REFINE_LEVELS: u32 = 2;
/// Default translation radius, around the peak, that a competing peak must leave to count as a
/// different answer in [`crate::MatchResult::confidence`].
pub const DEFAULT_CONFIDENCE_EXCLUSION_M: f64 = 0.5;
/// Default rotation, around the peak, that a competing peak must leave to count as a different
/// answer in [`crate::MatchResult::confidence`] (15°: the neighbouring 10° rotations are excluded).
pub const DEFAULT_CONFIDENCE_EXCLUSION_DEG: f64 = 15.0;

/// How [`crate::Matcher`] searches. TOML/JSON friendly; missing fields take the defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MatchConfig {
    /// Rotations of the coarse stack, evenly spaced over 360° starting at 0 (default 36 = 10°).
    /// A multiple of 4 on a square grid lets the matcher derive three quarters of the stack from
    /// exact 90° turns (faster); any count ≥ 1 works.
    pub rotations: usize,
    /// Bisection levels of the rotation refinement around the best coarse rotation: level `l`
    /// evaluates the full translation correlation at ± step/2^(l+1) around the current best;
    /// a parabola through the last three samples then gives a sub-step yaw (default 2). With 0,
    /// the parabola goes through the coarse peak and its two neighbouring rotations.
    pub refine_levels: u32,
    /// Parabolic sub-cell interpolation of the translation peak (default true).
    pub subcell: bool,
    /// Largest translation searched, metres (Euclidean norm of `reference_from_query`'s
    /// translation); `None` (default) searches every shift of the correlation grid.
    pub max_translation_m: Option<f64>,
    /// Zero padding added to each axis before the FFT (default 0). The FFT correlation is
    /// circular over the padded size: with `P` cells of padding, shifts up to `P` cells per axis
    /// are exact linear correlations and only those are searched; with 0, every shift is searched
    /// and a shift of `s` cells also wraps the query's far edge onto the reference's opposite edge
    /// (cheap, and harmless while the true shift is small compared with the map and the map's
    /// borders are unknown, i.e. zero). `P ≥ width − 1` makes every overlap exact.
    pub pad_cells: usize,
    /// See [`DEFAULT_CONFIDENCE_EXCLUSION_M`].
    pub confidence_exclusion_m: f64,
    /// See [`DEFAULT_CONFIDENCE_EXCLUSION_DEG`].
    pub confidence_exclusion_deg: f64,
}

impl Default for MatchConfig {
    fn default() -> Self {
        Self {
            rotations: DEFAULT_ROTATIONS,
            refine_levels: DEFAULT_REFINE_LEVELS,
            subcell: true,
            max_translation_m: None,
            pad_cells: 0,
            confidence_exclusion_m: DEFAULT_CONFIDENCE_EXCLUSION_M,
            confidence_exclusion_deg: DEFAULT_CONFIDENCE_EXCLUSION_DEG,
        }
    }
}

/// The most coarse rotations a matcher takes (a tenth of a degree apart).
pub const MAX_ROTATIONS: usize = 3600;

impl MatchConfig {
    /// Checks ranges.
    pub fn validate(&self) -> Result<(), MatchError> {
        let bad = |reason: String| Err(MatchError::InvalidConfig { reason });
        if self.rotations == 0 || self.rotations > MAX_ROTATIONS {
            return bad(format!("rotations {}: expected 1 to {MAX_ROTATIONS}", self.rotations));
        }
        if self.refine_levels > 16 {
            return bad(format!("refine_levels {} is more than 16", self.refine_levels));
        }
        if let Some(r) = self.max_translation_m
            && !(r.is_finite() && r >= 0.0)
        {
            return bad(format!("max_translation_m {r} must be finite and ≥ 0"));
        }
        if !(self.confidence_exclusion_m.is_finite() && self.confidence_exclusion_m >= 0.0) {
            return bad(format!(
                "confidence_exclusion_m {} must be finite and ≥ 0",
                self.confidence_exclusion_m
            ));
        }
        if !(self.confidence_exclusion_deg.is_finite() && self.confidence_exclusion_deg >= 0.0) {
            return bad(format!(
                "confidence_exclusion_deg {} must be finite and ≥ 0",
                self.confidence_exclusion_deg
            ));
        }
        Ok(())
    }

    /// [`MatchConfig::validate`], and the padding against the maps' grid: at most the grid's
    /// larger side (correlation is exact for every shift from there on, so more padding only
    /// grows the transforms).
    pub fn validate_for(&self, grid: &tlo2m_core::LocalGrid) -> Result<(), MatchError> {
        self.validate()?;
        let side = grid.width.max(grid.height);
        if self.pad_cells > side {
            return Err(MatchError::InvalidConfig {
                reason: format!(
                    "pad_cells {}: expected at most the map's side, {side} cells",
                    self.pad_cells
                ),
            });
        }
        Ok(())
    }

    /// Yaw of coarse rotation `k`, radians.
    pub fn rotation_rad(&self, k: usize) -> f64 {
        std::f64::consts::TAU * k as f64 / self.rotations.max(1) as f64
    }
}
