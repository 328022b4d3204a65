//! Evaluations of the learned networks on held-out houses: φ against eq. 1 labels
//! (`tlo2m eval localizability`) and ψ's similarity against the true distance between places
//! (`tlo2m eval similarity`).

use std::path::Path;

use rayon::prelude::*;
use serde::Serialize;
use tlo2m_core::{Rng, Se2};
use tlo2m_learn::dataset::{LabelSummary, Manifest, read_label_summary, read_samples, read_scores};
use tlo2m_learn::{BinaryMetrics, Phi, Psi, binary_metrics, localizability, roc_auc};
use tlo2m_sequence::Observation;
use tlo2m_sim::{Detector, Observer, RenderConfig, World};

use crate::dataset::scoring_of;
use crate::error::EvalError;

/// φ against the eq. 1 labels of a dataset.
#[derive(Clone, Debug, Serialize)]
pub struct PhiReport {
    /// The dataset folder.
    pub data: String,
    /// Its scenes.
    pub scenes: Vec<String>,
    /// Samples and references.
    pub samples: usize,
    /// References per sample.
    pub refs: usize,
    /// The label threshold on `L` (from φ's training data when known).
    pub label_threshold: f32,
    /// Where the threshold came from.
    pub label_threshold_source: String,
    /// The test set's own label distribution.
    pub labels: LabelSummary,
    /// Metrics of φ's probability at 0.5.
    pub metrics: BinaryMetrics,
    /// Spearman rank correlation of φ's probability with `L`.
    pub spearman_vs_l: f64,
}

fn ranks(v: &[f32]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..v.len()).collect();
    order.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    let mut r = vec![0.0; v.len()];
    let mut i = 0;
    while i < order.len() {
        let mut j = i;
        while j + 1 < order.len() && v[order[j + 1]] == v[order[i]] {
            j += 1;
        }
        for &k in &order[i..=j] {
            r[k] = (i + j) as f64 / 2.0;
        }
        i = j + 1;
    }
    r
}

/// Spearman's rank correlation.
pub fn spearman(a: &[f32], b: &[f32]) -> f64 {
    let (ra, rb) = (ranks(a), ranks(b));
    let n = ra.len().min(rb.len()) as f64;
    if n < 2.0 {
        return 0.0;
    }
    let (ma, mb) = (ra.iter().sum::<f64>() / n, rb.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in ra.iter().zip(&rb) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    if saa == 0.0 || sbb == 0.0 { 0.0 } else { sab / (saa * sbb).sqrt() }
}

impl std::fmt::Display for PhiReport {
    /// `φ on 1200 panoramas of 12 scenes (labels: L ≥ …, … positive): accuracy …, balanced
    /// accuracy …, ROC-AUC …, Spearman(φ, L) …`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let m = &self.metrics;
        write!(
            f,
            "φ on {} panoramas of {} scenes (labels: L ≥ {:.4}, {:.3} positive): accuracy {:.3}, balanced \
             accuracy {:.3}, ROC-AUC {:.3}, Spearman(φ, L) {:.3}",
            m.n,
            self.scenes.len(),
            self.label_threshold,
            m.positives as f64 / m.n.max(1) as f64,
            m.accuracy,
            m.balanced_accuracy,
            m.roc_auc,
            self.spearman_vs_l
        )
    }
}

/// Evaluates φ on the dataset in `dir` (made by [`crate::dataset::generate_dataset`]), with
/// labels thresholded at `threshold` (φ's training threshold) or, when `None`, at the dataset's
/// own threshold.
pub fn evaluate_phi(phi: &Phi, dir: &Path, threshold: Option<f32>) -> Result<PhiReport, EvalError> {
    let manifest = Manifest::read(dir)?;
    let scoring = scoring_of(&manifest)?;
    let scores = read_scores(dir, &manifest)?;
    let summary = read_label_summary(dir)?;
    let ls: Vec<f32> =
        scores.iter().map(|r| localizability(r, 0, scoring.temperature).unwrap_or(0.0)).collect();
    let probs = read_samples(dir, &manifest, |_, s| phi.localizability(&s.observation))?
        .into_iter()
        .collect::<Result<Vec<f32>, _>>()?;
    let (label_threshold, source) = match threshold {
        Some(t) => (t, "phi's training data (labels.json of its dataset)".to_string()),
        None => (summary.threshold, "this dataset's own quantile".to_string()),
    };
    let labels: Vec<bool> = ls.iter().map(|&l| l >= label_threshold).collect();
    Ok(PhiReport {
        data: dir.display().to_string(),
        scenes: manifest.scenes.clone(),
        samples: manifest.samples,
        refs: manifest.refs,
        label_threshold,
        label_threshold_source: source,
        labels: summary,
        metrics: binary_metrics(&probs, &labels, 0.5),
        spearman_vs_l: spearman(&probs, &ls),
    })
}

/// Settings of the similarity evaluation.
#[derive(Clone, Debug, Serialize)]
pub struct SimilarityConfig {
    /// Anchor poses per scene.
    pub anchors_per_scene: usize,
    /// "Near" pairs are at most this far apart, metres.
    pub near_m: f64,
    /// "Far" pairs are at least this far apart, metres.
    pub far_m: f64,
    /// Seed.
    pub seed: u64,
}

impl Default for SimilarityConfig {
    fn default() -> Self {
        Self { anchors_per_scene: 100, near_m: 1.0, far_m: 3.0, seed: 0 }
    }
}

