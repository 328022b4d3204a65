//! The localizability dataset of the paper's §III-C (`tlo2m dataset localizability`): panoramas at
//! random navigable poses with random headings, the O2M of each, and its eq. 1 label
//! `L(o_k) = softmax_j M(o_k, o_j)[k]` over a seeded random subset of the other samples.
//!
//! # The score M and its normalisation
//! `M(o_k, o_j)` is the peak of the matcher's dense correlation over 12 rotations (30°, the
//! paper's Habitat setting) and every shift up to ±1.6 m, computed by
//! [`tlo2m_matching::BatchScorer`] on O2Ms built directly at 10 cm cells (64 × 64 cells, the
//! same 6.4 m square as the agent's 5 cm maps), their matching features
//! ([`tlo2m_mapping::O2m::matching_channels`], occupancy and the 14 classes) zero-padded by 16
//! cells: exact linear correlation, no wrap-around. No refinement below 30° or the cell: eq. 1
//! only needs how well the best alignment scores, and coarse rotations find it (the features are
//! blurred). `o_k` is the rotated map (the matcher's reference), each `o_j` the query.
//!
//! Raw correlation scores grow with how much a map contains (a large open room outscores a
//! corridor against anything), which would make eq. 1 measure map size. Each score is therefore
//! normalised like a correlation coefficient: `M̃(k, j) = M(k, j) / √(E_k E_j)` with `E` a map's
//! energy (its score against itself), so `M̃(k, k) = 1` and `M̃ ≤ 1` up to resampling. The shards
//! store `M̃`; the label is computed from them at a temperature `T`:
//! `L(o_k) = 1 / Σ_j exp((M̃_kj − M̃_kk) / T)`. See [`ScoringConfig::temperature`] for `T`.
//!
//! # Cost
//! Per sample: one render and one O2M (a few ms), 12 rotations of its features (once), and per
//! reference one multiply-accumulate over the shared channels plus one 80 × 80 inverse FFT per
//! rotation. Every map's unrotated spectra are computed once and kept in memory (about 100 kB a
//! map), so the 1,024 references of a sample cost only their inverse FFTs.
//!
//! # Resuming
//! Panorama shards are made first, then score shards, then `labels.json`; every file is written
//! atomically and is a pure function of the manifest (poses, detector draws and reference subsets
//! come from `Rng` streams derived from the seed and the sample index), so a restarted run skips
//! the shards that exist and ends with the same bytes.

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use tlo2m_core::{LocalGrid, Rng};
use tlo2m_learn::dataset::{
    DatasetMasks, LabelSummary, MANIFEST_FORMAT, Manifest, PanoramaShard, Sample, ScoreShard,
    panorama_shard_path, read_scores, score_shard_path, summarize_labels, write_file,
};
use tlo2m_mapping::{FeatureMode, O2mBuilder, O2mConfig, PanoramaView};
use tlo2m_matching::{BatchScorer, MapSpectrum, MatchConfig};
use tlo2m_sim::{Detector, Observer, RenderConfig, World};

use crate::error::EvalError;
use crate::shard::Shard;

/// A sample's reference indices and normalised scores.
type ScoreRow = (Vec<u32>, Vec<f32>);
/// A sample's query spectrum, and its features when it still has to be scored.
type PreparedMap = (MapSpectrum, Option<tlo2m_mapping::MatchingFeatures>);

/// How the scores and labels are computed (stored in the manifest).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScoringConfig {
    /// Cells per side of the scoring O2M.
    pub cells: usize,
    /// Cell size of the scoring O2M, metres.
    pub cell_m: f64,
    /// Coarse rotations.
    pub rotations: usize,
    /// Zero padding of the correlation, cells (the largest shift searched).
    pub pad_cells: usize,
    /// Softmax temperature of eq. 1 on the normalised scores (default 0.1). An other sample adds
    /// `exp(−(1 − M̃)/T)` to the denominator of `L` (the self term is 1). Measured on 400
    /// training-house samples against 400 references each (`--seed 7`): the mean score against
    /// another sample is 0.17 and each sample's best other score has median 0.58 (5 %: 0.38,
    /// 95 %: 0.85). At `T = 0.1` the bulk adds about `1023 · e^{−8.3} ≈ 0.25` and a look-alike
    /// at 0.85 adds 0.22, so `L` spreads over (0.14, 0.95) with 400 references (median 0.83);
    /// at 0.02 every `L` is 1.000 (too cold: nothing but a near-identical map counts), at 0.3
    /// all lie in (0.02, 0.05) (too hot: `L` only counts references). `labels.json` records
    /// the distribution that a dataset gets.
    pub temperature: f32,
    /// The quantile of `L` that separates the two classes (0.5: the median, balanced classes).
    pub threshold_quantile: f64,
}

