//! The class study: where do the O2M's object-class channels change homing? The benchmark runs
//! under several conditions, each with the same two methods on the same outbound walks —
//! `tlo2m_no_class` and `tlo2m` by default, one memory but for the class channels — so that each
//! condition gives a paired test of what the classes change (the discordant episodes and the
//! exact McNemar p-value) and the localisation behind it (how far the belief was from the truth,
//! how many matches the agent took). The conditions are the ones where classes could matter:
//! more actuation noise, perfect masks, fewer wall returns, a lower camera, and the paper's
//! integration at dead-reckoned poses.

use super::output::{parse_names, write_rows};
use super::{BenchConfig, BenchReport, Paired, run_rows};
use crate::EvalError;
use crate::homing::EpisodeResult;
use serde::Serialize;
use std::fmt::Write;
use std::path::Path;
use tlo2m_nav::HomingEvent;
use tlo2m_sim::Detector;

/// A condition of the study: one change to the benchmark's settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Condition {
    /// The benchmark as it is.
    Default,
    /// Twice the actuation noise, out and home.
    NoiseX2,
    /// Ground-truth masks instead of the detector model's.
    OracleMasks,
    /// Depth returns only up to 3 m (10 m by default): fewer walls in each frame.
    Depth3m,
    /// The camera 0.4 m above the floor (0.88 m by default): furniture hides more of the walls.
    Camera0_4m,
    /// Observations integrated at their dead-reckoned poses, as the paper does.
    NoRegistration,
}

impl Condition {
    /// Every condition, in the table's order.
    pub const ALL: [Condition; 6] = [
        Condition::Default,
        Condition::NoiseX2,
        Condition::OracleMasks,
        Condition::Depth3m,
        Condition::Camera0_4m,
        Condition::NoRegistration,
    ];

    /// The name, as `--study` and `study.json` spell it.
    pub fn name(self) -> &'static str {
        match self {
            Condition::Default => "default",
            Condition::NoiseX2 => "noise_x2",
            Condition::OracleMasks => "oracle_masks",
            Condition::Depth3m => "depth_3m",
            Condition::Camera0_4m => "camera_0_4m",
            Condition::NoRegistration => "no_registration",
        }
    }

    /// The condition of a name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }

    /// The benchmark's settings under this condition.
    pub fn apply(self, base: &BenchConfig) -> BenchConfig {
        let mut c = base.clone();
        let run = &mut c.run;
        match self {
            Condition::Default => {}
            Condition::NoiseX2 => run.episode.noise.multiplier *= 2.0,
            Condition::OracleMasks => run.detector = Detector::Oracle,
            Condition::Depth3m => run.render.max_depth_m = 3.0,
            Condition::Camera0_4m => run.render.camera_height_m = 0.4,
            Condition::NoRegistration => run.memory.registration.enabled = false,
        }
        c
    }
}

/// A study: its conditions, parsed from `classes` (all of them) or `classes=default,noise_x2`.
#[derive(Clone, Debug, PartialEq)]
pub struct StudySpec {
    /// The conditions, in the order given.
    pub conditions: Vec<Condition>,
}

/// Why a study cannot be parsed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StudySpecError {
    /// Not `classes`.
    #[error("{0:?}: expected `classes`, optionally with conditions (`classes=default,noise_x2`)")]
    Kind(String),
    /// A condition that does not exist.
    #[error("{spec:?}: no condition {name:?} (expected one of {})", Condition::ALL.map(Condition::name).join(", "))]
    Condition {
        /// The whole study.
        spec: String,
        /// The name.
        name: String,
    },
}

impl std::str::FromStr for StudySpec {
    type Err = StudySpecError;

    fn from_str(spec: &str) -> Result<Self, StudySpecError> {
        let (kind, names) = match spec.split_once('=') {
            Some((k, v)) => (k, Some(v)),
            None => (spec, None),
        };
        if kind != "classes" {
            return Err(StudySpecError::Kind(spec.to_string()));
        }
        let Some(names) = names else { return Ok(StudySpec { conditions: Condition::ALL.to_vec() }) };
        let conditions = parse_names(names, &Condition::ALL, Condition::name)
            .map_err(|name| StudySpecError::Condition { spec: spec.to_string(), name })?;
        Ok(StudySpec { conditions })
    }
}

