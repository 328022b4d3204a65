//! The fault ladder (`tlo2m bench --faults`): the benchmark run again under each fault of a fixed
//! ladder — furniture moved, removed or added, frames dropped, the robot kidnapped, the detector
//! off or worse, the bumper off, twice the actuation noise — next to the fault-free run, every
//! method on the same walks; one table and one figure of success, collision-free success and
//! false stops per fault and method. What each fault does: [`crate::faults`].

use super::output::{parse_names, write_rows};
use super::{BenchConfig, BenchReport, run_rows};
use crate::EvalError;
use crate::chart::{Chart, Series};
use std::fmt::Write;
use std::path::Path;
use tlo2m_sim::{Detector, DetectorConfig, Kidnap, SceneChanges};

/// One rung of the ladder: a single fault on top of the benchmark's settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fault {
    /// No fault: the benchmark as it is, measured in the same run.
    None,
    /// Three movable objects moved 0.3–1.0 m and turned between the walk and the return.
    Moved3,
    /// Three movable objects taken away.
    Removed3,
    /// Five unlabelled boxes put down off the walked path.
    Added5,
    /// Each frame lost with probability 0.3, out and home.
    Dropped0_3,
    /// The robot carried 1 m and turned 45° at the start of homing.
    Kidnap1m45,
    /// No object masks at all.
    DetectorOff,
    /// Miss rates and confusions of the detector doubled.
    DetectorDegraded,
    /// The bumper never fires.
    BumperOff,
    /// Twice the actuation noise, out and home.
    NoiseX2,
}

impl Fault {
    /// The ladder, in the table's order.
    pub const LADDER: [Fault; 10] = [
        Fault::None,
        Fault::Moved3,
        Fault::Removed3,
        Fault::Added5,
        Fault::Dropped0_3,
        Fault::Kidnap1m45,
        Fault::DetectorOff,
        Fault::DetectorDegraded,
        Fault::BumperOff,
        Fault::NoiseX2,
    ];

    /// The name, as `--faults` and `faults.json` spell it.
    pub fn name(self) -> &'static str {
        match self {
            Fault::None => "none",
            Fault::Moved3 => "moved_3",
            Fault::Removed3 => "removed_3",
            Fault::Added5 => "added_5",
            Fault::Dropped0_3 => "dropped_0_3",
            Fault::Kidnap1m45 => "kidnap_1m_45deg",
            Fault::DetectorOff => "detector_off",
            Fault::DetectorDegraded => "detector_degraded",
            Fault::BumperOff => "bumper_off",
            Fault::NoiseX2 => "noise_x2",
        }
    }

    /// A short label for the figure's axis.
    fn label(self) -> &'static str {
        match self {
            Fault::None => "none",
            Fault::Moved3 => "moved 3",
            Fault::Removed3 => "removed 3",
            Fault::Added5 => "added 5",
            Fault::Dropped0_3 => "drop 0.3",
            Fault::Kidnap1m45 => "kidnap",
            Fault::DetectorOff => "det. off",
            Fault::DetectorDegraded => "det. worse",
            Fault::BumperOff => "no bumper",
            Fault::NoiseX2 => "noise x2",
        }
    }

    /// The fault of a name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::LADDER.into_iter().find(|f| f.name() == name)
    }

    /// The benchmark's settings with this fault.
    pub fn apply(self, base: &BenchConfig) -> BenchConfig {
        let mut c = base.clone();
        let run = &mut c.run;
        let changes = |moved, removed, added| SceneChanges { moved, removed, added };
        match self {
            Fault::None => {}
            Fault::Moved3 => run.faults.changes = changes(3, 0, 0),
            Fault::Removed3 => run.faults.changes = changes(0, 3, 0),
            Fault::Added5 => run.faults.changes = changes(0, 0, 5),
            Fault::Dropped0_3 => run.faults.dropped = 0.3,
            Fault::Kidnap1m45 => {
                run.faults.kidnap = Some(Kidnap { distance_m: 1.0, turn_rad: 45f64.to_radians() })
            }
            Fault::DetectorOff => run.detector = Detector::Off,
            Fault::DetectorDegraded => run.detector = Detector::Model(DetectorConfig::degraded()),
            Fault::BumperOff => run.faults.bumper_off = true,
            Fault::NoiseX2 => run.episode.noise.multiplier *= 2.0,
        }
        c
    }
}