impl Default for ScoringConfig {
    fn default() -> Self {
        Self {
            cells: 64,
            cell_m: 0.1,
            rotations: 12,
            pad_cells: 16,
            temperature: 0.1,
            threshold_quantile: 0.5,
        }
    }
}

impl ScoringConfig {
    /// The O2M settings of the scoring maps.
    pub fn o2m(&self) -> O2mConfig {
        O2mConfig { grid: LocalGrid::new(self.cells, self.cells, self.cell_m), ..O2mConfig::default() }
    }

    /// The matcher settings of the scores.
    pub fn matcher(&self) -> MatchConfig {
        MatchConfig { rotations: self.rotations, pad_cells: self.pad_cells, ..MatchConfig::default() }
    }
}

/// What to make.
#[derive(Clone, Debug)]
pub struct DatasetConfig {
    /// Scenes (samples split evenly in order).
    pub scenes: Vec<String>,
    /// Samples.
    pub samples: usize,
    /// References per sample, itself included (at most `samples`).
    pub refs: usize,
    /// Seed.
    pub seed: u64,
    /// Samples per shard.
    pub shard_size: usize,
    /// Where the masks come from.
    pub detector: DatasetMasks,
    /// Scores and labels.
    pub scoring: ScoringConfig,
}

impl Default for DatasetConfig {
    /// No scenes yet; the paper's 13,566 samples × 1,024 references, seed 0, 128 samples a
    /// shard, the detector model's masks, the default scoring.
    fn default() -> Self {
        Self {
            scenes: Vec::new(),
            samples: 13566,
            refs: 1024,
            seed: 0,
            shard_size: 128,
            detector: DatasetMasks::Default,
            scoring: ScoringConfig::default(),
        }
    }
}

impl DatasetConfig {
    /// The manifest of this config.
    pub fn manifest(&self) -> Result<Manifest, EvalError> {
        Ok(Manifest {
            format: MANIFEST_FORMAT.into(),
            scenes: self.scenes.clone(),
            samples: self.samples,
            refs: self.refs.min(self.samples),
            seed: self.seed,
            shard_size: self.shard_size,
            detector: self.detector,
            scoring: serde_json::to_value(&self.scoring)?,
        })
    }
}

/// Which part of the work a progress report is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Rendering panoramas.
    Panoramas,
    /// Spectra of every map.
    Spectra,
    /// Scores against the references.
    Scores,
}

impl Phase {
    /// What the phase counts: `panoramas`, `spectra` or `scores`.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Panoramas => "panoramas",
            Phase::Spectra => "spectra",
            Phase::Scores => "scores",
        }
    }
}

/// Timings and counts of a run.
#[derive(Clone, Debug, Serialize)]
pub struct GenerateReport {
    /// Samples.
    pub samples: usize,
    /// References per sample.
    pub refs: usize,
    /// Samples per shard.
    pub shard_size: usize,
    /// Panorama shards made by this run (the others existed).
    pub panorama_shards_made: usize,
    /// Score shards made by this run.
    pub score_shards_made: usize,
    /// Seconds rendering (this run).
    pub panorama_seconds: f64,
    /// Seconds of the spectra.
    pub spectra_seconds: f64,
    /// Seconds scoring (this run).
    pub score_seconds: f64,
    /// Pairs scored by this run.
    pub pairs_scored: usize,
    /// Pairs per second while scoring.
    pub pairs_per_second: f64,
    /// Rayon threads.
    pub threads: usize,
    /// The labels (of a whole run; a part of a sharded one makes none).
    pub labels: Option<LabelSummary>,
}

