//! The batch peak scorer equals the peak of the direct volume (same grid, rotations, padding)
//! and of the matcher's coarse volume, for several queries at once.

use tlo2m_core::{LocalGrid, Rng};
use tlo2m_matching::{BatchScorer, MatchConfig, Matcher, correlate_direct};

use crate::common::{random_planes, refs};

fn check(grid: LocalGrid, config: MatchConfig, seed: u64) {
    let mut rng = Rng::new(seed);
    let channels = 3;
    let weights = [1.0, 0.5, 0.25];
    let reference = random_planes(&mut rng, channels, grid.len());
    let mut queries: Vec<Vec<Vec<f32>>> =
        (0..3).map(|_| random_planes(&mut rng, channels, grid.len())).collect();
    // One query with an empty channel, one identical to the reference.
    queries[1][2].fill(0.0);
    queries.push(reference.clone());
    let mut scorer = BatchScorer::new(grid, &config).unwrap();
    let rotated = scorer.rotated(&refs(&reference), &weights).unwrap();
    let spectra: Vec<_> = queries.iter().map(|q| scorer.spectrum(&refs(q), &weights).unwrap()).collect();
    let mut out = vec![0.0; spectra.len()];
    scorer.peak_scores(&rotated, &spectra.iter().collect::<Vec<_>>(), &mut out).unwrap();
    let mut matcher = Matcher::new(grid, MatchConfig { refine_levels: 0, ..config.clone() }).unwrap();
    for (q, &fast) in queries.iter().zip(&out) {
        let direct = correlate_direct(&refs(&reference), &refs(q), &weights, grid, &config).unwrap().max();
        assert!(
            (fast - direct).abs() <= 2e-5 * direct.abs().max(1.0),
            "{config:?}: batch {fast} vs direct {direct}"
        );
        matcher.match_maps(&refs(&reference), &refs(q), &weights).unwrap();
        let coarse = matcher.score_volume().max();
        assert!((fast - coarse).abs() <= 2e-5 * coarse.abs().max(1.0), "batch {fast} vs matcher {coarse}");
    }
    // The self-match is at most the energy (Cauchy–Schwarz) and close to it.
    let e = spectra[3].energy();
    assert!(out[3] <= e * (1.0 + 1e-4) && out[3] >= 0.99 * e, "self {} vs energy {e}", out[3]);
}

#[test]
fn batch_peaks_equal_direct_and_matcher() {
    check(
        LocalGrid::new(16, 16, 0.1),
        MatchConfig { rotations: 12, pad_cells: 4, ..MatchConfig::default() },
        1,
    );
    check(LocalGrid::new(14, 14, 0.1), MatchConfig { rotations: 6, ..MatchConfig::default() }, 2);
}

#[test]
fn batch_refuses_bad_input() {
    let grid = LocalGrid::new(8, 8, 0.1);
    let mut scorer = BatchScorer::new(grid, &MatchConfig::default()).unwrap();
    let plane = vec![0.0f32; 10];
    assert!(scorer.spectrum(&[&plane], &[1.0]).is_err());
    assert!(scorer.rotated(&[&vec![0.0; 64]], &[f32::NAN]).is_err());
}
