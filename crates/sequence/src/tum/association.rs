//! Association of timestamps: RGB images with depth images as TUM's `associate.py` pairs them, and
//! a frame with the pose nearest to it in time.

/// Pairs two sorted timestamp lists as TUM's `associate.py` does: all pairs with
/// `|a − b| < max_difference_s` are candidates, taken by increasing difference (ties by index),
/// each element at most once. Returns index pairs sorted by the first list's index.
pub fn associate(first: &[f64], second: &[f64], max_difference_s: f64) -> Vec<(usize, usize)> {
    let mut candidates: Vec<(f64, usize, usize)> = Vec::new();
    let mut start = 0;
    for (i, &a) in first.iter().enumerate() {
        // `second` is sorted: skip what is too early for this and every later `a`.
        while start < second.len() && second[start] <= a - max_difference_s {
            start += 1;
        }
        for (j, &b) in second.iter().enumerate().skip(start) {
            if b >= a + max_difference_s {
                break;
            }
            let d = (a - b).abs();
            if d < max_difference_s {
                candidates.push((d, i, j));
            }
        }
    }
    candidates.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
    let (mut used_a, mut used_b) = (vec![false; first.len()], vec![false; second.len()]);
    let mut pairs = Vec::new();
    for (_, i, j) in candidates {
        if !used_a[i] && !used_b[j] {
            used_a[i] = true;
            used_b[j] = true;
            pairs.push((i, j));
        }
    }
    pairs.sort_unstable();
    pairs
}

/// The index of the element of sorted `times` nearest to `t`, if closer than `max_difference_s`
/// (the earlier one on a tie).
pub fn nearest_within(times: &[f64], t: f64, max_difference_s: f64) -> Option<usize> {
    let k = times.partition_point(|&x| x < t);
    let before = k.checked_sub(1).map(|i| (i, t - times[i]));
    let after = times.get(k).map(|&x| (k, x - t));
    let best = match (before, after) {
        (Some(b), Some(a)) => {
            if a.1 < b.1 {
                a
            } else {
                b
            }
        }
        (Some(b), None) => b,
        (None, Some(a)) => a,
        (None, None) => return None,
    };
    (best.1 < max_difference_s).then_some(best.0)
}
