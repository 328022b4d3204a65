//! The FFT score volume equals the direct nested-loop volume (same resampler), on every code
//! path: quarter-turn symmetry (square grid, R % 4 = 0), half-turn symmetry, none, padding,
//! a translation radius.

use tlo2m_core::{LocalGrid, Rng};
use tlo2m_matching::{MatchConfig, Matcher, correlate_direct};

use crate::common::{random_planes, refs};

fn check(grid: LocalGrid, config: MatchConfig, seed: u64) {
    let mut rng = Rng::new(seed);
    let channels = 3;
    let reference = random_planes(&mut rng, channels, grid.len());
    let query = random_planes(&mut rng, channels, grid.len());
    let weights = [1.0, 0.5, -0.25];
    let mut matcher = Matcher::new(grid, config.clone()).unwrap();
    matcher.match_maps(&refs(&reference), &refs(&query), &weights).unwrap();
    let fast = matcher.score_volume();
    let slow = correlate_direct(&refs(&reference), &refs(&query), &weights, grid, &config).unwrap();
    assert_eq!(fast.as_slice().len(), slow.as_slice().len());
    let scale = slow.as_slice().iter().filter(|v| v.is_finite()).fold(0.0f32, |m, v| m.max(v.abs()));
    let mut searched = 0;
    for (i, (a, b)) in fast.as_slice().iter().zip(slow.as_slice()).enumerate() {
        if b.is_finite() {
            searched += 1;
            assert!((a - b).abs() <= 2e-5 * scale, "{config:?} entry {i}: fft {a} vs direct {b}");
        } else {
            assert_eq!(a, b, "entry {i}: searched in one, not the other");
        }
    }
    assert!(searched > 0);
}

#[test]
fn quarter_turn_path_equals_direct() {
    check(LocalGrid::new(24, 24, 0.05), MatchConfig { rotations: 8, ..MatchConfig::default() }, 1);
}

#[test]
fn half_turn_path_equals_direct() {
    check(LocalGrid::new(24, 24, 0.05), MatchConfig { rotations: 6, ..MatchConfig::default() }, 2);
    check(LocalGrid::new(20, 16, 0.05), MatchConfig { rotations: 8, ..MatchConfig::default() }, 3);
}

#[test]
fn plain_path_equals_direct() {
    check(LocalGrid::new(17, 24, 0.05), MatchConfig { rotations: 5, ..MatchConfig::default() }, 4);
}

#[test]
fn padding_and_radius_equal_direct() {
    let config = MatchConfig { rotations: 8, pad_cells: 5, ..MatchConfig::default() };
    check(LocalGrid::new(16, 16, 0.05), config, 5);
    let config =
        MatchConfig { rotations: 4, pad_cells: 3, max_translation_m: Some(0.2), ..MatchConfig::default() };
    check(LocalGrid::new(15, 13, 0.05), config, 6);
    let config = MatchConfig { rotations: 12, max_translation_m: Some(0.33), ..MatchConfig::default() };
    check(LocalGrid::new(20, 20, 0.05), config, 7);
}
