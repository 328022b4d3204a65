//! The on-disk localizability dataset (written by `tlo2m dataset localizability`, read by the
//! training commands) and the paper's eq. 1.
//!
//! A dataset folder holds:
//! - `dataset.json` ([`Manifest`]): how it was made (scenes, samples, references, seed, the
//!   O2M grid and the matcher settings of the scores);
//! - `panoramas-NNNNN.bin`: [`PanoramaShard`]s of [`Manifest::shard_size`] samples each
//!   (the last one shorter): the panorama the agent saw (sRGB, range in millimetres, detector
//!   classes), its scene and its true pose;
//! - `scores-NNNNN.bin`: [`ScoreShard`]s, for the same samples, the indices of the references
//!   each sample was scored against (itself first) and the normalised scores;
//! - `labels.json`: the label distribution and the threshold of the binary target (written last).
//!
//! Shards are binary: the 8-byte magic `TLO2MDS2`, a little-endian `u64` header length, the
//! CRC-32 (IEEE, little-endian `u32`) of everything after it, a JSON header, then the payload
//! arrays, little-endian. They are written atomically, so a shard that exists is complete, and a
//! restarted run skips it; the checksum finds one that was damaged since. Shards of the first
//! format (`TLO2MDS1`: no checksum) are still read.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use tlo2m_sequence::Observation;

use crate::error::{LearnError, Result};

/// The magic of the shards written now (with a checksum).
const MAGIC: &[u8; 8] = b"TLO2MDS2";
/// The magic of the first shard format (no checksum), still read.
const MAGIC_V1: &[u8; 8] = b"TLO2MDS1";

/// How a dataset was made: the contents of `dataset.json`. A restart must ask for the same.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Format name, `tlo2m-localizability`.
    pub format: String,
    /// Scenes, in sample order: sample `i` is in scene `i · scenes.len() / samples`.
    pub scenes: Vec<String>,
    /// Number of samples.
    pub samples: usize,
    /// References per sample (itself included), at most `samples`.
    pub refs: usize,
    /// Seed of the poses, the detector draws and the reference subsets.
    pub seed: u64,
    /// Samples per shard.
    pub shard_size: usize,
    /// Where the panoramas' masks came from.
    pub detector: DatasetMasks,
    /// Free-form settings of the scores (grid, rotations, padding, normalisation).
    pub scoring: serde_json::Value,
}

/// Where a dataset's masks come from: written as `default` or `oracle` in `dataset.json`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DatasetMasks {
    /// The simulator's Mask R-CNN-like detector model: what the agent sees.
    #[default]
    Default,
    /// The ground-truth masks.
    Oracle,
}

/// The format name in [`Manifest::format`].
pub const MANIFEST_FORMAT: &str = "tlo2m-localizability";

impl Manifest {
    /// Number of shards.
    pub fn shards(&self) -> usize {
        self.samples.div_ceil(self.shard_size.max(1))
    }

    /// The sample range of shard `s`.
    pub fn shard_range(&self, s: usize) -> std::ops::Range<usize> {
        let at = |k: usize| k.saturating_mul(self.shard_size).min(self.samples);
        at(s)..at(s.saturating_add(1))
    }

    /// The scene index of sample `i` (in 128 bits: `i · scenes` need not fit a `usize`).
    pub fn scene_of(&self, i: usize) -> usize {
        let scene = (i as u128 * self.scenes.len() as u128).checked_div(self.samples as u128).unwrap_or(0);
        (scene as usize).min(self.scenes.len().saturating_sub(1))
    }

    /// Reads `dir/dataset.json`.
    pub fn read(dir: &Path) -> Result<Self> {
        let path = dir.join("dataset.json");
        let bytes = tlo2m_sequence::read_input(&path).map_err(LearnError::io(&path))?;
        let m: Manifest = serde_json::from_slice(&bytes)
            .map_err(|e| LearnError::format(&path, tlo2m_sequence::one_line(e)))?;
        if m.format != MANIFEST_FORMAT {
            return Err(LearnError::format(
                &path,
                format!("format {}, expected {MANIFEST_FORMAT:?}", tlo2m_sequence::excerpt(&m.format)),
            ));
        }
        let wrong = if m.scenes.is_empty() {
            Some("no scenes".to_string())
        } else if m.shard_size == 0 {
            Some("shard_size 0: expected 1 or more".to_string())
        } else if m.refs == 0 || m.refs > m.samples {
            Some(format!("refs {}: expected 1 to samples ({})", m.refs, m.samples))
        } else {
            None
        };
        match wrong {
            Some(reason) => Err(LearnError::format(&path, reason)),
            None => Ok(m),
        }
    }
}

