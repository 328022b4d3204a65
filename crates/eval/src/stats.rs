//! Summary statistics of error samples.

use serde::Serialize;

/// Median, 90th percentile and mean of a sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Number of samples.
    pub n: usize,
    /// Median (linear interpolation between order statistics).
    pub median: f64,
    /// 90th percentile (same interpolation).
    pub p90: f64,
    /// Mean.
    pub mean: f64,
}

/// The `q`-quantile (0 ≤ q ≤ 1) of sorted samples, interpolating linearly; NaN when empty.
pub fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo as f64)
}

/// Summary of `values` (non-finite values are kept and sort last).
pub fn summarize(values: &[f64]) -> Summary {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let mean = if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 };
    Summary { n: v.len(), median: quantile_sorted(&v, 0.5), p90: quantile_sorted(&v, 0.9), mean }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles() {
        let s = summarize(&[3.0, 1.0, 2.0, 4.0, 5.0]);
        assert_eq!((s.n, s.median, s.mean), (5, 3.0, 3.0));
        assert!((s.p90 - 4.6).abs() < 1e-12);
        assert!(summarize(&[]).median.is_nan());
    }
}
