//! A benchmark's output folder: `results.json`, `config.json` and `episodes.jsonl`, each written
//! atomically (a run stopped halfway leaves the old file or the new one, never half of one).

use super::BenchReport;
use crate::EvalError;
use crate::homing::EpisodeResult;
use std::path::Path;

/// Writes `value` as pretty JSON to `path`, atomically.
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<(), EvalError> {
    let bytes = serde_json::to_vec_pretty(value)
        .map_err(|e| EvalError::Format { path: path.to_path_buf(), message: e.to_string() })?;
    tlo2m_sequence::write_atomically(path, &bytes)?;
    Ok(())
}

/// Episodes as JSON lines, each with `extra`'s fields added (e.g. a sweep point's value).
pub fn episodes_jsonl<'a>(
    episodes: impl IntoIterator<Item = (&'a EpisodeResult, Option<(&'a str, serde_json::Value)>)>,
) -> Vec<u8> {
    let mut lines = Vec::new();
    for (e, extra) in episodes {
        // Serialising plain data into memory cannot fail.
        let _ = match extra {
            None => serde_json::to_writer(&mut lines, e),
            Some((key, value)) => {
                let mut line = serde_json::to_value(e).unwrap_or_default();
                line[key] = value;
                serde_json::to_writer(&mut lines, &line)
            }
        };
        lines.push(b'\n');
    }
    lines
}

/// Writes a run's folder: `results.json` (`results`, from [`BenchReport::results`]), the
/// configuration and every episode.
pub fn write_outputs(dir: &Path, report: &BenchReport, results: &serde_json::Value) -> Result<(), EvalError> {
    std::fs::create_dir_all(dir).map_err(EvalError::io(dir))?;
    write_json(&dir.join("results.json"), results)?;
    write_json(&dir.join("config.json"), &report.config)?;
    let lines = episodes_jsonl(report.episodes.iter().map(|e| (e, None)));
    tlo2m_sequence::write_atomically(&dir.join("episodes.jsonl"), &lines)?;
    Ok(())
}

/// Writes a multi-run report's folder: `json` as `file` and every episode of every row tagged
/// with `key: tag(row)` (`episodes.jsonl`), into `dir` (made if missing).
pub(crate) fn write_rows<T>(
    dir: &Path,
    file: &str,
    json: &serde_json::Value,
    rows: &[(T, BenchReport)],
    key: &str,
    tag: impl Fn(&T) -> serde_json::Value,
) -> Result<(), EvalError> {
    std::fs::create_dir_all(dir).map_err(EvalError::io(dir))?;
    write_json(&dir.join(file), json)?;
    let lines =
        episodes_jsonl(rows.iter().flat_map(|(t, r)| r.episodes.iter().map(|e| (e, Some((key, tag(t)))))));
    tlo2m_sequence::write_atomically(&dir.join("episodes.jsonl"), &lines)?;
    Ok(())
}

/// The items of a comma-separated list of `all`'s names, in the order given; the first name
/// that is none of them is the error.
pub(crate) fn parse_names<T: Copy>(
    list: &str,
    all: &[T],
    name: impl Fn(T) -> &'static str,
) -> Result<Vec<T>, String> {
    list.split(',')
        .map(|n| all.iter().copied().find(|&t| name(t) == n.trim()).ok_or_else(|| n.to_string()))
        .collect()
}