/// Path of panorama shard `s` in `dir`.
pub fn panorama_shard_path(dir: &Path, s: usize) -> PathBuf {
    dir.join(format!("panoramas-{s:05}.bin"))
}

/// Path of score shard `s` in `dir`.
pub fn score_shard_path(dir: &Path, s: usize) -> PathBuf {
    dir.join(format!("scores-{s:05}.bin"))
}

/// One sample's panorama and where it was taken.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Scene index into [`Manifest::scenes`].
    pub scene: u32,
    /// True pose `[x, z, yaw]` (metres, radians), for evaluation.
    pub pose: [f64; 3],
    /// The observation; depth as stored (millimetres, so the O2M is rebuilt exactly on resume).
    pub observation: Observation,
}

/// A shard of samples.
#[derive(Clone, Debug, PartialEq)]
pub struct PanoramaShard {
    /// Index of the first sample.
    pub first: usize,
    /// The samples.
    pub samples: Vec<Sample>,
}

#[derive(Serialize, Deserialize)]
struct PanoramaHeader {
    kind: String,
    first: usize,
    count: usize,
    width: usize,
    height: usize,
    scenes: Vec<u32>,
    poses: Vec<[f64; 3]>,
}

#[derive(Serialize, Deserialize)]
struct ScoreHeader {
    kind: String,
    first: usize,
    count: usize,
    refs: usize,
}

/// Normalised matching scores of a shard's samples against their references.
#[derive(Clone, Debug, PartialEq)]
pub struct ScoreShard {
    /// Index of the first sample.
    pub first: usize,
    /// References per sample.
    pub refs: usize,
    /// `count × refs` sample indices; entry 0 of each row is the sample itself.
    pub indices: Vec<u32>,
    /// `count × refs` normalised scores `M(o_k, o_j) / √(E_k E_j)` (see the eval crate's
    /// dataset docs); entry 0 is the self-match, 1 up to round-off.
    pub scores: Vec<f32>,
}

impl ScoreShard {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.scores.len().checked_div(self.refs).unwrap_or(0)
    }

    /// True when the shard has no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The scores of the shard's sample `i` (self first).
    pub fn row(&self, i: usize) -> &[f32] {
        self.scores.get(i * self.refs..(i + 1) * self.refs).unwrap_or(&[])
    }
}

fn encode(header: &impl Serialize, payload: &[&[u8]]) -> Result<Vec<u8>> {
    let h = serde_json::to_vec(header).map_err(|e| LearnError::Input(e.to_string()))?;
    let total: usize = payload.iter().map(|p| p.len()).sum();
    let mut out = Vec::with_capacity(20 + h.len() + total);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(h.len() as u64).to_le_bytes());
    out.extend_from_slice(&[0; 4]);
    out.extend_from_slice(&h);
    for p in payload {
        out.extend_from_slice(p);
    }
    let crc = crc32fast::hash(&out[20..]);
    out[16..20].copy_from_slice(&crc.to_le_bytes());
    Ok(out)
}

fn decode<'a, H: for<'de> Deserialize<'de>>(path: &Path, bytes: &'a [u8]) -> Result<(H, &'a [u8])> {
    let checked = match bytes.get(..8) {
        Some(m) if m == MAGIC => true,
        Some(m) if m == MAGIC_V1 => false,
        _ => return Err(LearnError::format(path, "not a tlo2m dataset shard (bad magic)")),
    };
    let start = if checked { 20 } else { 16 };
    if bytes.len() < start {
        return Err(LearnError::format(path, "truncated header"));
    }
    let word = |a: usize, b: usize| bytes[a..b].iter().rev().fold(0u64, |acc, &x| (acc << 8) | x as u64);
    if checked && crc32fast::hash(&bytes[20..]) != word(16, 20) as u32 {
        return Err(LearnError::format(
            path,
            "checksum mismatch: the shard was damaged after it was written",
        ));
    }
    let n = word(8, 16);
    let end = usize::try_from(n).ok().and_then(|n| start.checked_add(n)).filter(|&e| e <= bytes.len());
    let Some(end) = end else {
        return Err(LearnError::format(
            path,
            format!("header of {n} bytes announced, the file has {}", bytes.len()),
        ));
    };
    let header = serde_json::from_slice(&bytes[start..end])
        .map_err(|e| LearnError::format(path, format!("header: {}", tlo2m_sequence::one_line(e))))?;
    Ok((header, &bytes[end..]))
}

