//! Shards back into one benchmark: a shard's output folder read back ([`read_shard`]), and the
//! shards' reports merged into the report a single run would have given ([`merge`]).

use super::{BenchConfig, BenchReport, Shard, summarize};
use crate::EvalError;
use crate::homing::EpisodeResult;
use std::collections::BTreeMap;
use std::io::BufRead;
use std::path::{Path, PathBuf};

/// Why shards cannot be merged.
#[derive(Debug, PartialEq, Eq, thiserror::Error)]
pub enum MergeError {
    /// No shard was given.
    #[error("nothing to merge")]
    Nothing,
    /// A shard of a split into another number of parts than the first shard's.
    #[error("shard {shard} is of a {}-way split, shard {first} of a {}-way one", .shard.count, .first.count)]
    OtherSplit {
        /// The shard.
        shard: Shard,
        /// The first shard given.
        first: Shard,
    },
    /// The same shard twice.
    #[error("shard {0} is given twice")]
    GivenTwice(Shard),
    /// A shard that ran other settings than the first.
    #[error(
        "shard {shard} ran other settings than shard {first} (scenes, episodes, methods, seed or episode settings differ)"
    )]
    OtherSettings {
        /// The shard.
        shard: Shard,
        /// The first shard given.
        first: Shard,
    },
    /// A shard of the split is not among those given.
    #[error("shard {0} is missing")]
    Missing(Shard),
    /// The shards' episodes do not add up to the benchmark's.
    #[error("the shards hold {found} episode results, the benchmark has {expected}")]
    Episodes {
        /// Episode results in the shards.
        found: usize,
        /// Episodes × methods of the benchmark.
        expected: usize,
    },
}

/// Merges the reports of the shards of one benchmark into the report of the whole: the shards
/// must share every setting but the shard, and together hold each shard `0..N` once.
pub fn merge(parts: Vec<BenchReport>) -> Result<BenchReport, MergeError> {
    let first = parts.first().ok_or(MergeError::Nothing)?;
    let count = first.config.shard.count;
    let mut whole = first.config.clone();
    whole.shard = Shard::default();
    let mut seen = vec![false; count];
    for p in &parts {
        let mut c = p.config.clone();
        if c.shard.count != count {
            return Err(MergeError::OtherSplit { shard: c.shard, first: first.config.shard });
        }
        let i = c.shard.index;
        if std::mem::replace(&mut seen[i], true) {
            return Err(MergeError::GivenTwice(c.shard));
        }
        c.shard = Shard::default();
        if c != whole {
            return Err(MergeError::OtherSettings { shard: p.config.shard, first: first.config.shard });
        }
    }
    if let Some(i) = seen.iter().position(|s| !s) {
        return Err(MergeError::Missing(Shard { index: i, count }));
    }
    let order: BTreeMap<&str, usize> = whole.methods.iter().enumerate().map(|(k, m)| (m.name(), k)).collect();
    let mut episodes: Vec<EpisodeResult> = parts.into_iter().flat_map(|p| p.episodes).collect();
    episodes.sort_by_key(|e| {
        (e.scene_index, e.episode, order.get(e.method.as_str()).copied().unwrap_or(usize::MAX))
    });
    let expected = whole.scenes.len() * whole.episodes_per_scene * whole.methods.len();
    if episodes.len() != expected {
        return Err(MergeError::Episodes { found: episodes.len(), expected });
    }
    let methods = summarize(&whole.methods, &episodes);
    Ok(BenchReport { config: whole, methods, episodes })
}

/// Reads one shard's output folder (its `config.json` and `episodes.jsonl`).
pub fn read_shard(dir: &Path) -> Result<BenchReport, EvalError> {
    let path = dir.join("config.json");
    let bytes = tlo2m_sequence::read_input(&path).map_err(EvalError::io(&path))?;
    let config: BenchConfig = serde_json::from_slice(&bytes).map_err(|e| EvalError::Format {
        path: path.clone(),
        message: format!("not a bench configuration: {e}"),
    })?;
    let path = dir.join("episodes.jsonl");
    let file = std::fs::File::open(&path).map_err(EvalError::io(&path))?;
    let mut episodes = Vec::new();
    for (k, line) in std::io::BufReader::new(file).lines().enumerate() {
        let line = line.map_err(EvalError::io(&path))?;
        if line.trim().is_empty() {
            continue;
        }
        let e: EpisodeResult = serde_json::from_str(&line).map_err(|e| EvalError::Format {
            path: path.clone(),
            message: format!("line {}: not an episode result: {e}", k + 1),
        })?;
        episodes.push(e);
    }
    let methods = summarize(&config.methods, &episodes);
    Ok(BenchReport { config, methods, episodes })
}

/// The shards' folders merged.
#[derive(Clone, Debug)]
pub struct Merged {
    /// The report of the whole benchmark.
    pub report: BenchReport,
    /// The shards' wall times added up (from each folder's `results.json`, 0 where it has none).
    pub wall_s_sum: f64,
}

/// Reads the output folders of the shards of one benchmark and merges them.
pub fn merge_dirs(dirs: &[PathBuf]) -> Result<Merged, EvalError> {
    let mut parts = Vec::with_capacity(dirs.len());
    let mut wall_s_sum = 0.0;
    for d in dirs {
        parts.push(read_shard(d)?);
        let timing = tlo2m_sequence::read_input(d.join("results.json"))
            .ok()
            .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
            .and_then(|v| v["timing"]["wall_s"].as_f64());
        wall_s_sum += timing.unwrap_or(0.0);
    }
    Ok(Merged { report: merge(parts)?, wall_s_sum })
}
