//! What the matcher correlates: plain `f32` planes on the map's grid with a weight each.
//!
//! Unknown cells are 0 in every feature, so unseen space neither helps nor hurts a match: the
//! correlation of two maps only sums over cells both have seen.
//! - occupancy: `p − ½` where the occupancy is known (from −0.38 at the free clamp to +0.47 at
//!   the occupied clamp, by default); signed, so that a wall on a wall and free on free both add
//!   and a wall on free subtracts;
//! - each class: `max(0, 2p − 1)` (= `max(0, tanh(l/2))`): positive evidence only, 0 where the
//!   class is unlikely. Being seen free of a chair is what almost every cell is; rewarding that
//!   would make the 14 class planes 14 copies of the free space.

use crate::o2m::{Channel, NUM_CHANNELS, O2m, probability_from_log_odds};
use tlo2m_core::{LocalGrid, ObjectClass};

/// Weight of the occupancy feature.
pub const OCCUPANCY_FEATURE_WEIGHT: f32 = 1.0;

/// Weight of each class feature. Objects cover a few percent of the seen cells, so at weight 1
/// the walls and free space would decide every match alone; at 2 a handful of agreeing object
/// cells can break the tie between structurally similar alignments (a corridor, a symmetric
/// room), while one false detection (a few cells) cannot outvote a room's walls. A starting point
/// for the matcher to tune on training houses, not a fitted value.
pub const CLASS_FEATURE_WEIGHT: f32 = 2.0;

/// Which channels to match on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FeatureMode {
    /// Occupancy and the 14 classes (TLO2M).
    #[default]
    Full,
    /// Occupancy only ("TLO2M without object class", the paper's ablation: an occupancy grid).
    OccupancyOnly,
}

/// Feature planes of one map, row-major on `grid`, with their weights.
#[derive(Clone, Debug, PartialEq)]
pub struct MatchingFeatures {
    /// The grid every plane is laid on.
    pub grid: LocalGrid,
    /// One plane per channel: occupancy first, then the classes in id order (for
    /// [`FeatureMode::Full`]).
    pub channels: Vec<Vec<f32>>,
    /// One weight per plane.
    pub weights: Vec<f32>,
}

impl MatchingFeatures {
    /// The planes as the slices a matcher takes.
    pub fn channel_slices(&self) -> Vec<&[f32]> {
        self.channels.iter().map(Vec::as_slice).collect()
    }
}

/// The occupancy feature of a log-odds value: `p − ½`, 0 where unknown.
#[inline]
pub fn occupancy_feature(l: f32) -> f32 {
    if l == 0.0 { 0.0 } else { probability_from_log_odds(l) - 0.5 }
}

/// The class feature of a log-odds value: `max(0, 2p − 1)`, 0 where unknown or unlikely.
#[inline]
pub fn class_feature(l: f32) -> f32 {
    if l > 0.0 { 2.0 * probability_from_log_odds(l) - 1.0 } else { 0.0 }
}

impl O2m {
    /// The planes the matcher correlates (see the module docs for the definitions).
    pub fn matching_channels(&self, mode: FeatureMode) -> MatchingFeatures {
        let occupancy: Vec<f32> =
            self.plane(Channel::Occupancy).iter().map(|&l| occupancy_feature(l)).collect();
        let mut channels = Vec::with_capacity(NUM_CHANNELS);
        channels.push(occupancy);
        let mut weights = vec![OCCUPANCY_FEATURE_WEIGHT];
        if mode == FeatureMode::Full {
            for class in ObjectClass::ALL {
                channels.push(self.plane(Channel::Class(class)).iter().map(|&l| class_feature(l)).collect());
                weights.push(CLASS_FEATURE_WEIGHT);
            }
        }
        MatchingFeatures { grid: *self.grid(), channels, weights }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn features_are_zero_where_unknown_and_signed_as_documented() {
        assert_eq!(occupancy_feature(0.0), 0.0);
        assert!(occupancy_feature(0.85) > 0.19 && occupancy_feature(-0.4) < -0.09);
        assert_eq!(class_feature(0.0), 0.0);
        assert_eq!(class_feature(-0.2), 0.0);
        assert!((class_feature(0.85) - (0.85f32 / 2.0).tanh()).abs() < 1e-6);
        let m = O2m::new(crate::O2mConfig::default()).unwrap();
        let f = m.matching_channels(FeatureMode::Full);
        assert_eq!((f.channels.len(), f.weights.len()), (15, 15));
        assert!(f.channels.iter().all(|c| c.len() == m.grid().len() && c.iter().all(|&v| v == 0.0)));
        let o = m.matching_channels(FeatureMode::OccupancyOnly);
        assert_eq!((o.channels.len(), o.weights.as_slice()), (1, &[OCCUPANCY_FEATURE_WEIGHT][..]));
        assert_eq!(o.channel_slices().len(), 1);
    }
}