/// `count × per_sample` payload bytes, or an error naming the shard when the header's sizes
/// overflow.
fn payload_len(path: &Path, count: usize, per_sample: &[usize]) -> Result<usize> {
    per_sample
        .iter()
        .try_fold(count, |acc, &f| acc.checked_mul(f))
        .ok_or_else(|| LearnError::format(path, "the header's sizes overflow"))
}

fn take<'a>(path: &Path, rest: &mut &'a [u8], n: usize) -> Result<&'a [u8]> {
    if rest.len() < n {
        return Err(LearnError::format(path, "truncated payload"));
    }
    let (a, b) = rest.split_at(n);
    *rest = b;
    Ok(a)
}

impl PanoramaShard {
    /// The shard's bytes.
    pub fn to_bytes(&self) -> Result<Vec<u8>> {
        let (width, height) =
            self.samples.first().map(|s| (s.observation.width, s.observation.height)).unwrap_or((0, 0));
        if self.samples.iter().any(|s| s.observation.width != width || s.observation.height != height) {
            return Err(LearnError::Input("samples of one shard must share a size".into()));
        }
        let header = PanoramaHeader {
            kind: "panoramas".into(),
            first: self.first,
            count: self.samples.len(),
            width,
            height,
            scenes: self.samples.iter().map(|s| s.scene).collect(),
            poses: self.samples.iter().map(|s| s.pose).collect(),
        };
        let mut rgb = Vec::new();
        let mut depth = Vec::new();
        let mut semantic = Vec::new();
        for s in &self.samples {
            rgb.extend_from_slice(&s.observation.rgb);
            for &d in &s.observation.depth_m {
                depth.extend_from_slice(&tlo2m_sequence::depth_mm_from_m(d).to_le_bytes());
            }
            semantic.extend_from_slice(&s.observation.semantic);
        }
        encode(&header, &[&rgb, &depth, &semantic])
    }

    /// Parses a shard; `path` names it in errors.
    pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Self> {
        let (h, mut rest): (PanoramaHeader, _) = decode(path, bytes)?;
        if h.kind != "panoramas" || h.scenes.len() != h.count || h.poses.len() != h.count {
            return Err(LearnError::format(path, "not a panorama shard"));
        }
        let n = payload_len(path, 1, &[h.width, h.height])?;
        let rgb = take(path, &mut rest, payload_len(path, h.count, &[3, n])?)?;
        let depth = take(path, &mut rest, payload_len(path, h.count, &[2, n])?)?;
        let semantic = take(path, &mut rest, payload_len(path, h.count, &[n])?)?;
        if !rest.is_empty() {
            return Err(LearnError::format(path, format!("{} bytes after the payload", rest.len())));
        }
        let samples = (0..h.count)
            .map(|i| Sample {
                scene: h.scenes[i],
                pose: h.poses[i],
                observation: Observation {
                    width: h.width,
                    height: h.height,
                    rgb: rgb[i * 3 * n..(i + 1) * 3 * n].to_vec(),
                    depth_m: depth[i * 2 * n..(i + 1) * 2 * n]
                        .chunks_exact(2)
                        .map(|b| tlo2m_sequence::depth_m_from_mm(u16::from_le_bytes([b[0], b[1]])))
                        .collect(),
                    semantic: semantic[i * n..(i + 1) * n].to_vec(),
                },
            })
            .collect();
        Ok(Self { first: h.first, samples })
    }

    /// Writes the shard atomically.
    pub fn write(&self, path: &Path) -> Result<()> {
        write_file(path, &self.to_bytes()?)
    }

    /// Reads a shard.
    pub fn read(path: &Path) -> Result<Self> {
        let bytes = tlo2m_sequence::read_input(path).map_err(LearnError::io(path))?;
        Self::from_bytes(path, &bytes)
    }
}

