//! Shards: the slice of a job list one process of an array job makes.

use serde::{Deserialize, Serialize};

/// A deterministic slice of a job list: job `j` belongs to shard `j mod count`. In the benchmark
/// job `j` is scene `s`, episode `e`, `j = s · episodes + e` (round robin spreads every scene
/// over the shards, so that shards take about the same time); in the localizability dataset it
/// is the dataset's shard `j` of samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, `0 ≤ index < count`.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Default for Shard {
    fn default() -> Self {
        Self { index: 0, count: 1 }
    }
}

/// A shard that is not `I/N` with `0 ≤ I < N`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0:?}: expected I/N with 0 ≤ I < N, e.g. 0/4")]
pub struct ShardError(pub String);

impl std::str::FromStr for Shard {
    type Err = ShardError;

    /// Parses `I/N`.
    fn from_str(s: &str) -> Result<Self, ShardError> {
        let bad = || ShardError(s.to_string());
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

impl Shard {
    /// Whether job `job` is in this shard.
    pub fn contains(&self, job: usize) -> bool {
        job % self.count.max(1) == self.index
    }

    /// Whether this is the whole job list.
    pub fn is_whole(&self) -> bool {
        self.count <= 1
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}
