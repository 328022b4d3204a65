//! How many 2-D FFTs a match does: the count that the speed floor (`FftFloor`) multiplies.

use tlo2m_core::{LocalGrid, Rng};
use tlo2m_matching::{FftFloor, MatchConfig, Matcher};

use crate::common::{random_planes, refs};

#[test]
fn transforms_follow_the_rotation_stack_and_skip_empty_channels() {
    let grid = LocalGrid::new(32, 32, 0.05);
    let mut rng = Rng::new(31);
    // Four channels: the reference leaves channel 2 empty and the query channel 3, so two are
    // correlated.
    let mut a = random_planes(&mut rng, 4, grid.len());
    let mut b = random_planes(&mut rng, 4, grid.len());
    a[2].fill(0.0);
    b[3].fill(0.0);
    let weights = [1.0, 0.5, 1.0, 1.0];
    for rotations in [36usize, 12] {
        let config = MatchConfig { rotations, refine_levels: 0, ..MatchConfig::default() };
        let mut m = Matcher::new(grid, config).unwrap();
        assert_eq!(m.transforms(), 0);
        m.match_maps(&refs(&a), &refs(&b), &weights).unwrap();
        // 9 (or 3) base rotations of 2 reference channels, 2 query spectra, one inverse a rotation.
        let base = (rotations / 4) as u64;
        let scratch = m.transforms();
        assert_eq!(scratch, base * 2 + 2 + rotations as u64, "{rotations} rotations from scratch");
        // Preparing keeps the reference's 3 non-empty channels (the query is not known yet);
        // matching then correlates the 2 it shares with the query.
        let prepared = m.prepare(&refs(&a), &weights).unwrap();
        assert_eq!(m.transforms() - scratch, base * 3, "{rotations} rotations, prepare");
        let before = m.transforms();
        m.match_prepared(&refs(&b), &prepared).unwrap();
        assert_eq!(m.transforms() - before, 2 + rotations as u64, "{rotations} rotations, prepared");
    }
}

#[test]
fn the_floor_runs_at_any_matcher_size() {
    for (w, pad) in [(128usize, 0usize), (31, 0), (20, 5)] {
        let config = MatchConfig { pad_cells: pad, ..MatchConfig::default() };
        let mut floor = FftFloor::new(LocalGrid::new(w, w, 0.05), &config);
        floor.run();
        floor.run();
    }
}
