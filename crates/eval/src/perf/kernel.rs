//! One timed kernel of `tlo2m perf`: its median and fastest run, and the clock that times it.

use serde::Serialize;
use std::time::Instant;

/// One timed kernel.
#[derive(Clone, Debug, Serialize)]
pub struct Kernel {
    /// The kernel's name in the report (`render_panorama`, `match_prepared`, …).
    pub name: &'static str,
    /// Median run, milliseconds.
    pub median_ms: f64,
    /// Fastest run, milliseconds.
    pub min_ms: f64,
    /// Runs timed.
    pub runs: usize,
    /// Threads a run uses.
    pub threads: usize,
    /// Mean and largest time, for kernels whose runs are unlike each other (a homing step
    /// may follow its plan or build, match and plan anew).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mean_ms: Option<f64>,
    /// Largest run, milliseconds (see `mean_ms`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_ms: Option<f64>,
    /// What one run does.
    pub note: String,
}

/// Median and minimum of `xs`; NaN (null in the JSON) when it is empty.
pub(super) fn median_min(mut xs: Vec<f64>) -> (f64, f64) {
    if xs.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    let med = if n % 2 == 1 { xs[n / 2] } else { 0.5 * (xs[n / 2 - 1] + xs[n / 2]) };
    (med, xs[0])
}

/// Runs `f` and times it, milliseconds.
pub(super) fn time<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t = Instant::now();
    let out = f();
    (out, t.elapsed().as_secs_f64() * 1e3)
}