impl ScoreShard {
    /// The shard's bytes.
    pub fn to_bytes(&self) -> Result<Vec<u8>> {
        let count = self.len();
        if self.indices.len() != self.scores.len() {
            return Err(LearnError::Input("one index per score expected".into()));
        }
        let header = ScoreHeader { kind: "scores".into(), first: self.first, count, refs: self.refs };
        let idx: Vec<u8> = self.indices.iter().flat_map(|v| v.to_le_bytes()).collect();
        let sc: Vec<u8> = self.scores.iter().flat_map(|v| v.to_le_bytes()).collect();
        encode(&header, &[&idx, &sc])
    }

    /// Parses a shard; `path` names it in errors.
    pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Self> {
        let (h, mut rest): (ScoreHeader, _) = decode(path, bytes)?;
        if h.kind != "scores" {
            return Err(LearnError::format(path, "not a score shard"));
        }
        let bytes = payload_len(path, h.count, &[h.refs, 4])?;
        let idx = take(path, &mut rest, bytes)?;
        let sc = take(path, &mut rest, bytes)?;
        if !rest.is_empty() {
            return Err(LearnError::format(path, format!("{} bytes after the payload", rest.len())));
        }
        let u32s =
            |b: &[u8]| b.chunks_exact(4).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
        let indices: Vec<u32> = u32s(idx);
        let scores = sc.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
        Ok(Self { first: h.first, refs: h.refs, indices, scores })
    }

    /// Writes the shard atomically.
    pub fn write(&self, path: &Path) -> Result<()> {
        write_file(path, &self.to_bytes()?)
    }

    /// Reads a shard.
    pub fn read(path: &Path) -> Result<Self> {
        let bytes = tlo2m_sequence::read_input(path).map_err(LearnError::io(path))?;
        Self::from_bytes(path, &bytes)
    }
}

/// Every sample's normalised score row (self first), in sample order.
pub fn read_scores(dir: &Path, manifest: &Manifest) -> Result<Vec<Vec<f32>>> {
    let mut out = Vec::with_capacity(manifest.samples);
    for s in 0..manifest.shards() {
        let shard = ScoreShard::read(&score_shard_path(dir, s))?;
        for i in 0..shard.len() {
            out.push(shard.row(i).to_vec());
        }
    }
    if out.len() != manifest.samples {
        return Err(LearnError::Dataset {
            path: dir.into(),
            reason: format!("{} score rows for {} samples", out.len(), manifest.samples),
        });
    }
    Ok(out)
}

/// Every sample, in sample order (the panorama shards concatenated), through `f` (so that the
/// caller keeps only what it needs: the whole set at paper scale is 1.8 GB as observations).
pub fn read_samples<T>(
    dir: &Path,
    manifest: &Manifest,
    mut f: impl FnMut(usize, Sample) -> T,
) -> Result<Vec<T>> {
    let mut out = Vec::with_capacity(manifest.samples);
    for s in 0..manifest.shards() {
        let shard = PanoramaShard::read(&panorama_shard_path(dir, s))?;
        for (i, sample) in shard.samples.into_iter().enumerate() {
            out.push(f(shard.first + i, sample));
        }
    }
    if out.len() != manifest.samples {
        return Err(LearnError::Dataset {
            path: dir.into(),
            reason: format!("{} panoramas for {} samples", out.len(), manifest.samples),
        });
    }
    Ok(out)
}

/// Reads `labels.json`.
pub fn read_label_summary(dir: &Path) -> Result<LabelSummary> {
    let path = dir.join("labels.json");
    let bytes = tlo2m_sequence::read_input(&path).map_err(LearnError::io(&path))?;
    serde_json::from_slice(&bytes).map_err(|e| LearnError::format(&path, tlo2m_sequence::one_line(e)))
}

/// Writes `bytes` atomically, naming the file in errors.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    tlo2m_sequence::write_atomically(path, bytes).map_err(|e| match e {
        tlo2m_sequence::SequenceError::Io { path, source } => LearnError::Io { path, source },
        e => LearnError::Io { path: path.to_path_buf(), source: std::io::Error::other(e.to_string()) },
    })
}

/// The paper's eq. 1: `L(o_k) = softmax_j(M(o_k, o_j) / T)[k]` over one row of scores, `self_index`
/// being the position of `M(o_k, o_k)`: `1 / Σ_j exp((M_kj − M_kk) / T)`, computed stably.
/// `None` for an empty row, a bad index or a non-positive temperature.
pub fn localizability(scores: &[f32], self_index: usize, temperature: f32) -> Option<f32> {
    let &own = scores.get(self_index)?;
    if temperature.is_nan() || temperature <= 0.0 || !own.is_finite() {
        return None;
    }
    let m = scores.iter().copied().filter(|v| v.is_finite()).fold(own, f32::max);
    let sum: f64 =
        scores.iter().filter(|v| v.is_finite()).map(|&v| (((v - m) / temperature) as f64).exp()).sum();
    Some(((((own - m) / temperature) as f64).exp() / sum) as f32)
}

