//! True pairs are more confident than unrelated pairs.

use std::f64::consts::PI;

use tlo2m_core::{LocalGrid, Rng, Se2};
use tlo2m_matching::{MatchConfig, Matcher};

use crate::common::{World, refs};

#[test]
fn true_pairs_are_more_confident_than_unrelated_pairs() {
    let grid = LocalGrid::new(64, 64, 0.1);
    let mut rng = Rng::new(99);
    let mut matcher = Matcher::new(grid, MatchConfig { refine_levels: 0, ..MatchConfig::default() }).unwrap();
    let weights = [1.0, 0.5, 0.5, 0.5];
    let (mut truth_conf, mut unrelated_conf) = (Vec::new(), Vec::new());
    for _ in 0..6 {
        let world = World::random(&mut rng, 4, 3.0);
        let other = World::random(&mut rng, 4, 3.0);
        let pose = Se2::new(rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), rng.uniform(-PI, PI));
        let reference = world.map(grid, Se2::IDENTITY, 3.0);
        let query = world.map(grid, pose, 3.0);
        let unrelated = other.map(grid, pose, 3.0);
        truth_conf.push(matcher.match_maps(&refs(&reference), &refs(&query), &weights).unwrap().confidence);
        unrelated_conf
            .push(matcher.match_maps(&refs(&reference), &refs(&unrelated), &weights).unwrap().confidence);
    }
    let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len() as f32;
    let (t, u) = (mean(&truth_conf), mean(&unrelated_conf));
    println!(
        "confidence: true pairs {truth_conf:?} (mean {t:.3}), unrelated {unrelated_conf:?} (mean {u:.3})"
    );
    assert!(t > u + 0.2, "true pairs {truth_conf:?} vs unrelated {unrelated_conf:?}");
    let worst_true = truth_conf.iter().copied().fold(f32::INFINITY, f32::min);
    let best_unrelated = unrelated_conf.iter().copied().fold(0.0f32, f32::max);
    assert!(worst_true > best_unrelated, "true pairs {truth_conf:?} vs unrelated {unrelated_conf:?}");
}
