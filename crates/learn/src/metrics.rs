//! Binary classification metrics: accuracy, balanced accuracy and ROC-AUC.

use serde::Serialize;

/// Metrics of scores against binary labels.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BinaryMetrics {
    /// Examples.
    pub n: usize,
    /// Positive examples.
    pub positives: usize,
    /// Share of correct decisions at `threshold`.
    pub accuracy: f64,
    /// Mean of the true-positive and true-negative rates at `threshold`.
    pub balanced_accuracy: f64,
    /// Area under the ROC curve (ties count one half); 0.5 when one class is absent.
    pub roc_auc: f64,
    /// The decision threshold on the score.
    pub threshold: f64,
}

/// The metrics of `scores` (higher = positive) against `labels` at `threshold`.
pub fn binary_metrics(scores: &[f32], labels: &[bool], threshold: f64) -> BinaryMetrics {
    let n = scores.len().min(labels.len());
    let (mut tp, mut tn, mut pos) = (0usize, 0usize, 0usize);
    for (&s, &l) in scores.iter().zip(labels) {
        let p = s as f64 >= threshold;
        pos += usize::from(l);
        tp += usize::from(p && l);
        tn += usize::from(!p && !l);
    }
    let neg = n - pos;
    let rate = |a: usize, b: usize| if b == 0 { 0.0 } else { a as f64 / b as f64 };
    let balanced = match (pos, neg) {
        (0, _) => rate(tn, neg),
        (_, 0) => rate(tp, pos),
        _ => 0.5 * (rate(tp, pos) + rate(tn, neg)),
    };
    BinaryMetrics {
        n,
        positives: pos,
        accuracy: rate(tp + tn, n),
        balanced_accuracy: balanced,
        roc_auc: roc_auc(&scores[..n], &labels[..n]),
        threshold,
    }
}

/// ROC-AUC by ranks (Mann–Whitney U), ties counting one half; 0.5 when a class is absent.
pub fn roc_auc(scores: &[f32], labels: &[bool]) -> f64 {
    let n = scores.len().min(labels.len());
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| scores[a].total_cmp(&scores[b]));
    let pos = labels[..n].iter().filter(|&&l| l).count();
    let neg = n - pos;
    if pos == 0 || neg == 0 {
        return 0.5;
    }
    // Sum of the (mid-)ranks of the positives.
    let mut rank_sum = 0.0f64;
    let mut i = 0;
    while i < n {
        let mut j = i;
        while j + 1 < n && scores[order[j + 1]] == scores[order[i]] {
            j += 1;
        }
        let mid = (i + j) as f64 / 2.0 + 1.0;
        for &k in &order[i..=j] {
            if labels[k] {
                rank_sum += mid;
            }
        }
        i = j + 1;
    }
    (rank_sum - (pos * (pos + 1)) as f64 / 2.0) / (pos as f64 * neg as f64)
}
