//! How sure the benchmark's rates are, and which methods differ: each method's success rates
//! with their 95 % Wilson intervals, and for every two methods the episodes only one of them
//! came home in, with the exact McNemar p-value (the methods of a benchmark home from the same
//! outbound walks, so their outcomes are paired). Derived from the episodes after the digest
//! (`results.json`'s `intervals` and `paired`), so that they change no digest.

use super::BenchReport;
use crate::homing::EpisodeResult;
use crate::significance::{Z_95, mcnemar_exact, wilson_interval};
use serde::Serialize;
use std::collections::BTreeMap;

/// A rate with its 95 % interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Rate {
    /// Episodes that count.
    pub successes: usize,
    /// Episodes.
    pub episodes: usize,
    /// `successes / episodes`.
    pub rate: f64,
    /// Lower end of the 95 % Wilson interval.
    pub low: f64,
    /// Upper end.
    pub high: f64,
}

impl Rate {
    fn of(eps: &[&EpisodeResult], f: impl Fn(&EpisodeResult) -> bool) -> Self {
        let successes = eps.iter().filter(|e| f(e)).count();
        let (low, high) = wilson_interval(successes, eps.len(), Z_95);
        let rate = if eps.is_empty() { f64::NAN } else { successes as f64 / eps.len() as f64 };
        Self { successes, episodes: eps.len(), rate, low, high }
    }
}

/// A method's rates: success (the agent's stop within the success radius), success within
/// 0.2 m and 1.0 m, and success without a single collision on the way home.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Rates {
    /// Success.
    pub success: Rate,
    /// Success within 0.2 m.
    pub success_0_2m: Rate,
    /// Success within 1.0 m.
    pub success_1_0m: Rate,
    /// Success with no collision.
    pub collision_free_success: Rate,
}

/// Two methods' success on the same episodes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Paired {
    /// The first method.
    pub a: String,
    /// The second method.
    pub b: String,
    /// Episodes both ran.
    pub episodes: usize,
    /// Episodes only `a` succeeded in.
    pub only_a: usize,
    /// Episodes only `b` succeeded in.
    pub only_b: usize,
    /// Exact two-sided McNemar p-value of "no difference".
    pub p_value: f64,
}

impl Paired {
    /// Whether the difference is significant at `alpha` (e.g. 0.05).
    pub fn significant(&self, alpha: f64) -> bool {
        self.p_value < alpha
    }
}

impl BenchReport {
    /// Each method's rates with their intervals, by name.
    pub fn rates(&self) -> BTreeMap<String, Rates> {
        self.config
            .methods
            .iter()
            .map(|m| {
                let eps: Vec<&EpisodeResult> =
                    self.episodes.iter().filter(|e| e.method == m.name()).collect();
                let rates = Rates {
                    success: Rate::of(&eps, |e| e.success),
                    success_0_2m: Rate::of(&eps, |e| e.success_0_2m),
                    success_1_0m: Rate::of(&eps, |e| e.success_1_0m),
                    collision_free_success: Rate::of(&eps, |e| e.success && e.collisions == 0),
                };
                (m.name().to_string(), rates)
            })
            .collect()
    }

    /// Every two methods, in the configuration's order, on the episodes both ran.
    pub fn paired(&self) -> Vec<Paired> {
        let outcome = |m: &str| -> BTreeMap<(usize, usize), bool> {
            self.episodes
                .iter()
                .filter(|e| e.method == m)
                .map(|e| ((e.scene_index, e.episode), e.success))
                .collect()
        };
        let methods = &self.config.methods;
        let outcomes: Vec<_> = methods.iter().map(|m| outcome(m.name())).collect();
        let mut out = Vec::new();
        for (i, a) in methods.iter().enumerate() {
            for (j, b) in methods.iter().enumerate().skip(i + 1) {
                let (oa, ob) = (&outcomes[i], &outcomes[j]);
                let both: Vec<(bool, bool)> =
                    oa.iter().filter_map(|(k, &sa)| ob.get(k).map(|&sb| (sa, sb))).collect();
                let only_a = both.iter().filter(|(sa, sb)| *sa && !*sb).count();
                let only_b = both.iter().filter(|(sa, sb)| !*sa && *sb).count();
                out.push(Paired {
                    a: a.name().to_string(),
                    b: b.name().to_string(),
                    episodes: both.len(),
                    only_a,
                    only_b,
                    p_value: mcnemar_exact(only_a, only_b),
                });
            }
        }
        out
    }