impl std::fmt::Display for GenerateReport {
    /// What was made and how fast, what the paper's scale (13,566 samples × 1,024 references)
    /// would take at this rate, and the labels' distribution; four lines.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{} samples × {} refs: panoramas {:.1} s ({} shards made), spectra {:.1} s, scores {:.1} s ({} \
             shards made, {:.0} pairs/s on {} threads)",
            self.samples,
            self.refs,
            self.panorama_seconds,
            self.panorama_shards_made,
            self.spectra_seconds,
            self.score_seconds,
            self.score_shards_made,
            self.pairs_per_second,
            self.threads
        )?;
        if self.pairs_per_second > 0.0 {
            let scores = 13566.0 * 1024.0 / self.pairs_per_second;
            let shard_s = self.panorama_seconds / self.panorama_shards_made.max(1) as f64;
            let panoramas = shard_s * 13566.0 / self.shard_size.max(1) as f64;
            writeln!(
                f,
                "paper scale (13,566 × 1,024) at this rate: scores {scores:.0} s, panoramas about {panoramas:.0} s"
            )?;
        }
        let Some(l) = &self.labels else {
            return write!(f, "no labels yet: the last run, without --shard, writes them");
        };
        let median = l.quantiles.iter().find(|q| q[0] == 0.5).map_or(f64::NAN, |q| q[1]);
        let quantiles: Vec<String> = l.quantiles.iter().map(|q| format!("{:.2}:{:.4}", q[0], q[1])).collect();
        writeln!(
            f,
            "L at T = {}: median {median:.4}, threshold {:.4} ({} positive), quantiles {quantiles:?}",
            l.temperature, l.threshold, l.positive_share
        )?;
        write!(f, "histogram of L (20 bins over [0, 1]): {:?}", l.histogram)
    }
}

fn detector(masks: DatasetMasks) -> Detector {
    match masks {
        DatasetMasks::Default => Detector::default(),
        DatasetMasks::Oracle => Detector::Oracle,
    }
}

/// Checks `dir/dataset.json` against `manifest` (writing it when absent).
fn check_manifest(dir: &Path, manifest: &Manifest) -> Result<(), EvalError> {
    let path = dir.join("dataset.json");
    if path.exists() {
        let old = Manifest::read(dir)?;
        if &old != manifest {
            return Err(EvalError::Format {
                path,
                message: "made with other settings (scenes, samples, refs, seed, shard size, detector or \
                          scoring differ); use another folder or remove it"
                    .into(),
            });
        }
        return Ok(());
    }
    let bytes = serde_json::to_vec_pretty(manifest)?;
    write_file(&path, &bytes).map_err(Into::into)
}

/// Renders panorama shard `s`.
fn make_panorama_shard(
    manifest: &Manifest,
    s: usize,
    world: &mut Option<(usize, World)>,
    done: &AtomicUsize,
    progress: &(dyn Fn(Phase, usize, usize) + Sync),
) -> Result<PanoramaShard, EvalError> {
    let range = manifest.shard_range(s);
    let det = detector(manifest.detector);
    let mut samples = Vec::with_capacity(range.len());
    let mut i = range.start;
    while i < range.end {
        let scene = manifest.scene_of(i);
        let end = (i..range.end).find(|&j| manifest.scene_of(j) != scene).unwrap_or(range.end);
        if world.as_ref().is_none_or(|(k, _)| *k != scene) {
            *world = None;
            *world = Some((scene, World::load(&manifest.scenes[scene])?));
        }
        let Some((_, w)) = world.as_ref() else { continue };
        let observer = Observer::new(w, RenderConfig::default(), det.clone());
        let part: Vec<Sample> = (i..end)
            .into_par_iter()
            .map(|k| {
                let pose = w.nav.random_navigable_pose(&mut Rng::derived(manifest.seed, k as u64));
                let seed = Rng::derived(manifest.seed ^ 0x0B5E, k as u64).next_u64();
                let (obs, _) = observer.observe(&pose, seed);
                // Stored depth is millimetres: quantise now, so that maps made from this sample
                // and from its shard after a restart are the same.
                let mut observation = obs;
                for d in &mut observation.depth_m {
                    *d = tlo2m_sequence::depth_m_from_mm(tlo2m_sequence::depth_mm_from_m(*d));
                }
                let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                progress(Phase::Panoramas, n, manifest.samples);
                Sample { scene: scene as u32, pose: [pose.x, pose.z, pose.yaw], observation }
            })
            .collect();
        samples.extend(part);
        i = end;
    }
    Ok(PanoramaShard { first: range.start, samples })
}

/// The scoring features of one sample's map.
fn features(
    sample: &Sample,
    camera: &tlo2m_sequence::CameraInfo,
    o2m: O2mConfig,
    builder: &mut O2mBuilder,
) -> Result<tlo2m_mapping::MatchingFeatures, EvalError> {
    let view = PanoramaView::from_observation(&sample.observation, camera)?;
    let map = builder.from_panorama(o2m, &view)?;
    Ok(map.matching_channels(FeatureMode::Full))
}

