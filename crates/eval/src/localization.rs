//! The localization evaluation of the O2M and its matching (`tlo2m eval localization`): pairs of
//! poses 0–1.5 m apart with any headings, an O2M at each from what the agent would see, the query
//! matched against the reference, and the estimate compared with the truth.
//!
//! Every pair is scored under four conditions — object classes and occupancy or occupancy only
//! (the paper's ablation), with oracle masks or the detector model — on the same poses, so the
//! conditions differ only in what they are about.

use crate::error::EvalError;
use crate::pairs::{PosePair, draw_pair};
use crate::stats::{Summary, summarize};
use rayon::prelude::*;
use serde::Serialize;
use tlo2m_core::{Rng, wrap_angle};
use tlo2m_mapping::{FeatureMode, O2m, O2mConfig, PanoramaView};
use tlo2m_matching::{MatchConfig, Matcher};
use tlo2m_sim::{Detector, Observer, RenderConfig, World};

/// Settings of the evaluation.
#[derive(Clone, Debug, Serialize)]
pub struct LocalizationConfig {
    /// Number of pose pairs over all scenes (split evenly, the remainder to the first scenes).
    pub pairs: usize,
    /// Largest distance between the two poses, metres.
    pub max_distance_m: f64,
    /// Edges of the distance bins, metres (ascending; the last bin includes its upper edge).
    pub bin_edges_m: Vec<f64>,
    /// Seed of the poses and of the detector's draws.
    pub seed: u64,
    /// A match succeeds when its translation error is below this, metres.
    pub success_translation_m: f64,
    /// … and its heading error below this, degrees.
    pub success_heading_deg: f64,
    /// The maps.
    pub o2m: O2mConfig,
    /// The matcher.
    pub matcher: MatchConfig,
}

impl Default for LocalizationConfig {
    fn default() -> Self {
        Self {
            pairs: 240,
            max_distance_m: 1.5,
            bin_edges_m: vec![0.0, 0.5, 1.0, 1.5],
            seed: 0,
            success_translation_m: 0.25,
            success_heading_deg: 10.0,
            o2m: O2mConfig::default(),
            matcher: MatchConfig::default(),
        }
    }
}

/// The four conditions, in report order: (detector, features).
pub const CONDITIONS: [(&str, &str); 4] =
    [("oracle", "full"), ("oracle", "occupancy_only"), ("default", "full"), ("default", "occupancy_only")];

/// One condition's result for one pair.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Outcome {
    /// Translation error of the estimated relative pose, metres.
    pub translation_error_m: f64,
    /// Heading error, degrees.
    pub heading_error_deg: f64,
    /// Both under the thresholds.
    pub success: bool,
    /// The matcher's confidence.
    pub confidence: f32,
}

/// One pair with its four outcomes (in [`CONDITIONS`] order).
#[derive(Clone, Debug, Serialize)]
pub struct PairRecord {
    /// Scene name.
    pub scene: String,
    /// The poses.
    pub pair: PosePair,
    /// Outcomes per condition.
    pub outcomes: Vec<Outcome>,
    /// Per detector (oracle, default): the object classes seen in both maps, i.e. whose
    /// feature planes are non-zero in both — the only class channels the matcher correlates.
    pub shared_classes: Vec<usize>,
}

/// Results of one distance bin.
#[derive(Clone, Debug, Serialize)]
pub struct BinReport {
    /// Lower edge, metres.
    pub from_m: f64,
    /// Upper edge, metres.
    pub to_m: f64,
    /// Pairs in the bin.
    pub pairs: usize,
    /// Share of successes.
    pub success_rate: f64,
    /// Translation errors, metres.
    pub translation_error_m: Summary,
    /// Heading errors, degrees.
    pub heading_error_deg: Summary,
}

