//! Sweeps beyond the paper: the benchmark run again at several outbound lengths or actuation-noise
//! multipliers, one report per point.

use super::output::write_rows;
use super::{BenchConfig, BenchReport, MethodSummary, run_rows};
use crate::EvalError;
use crate::chart::{Chart, Series};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

/// What a sweep varies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SweepKind {
    /// The outbound walk's length, actions (each point ± 10 %, legs chained when one goal is not
    /// far enough).
    Length,
    /// The actuation noise's multiplier (0: noise-free).
    Noise,
}

impl SweepKind {
    /// The name, as `--sweep` and `sweep.json` spell it.
    pub fn name(self) -> &'static str {
        match self {
            SweepKind::Length => "length",
            SweepKind::Noise => "noise",
        }
    }

    /// The points swept when none are given.
    pub fn default_points(self) -> Vec<f64> {
        match self {
            SweepKind::Length => vec![20.0, 40.0, 80.0, 120.0, 160.0, 200.0],
            SweepKind::Noise => vec![0.0, 0.5, 1.0, 1.5, 2.0],
        }
    }

    /// Whether `x` is a point of this kind, and the range that says so.
    fn accepts(self, x: f64) -> (bool, &'static str) {
        match self {
            SweepKind::Length => (x.fract() == 0.0 && (10.0..=2000.0).contains(&x), "whole actions, 10–2000"),
            SweepKind::Noise => ((0.0..=10.0).contains(&x), "multipliers 0–10"),
        }
    }

    /// The configuration of one point.
    pub fn at(self, base: &BenchConfig, value: f64) -> BenchConfig {
        let mut c = base.clone();
        let ep = &mut c.run.episode;
        match self {
            SweepKind::Length => {
                // Walks of `value` ± 10 % actions, chained over several goals when one is not far enough.
                let n = value as usize;
                let tol = (n / 10).max(3);
                ep.min_actions = n - tol;
                ep.max_actions = n + tol;
                ep.mean_actions = n;
                ep.length_tolerance = tol;
                ep.multi_leg = true;
            }
            SweepKind::Noise => ep.noise.multiplier = value,
        }
        c
    }

    /// The table's first column.
    fn column(self) -> &'static str {
        match self {
            SweepKind::Length => "actions",
            SweepKind::Noise => "noise x",
        }
    }
}

/// A sweep: its kind and points, parsed from `length`, `noise`, or either with its own points
/// (`length=120,200`, `noise=0.5`).
#[derive(Clone, Debug, PartialEq)]
pub struct SweepSpec {
    /// What varies.
    pub kind: SweepKind,
    /// The values, in the order given.
    pub points: Vec<f64>,
}

/// Why a sweep cannot be parsed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SweepSpecError {
    /// Neither `length` nor `noise`.
    #[error("{0:?}: expected `length` or `noise`, optionally with points (`length=120,200`)")]
    Kind(String),
    /// A point that is not a number.
    #[error("{spec:?}: {value:?} is not a number")]
    NotNumber {
        /// The whole sweep.
        spec: String,
        /// The point.
        value: String,
    },
    /// A point out of the kind's range.
    #[error("{spec:?}: {value} is out of range ({range})")]
    OutOfRange {
        /// The whole sweep.
        spec: String,
        /// The point.
        value: String,
        /// The range of the kind.
        range: &'static str,
    },
}

impl std::str::FromStr for SweepSpec {
    type Err = SweepSpecError;

    fn from_str(spec: &str) -> Result<Self, SweepSpecError> {
        let (kind, values) = match spec.split_once('=') {
            Some((k, v)) => (k, Some(v)),
            None => (spec, None),
        };
        let kind = match kind {
            "length" => SweepKind::Length,
            "noise" => SweepKind::Noise,
            _ => return Err(SweepSpecError::Kind(spec.to_string())),
        };
        let Some(values) = values else { return Ok(SweepSpec { kind, points: kind.default_points() }) };
        let mut points = Vec::new();
        for v in values.split(',') {
            let x: f64 = v
                .trim()
                .parse()
                .map_err(|_| SweepSpecError::NotNumber { spec: spec.to_string(), value: v.to_string() })?;
            let (ok, range) = kind.accepts(x);
            if !ok {
                return Err(SweepSpecError::OutOfRange {
                    spec: spec.to_string(),
                    value: v.to_string(),
                    range,
                });
            }
            points.push(x);
        }
        Ok(SweepSpec { kind, points })
    }
}