/// The rungs to run, parsed from `all` (the whole ladder) or names (`none,moved_3`).
#[derive(Clone, Debug, PartialEq)]
pub struct FaultSpec {
    /// The faults, in the order given.
    pub faults: Vec<Fault>,
}

/// Why a fault list cannot be parsed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{spec:?}: no fault {name:?} (expected `all` or names among {})", Fault::LADDER.map(Fault::name).join(", "))]
pub struct FaultSpecError {
    /// The whole list.
    pub spec: String,
    /// The name.
    pub name: String,
}

impl std::str::FromStr for FaultSpec {
    type Err = FaultSpecError;

    fn from_str(spec: &str) -> Result<Self, FaultSpecError> {
        if spec.trim() == "all" {
            return Ok(FaultSpec { faults: Fault::LADDER.to_vec() });
        }
        let faults = parse_names(spec, &Fault::LADDER, Fault::name)
            .map_err(|name| FaultSpecError { spec: spec.to_string(), name })?;
        Ok(FaultSpec { faults })
    }
}

/// The ladder's results: the base configuration and one report per fault.
#[derive(Clone, Debug)]
pub struct FaultReport {
    /// The configuration every fault is added to.
    pub base: BenchConfig,
    /// (fault, its report), in the spec's order.
    pub rows: Vec<(Fault, BenchReport)>,
}