/// What one method's localisation did under a condition, over the homing steps of all its
/// episodes (the evaluation's view: the agent never sees these).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LocalisationSummary {
    /// Median distance between the believed and the true position, metres.
    pub belief_error_m_median: f64,
    /// Steps whose belief was more than 0.5 m off.
    pub steps_off_0_5m: f64,
    /// Matches the belief took, per run.
    pub matches_accepted_per_run: f64,
}

impl LocalisationSummary {
    /// The summary of `episodes` (NaN where there are none).
    pub fn of<'a>(episodes: impl IntoIterator<Item = &'a EpisodeResult>) -> Self {
        let (mut errors, mut runs, mut accepted) = (Vec::new(), 0usize, 0usize);
        for e in episodes {
            runs += 1;
            errors.extend(e.steps.iter().map(|s| s.true_pose.distance_to(&s.believed_pose)));
            accepted +=
                e.events.iter().filter(|ev| matches!(ev, HomingEvent::Match { accepted: true, .. })).count();
        }
        errors.sort_by(f64::total_cmp);
        let steps = errors.len();
        let off = errors.iter().filter(|&&d| d > 0.5).count();
        let nan_if_none = |x: f64, n: usize| if n == 0 { f64::NAN } else { x };
        Self {
            belief_error_m_median: nan_if_none(crate::stats::quantile_sorted(&errors, 0.5), steps),
            steps_off_0_5m: nan_if_none(off as f64 / steps.max(1) as f64, steps),
            matches_accepted_per_run: nan_if_none(accepted as f64 / runs.max(1) as f64, runs),
        }
    }
}

/// A study's results: the base configuration and one benchmark report per condition.
#[derive(Clone, Debug)]
pub struct StudyReport {
    /// The configuration every condition starts from (its first two methods are compared).
    pub base: BenchConfig,
    /// (condition, its report), in the spec's order.
    pub rows: Vec<(Condition, BenchReport)>,
}