/// Results of one condition.
#[derive(Clone, Debug, Serialize)]
pub struct ConditionReport {
    /// `oracle` or `default`.
    pub detector: String,
    /// `full` or `occupancy_only`.
    pub features: String,
    /// Pairs.
    pub pairs: usize,
    /// Share of successes over all pairs.
    pub success_rate: f64,
    /// Share of successes over pairs at most 1 m apart.
    pub success_rate_within_1m: f64,
    /// Translation errors, metres.
    pub translation_error_m: Summary,
    /// Heading errors, degrees.
    pub heading_error_deg: Summary,
    /// By distance between the poses.
    pub bins: Vec<BinReport>,
    /// Success by the number of object classes seen in both maps (with this condition's
    /// masks): 0, 1, 2, 3 or more.
    pub by_shared_classes: Vec<SharedClassesBin>,
}

/// The pairs of one count of shared classes.
#[derive(Clone, Debug, Serialize)]
pub struct SharedClassesBin {
    /// Classes seen in both maps; the last bin is this many or more.
    pub shared_classes: usize,
    /// Pairs in the bin.
    pub pairs: usize,
    /// Their success rate.
    pub success_rate: f64,
}

/// The whole evaluation.
#[derive(Clone, Debug, Serialize)]
pub struct LocalizationReport {
    /// Scenes used.
    pub scenes: Vec<String>,
    /// Settings.
    pub config: LocalizationConfig,
    /// One entry per condition.
    pub conditions: Vec<ConditionReport>,
    /// Every pair.
    pub records: Vec<PairRecord>,
}

impl LocalizationReport {
    /// The report's tables: success and errors per condition, then the success rate per distance
    /// bin and per count of object classes seen in both maps; each line ends in `\n`.
    pub fn table(&self) -> String {
        use std::fmt::Write;
        let mut t = String::new();
        // Writing to a String cannot fail.
        let _ = writeln!(
            t,
            "{:<8} {:<15} {:>6} {:>9} {:>10} {:>10} {:>10} {:>10} {:>10}",
            "masks",
            "features",
            "pairs",
            "success",
            "succ<=1m",
            "t_med_m",
            "t_p90_m",
            "h_med_deg",
            "h_p90_deg"
        );
        for c in &self.conditions {
            let _ = writeln!(
                t,
                "{:<8} {:<15} {:>6} {:>9.3} {:>10.3} {:>10.3} {:>10.3} {:>10.2} {:>10.2}",
                c.detector,
                c.features,
                c.pairs,
                c.success_rate,
                c.success_rate_within_1m,
                c.translation_error_m.median,
                c.translation_error_m.p90,
                c.heading_error_deg.median,
                c.heading_error_deg.p90
            );
        }
        let _ = writeln!(t, "by distance (success rate per bin):");
        for c in &self.conditions {
            let bins: Vec<String> = c
                .bins
                .iter()
                .map(|b| format!("{:.1}-{:.1} m: {:.3} (n={})", b.from_m, b.to_m, b.success_rate, b.pairs))
                .collect();
            let _ = writeln!(t, "  {:<8} {:<15} {}", c.detector, c.features, bins.join("  "));
        }
        let _ = writeln!(t, "by object classes seen in both maps (success rate per bin):");
        for c in &self.conditions {
            let bins: Vec<String> = c
                .by_shared_classes
                .iter()
                .map(|b| {
                    let more = if b.shared_classes == SHARED_CLASSES_BINS { "+" } else { "" };
                    format!("{}{more}: {:.3} (n={})", b.shared_classes, b.success_rate, b.pairs)
                })
                .collect();
            let _ = writeln!(t, "  {:<8} {:<15} {}", c.detector, c.features, bins.join("  "));
        }
        t
    }
}