/// ψ's separation of places.
#[derive(Clone, Debug, Serialize)]
pub struct SimilarityReport {
    /// Scenes.
    pub scenes: Vec<String>,
    /// Settings.
    pub config: SimilarityConfig,
    /// Pairs of each kind.
    pub pairs: usize,
    /// ROC-AUC of S: pairs under `near_m` (positive) against pairs over `far_m` (negative), both
    /// with independent random headings.
    pub auc_near_vs_far: f64,
    /// ROC-AUC of S: the same position with another random heading (positive) against the far
    /// pairs.
    pub auc_same_place_vs_far: f64,
    /// Mean S of near pairs.
    pub mean_near: f64,
    /// Mean S of same-place pairs.
    pub mean_same_place: f64,
    /// Mean S of far pairs.
    pub mean_far: f64,
    /// Mean per-dimension std of the unit embeddings over all anchors (collapse guard).
    pub embedding_std: f64,
}

/// A navigable pose `d` metres from `from` (any direction) with a random heading.
fn pose_at(world: &World, from: &Se2, lo: f64, hi: f64, rng: &mut Rng) -> Option<Se2> {
    for _ in 0..200 {
        let (x, z) = if hi.is_finite() {
            let d = rng.uniform(lo, hi);
            let a = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
            (from.x + d * a.cos(), from.z + d * a.sin())
        } else {
            world.nav.random_navigable_point(rng)
        };
        let d = (x - from.x).hypot(z - from.z);
        if (lo..=hi).contains(&d) && world.nav.is_navigable(x, z) && world.nav.is_free(x, z) {
            return Some(Se2::new(x, z, rng.uniform(-std::f64::consts::PI, std::f64::consts::PI)));
        }
    }
    None
}

impl std::fmt::Display for SimilarityReport {
    /// The two ROC-AUCs, the mean similarity of each kind of pair and the embeddings' spread.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "ψ on {} pairs of each kind: ROC-AUC near (<{} m) vs far (>{} m) {:.3}, same place other heading \
             vs far {:.3}; mean S near {:.3}, same place {:.3}, far {:.3}; embedding std {:.4}",
            self.pairs,
            self.config.near_m,
            self.config.far_m,
            self.auc_near_vs_far,
            self.auc_same_place_vs_far,
            self.mean_near,
            self.mean_same_place,
            self.mean_far,
            self.embedding_std
        )
    }
}

/// Evaluates ψ in `scenes`: per anchor one near, one same-place and one far pair.
pub fn evaluate_similarity(
    psi: &Psi,
    scenes: &[String],
    config: &SimilarityConfig,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<SimilarityReport, EvalError> {
    let (mut near, mut same, mut far) = (Vec::new(), Vec::new(), Vec::new());
    let mut anchors_emb: Vec<Vec<f32>> = Vec::new();
    let total = scenes.len() * config.anchors_per_scene;
    let mut done = 0;
    for (si, name) in scenes.iter().enumerate() {
        let world = World::load(name)?;
        let observer = Observer::new(&world, RenderConfig::default(), Detector::default());
        let mut rng = Rng::derived(config.seed, si as u64);
        let mut quads: Vec<[Se2; 4]> = Vec::new();
        while quads.len() < config.anchors_per_scene {
            let a = world.nav.random_navigable_pose(&mut rng);
            let (x, z) = (a.x, a.z);
            let Some(n) = pose_at(&world, &a, 0.0, config.near_m, &mut rng) else { continue };
            let Some(f) = pose_at(&world, &a, config.far_m, f64::INFINITY, &mut rng) else { continue };
            let s = Se2::new(x, z, rng.uniform(-std::f64::consts::PI, std::f64::consts::PI));
            quads.push([a, n, s, f]);
        }
        let observations: Vec<[Observation; 4]> = quads
            .par_iter()
            .enumerate()
            .map(|(q, poses)| {
                let seed = Rng::derived(config.seed ^ 0x51A1, ((si as u64) << 32) | q as u64).next_u64();
                std::array::from_fn(|i| observer.observe(&poses[i], seed.wrapping_add(i as u64)).0)
            })
            .collect();
        for obs in &observations {
            let refs: Vec<&Observation> = obs.iter().collect();
            let e = psi.embed_batch(&refs)?;
            near.push(Psi::similarity(&e[0], &e[1]));
            same.push(Psi::similarity(&e[0], &e[2]));
            far.push(Psi::similarity(&e[0], &e[3]));
            anchors_emb.push(e[0].0.clone());
            done += 1;
            progress(done, total);
        }
    }
    let auc = |pos: &[f32], neg: &[f32]| {
        let scores: Vec<f32> = pos.iter().chain(neg).copied().collect();
        let labels: Vec<bool> = pos.iter().map(|_| true).chain(neg.iter().map(|_| false)).collect();
        roc_auc(&scores, &labels)
    };
    let mean = |v: &[f32]| v.iter().map(|&x| x as f64).sum::<f64>() / v.len().max(1) as f64;
    Ok(SimilarityReport {
        scenes: scenes.to_vec(),
        config: config.clone(),
        pairs: near.len(),
        auc_near_vs_far: auc(&near, &far),
        auc_same_place_vs_far: auc(&same, &far),
        mean_near: mean(&near),
        mean_same_place: mean(&same),
        mean_far: mean(&far),
        embedding_std: tlo2m_learn::embedding_spread(&anchors_emb),
    })
}