/// The camera the panoramas were rendered with.
fn camera_info() -> tlo2m_sequence::CameraInfo {
    let c = RenderConfig::default();
    tlo2m_sequence::CameraInfo {
        equirect: c.camera,
        height_m: c.camera_height_m,
        depth_units_per_m: 1000.0,
        min_depth_m: c.min_depth_m,
        max_depth_m: c.max_depth_m,
    }
}

/// The references of sample `k`: itself first, then `refs − 1` distinct others, seeded.
pub fn reference_subset(seed: u64, k: usize, samples: usize, refs: usize) -> Vec<u32> {
    let refs = refs.min(samples).max(1);
    let mut out = Vec::with_capacity(refs);
    out.push(k as u32);
    if refs == samples {
        out.extend((0..samples).filter(|&j| j != k).map(|j| j as u32));
        return out;
    }
    let mut taken = vec![false; samples];
    taken[k] = true;
    let mut rng = Rng::derived(seed ^ 0x5EF5, k as u64);
    while out.len() < refs {
        let j = rng.below(samples);
        if !taken[j] {
            taken[j] = true;
            out.push(j as u32);
        }
    }
    out
}

/// Which part of a dataset one run makes. A single process makes the whole; on a cluster an
/// array job makes the panoramas of its shards, then (once every panorama shard exists) a second
/// one their scores, and a last whole run, which finds everything made, writes the labels. The
/// files are the same bytes however the work was split.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DatasetPart {
    /// Everything missing, then the labels.
    Whole,
    /// The panorama shards `j` of the dataset with `j mod N = I`.
    Panoramas(Shard),
    /// The score shards `j` with `j mod N = I`; every panorama shard must exist.
    Scores(Shard),
}

/// Makes (or completes) the dataset in `dir`; `progress(phase, done, total)` as work is done.
pub fn generate_dataset(
    dir: &Path,
    config: &DatasetConfig,
    progress: &(dyn Fn(Phase, usize, usize) + Sync),
) -> Result<GenerateReport, EvalError> {
    generate_dataset_part(dir, config, DatasetPart::Whole, progress)
}

