//! How sure a rate is, and whether two methods differ: the Wilson score interval of a success
//! rate, and the exact McNemar test of two methods run on the same episodes (every method of a
//! benchmark walks the same outbound path, so their outcomes are paired).

/// The normal quantile of a two-sided 95 % interval.
pub const Z_95: f64 = 1.959_963_984_540_054;

/// The Wilson score interval `(low, high)` of `successes` out of `n` trials at normal quantile
/// `z` ([`Z_95`] for 95 %). Unlike the normal approximation it stays inside [0, 1] and is not
/// empty at 0 or `n` successes; `(0, 1)` when `n` is 0.
pub fn wilson_interval(successes: usize, n: usize, z: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (k, n) = (successes.min(n) as f64, n as f64);
    let p = k / n;
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// The two-sided exact McNemar p-value of paired outcomes with `b` episodes where only the first
/// method succeeded and `c` where only the second did: under "no difference" each discordant
/// episode goes either way with probability ½, so p = min(1, 2 · P(X ≤ min(b, c))) for X ~
/// Binomial(b + c, ½). 1 when there is no discordant episode.
pub fn mcnemar_exact(b: usize, c: usize) -> f64 {
    let n = b + c;
    if n == 0 {
        return 1.0;
    }
    // Log-space, so that thousands of discordant episodes neither underflow nor overflow.
    let ln_half_n = -(n as f64) * std::f64::consts::LN_2;
    let mut ln_choose = 0.0f64;
    let mut terms = Vec::with_capacity(b.min(c) + 1);
    for i in 0..=b.min(c) {
        if i > 0 {
            ln_choose += ((n - i + 1) as f64).ln() - (i as f64).ln();
        }
        terms.push(ln_choose + ln_half_n);
    }
    let top = terms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let tail = top.exp() * terms.iter().map(|t| (t - top).exp()).sum::<f64>();
    (2.0 * tail).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_hand_computed_intervals() {
        // 1,188 of 1,200: [0.9826, 0.9943]; 1,153 of 1,200: [0.9483, 0.9704].
        let (lo, hi) = wilson_interval(1188, 1200, Z_95);
        assert!((lo - 0.98259).abs() < 5e-5 && (hi - 0.99427).abs() < 5e-5, "{lo} {hi}");
        let (lo, hi) = wilson_interval(1153, 1200, Z_95);
        assert!((lo - 0.94830).abs() < 5e-5 && (hi - 0.97041).abs() < 5e-5, "{lo} {hi}");
        // All or nothing still gives an interval; no trials give the whole range.
        let (lo, hi) = wilson_interval(10, 10, Z_95);
        assert!((lo - 0.72247).abs() < 5e-5 && hi > 1.0 - 1e-12, "{lo} {hi}");
        assert_eq!(wilson_interval(0, 0, Z_95), (0.0, 1.0));
    }

    #[test]
    fn mcnemar_is_the_exact_binomial_tail() {
        assert_eq!(mcnemar_exact(0, 0), 1.0);
        assert!((mcnemar_exact(0, 6) - 2.0 / 64.0).abs() < 1e-15);
        assert!((mcnemar_exact(9, 1) - 2.0 * 11.0 / 1024.0).abs() < 1e-15);
        assert!((mcnemar_exact(9, 10) - 1.0).abs() < 1e-12, "9 against 10: the whole of the two tails");
        assert_eq!(mcnemar_exact(3, 4), mcnemar_exact(4, 3));
        // Many discordant episodes: no overflow; 2 · Σ_{i ≤ 400} C(1000, i) / 2^1000 in exact
        // integers is 2.7284641560660184e-10.
        let p = mcnemar_exact(400, 600);
        assert!((p / 2.728_464_156_066_018_4e-10 - 1.0).abs() < 1e-9, "{p}");
    }
}