/// What `labels.json` holds: the distribution of `L` and the binary target's threshold.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LabelSummary {
    /// Softmax temperature of eq. 1 on the normalised scores.
    pub temperature: f32,
    /// Samples.
    pub samples: usize,
    /// References per sample.
    pub refs: usize,
    /// A sample is "localizable" (positive) when `L ≥ threshold`.
    pub threshold: f32,
    /// Why this threshold, in words.
    pub threshold_rule: String,
    /// Share of positives at the threshold.
    pub positive_share: f64,
    /// Quantiles of `L`: `[q, value]` for q = 0, 0.05, 0.1, 0.25, 0.5, 0.75, 0.9, 0.95, 1.
    pub quantiles: Vec<[f64; 2]>,
    /// Histogram of `L` over 20 equal bins of [0, 1]: counts.
    pub histogram: Vec<usize>,
    /// Histogram of `log10 L` over 20 equal bins of [log10(1/refs), 0]: counts.
    pub log_histogram: Vec<usize>,
    /// Mean normalised score of a sample against the others (not itself).
    pub mean_other_score: f64,
    /// Quantiles of each sample's best score against another (in the order of `quantiles`).
    pub best_other_score_quantiles: Vec<[f64; 2]>,
}

/// Quantile of sorted values (linear interpolation).
pub fn quantile(sorted: &[f32], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let x = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let (i, f) = (x.floor() as usize, x - x.floor());
    let a = sorted[i] as f64;
    let b = sorted[(i + 1).min(sorted.len() - 1)] as f64;
    a + f * (b - a)
}

const QS: [f64; 9] = [0.0, 0.05, 0.1, 0.25, 0.5, 0.75, 0.9, 0.95, 1.0];

/// The label summary of score rows (self first): eq. 1 at `temperature`, threshold at the
/// `threshold_quantile` of `L`.
pub fn summarize_labels(rows: &[&[f32]], temperature: f32, threshold_quantile: f64) -> LabelSummary {
    let ls: Vec<f32> = rows.iter().filter_map(|r| localizability(r, 0, temperature)).collect();
    let refs = rows.first().map(|r| r.len()).unwrap_or(0);
    let mut sorted = ls.clone();
    sorted.sort_by(f32::total_cmp);
    let threshold = quantile(&sorted, threshold_quantile) as f32;
    let mut histogram = vec![0usize; 20];
    let mut log_histogram = vec![0usize; 20];
    let lo = -(refs.max(2) as f64).log10();
    for &l in &ls {
        histogram[((l as f64 * 20.0) as usize).min(19)] += 1;
        let t = ((l.max(1e-12) as f64).log10() - lo) / -lo;
        log_histogram[((t.clamp(0.0, 1.0) * 20.0) as usize).min(19)] += 1;
    }
    let (mut sum, mut count) = (0.0f64, 0usize);
    let mut best: Vec<f32> = Vec::with_capacity(rows.len());
    for r in rows {
        let others = r.get(1..).unwrap_or(&[]);
        sum += others.iter().map(|&v| v as f64).sum::<f64>();
        count += others.len();
        best.push(others.iter().copied().fold(f32::NEG_INFINITY, f32::max));
    }
    best.sort_by(f32::total_cmp);
    let positives = ls.iter().filter(|&&l| l >= threshold).count();
    LabelSummary {
        temperature,
        samples: ls.len(),
        refs,
        threshold,
        threshold_rule: format!(
            "the {threshold_quantile} quantile of L on these samples: balanced classes for the \
             classifier; L is a relative uniqueness (its scale moves with the temperature and the \
             reference count), so a quantile transfers where a fixed value would not"
        ),
        positive_share: positives as f64 / ls.len().max(1) as f64,
        quantiles: QS.iter().map(|&q| [q, quantile(&sorted, q)]).collect(),
        histogram,
        log_histogram,
        mean_other_score: sum / count.max(1) as f64,
        best_other_score_quantiles: QS.iter().map(|&q| [q, quantile(&best, q)]).collect(),
    }
}
