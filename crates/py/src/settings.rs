//! The episode settings the Python calls take as keywords — the CLI's `--noise`,
//! `--noise-multiplier`, `--detector` and `--no-models` — turned into the library's
//! configuration the same way, so that `bench()` from Python and `tlo2m bench` run the same
//! episodes.

use crate::error::value;
use pyo3::PyResult;
use tlo2m_eval::homing::HomingRunConfig;
use tlo2m_nav::Method;
use tlo2m_sim::{Detector, NoiseKind, NoiseModel};

/// The actuation noise `kind` (`rpf` or `locobot`) scaled by `multiplier`.
pub fn noise(kind: &str, multiplier: f64) -> PyResult<NoiseModel> {
    let kind = NoiseKind::from_name(kind)
        .ok_or_else(|| value(format!("no noise model {kind:?}: expected \"rpf\" or \"locobot\"")))?;
    if !(multiplier.is_finite() && multiplier >= 0.0) {
        return Err(value(format!("noise multiplier {multiplier}: expected a finite number ≥ 0")));
    }
    Ok(NoiseModel { kind, multiplier })
}

/// The masks' detector: `default` (the Mask R-CNN-like model) or `oracle` (ground truth).
pub fn detector(name: &str) -> PyResult<Detector> {
    match name {
        "default" => Ok(Detector::default()),
        "oracle" => Ok(Detector::Oracle),
        "off" => Ok(Detector::Off),
        "degraded" => Ok(Detector::Model(tlo2m_sim::DetectorConfig::degraded())),
        _ => Err(value(format!(
            "no detector {name:?}: expected \"default\", \"oracle\", \"off\" or \"degraded\""
        ))),
    }
}

/// A method by name.
pub fn method(name: &str) -> PyResult<Method> {
    Method::from_name(name).ok_or_else(|| {
        let all: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
        value(format!("no method {name:?}: expected one of {}", all.join(", ")))
    })
}

/// The settings of a homing episode, as `tlo2m bench` and `tlo2m home` make them from their
/// flags ([`HomingRunConfig::with_settings`]).
pub fn run_config(
    noise_kind: &str,
    multiplier: f64,
    detector_name: &str,
    use_models: bool,
) -> PyResult<HomingRunConfig> {
    Ok(HomingRunConfig::with_settings(noise(noise_kind, multiplier)?, detector(detector_name)?, use_models))
}