/// Runs the benchmark under every condition of `spec`; `progress(done, total)` after each job,
/// counted over all conditions.
pub fn run_study(
    base: &BenchConfig,
    spec: &StudySpec,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<StudyReport, EvalError> {
    if base.methods.len() < 2 {
        return Err(EvalError::Invalid("a study compares two methods: give at least two".into()));
    }
    let rows = run_rows(base, &spec.conditions, Condition::apply, progress)?;
    Ok(StudyReport { base: base.clone(), rows })
}

impl StudyReport {
    /// The two methods compared: the configuration's first two.
    fn pair(&self) -> (&'static str, &'static str) {
        (self.base.methods[0].name(), self.base.methods[1].name())
    }

    /// The paired test of the two methods in `report`.
    fn paired(&self, report: &BenchReport) -> Option<Paired> {
        let (a, b) = self.pair();
        report.paired().into_iter().find(|p| p.a == a && p.b == b)
    }

    /// The level below which a condition's p-value calls its difference significant: 0.05
    /// shared among the conditions (Bonferroni), since each is a test of its own.
    pub fn alpha(&self) -> f64 {
        0.05 / self.rows.len().max(1) as f64
    }

    fn localisation(report: &BenchReport, method: &str) -> LocalisationSummary {
        LocalisationSummary::of(report.episodes.iter().filter(|e| e.method == method))
    }

    /// The table: per condition, each method's success, the discordant episodes and p-value,
    /// and each method's median belief error and matches taken, then the conditions whose
    /// difference is significant at [`StudyReport::alpha`]; lines end in `\n`.
    pub fn table(&self) -> String {
        let (a, b) = self.pair();
        let mut t = String::new();
        let episodes = self.base.scenes.len() * self.base.episodes_per_scene;
        // Writing to a String cannot fail.
        let _ = writeln!(t, "class study: {a} (a) against {b} (b), {episodes} episodes per condition");
        let _ = writeln!(
            t,
            "{:<16} {:>9} {:>9} {:>7} {:>7} {:>9} {:>15} {:>15} {:>13}",
            "condition",
            "success a",
            "success b",
            "only a",
            "only b",
            "McNemar p",
            "belief err a/b",
            "off 0.5 m a/b",
            "matches a/b"
        );
        for (condition, report) in &self.rows {
            let success = |m: &str| report.methods.get(m).map_or(f64::NAN, |s| s.success);
            let (la, lb) = (Self::localisation(report, a), Self::localisation(report, b));
            let (only_a, only_b, p) =
                self.paired(report).map_or((0, 0, f64::NAN), |p| (p.only_a, p.only_b, p.p_value));
            let _ = writeln!(
                t,
                "{:<16} {:>9.3} {:>9.3} {only_a:>7} {only_b:>7} {p:>9.3} {:>15} {:>15} {:>13}",
                condition.name(),
                success(a),
                success(b),
                format!("{:.3}/{:.3}", la.belief_error_m_median, lb.belief_error_m_median),
                format!("{:.3}/{:.3}", la.steps_off_0_5m, lb.steps_off_0_5m),
                format!("{:.1}/{:.1}", la.matches_accepted_per_run, lb.matches_accepted_per_run),
            );
        }
        let alpha = self.alpha();
        let significant: Vec<&str> = self
            .rows
            .iter()
            .filter(|(_, r)| self.paired(r).is_some_and(|p| p.p_value < alpha))
            .map(|(c, _)| c.name())
            .collect();
        let verdict = if significant.is_empty() {
            "none: no measurable difference under any condition".to_string()
        } else {
            significant.join(", ")
        };
        let _ = writeln!(
            t,
            "significant at p < {alpha:.4} (0.05 over {} conditions): {verdict}",
            self.rows.len()
        );
        t
    }

    /// `study.json`: the base configuration, the significance level ([`StudyReport::alpha`]),
    /// and per condition its name, its run's digest (as `results.json` would give it), the
    /// per-method aggregates and localisation summaries, and the paired test; `timing` is the
    /// caller's wall-clock fields.
    pub fn to_json(&self, timing: serde_json::Value) -> Result<serde_json::Value, EvalError> {
        let conditions: Vec<serde_json::Value> = self
            .rows
            .iter()
            .map(|(condition, report)| {
                let results = report.results(serde_json::json!({}));
                let localisation: std::collections::BTreeMap<&str, LocalisationSummary> = report
                    .config
                    .methods
                    .iter()
                    .map(|m| (m.name(), Self::localisation(report, m.name())))
                    .collect();
                serde_json::json!({
                    "condition": condition.name(),
                    "digest": results["digest"],
                    "methods": report.methods,
                    "localisation": localisation,
                    "paired": self.paired(report),
                })
            })
            .collect();
        let base = serde_json::to_value(&self.base)?;
        Ok(
            serde_json::json!({ "config": base, "alpha": self.alpha(), "conditions": conditions, "timing": timing }),
        )
    }

    /// Writes `study.json` (`study`, from [`StudyReport::to_json`]) and every episode of every
    /// condition tagged with its `condition` (`episodes.jsonl`) into `dir`.
    pub fn write(&self, dir: &Path, study: &serde_json::Value) -> Result<(), EvalError> {
        write_rows(dir, "study.json", study, &self.rows, "condition", |c| serde_json::json!(c.name()))
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn a_study_names_its_conditions_and_refuses_others() {
        let all: StudySpec = "classes".parse().unwrap();
        assert_eq!(all.conditions, Condition::ALL.to_vec());
        let two: StudySpec = "classes=oracle_masks, depth_3m".parse().unwrap();
        assert_eq!(two.conditions, vec![Condition::OracleMasks, Condition::Depth3m]);
        assert!(matches!("length".parse::<StudySpec>(), Err(StudySpecError::Kind(_))));
        let err = "classes=default,fog".parse::<StudySpec>().unwrap_err();
        assert!(err.to_string().contains("\"fog\"") && err.to_string().contains("noise_x2"), "{err}");
        for c in Condition::ALL {
            assert_eq!(Condition::from_name(c.name()), Some(c));
        }
    }

    #[test]
    fn each_condition_changes_its_own_setting_and_nothing_else() {
        let base = super::super::test_config(1, vec![]);
        assert_eq!(Condition::Default.apply(&base), base);
        let changed: Vec<BenchConfig> = Condition::ALL.iter().map(|c| c.apply(&base)).collect();
        for (i, a) in changed.iter().enumerate() {
            for b in &changed[i + 1..] {
                assert_ne!(a, b, "two conditions gave the same settings");
            }
        }
        let noisy = Condition::NoiseX2.apply(&base);
        assert_eq!(noisy.run.episode.noise.multiplier, 2.0 * base.run.episode.noise.multiplier);
        assert_eq!(noisy.run.render, base.run.render);
        assert_eq!(Condition::Depth3m.apply(&base).run.render.max_depth_m, 3.0);
        assert!(!Condition::NoRegistration.apply(&base).run.memory.registration.enabled);
    }

    /// An episode whose homing steps believed the agent `errors` metres off (along x), with
    /// `accepted` and `refused` matches.
    fn episode(errors: &[f64], accepted: usize, refused: usize) -> EpisodeResult {
        episode_of(tlo2m_nav::Method::Tlo2m, 0, true, errors, accepted, refused)
    }

    /// As [`episode`], of `method`, episode `e`, home or not.
    fn episode_of(
        method: tlo2m_nav::Method,
        e: usize,
        success: bool,
        errors: &[f64],
        accepted: usize,
        refused: usize,
    ) -> EpisodeResult {
        let pose = |x: f64| serde_json::json!({ "x": x, "z": 0.0, "yaw": 0.0 });
        let steps: Vec<_> = errors
            .iter()
            .map(|&e| {
                serde_json::json!({
                    "action": "move_forward", "true_pose": pose(1.0), "believed_pose": pose(1.0 + e),
                    "bumped": false, "localization": { "state": "tracking", "sigma_m": 0.1 }
                })
            })
            .collect();
        let events: Vec<_> = (0..accepted + refused)
            .map(|k| {
                serde_json::json!({
                    "event": "match", "step": 0, "node": 0, "fallback": false, "score": 1.0,
                    "confidence": 0.5, "pose": pose(0.0), "innovation_m": 0.0, "accepted": k < accepted
                })
            })
            .collect();
        serde_json::from_value(serde_json::json!({
            "scene": "s", "scene_index": 0, "episode": e, "seed": e, "method": method.name(),
            "outbound_actions": 10, "nodes": 1, "sparsity": 0.1, "map_bytes": 1, "homing_actions": errors.len(),
            "collisions": 0, "stopped": true, "success": success, "success_0_2m": success,
            "success_1_0m": success, "final_distance_m": 0.1, "geodesic_m": 1.0, "path_length_m": 1.0, "spl": 1.0,
            "ms_per_step": 1.0, "build_ms_per_step": 1.0, "outbound": [], "node_true_poses": [],
            "node_believed_poses": [], "steps": steps, "final_pose": pose(0.0), "events": events
        }))
        .unwrap()
    }

    #[test]
    fn localisation_counts_the_belief_error_and_the_matches_taken() {
        let eps = [episode(&[0.1, 0.2, 0.9], 3, 2), episode(&[0.3, 0.6], 1, 0)];
        let s = LocalisationSummary::of(&eps);
        assert!((s.belief_error_m_median - 0.3).abs() < 1e-9, "{s:?}");
        assert!((s.steps_off_0_5m - 0.4).abs() < 1e-9, "{s:?}");
        assert!((s.matches_accepted_per_run - 2.0).abs() < 1e-9, "{s:?}");
        let none = LocalisationSummary::of(std::iter::empty::<&EpisodeResult>());
        assert!(none.belief_error_m_median.is_nan() && none.matches_accepted_per_run.is_nan());
    }

    #[test]
    fn the_table_names_the_conditions_significant_over_all_of_them() {
        use tlo2m_nav::Method;
        let (a, b) = (Method::Tlo2mNoClass, Method::Tlo2m);
        let base = super::super::test_config(12, vec![a, b]);
        // Under the first condition only `b` comes home (12 discordant episodes: p = 2⁻¹¹),
        // under the second both always do.
        let report = |b_only: bool| {
            let episodes: Vec<EpisodeResult> = (0..12)
                .flat_map(|e| [episode_of(a, e, !b_only, &[0.1], 1, 0), episode_of(b, e, true, &[0.1], 1, 0)])
                .collect();
            BenchReport {
                methods: super::super::summarize(&base.methods, &episodes),
                config: base.clone(),
                episodes,
            }
        };
        let study = StudyReport {
            base: base.clone(),
            rows: vec![(Condition::NoRegistration, report(true)), (Condition::NoiseX2, report(false))],
        };
        assert_eq!(study.alpha(), 0.025);
        let table = study.table();
        assert!(table.contains("(0.05 over 2 conditions): no_registration\n"), "{table}");
        let json = study.to_json(serde_json::json!({})).unwrap();
        assert_eq!(json["conditions"][0]["paired"]["only_b"], 12);
        assert_eq!(json["conditions"][1]["condition"], "noise_x2");
        let quiet = StudyReport { base: base.clone(), rows: vec![(Condition::NoiseX2, report(false))] };
        assert!(quiet.table().contains("none: no measurable difference"), "{}", quiet.table());
    }
}
