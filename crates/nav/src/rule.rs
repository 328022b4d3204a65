//! Node-selection rules: Algorithm 1's inner `if` (paper §III-C). Once the agent stands
//! `th_dist` (dead-reckoned) from the last node, a rule decides whether this place opens a node.
//!
//! A rule is a type implementing [`PlaceRule`]; it asks what it needs of the place through
//! [`Place`] — φ's verdict, ψ's similarity to the last node — and each answer is computed on
//! first ask, so φ and ψ run only for the rules that use them. [`NodeRule`] names a rule in the
//! settings and map files (`"distance_only"`, `"localizability"`, …) and is its handle in code.
//!
//! The paper's rule and the ablations of every table are the rules here:
//!
//! | rule | opens a node when | method |
//! |---|---|---|
//! | [`DistanceOnly`] | always (φ ≡ 1) | `distance_only`, `o2m_dense`, and every method without networks |
//! | [`Localizability`] | `φ(I(t_k)) = 1` | `phi_only` |
//! | [`Similarity`] | `S(t_k, LastNode) < th_sim` | `psi_only` |
//! | [`LocalizabilityOrSimilarity`] | either (Algorithm 1 as printed) | `tlo2m`, `tlo2m_no_class` |
//!
//! A new rule is a type implementing [`PlaceRule`] and its entry in [`RULES`]; a method that asks
//! for it names it in `crate::Method::rule`.

use crate::Result;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// What a rule may ask about the place the agent stands at.
pub trait Place {
    /// `φ(I(t_k)) = 1`: the place is structurally unique.
    fn localizable(&mut self) -> Result<bool>;
    /// `S(t_k, LastNode) ∈ [0, 1]`, ψ's similarity to the last node; `None` where the last node
    /// has no embedding.
    fn similarity_to_last_node(&mut self) -> Result<Option<f32>>;
}

/// A node-selection rule.
pub trait PlaceRule: Sync {
    /// The rule's name in settings and map files.
    fn name(&self) -> &'static str;
    /// Whether it asks φ (the memory then records φ's identity).
    fn asks_phi(&self) -> bool;
    /// Whether it asks ψ (the memory then keeps each node's embedding, and records ψ's identity).
    fn asks_psi(&self) -> bool;
    /// Whether `place`, `th_dist` or more from the last node, opens a node; `th_sim` is ψ's
    /// threshold of the settings.
    fn opens(&self, place: &mut dyn Place, th_sim: f32) -> Result<bool>;
}

/// Always opens a node (φ ≡ 1): the `distance_only` variant, and the rule of every method until
/// the learned networks are loaded.
#[derive(Clone, Copy, Debug)]
pub struct DistanceOnly;

impl PlaceRule for DistanceOnly {
    fn name(&self) -> &'static str {
        "distance_only"
    }
    fn asks_phi(&self) -> bool {
        false
    }
    fn asks_psi(&self) -> bool {
        false
    }
    fn opens(&self, _: &mut dyn Place, _: f32) -> Result<bool> {
        Ok(true)
    }
}

/// `φ(I(t_k)) = 1` (the `phi_only` ablation).
#[derive(Clone, Copy, Debug)]
pub struct Localizability;

impl PlaceRule for Localizability {
    fn name(&self) -> &'static str {
        "localizability"
    }
    fn asks_phi(&self) -> bool {
        true
    }
    fn asks_psi(&self) -> bool {
        false
    }
    fn opens(&self, place: &mut dyn Place, _: f32) -> Result<bool> {
        place.localizable()
    }
}

/// `S(t_k, LastNode) < th_sim` (the `psi_only` ablation).
#[derive(Clone, Copy, Debug)]
pub struct Similarity;

impl PlaceRule for Similarity {
    fn name(&self) -> &'static str {
        "similarity"
    }
    fn asks_phi(&self) -> bool {
        false
    }
    fn asks_psi(&self) -> bool {
        true
    }
    fn opens(&self, place: &mut dyn Place, th_sim: f32) -> Result<bool> {
        Ok(place.similarity_to_last_node()?.is_some_and(|s| s < th_sim))
    }
}

/// `φ(I(t_k)) = 1 or S(t_k, LastNode) < th_sim`: Algorithm 1 as printed (`tlo2m`); ψ is asked
/// only where φ says no.
#[derive(Clone, Copy, Debug)]
pub struct LocalizabilityOrSimilarity;

impl PlaceRule for LocalizabilityOrSimilarity {
    fn name(&self) -> &'static str {
        "localizability_or_similarity"
    }
    fn asks_phi(&self) -> bool {
        true
    }
    fn asks_psi(&self) -> bool {
        true
    }
    fn opens(&self, place: &mut dyn Place, th_sim: f32) -> Result<bool> {
        Ok(Localizability.opens(place, th_sim)? || Similarity.opens(place, th_sim)?)
    }
}

