//! A map seen from a known relative pose is registered back to it.

use std::f64::consts::PI;

use tlo2m_core::{LocalGrid, Rng, Se2, wrap_angle};
use tlo2m_matching::{MatchConfig, Matcher};

use crate::common::{World, refs};

/// Worst translation (cells) and yaw (degrees) errors over `trials` random poses.
pub fn recovery_errors(config: MatchConfig, trials: usize, seed: u64) -> (f64, f64, Vec<f32>) {
    let grid = LocalGrid::new(64, 64, 0.1);
    let mut rng = Rng::new(seed);
    let mut matcher = Matcher::new(grid, config).unwrap();
    let (mut worst_t, mut worst_yaw) = (0.0f64, 0.0f64);
    let mut confidences = Vec::new();
    for _ in 0..trials {
        let world = World::random(&mut rng, 4, 3.0);
        let truth = Se2::new(rng.uniform(-0.8, 0.8), rng.uniform(-0.8, 0.8), rng.uniform(-PI, PI));
        let reference = world.map(grid, Se2::IDENTITY, 3.0);
        let query = world.map(grid, truth, 3.0);
        let m = matcher.match_maps(&refs(&reference), &refs(&query), &[1.0, 0.5, 0.5, 0.5]).unwrap();
        let est = m.reference_from_query;
        worst_t = worst_t.max(est.distance_to(&truth) / grid.cell_m());
        worst_yaw = worst_yaw.max(wrap_angle(est.yaw - truth.yaw).abs().to_degrees());
        confidences.push(m.confidence);
    }
    (worst_t, worst_yaw, confidences)
}

#[test]
fn random_poses_are_recovered_to_a_cell_and_3_degrees() {
    let (t, yaw, _) = recovery_errors(MatchConfig::default(), 8, 42);
    assert!(t <= 1.0, "worst translation error {t} cells");
    assert!(yaw < 3.0, "worst yaw error {yaw}°");
}

#[test]
fn padded_search_recovers_too() {
    let config = MatchConfig { pad_cells: 16, max_translation_m: Some(1.5), ..MatchConfig::default() };
    let (t, yaw, _) = recovery_errors(config, 4, 7);
    assert!(t <= 1.0, "worst translation error {t} cells");
    assert!(yaw < 3.0, "worst yaw error {yaw}°");
}

#[test]
fn identity_match_is_exact() {
    let grid = LocalGrid::new(48, 48, 0.05);
    let world = World::random(&mut Rng::new(3), 3, 1.2);
    let map = world.map(grid, Se2::IDENTITY, 1.2);
    let mut matcher = Matcher::new(grid, MatchConfig::default()).unwrap();
    let m = matcher.match_maps(&refs(&map), &refs(&map), &[1.0, 1.0, 1.0]).unwrap();
    assert_eq!(m.rotation_index, 0);
    assert_eq!(m.shift_cells, [0, 0]);
    assert!(m.reference_from_query.distance_to(&Se2::IDENTITY) < 0.2 * grid.cell_m());
    assert!(m.reference_from_query.yaw.abs() < 0.5f64.to_radians());
    // The self-match score is the weighted energy of the map.
    let energy: f32 = map.iter().map(|p| p.iter().map(|v| v * v).sum::<f32>()).sum();
    assert!((m.score - energy).abs() < 1e-3 * energy);
}

/// Each refinement level keeps or lowers the mean translation error of the one before, and the
/// finest ends with both mean errors below the coarse stage's (level 0) and well within a cell
/// and a degree. Level 1 alone raises the mean yaw error (1.04° → 1.38° on these trials, 40
/// maps of seed 1234); levels 2 and 3 bring it to 0.46°.
#[test]
fn refinement_lowers_the_mean_error() {
    let stats: Vec<_> = (0..=3)
        .map(|levels| {
            let config = MatchConfig { refine_levels: levels, ..MatchConfig::default() };
            recovery_errors_stats(config, 40, 1234)
        })
        .collect();
    let report: Vec<String> = stats
        .iter()
        .enumerate()
        .map(|(l, (t, yaw, conf))| {
            format!("levels {l}: cells {t:.3?}, yaw deg {yaw:.3?}, min confidence {conf:.3}")
        })
        .collect();
    for w in stats.windows(2) {
        assert!((w[1].0).0 <= (w[0].0).0 * 1.05 + 1e-3, "{report:#?}");
    }
    let ((t0, _), (y0, _), _) = stats[0];
    let ((t, _), (yaw, _), _) = stats[3];
    assert!(t < t0 && yaw < y0 && t < 0.5 && yaw < 1.0, "{report:#?}");
}

/// (mean, max) translation error in cells, (mean, max) yaw error in degrees, min confidence.
fn recovery_errors_stats(config: MatchConfig, trials: usize, seed: u64) -> ((f64, f64), (f64, f64), f32) {
    let grid = LocalGrid::new(64, 64, 0.1);
    let mut rng = Rng::new(seed);
    let mut matcher = Matcher::new(grid, config).unwrap();
    let (mut ts, mut ys, mut min_conf) = (Vec::new(), Vec::new(), f32::INFINITY);
    for _ in 0..trials {
        let world = World::random(&mut rng, 4, 3.0);
        let truth = Se2::new(rng.uniform(-0.8, 0.8), rng.uniform(-0.8, 0.8), rng.uniform(-PI, PI));
        let reference = world.map(grid, Se2::IDENTITY, 3.0);
        let query = world.map(grid, truth, 3.0);
        let m = matcher.match_maps(&refs(&reference), &refs(&query), &[1.0, 0.5, 0.5, 0.5]).unwrap();
        ts.push(m.reference_from_query.distance_to(&truth) / grid.cell_m());
        ys.push(wrap_angle(m.reference_from_query.yaw - truth.yaw).abs().to_degrees());
        min_conf = min_conf.min(m.confidence);
    }
    let stats = |v: &[f64]| (v.iter().sum::<f64>() / v.len() as f64, v.iter().copied().fold(0.0, f64::max));
    (stats(&ts), stats(&ys), min_conf)
}
