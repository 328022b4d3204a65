//! The homing methods compared in every table, by the names the tables use.

use crate::graph::{NodeRule, SelectionConfig};
use crate::homing::{HomingConfig, SafetyConfig};
use serde::{Deserialize, Serialize};
use tlo2m_mapping::FeatureMode;

/// A way of remembering the outbound walk and of coming home with it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// No map: turn round, replay the commanded actions backwards (turns swapped), stop.
    ReverseReplay,
    /// Every observation a node ("O2M w/o node split", sparsity 1).
    O2mDense,
    /// TLO2M matched on the occupancy channel only ("TLO2M w/o object class").
    Tlo2mNoClass,
    /// TLO2M: Algorithm 1 with φ or ψ, classes and occupancy.
    Tlo2m,
    /// Ablation: nodes by the distance rule alone (φ ≡ 1).
    DistanceOnly,
    /// Ablation: nodes by φ only.
    PhiOnly,
    /// Ablation: nodes by ψ only.
    PsiOnly,
    /// `tlo2m`'s memory homed by the agent before collision-free homing: no safety layer (bump,
    /// mark and re-plan), no strict gate when lost (for the comparison in one run).
    Tlo2mBumper,
}

impl Method {
    /// Every method.
    pub const ALL: [Method; 8] = [
        Method::ReverseReplay,
        Method::O2mDense,
        Method::Tlo2mNoClass,
        Method::Tlo2m,
        Method::DistanceOnly,
        Method::PhiOnly,
        Method::PsiOnly,
        Method::Tlo2mBumper,
    ];

    /// What `tlo2m bench` runs by default: [`Method::TABLE`], then `tlo2m_bumper`, so that
    /// every run measures what the safety layer gives.
    pub const BENCH: [Method; 5] =
        [Method::ReverseReplay, Method::O2mDense, Method::Tlo2mNoClass, Method::Tlo2m, Method::Tlo2mBumper];

    /// The four methods of the paper's Table I, in its order (weakest first).
    pub const TABLE: [Method; 4] =
        [Method::ReverseReplay, Method::O2mDense, Method::Tlo2mNoClass, Method::Tlo2m];

    /// The name used in tables, files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Method::ReverseReplay => "reverse_replay",
            Method::O2mDense => "o2m_dense",
            Method::Tlo2mNoClass => "tlo2m_no_class",
            Method::Tlo2m => "tlo2m",
            Method::DistanceOnly => "distance_only",
            Method::PhiOnly => "phi_only",
            Method::PsiOnly => "psi_only",
            Method::Tlo2mBumper => "tlo2m_bumper",
        }
    }

    /// Parses [`Method::name`].
    pub fn from_name(s: &str) -> Option<Method> {
        Self::ALL.into_iter().find(|m| m.name() == s)
    }

    /// Whether the method keeps maps (all but `reverse_replay`).
    pub fn uses_maps(self) -> bool {
        self != Method::ReverseReplay
    }

    /// The features its matcher correlates.
    pub fn features(self) -> FeatureMode {
        if self == Method::Tlo2mNoClass { FeatureMode::OccupancyOnly } else { FeatureMode::Full }
    }

    /// The node rule it asks for (before knowing whether the networks are there).
    pub fn rule(self) -> NodeRule {
        match self {
            Method::ReverseReplay | Method::O2mDense | Method::DistanceOnly => NodeRule::DISTANCE_ONLY,
            Method::Tlo2m | Method::Tlo2mNoClass | Method::Tlo2mBumper => {
                NodeRule::LOCALIZABILITY_OR_SIMILARITY
            }
            Method::PhiOnly => NodeRule::LOCALIZABILITY,
            Method::PsiOnly => NodeRule::SIMILARITY,
        }
    }

    /// Its node selection, from the shared settings `base`: `o2m_dense` opens a node at every
    /// observation (`th_dist` 0); `tlo2m` and `tlo2m_no_class` differ only in features.
    pub fn selection(self, base: &SelectionConfig) -> SelectionConfig {
        let th_dist_m = if self == Method::O2mDense { 0.0 } else { base.th_dist_m };
        SelectionConfig { th_dist_m, rule: self.rule(), ..*base }
    }

    /// Its homing agent, from the shared settings `base`: `tlo2m_bumper` turns the safety layer
    /// and the lost agent's strict gate off (the agent as it was before either); every other
    /// map-based method homes with `base` as it is.
    pub fn homing(self, base: &HomingConfig) -> HomingConfig {
        let mut h = base.clone();
        if self == Method::Tlo2mBumper {
            h.safety = SafetyConfig::OFF;
            h.strict_when_lost = false;
        }
        h
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_the_table_is_in_the_papers_order() {
        for m in Method::ALL {
            assert_eq!(Method::from_name(m.name()), Some(m));
        }
        assert_eq!(Method::from_name("TLO2M"), None);
        let names: Vec<_> = Method::TABLE.iter().map(|m| m.name()).collect();
        assert_eq!(names, ["reverse_replay", "o2m_dense", "tlo2m_no_class", "tlo2m"]);
        assert_eq!(Method::O2mDense.selection(&SelectionConfig::default()).th_dist_m, 0.0);
        assert_eq!(Method::Tlo2mNoClass.features(), FeatureMode::OccupancyOnly);
    }
}