    /// The table's notes: every two methods' discordant episodes and p-value, and whether the
    /// difference in success is significant at 5 %; one line each.
    pub fn paired_notes(&self) -> String {
        let mut t = String::new();
        for p in self.paired() {
            let verdict = if p.significant(0.05) { "significant at 5 %" } else { "no measurable difference" };
            let pv =
                if p.p_value < 1e-3 { format!("{:.1e}", p.p_value) } else { format!("{:.3}", p.p_value) };
            t += &format!(
                "{} vs {}: of {} episodes, {} home only with {}, {} only with {}; McNemar p = {pv} ({verdict})\n",
                p.a, p.b, p.episodes, p.only_a, p.a, p.only_b, p.b
            );
        }
        t
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::bench::BenchConfig;
    use tlo2m_nav::Method;

    /// An episode of `method` in scene 0, episode `e`, home or not, with `collisions` bumps.
    fn episode(method: Method, e: usize, success: bool, collisions: usize) -> EpisodeResult {
        let pose = serde_json::json!({ "x": 0.0, "z": 0.0, "yaw": 0.0 });
        serde_json::from_value(serde_json::json!({
            "scene": "s", "scene_index": 0, "episode": e, "seed": e, "method": method.name(),
            "outbound_actions": 10, "nodes": 1, "sparsity": 0.1, "map_bytes": 1, "homing_actions": 10,
            "collisions": collisions, "stopped": true, "success": success, "success_0_2m": success,
            "success_1_0m": true, "final_distance_m": 0.1, "geodesic_m": 1.0, "path_length_m": 1.0, "spl": 1.0,
            "ms_per_step": 1.0, "build_ms_per_step": 1.0, "outbound": [], "node_true_poses": [],
            "node_believed_poses": [], "steps": [], "final_pose": pose, "events": []
        }))
        .unwrap()
    }

    #[test]
    fn rates_and_discordant_pairs_come_from_the_episodes() {
        let (a, b) = (Method::Tlo2m, Method::O2mDense);
        let config = BenchConfig {
            scenes: vec!["s".into()],
            episodes_per_scene: 10,
            methods: vec![a, b],
            seed: 0,
            run: Default::default(),
            shard: Default::default(),
        };
        // Ten episodes: both home in 5, only `a` in 3 (one of them with a bump), only `b` in 1.
        let mut episodes = Vec::new();
        for e in 0..10 {
            let (sa, sb) = match e {
                0..5 => (true, true),
                5..8 => (true, false),
                8 => (false, true),
                _ => (false, false),
            };
            episodes.push(episode(a, e, sa, usize::from(e == 5)));
            episodes.push(episode(b, e, sb, 0));
        }
        let report =
            BenchReport { methods: super::super::summarize(&config.methods, &episodes), config, episodes };
        let rates = report.rates();
        let ra = rates["tlo2m"];
        assert_eq!((ra.success.successes, ra.success.episodes), (8, 10));
        assert_eq!(ra.collision_free_success.successes, 7);
        assert!(ra.success.low < 0.8 && ra.success.high > 0.8 && ra.success_1_0m.rate == 1.0);
        let pairs = report.paired();
        assert_eq!(pairs.len(), 1);
        assert_eq!((pairs[0].only_a, pairs[0].only_b, pairs[0].episodes), (3, 1, 10));
        assert_eq!(pairs[0].p_value, mcnemar_exact(3, 1));
        assert!(!pairs[0].significant(0.05));
        let notes = report.paired_notes();
        assert!(notes.contains("of 10 episodes, 3 home only with tlo2m, 1 only with o2m_dense"), "{notes}");
    }
}