/// Runs the benchmark under every fault of `spec`; `progress(done, total)` after each job,
/// counted over all faults.
pub fn run_faults(
    base: &BenchConfig,
    spec: &FaultSpec,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<FaultReport, EvalError> {
    let rows = run_rows(base, &spec.faults, Fault::apply, progress)?;
    Ok(FaultReport { base: base.clone(), rows })
}

impl FaultReport {
    /// The table: per fault and method, success with its 95 % interval, success without a bump,
    /// false stops, runs given up and bumps per run; lines end in `\n`.
    pub fn table(&self) -> String {
        let mut t = String::new();
        let episodes = self.base.scenes.len() * self.base.episodes_per_scene;
        // Writing to a String cannot fail.
        let _ = writeln!(t, "fault ladder: {episodes} episodes per fault, every method on the same walks");
        let _ = writeln!(
            t,
            "{:<18} {:<16} {:>8} {:>15} {:>13} {:>11} {:>8} {:>9}",
            "fault",
            "method",
            "success",
            "95 % interval",
            "without bump",
            "false stop",
            "gave up",
            "bumps/run"
        );
        for (fault, report) in &self.rows {
            let rates = report.rates();
            for m in &self.base.methods {
                let (Some(s), Some(r)) = (report.methods.get(m.name()), rates.get(m.name())) else {
                    continue;
                };
                let _ = writeln!(
                    t,
                    "{:<18} {:<16} {:>8.3} {:>15} {:>13.3} {:>11.3} {:>8.3} {:>9.1}",
                    fault.name(),
                    m.name(),
                    s.success,
                    format!("[{:.3}, {:.3}]", r.success.low, r.success.high),
                    s.collision_free_success,
                    s.false_stop_rate,
                    s.gave_up_rate,
                    s.collisions_per_run,
                );
            }
        }
        t
    }

    /// `faults.json`: the base configuration, and per fault its name, the run's digest (as its
    /// `results.json` would give it), the per-method aggregates and the rates' intervals;
    /// `timing` is the caller's wall-clock fields.
    pub fn to_json(&self, timing: serde_json::Value) -> Result<serde_json::Value, EvalError> {
        let rows: Vec<serde_json::Value> = self
            .rows
            .iter()
            .map(|(fault, report)| {
                let results = report.results(serde_json::json!({}));
                serde_json::json!({
                    "fault": fault.name(),
                    "digest": results["digest"],
                    "faults": report.config.run.faults,
                    "detector": report.config.run.detector,
                    "noise": report.config.run.episode.noise,
                    "methods": report.methods,
                    "intervals": results["intervals"],
                })
            })
            .collect();
        let base = serde_json::to_value(&self.base)?;
        Ok(serde_json::json!({ "config": base, "faults": rows, "timing": timing }))
    }

    /// Writes `faults.json` (`json`, from [`FaultReport::to_json`]), every episode tagged with
    /// its `fault` (`episodes.jsonl`) and the figure `faults.png` into `dir`.
    pub fn write(&self, dir: &Path, json: &serde_json::Value) -> Result<(), EvalError> {
        write_rows(dir, "faults.json", json, &self.rows, "fault", |f| serde_json::json!(f.name()))?;
        super::figures::write_png(&dir.join("faults.png"), &self.chart().draw())
    }

    /// Success per fault (x: the rung) and method; collision-free success dotted under it would
    /// crowd the plot, so the figure shows success and the table the rest.
    fn chart(&self) -> Chart {
        let series = self
            .base
            .methods
            .iter()
            .map(|m| Series {
                name: m.name().to_string(),
                points: (self.rows.iter().enumerate())
                    .filter_map(|(k, (_, r))| r.methods.get(m.name()).map(|s| (k as f64, s.success)))
                    .collect(),
                markers: true,
            })
            .collect();
        let n = self.rows.len().max(2) as f64;
        Chart {
            title: "success under each fault".into(),
            x_label: "fault (the same walks in every row)".into(),
            y_label: "success (stop within 0.36 m)".into(),
            x: (-0.5, n - 0.5),
            y: (0.0, 1.0),
            series,
            x_marks: vec![],
            x_ticks: self
                .rows
                .iter()
                .enumerate()
                .map(|(k, (f, _))| (k as f64, f.label().to_string()))
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn the_ladder_names_its_faults_and_refuses_others() {
        let all: FaultSpec = "all".parse().unwrap();
        assert_eq!(all.faults, Fault::LADDER.to_vec());
        let two: FaultSpec = "none, kidnap_1m_45deg".parse().unwrap();
        assert_eq!(two.faults, vec![Fault::None, Fault::Kidnap1m45]);
        let err = "none,fog".parse::<FaultSpec>().unwrap_err();
        assert!(err.to_string().contains("\"fog\"") && err.to_string().contains("moved_3"), "{err}");
        for f in Fault::LADDER {
            assert_eq!(Fault::from_name(f.name()), Some(f));
        }
    }

    #[test]
    fn each_fault_changes_its_own_setting_and_the_fault_free_config_is_unchanged() {
        let b = super::super::test_config(1, vec![]);
        assert_eq!(Fault::None.apply(&b), b);
        // A config without faults serialises as it did before faults existed.
        let json = serde_json::to_value(&b).unwrap();
        assert!(json["run"].get("faults").is_none(), "{}", json["run"]);
        assert!(!json["run"]["detector"].to_string().contains("miss_rate_factor"));
        let changed: Vec<BenchConfig> = Fault::LADDER.iter().map(|f| f.apply(&b)).collect();
        for (i, a) in changed.iter().enumerate() {
            for c in &changed[i + 1..] {
                assert_ne!(a, c, "two faults gave the same settings");
            }
        }
        let moved = Fault::Moved3.apply(&b);
        assert_eq!(moved.run.faults.changes, SceneChanges { moved: 3, removed: 0, added: 0 });
        assert_eq!((moved.run.detector.clone(), moved.run.episode), (b.run.detector.clone(), b.run.episode));
        assert_eq!(Fault::Dropped0_3.apply(&b).run.faults.dropped, 0.3);
        assert!(Fault::BumperOff.apply(&b).run.faults.bumper_off);
        assert_eq!(Fault::DetectorOff.apply(&b).run.detector, Detector::Off);
        let noisy = Fault::NoiseX2.apply(&b);
        assert_eq!(noisy.run.episode.noise.multiplier, 2.0 * b.run.episode.noise.multiplier);
        assert!(noisy.run.faults.is_none());
    }
}
