//! The O2M's geometry and its inverse sensor model, as one serde config.

use crate::error::{MappingError, Result};
use serde::{Deserialize, Serialize};
use tlo2m_core::LocalGrid;

/// Settings of an object occupancy map: its grid and the inverse sensor model that turns one
/// observation into log-odds increments (paper §III-B; docs/protocol.md, "Maps").
///
/// Every field has a documented default; a config file may give any subset.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct O2mConfig {
    /// The map's cells, in the body frame of its reference pose. Default 128 × 128 cells of 5 cm
    /// (6.4 m square; docs/protocol.md, "Maps").
    pub grid: LocalGrid,
    /// Lowest height of an obstacle, metres (0.1: thresholds and rugs do not block;
    /// docs/protocol.md, "Maps"; the same as the simulator's step height). Returns below it are
    /// floor.
    pub obstacle_min_height_m: f32,
    /// Highest height of an obstacle, metres (0.88: the agent's height; geometry above it cannot
    /// hit the agent).
    pub obstacle_max_height_m: f32,
    /// Log-odds added to a cell's occupancy by an observation with a return in the obstacle band
    /// in it. Default 0.85 (p = 0.70), OctoMap's `prob_hit`.
    pub occupied_log_odds: f32,
    /// Log-odds added to a cell's occupancy by an observation that sees through it (a ray crossing
    /// it inside the obstacle band) or sees the floor in it, and has no obstacle return in it.
    /// Default −0.4 (p = 0.40), OctoMap's `prob_miss`: a pass is weaker evidence than a hit.
    pub free_log_odds: f32,
    /// Log-odds added to a class channel by an observation with a return of that class (at any
    /// height) in the cell. Default 0.85, as for obstacles: one confident detection makes the class
    /// likely (p = 0.70).
    pub class_hit_log_odds: f32,
    /// Log-odds added to a class channel by an observation that sees the cell (free, or returns)
    /// without that class. Default −0.2 (p = 0.45): half the occupancy miss, since a COCO-style
    /// detector misses tens of percent of small or distant objects, so one miss must not erase a
    /// detection (it takes five misses to undo two hits).
    pub class_miss_log_odds: f32,
    /// Lower clamp of every channel's log-odds. Default −2.0 (p = 0.12, OctoMap's `clamping_thres_min`)
    /// so that a map stays responsive to change.
    pub min_log_odds: f32,
    /// Upper clamp. Default 3.5 (p = 0.97, OctoMap's `clamping_thres_max`).
    pub max_log_odds: f32,
    /// Returns farther than this range along their ray, metres, are not used as hits; the ray is
    /// traced as free up to this range instead. Default 5.0: beyond the default grid's
    /// half-diagonal (4.53 m), so nothing inside the grid is cut; lower it for noisier depth.
    pub max_range_m: f32,
}

impl Default for O2mConfig {
    fn default() -> Self {
        Self {
            grid: LocalGrid::new(128, 128, 0.05),
            obstacle_min_height_m: 0.1,
            obstacle_max_height_m: 0.88,
            occupied_log_odds: 0.85,
            free_log_odds: -0.4,
            class_hit_log_odds: 0.85,
            class_miss_log_odds: -0.2,
            min_log_odds: -2.0,
            max_log_odds: 3.5,
            max_range_m: 5.0,
        }
    }
}

impl O2mConfig {
    /// Checks that the config can describe a map: a non-empty grid whose planes fit the memory
    /// budget ([`tlo2m_core::budget`]), finite values, an obstacle band with `min < max`, hits
    /// positive, misses negative, `min_log_odds < 0 < max_log_odds` and a positive range.
    pub fn validate(&self) -> Result<()> {
        let bad = |m: &str| Err(MappingError::InvalidConfig(m.to_string()));
        let (w, h) = (self.grid.width, self.grid.height);
        let planes = [w, h, crate::o2m::NUM_CHANNELS, std::mem::size_of::<f32>()];
        if let Err(e) = tlo2m_core::budget::bytes_usize(|| format!("an O2M of {w} × {h} cells"), &planes) {
            return bad(&e.to_string());
        }
        if self.grid.is_empty() {
            return bad("the grid has no cells");
        }
        let values = [
            self.obstacle_min_height_m,
            self.obstacle_max_height_m,
            self.occupied_log_odds,
            self.free_log_odds,
            self.class_hit_log_odds,
            self.class_miss_log_odds,
            self.min_log_odds,
            self.max_log_odds,
            self.max_range_m,
        ];
        if values.iter().any(|v| !v.is_finite()) {
            return bad("a value is NaN or infinite");
        }
        if self.obstacle_min_height_m >= self.obstacle_max_height_m {
            return bad("obstacle_min_height_m must be below obstacle_max_height_m");
        }
        if self.occupied_log_odds <= 0.0 || self.class_hit_log_odds <= 0.0 {
            return bad("hit log-odds must be positive");
        }
        if self.free_log_odds >= 0.0 || self.class_miss_log_odds >= 0.0 {
            return bad("miss log-odds must be negative");
        }
        if self.min_log_odds >= 0.0 || self.max_log_odds <= 0.0 {
            return bad("the clamp must satisfy min_log_odds < 0 < max_log_odds");
        }
        if self.max_range_m <= 0.0 {
            return bad("max_range_m must be positive");
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_serde_round_trips() {
        let c = O2mConfig::default();
        c.validate().unwrap();
        let json = serde_json::to_string(&c).unwrap();
        assert_eq!(serde_json::from_str::<O2mConfig>(&json).unwrap(), c);
        // A partial file takes the defaults for the rest.
        let partial: O2mConfig = serde_json::from_str(r#"{"max_range_m": 3.0}"#).unwrap();
        assert_eq!(partial.max_range_m, 3.0);
        assert_eq!(partial.grid, c.grid);
    }

    #[test]
    fn bad_configs_are_refused() {
        let base = O2mConfig::default();
        let cases = [
            O2mConfig { obstacle_min_height_m: 1.0, ..base },
            O2mConfig { free_log_odds: 0.1, ..base },
            O2mConfig { min_log_odds: f32::NAN, ..base },
            O2mConfig { max_log_odds: 0.0, ..base },
            O2mConfig { max_range_m: 0.0, ..base },
            O2mConfig { grid: LocalGrid::new(0, 4, 0.05), ..base },
        ];
        for c in cases {
            assert!(matches!(c.validate(), Err(MappingError::InvalidConfig(_))), "{c:?}");
        }
    }
}