/// A sweep's results: the base configuration and one report per point.
#[derive(Clone, Debug)]
pub struct SweepReport {
    /// What was swept.
    pub spec: SweepSpec,
    /// The configuration every point starts from.
    pub base: BenchConfig,
    /// (point, its report), in the spec's order.
    pub rows: Vec<(f64, BenchReport)>,
}

/// Runs the benchmark at every point of `spec`; `progress(done, total)` after each job, counted
/// over all points.
pub fn run_sweep(
    base: &BenchConfig,
    spec: &SweepSpec,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<SweepReport, EvalError> {
    let rows = run_rows(base, &spec.points, |v, b| spec.kind.at(b, v), progress)?;
    Ok(SweepReport { spec: spec.clone(), base: base.clone(), rows })
}

impl SweepReport {
    /// Episodes per point.
    pub fn episodes_per_point(&self) -> usize {
        self.base.scenes.len() * self.base.episodes_per_scene
    }

    /// The table: success (SPL, sparsity) per method and point, each line ending in `\n`.
    pub fn table(&self) -> String {
        let mut t = String::new();
        // Writing to a String cannot fail.
        let _ = writeln!(
            t,
            "sweep {}: success (SPL, sparsity) per method, {} episodes per point",
            self.spec.kind.name(),
            self.episodes_per_point()
        );
        let _ = write!(t, "{:>8}", self.spec.kind.column());
        for m in &self.base.methods {
            let _ = write!(t, " {:>24}", m.name());
        }
        t.push('\n');
        for (v, r) in &self.rows {
            let _ = write!(t, "{v:>8}");
            for m in &self.base.methods {
                let cell = match r.methods.get(m.name()) {
                    Some(s) => format!("{:.3} ({:.3}, {:.3})", s.success, s.spl, s.sparsity),
                    None => "-".to_string(),
                };
                let _ = write!(t, " {cell:>24}");
            }
            t.push('\n');
        }
        t
    }

    /// `sweep.json`: the base configuration with the sweep, each point's episode settings and
    /// per-method aggregates, and `timing` (the caller's wall-clock fields).
    pub fn to_json(&self, timing: serde_json::Value) -> Result<serde_json::Value, EvalError> {
        let points: Vec<serde_json::Value> = self
            .rows
            .iter()
            .map(|(v, r)| {
                let methods: BTreeMap<&String, &MethodSummary> = r.methods.iter().collect();
                serde_json::json!({ "value": v, "episode": r.config.run.episode, "methods": methods })
            })
            .collect();
        let mut base = serde_json::to_value(&self.base)?;
        base["sweep"] = serde_json::json!({ "kind": self.spec.kind.name(), "values": self.spec.points });
        Ok(serde_json::json!({ "config": base, "points": points, "timing": timing }))
    }

    /// Writes `sweep.json` (`sweep`, from [`SweepReport::to_json`]), every episode of every point
    /// tagged with its `sweep_value` (`episodes.jsonl`, for looking into the failures) and the
    /// plot `sweep_<kind>.png` into `dir`.
    pub fn write(&self, dir: &Path, sweep: &serde_json::Value) -> Result<(), EvalError> {
        write_rows(dir, "sweep.json", sweep, &self.rows, "sweep_value", |v| serde_json::json!(v))?;
        let series = self
            .base
            .methods
            .iter()
            .map(|m| Series {
                name: m.name().to_string(),
                points: self
                    .rows
                    .iter()
                    .filter_map(|(v, r)| r.methods.get(m.name()).map(|s| (*v, s.success)))
                    .collect(),
                markers: true,
            })
            .collect();
        let points = &self.spec.points;
        let (lo, hi) = (points[0], points[points.len() - 1]);
        let (what, x_label) = match self.spec.kind {
            SweepKind::Length => ("outbound length", "outbound actions"),
            SweepKind::Noise => ("actuation noise", "noise multiplier"),
        };
        let chart = Chart {
            title: format!("success against {what}"),
            x_label: x_label.into(),
            y_label: "success (stop within 0.36 m)".into(),
            x: (lo, hi),
            y: (0.0, 1.0),
            series,
            x_marks: vec![],
            x_ticks: vec![],
        };
        super::figures::write_png(&dir.join(format!("sweep_{}.png", self.spec.kind.name())), &chart.draw())
    }
}