/// Every rule, by [`NodeRule`]'s index.
pub static RULES: [&dyn PlaceRule; 4] =
    [&DistanceOnly, &Localizability, &Similarity, &LocalizabilityOrSimilarity];

/// A rule of [`RULES`]: what the settings hold, written and read by name.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct NodeRule(u8);

impl NodeRule {
    /// [`DistanceOnly`].
    pub const DISTANCE_ONLY: NodeRule = NodeRule(0);
    /// [`Localizability`].
    pub const LOCALIZABILITY: NodeRule = NodeRule(1);
    /// [`Similarity`].
    pub const SIMILARITY: NodeRule = NodeRule(2);
    /// [`LocalizabilityOrSimilarity`].
    pub const LOCALIZABILITY_OR_SIMILARITY: NodeRule = NodeRule(3);

    /// The rule.
    pub fn rule(self) -> &'static dyn PlaceRule {
        RULES[self.0 as usize]
    }

    /// Its name in settings and map files.
    pub fn name(self) -> &'static str {
        self.rule().name()
    }

    /// The rule of that name.
    pub fn named(name: &str) -> Option<NodeRule> {
        RULES.iter().position(|r| r.name() == name).map(|k| NodeRule(k as u8))
    }

    /// Every rule.
    pub fn all() -> impl Iterator<Item = NodeRule> {
        (0..RULES.len()).map(|k| NodeRule(k as u8))
    }

    /// Whether the rule asks φ.
    pub fn uses_phi(self) -> bool {
        self.rule().asks_phi()
    }

    /// Whether the rule asks ψ.
    pub fn uses_psi(self) -> bool {
        self.rule().asks_psi()
    }

    /// Whether the rule asks a learned network at all.
    pub fn uses_networks(self) -> bool {
        self.uses_phi() || self.uses_psi()
    }
}

impl std::fmt::Debug for NodeRule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "NodeRule({})", self.name())
    }
}

impl std::fmt::Display for NodeRule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for NodeRule {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for NodeRule {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        NodeRule::named(&name).ok_or_else(|| {
            let names: Vec<&str> = RULES.iter().map(|r| r.name()).collect();
            serde::de::Error::custom(format!(
                "unknown node rule {name:?}: expected one of {}",
                names.join(", ")
            ))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A place with scripted answers that counts what is asked.
    struct Scripted {
        phi: bool,
        similarity: Option<f32>,
        asked: (usize, usize),
    }

    impl Place for Scripted {
        fn localizable(&mut self) -> Result<bool> {
            self.asked.0 += 1;
            Ok(self.phi)
        }
        fn similarity_to_last_node(&mut self) -> Result<Option<f32>> {
            self.asked.1 += 1;
            Ok(self.similarity)
        }
    }

    #[test]
    fn rules_ask_only_what_they_use_and_the_printed_rule_asks_psi_only_where_phi_says_no() {
        let place = |phi, similarity| Scripted { phi, similarity, asked: (0, 0) };
        let opens = |rule: NodeRule, p: &mut Scripted| rule.rule().opens(p, 0.85).unwrap();
        let mut p = place(false, Some(0.5));
        assert!(opens(NodeRule::DISTANCE_ONLY, &mut p) && p.asked == (0, 0));
        assert!(!opens(NodeRule::LOCALIZABILITY, &mut p) && p.asked == (1, 0));
        let mut p = place(false, Some(0.5));
        assert!(opens(NodeRule::SIMILARITY, &mut p) && p.asked == (0, 1));
        let mut p = place(true, Some(0.5));
        assert!(opens(NodeRule::LOCALIZABILITY_OR_SIMILARITY, &mut p) && p.asked == (1, 0));
        let mut p = place(false, Some(0.9));
        assert!(!opens(NodeRule::LOCALIZABILITY_OR_SIMILARITY, &mut p) && p.asked == (1, 1));
        // No embedding at the last node: ψ cannot open one.
        let mut p = place(false, None);
        assert!(!opens(NodeRule::SIMILARITY, &mut p));
    }

    #[test]
    fn names_round_trip_through_settings_as_the_old_enum_wrote_them() {
        for rule in NodeRule::all() {
            assert_eq!(NodeRule::named(rule.name()), Some(rule));
            // A unit variant of the old enum was written as its name: the bytes are the same.
            let bytes = rmp_serde::to_vec_named(&rule).unwrap();
            assert_eq!(bytes, rmp_serde::to_vec_named(rule.name()).unwrap());
            assert_eq!(rmp_serde::from_slice::<NodeRule>(&bytes).unwrap(), rule);
        }
        assert_eq!(NodeRule::LOCALIZABILITY_OR_SIMILARITY.name(), "localizability_or_similarity");
        let bytes = rmp_serde::to_vec_named("nearest").unwrap();
        let e = rmp_serde::from_slice::<NodeRule>(&bytes).unwrap_err().to_string();
        assert!(e.contains("nearest") && e.contains("distance_only"), "{e}");
    }
}