/// Makes `part` of the dataset in `dir` (what of it is missing); the report's labels are those of
/// a [`DatasetPart::Whole`] run only.
pub fn generate_dataset_part(
    dir: &Path,
    config: &DatasetConfig,
    part: DatasetPart,
    progress: &(dyn Fn(Phase, usize, usize) + Sync),
) -> Result<GenerateReport, EvalError> {
    if config.scenes.is_empty() || config.samples == 0 || config.shard_size == 0 || config.refs == 0 {
        return Err(EvalError::Invalid("scenes, samples, refs and the shard size must be positive".into()));
    }
    std::fs::create_dir_all(dir).map_err(EvalError::io(dir))?;
    let manifest = config.manifest()?;
    check_manifest(dir, &manifest)?;
    let shards = manifest.shards();
    let (panoramas_of, scores_of) = match part {
        DatasetPart::Whole => (Some(Shard::default()), Some(Shard::default())),
        DatasetPart::Panoramas(shard) => (Some(shard), None),
        DatasetPart::Scores(shard) => (None, Some(shard)),
    };

    // 1. Panoramas.
    let t0 = std::time::Instant::now();
    let done = AtomicUsize::new(0);
    let mut world = None;
    let mut panorama_shards_made = 0;
    for s in 0..shards {
        let path = panorama_shard_path(dir, s);
        if path.exists() || !panoramas_of.is_some_and(|p| p.contains(s)) {
            if !path.exists() && scores_of.is_some() {
                return Err(EvalError::Format {
                    path,
                    message: format!(
                        "panorama shard {s} of {shards} is missing: the scores need every panorama (run the \
                         panoramas of every shard first)"
                    ),
                });
            }
            done.fetch_add(manifest.shard_range(s).len(), Ordering::Relaxed);
            continue;
        }
        let shard = make_panorama_shard(&manifest, s, &mut world, &done, progress)?;
        shard.write(&path)?;
        panorama_shards_made += 1;
    }
    drop(world);
    let panorama_seconds = t0.elapsed().as_secs_f64();

    // 2. Spectra of every map (only when a score shard of this part is missing).
    let mine = |s: &usize| scores_of.is_some_and(|p| p.contains(*s));
    let missing: Vec<usize> =
        (0..shards).filter(|&s| mine(&s) && !score_shard_path(dir, s).exists()).collect();
    let t1 = std::time::Instant::now();
    let scoring = &config.scoring;
    let grid = LocalGrid::new(scoring.cells, scoring.cells, scoring.cell_m);
    let matcher = scoring.matcher();
    let o2m = scoring.o2m();
    let camera = camera_info();
    let mut spectra: Vec<MapSpectrum> = Vec::new();
    let mut features_of: Vec<Option<tlo2m_mapping::MatchingFeatures>> = Vec::new();
    if !missing.is_empty() {
        let mut needed = vec![false; manifest.samples];
        for &s in &missing {
            for k in manifest.shard_range(s) {
                needed[k] = true;
            }
        }
        let done = AtomicUsize::new(0);
        spectra.reserve(manifest.samples);
        features_of.resize_with(manifest.samples, || None);
        for s in 0..shards {
            let shard = PanoramaShard::read(&panorama_shard_path(dir, s))?;
            let made: Vec<Result<PreparedMap, EvalError>> = shard
                .samples
                .par_iter()
                .enumerate()
                .map_init(
                    || (BatchScorer::new(grid, &matcher), O2mBuilder::new()),
                    |(scorer, builder), (i, sample)| {
                        let scorer = scorer.as_mut().map_err(|e| EvalError::from(e.clone()))?;
                        let f = features(sample, &camera, o2m, builder)?;
                        let spec = scorer.spectrum(&f.channel_slices(), &f.weights)?;
                        let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                        progress(Phase::Spectra, n, manifest.samples);
                        Ok((spec, needed[shard.first + i].then_some(f)))
                    },
                )
                .collect();
            for (i, r) in made.into_iter().enumerate() {
                let (spec, f) = r?;
                spectra.push(spec);
                features_of[shard.first + i] = f;
            }
        }
    }
    let spectra_seconds = t1.elapsed().as_secs_f64();

    // 3. Scores.
    let t2 = std::time::Instant::now();
    let done = AtomicUsize::new(
        (0..shards).filter(|s| !missing.contains(s)).map(|s| manifest.shard_range(s).len()).sum(),
    );
    let mut pairs_scored = 0usize;
    for &s in &missing {
        let range = manifest.shard_range(s);
        let rows: Vec<Result<ScoreRow, EvalError>> = range
            .clone()
            .into_par_iter()
            .map_init(
                || BatchScorer::new(grid, &matcher),
                |scorer, k| {
                    let scorer = scorer.as_mut().map_err(|e| EvalError::from(e.clone()))?;
                    let f = features_of[k]
                        .as_ref()
                        .ok_or_else(|| EvalError::Failed(format!("no map for sample {k}")))?;
                    let rotated = scorer.rotated(&f.channel_slices(), &f.weights)?;
                    let refs = reference_subset(manifest.seed, k, manifest.samples, manifest.refs);
                    let queries: Vec<&MapSpectrum> = refs.iter().map(|&j| &spectra[j as usize]).collect();
                    let mut raw = vec![0.0f32; refs.len()];
                    scorer.peak_scores(&rotated, &queries, &mut raw)?;
                    let ek = spectra[k].energy();
                    let norm: Vec<f32> = refs
                        .iter()
                        .zip(&raw)
                        .map(|(&j, &m)| {
                            let d = (ek as f64 * spectra[j as usize].energy() as f64).sqrt();
                            if d > 0.0 { (m as f64 / d) as f32 } else { 0.0 }
                        })
                        .collect();
                    let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                    progress(Phase::Scores, n, manifest.samples);
                    Ok((refs, norm))
                },
            )
            .collect();
        let mut shard =
            ScoreShard { first: range.start, refs: manifest.refs, indices: Vec::new(), scores: Vec::new() };
        for r in rows {
            let (idx, sc) = r?;
            shard.indices.extend(idx);
            shard.scores.extend(sc);
        }
        pairs_scored += range.len() * manifest.refs;
        shard.write(&score_shard_path(dir, s))?;
    }
    let score_seconds = t2.elapsed().as_secs_f64();

    // 4. Labels, of the whole only.
    let labels = if part == DatasetPart::Whole {
        let scores = read_scores(dir, &manifest)?;
        let rows: Vec<&[f32]> = scores.iter().map(Vec::as_slice).collect();
        let labels = summarize_labels(&rows, scoring.temperature, scoring.threshold_quantile);
        write_file(&dir.join("labels.json"), &serde_json::to_vec_pretty(&labels)?)?;
        Some(labels)
    } else {
        None
    };
    Ok(GenerateReport {
        samples: manifest.samples,
        refs: manifest.refs,
        shard_size: manifest.shard_size,
        panorama_shards_made,
        score_shards_made: missing.len(),
        panorama_seconds,
        spectra_seconds,
        score_seconds,
        pairs_scored,
        pairs_per_second: if score_seconds > 0.0 { pairs_scored as f64 / score_seconds } else { 0.0 },
        threads: rayon::current_num_threads(),
        labels,
    })
}