/// Runs the evaluation on `scenes`; `progress(done, total)` after each pair.
pub fn evaluate_localization(
    scenes: &[String],
    config: &LocalizationConfig,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<LocalizationReport, EvalError> {
    if scenes.is_empty() {
        return Err(EvalError::Invalid("no scenes to evaluate on".into()));
    }
    config.o2m.validate()?;
    let total = config.pairs;
    let done = std::sync::atomic::AtomicUsize::new(0);
    let mut records = Vec::with_capacity(total);
    for (si, name) in scenes.iter().enumerate() {
        let n = total / scenes.len() + usize::from(si < total % scenes.len());
        if n == 0 {
            continue;
        }
        let world = World::load(name)?;
        let mut rng = Rng::derived(config.seed, si as u64);
        let pairs: Vec<PosePair> =
            std::iter::from_fn(|| Some(draw_pair(&world.nav, config.max_distance_m, &mut rng)))
                .flatten()
                .take(n)
                .collect();
        let oracle = Observer::new(&world, RenderConfig::default(), Detector::Oracle);
        let model = Observer::new(&world, RenderConfig::default(), Detector::default());
        let camera = oracle.camera_info();
        let scene_records: Vec<Result<PairRecord, EvalError>> = pairs
            .par_iter()
            .enumerate()
            .map_init(
                || Matcher::new(config.o2m.grid, config.matcher.clone()),
                |matcher, (k, pair)| {
                    let matcher = matcher.as_mut().map_err(|e| EvalError::from(e.clone()))?;
                    let seed = Rng::derived(config.seed ^ 0x10CA1, (si as u64) << 32 | k as u64).next_u64();
                    let mut outcomes = Vec::with_capacity(CONDITIONS.len());
                    let mut shared_classes = Vec::with_capacity(2);
                    for observer in [&oracle, &model] {
                        let map_at = |pose, s| -> Result<O2m, EvalError> {
                            let (obs, _) = observer.observe(pose, s);
                            let view = PanoramaView::from_observation(&obs, &camera)?;
                            O2m::from_panorama(config.o2m, &view).map_err(Into::into)
                        };
                        let reference = map_at(&pair.reference, seed)?;
                        let query = map_at(&pair.query, seed.wrapping_add(1))?;
                        for mode in [FeatureMode::Full, FeatureMode::OccupancyOnly] {
                            let r = reference.matching_channels(mode);
                            let q = query.matching_channels(mode);
                            if mode == FeatureMode::Full {
                                let seen = |p: &Vec<f32>| p.iter().any(|&x| x != 0.0);
                                shared_classes.push(
                                    r.channels[1..]
                                        .iter()
                                        .zip(&q.channels[1..])
                                        .filter(|(a, b)| seen(a) && seen(b))
                                        .count(),
                                );
                            }
                            let m =
                                matcher.match_maps(&r.channel_slices(), &q.channel_slices(), &r.weights)?;
                            let truth = pair.reference_from_query();
                            let est = m.reference_from_query;
                            let t = (est.x - truth.x).hypot(est.z - truth.z);
                            let h = wrap_angle(est.yaw - truth.yaw).abs().to_degrees();
                            outcomes.push(Outcome {
                                translation_error_m: t,
                                heading_error_deg: h,
                                success: t < config.success_translation_m && h < config.success_heading_deg,
                                confidence: m.confidence,
                            });
                        }
                    }
                    let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                    progress(d, total);
                    Ok(PairRecord { scene: name.clone(), pair: *pair, outcomes, shared_classes })
                },
            )
            .collect();
        for r in scene_records {
            records.push(r?);
        }
    }
    let conditions = CONDITIONS
        .iter()
        .enumerate()
        .map(|(ci, (detector, features))| condition_report(&records, ci, detector, features, config))
        .collect();
    Ok(LocalizationReport { scenes: scenes.to_vec(), config: config.clone(), conditions, records })
}

fn condition_report(
    records: &[PairRecord],
    ci: usize,
    detector: &str,
    features: &str,
    config: &LocalizationConfig,
) -> ConditionReport {
    let rate = |rs: &[&PairRecord]| {
        if rs.is_empty() {
            f64::NAN
        } else {
            rs.iter().filter(|r| r.outcomes[ci].success).count() as f64 / rs.len() as f64
        }
    };
    let all: Vec<&PairRecord> = records.iter().collect();
    let near: Vec<&PairRecord> = records.iter().filter(|r| r.pair.distance_m <= 1.0).collect();
    let errs = |rs: &[&PairRecord]| {
        let t: Vec<f64> = rs.iter().map(|r| r.outcomes[ci].translation_error_m).collect();
        let h: Vec<f64> = rs.iter().map(|r| r.outcomes[ci].heading_error_deg).collect();
        (summarize(&t), summarize(&h))
    };
    let edges = &config.bin_edges_m;
    let bins = edges
        .windows(2)
        .enumerate()
        .map(|(b, w)| {
            let last = b + 2 == edges.len();
            let rs: Vec<&PairRecord> = records
                .iter()
                .filter(|r| {
                    r.pair.distance_m >= w[0]
                        && (r.pair.distance_m < w[1] || (last && r.pair.distance_m <= w[1]))
                })
                .collect();
            let (t, h) = errs(&rs);
            BinReport {
                from_m: w[0],
                to_m: w[1],
                pairs: rs.len(),
                success_rate: rate(&rs),
                translation_error_m: t,
                heading_error_deg: h,
            }
        })
        .collect();
    // CONDITIONS lists both feature modes of one detector, then of the other.
    let detector_index = ci / 2;
    let by_shared_classes = (0..=SHARED_CLASSES_BINS)
        .map(|k| {
            let rs: Vec<&PairRecord> = records
                .iter()
                .filter(|r| r.shared_classes[detector_index].min(SHARED_CLASSES_BINS) == k)
                .collect();
            SharedClassesBin { shared_classes: k, pairs: rs.len(), success_rate: rate(&rs) }
        })
        .collect();
    let (t, h) = errs(&all);
    ConditionReport {
        detector: detector.into(),
        features: features.into(),
        pairs: all.len(),
        success_rate: rate(&all),
        success_rate_within_1m: rate(&near),
        translation_error_m: t,
        heading_error_deg: h,
        bins,
        by_shared_classes,
    }
}

/// The last bin of [`ConditionReport::by_shared_classes`]: this many shared classes or more.
pub const SHARED_CLASSES_BINS: usize = 3;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_run_is_deterministic_and_mostly_right() {
        let scenes = vec!["house:train/2".to_string()];
        let config = LocalizationConfig { pairs: 6, max_distance_m: 0.5, seed: 3, ..Default::default() };
        let a = evaluate_localization(&scenes, &config, &|_, _| {}).unwrap();
        let b = evaluate_localization(&scenes, &config, &|_, _| {}).unwrap();
        assert_eq!(a.records.len(), 6);
        assert_eq!(a.conditions.len(), CONDITIONS.len());
        for (x, y) in a.records.iter().zip(&b.records) {
            for (o, p) in x.outcomes.iter().zip(&y.outcomes) {
                assert_eq!(o.translation_error_m, p.translation_error_m);
                assert_eq!(o.heading_error_deg, p.heading_error_deg);
            }
        }
        // Poses at most 0.5 m apart in a furnished house: the full O2M localises most of them.
        assert!(a.conditions[0].success_rate >= 0.5, "{:?}", a.conditions[0]);
        assert!(evaluate_localization(&[], &config, &|_, _| {}).is_err());
        // Every pair falls in one bin of shared classes, per condition; a pair whose maps share
        // no class matches the same with and without the class channels.
        for c in &a.conditions {
            assert_eq!(c.by_shared_classes.iter().map(|b| b.pairs).sum::<usize>(), a.records.len());
        }
        for r in &a.records {
            assert_eq!(r.shared_classes.len(), 2);
            assert!(r.shared_classes.iter().all(|&k| k <= tlo2m_core::ObjectClass::ALL.len()));
            if r.shared_classes[0] == 0 {
                assert_eq!(r.outcomes[0].translation_error_m, r.outcomes[1].translation_error_m);
                assert_eq!(r.outcomes[0].confidence, r.outcomes[1].confidence);
            }
        }
        // Six pairs within 0.5 m in a furnished house see some object in common.
        assert!(a.records.iter().any(|r| r.shared_classes[0] > 0));
    }
}