/// The scoring settings stored in a manifest.
pub fn scoring_of(manifest: &Manifest) -> Result<ScoringConfig, EvalError> {
    serde_json::from_value(manifest.scoring.clone()).map_err(Into::into)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
    use super::*;

    fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
        let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.file_name().is_some_and(|n| n != "generate-report.json"))
            .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap()))
            .collect();
        out.sort();
        out
    }

    #[test]
    fn dataset_is_seeded_and_resumes_to_the_same_bytes() {
        let base = std::env::temp_dir().join(format!("tlo2m-dataset-{}", std::process::id()));
        let (a, b) = (base.join("a"), base.join("b"));
        let config = DatasetConfig {
            scenes: vec!["house:train/0".into()],
            samples: 6,
            refs: 4,
            seed: 3,
            shard_size: 2,
            detector: DatasetMasks::Default,
            scoring: ScoringConfig::default(),
        };
        let report = generate_dataset(&a, &config, &|_, _, _| {}).unwrap();
        assert_eq!(report.panorama_shards_made, 3);
        assert_eq!(report.labels.as_ref().map(|l| l.samples), Some(6));
        // Self-scores are 1 (normalised), the others at most about 1.
        let manifest = Manifest::read(&a).unwrap();
        for row in read_scores(&a, &manifest).unwrap() {
            assert!((row[0] - 1.0).abs() < 1e-3, "self score {}", row[0]);
            assert!(row.iter().all(|&v| v <= 1.01), "{row:?}");
        }
        // An interrupted run (a panorama shard and a score shard missing, labels not written)
        // completes to the same bytes.
        generate_dataset(&b, &config, &|_, _, _| {}).unwrap();
        std::fs::remove_file(panorama_shard_path(&b, 1)).unwrap();
        std::fs::remove_file(score_shard_path(&b, 2)).unwrap();
        std::fs::remove_file(b.join("labels.json")).unwrap();
        let again = generate_dataset(&b, &config, &|_, _, _| {}).unwrap();
        assert_eq!((again.panorama_shards_made, again.score_shards_made), (1, 1));
        assert_eq!(files(&a), files(&b));
        // Made in parts, as two array jobs of two shards and a last whole run would: the scores
        // wait for every panorama, and the files are the same bytes.
        let c = base.join("c");
        let halves = ["0/2", "1/2"].map(|h| h.parse::<Shard>().unwrap());
        let e =
            generate_dataset_part(&c, &config, DatasetPart::Scores(halves[0]), &|_, _, _| {}).unwrap_err();
        assert!(e.to_string().contains("panorama shard 0 of 3 is missing"), "{e}");
        for h in halves {
            let r = generate_dataset_part(&c, &config, DatasetPart::Panoramas(h), &|_, _, _| {}).unwrap();
            assert!(r.labels.is_none() && r.score_shards_made == 0);
        }
        for h in halves {
            generate_dataset_part(&c, &config, DatasetPart::Scores(h), &|_, _, _| {}).unwrap();
        }
        assert!(!c.join("labels.json").exists());
        let last = generate_dataset(&c, &config, &|_, _, _| {}).unwrap();
        assert_eq!((last.panorama_shards_made, last.score_shards_made), (0, 0));
        assert_eq!(files(&a), files(&c));
        // Other settings in the same folder are refused.
        let other = DatasetConfig { seed: 4, ..config };
        let e = generate_dataset(&b, &other, &|_, _, _| {}).unwrap_err();
        assert!(e.to_string().contains("dataset.json"), "{e}");
        std::fs::remove_dir_all(&base).ok();
    }

    #[test]
    fn reference_subsets_are_distinct_and_start_with_self() {
        let r = reference_subset(1, 5, 100, 20);
        assert_eq!(r[0], 5);
        let mut s = r.clone();
        s.sort();
        s.dedup();
        assert_eq!(s.len(), 20);
        assert_eq!(reference_subset(1, 5, 100, 20), r);
        assert_eq!(reference_subset(1, 2, 4, 10), vec![2, 0, 1, 3]);
    }
}
