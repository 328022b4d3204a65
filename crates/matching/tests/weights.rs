//! Channel weights act linearly, as documented, and empty channels are skipped exactly.

use tlo2m_core::{LocalGrid, Rng, Se2};
use tlo2m_matching::{MatchConfig, Matcher};

use crate::common::{World, random_planes, refs};

#[test]
fn the_volume_is_linear_in_the_weights() {
    let grid = LocalGrid::new(32, 32, 0.05);
    let mut rng = Rng::new(8);
    let a = random_planes(&mut rng, 3, grid.len());
    let b = random_planes(&mut rng, 3, grid.len());
    let config = MatchConfig { rotations: 8, ..MatchConfig::default() };
    let mut m = Matcher::new(grid, config).unwrap();
    let vol = |m: &mut Matcher, w: &[f32]| {
        m.match_maps(&refs(&a), &refs(&b), w).unwrap();
        m.score_volume().as_slice().to_vec()
    };
    let v1 = vol(&mut m, &[1.0, 0.0, 0.0]);
    let v2 = vol(&mut m, &[0.0, 1.0, 0.0]);
    let v12 = vol(&mut m, &[2.0, -3.0, 0.0]);
    let scale = v12.iter().fold(0.0f32, |s, v| s.max(v.abs()));
    for ((x, y), z) in v1.iter().zip(&v2).zip(&v12) {
        assert!((2.0 * x - 3.0 * y - z).abs() < 1e-4 * scale);
    }
}

#[test]
fn weights_choose_which_channel_decides_the_pose() {
    // Channel 0 says the query is shifted by +4 cells in x, channel 1 says −3 cells in z.
    let grid = LocalGrid::new(48, 48, 0.05);
    let world_a = World::random(&mut Rng::new(1), 2, 1.0);
    let world_b = World::random(&mut Rng::new(2), 2, 1.0);
    let pose_a = Se2::new(0.2, 0.0, 0.0);
    let pose_b = Se2::new(0.0, -0.15, 0.0);
    let reference =
        [world_a.map(grid, Se2::IDENTITY, 1.1)[0].clone(), world_b.map(grid, Se2::IDENTITY, 1.1)[1].clone()];
    let query = [world_a.map(grid, pose_a, 1.1)[0].clone(), world_b.map(grid, pose_b, 1.1)[1].clone()];
    let mut m = Matcher::new(grid, MatchConfig::default()).unwrap();
    let ra = m.match_maps(&refs(&reference), &refs(&query), &[1.0, 0.0]).unwrap();
    let rb = m.match_maps(&refs(&reference), &refs(&query), &[0.0, 1.0]).unwrap();
    assert!(ra.reference_from_query.distance_to(&pose_a) < grid.cell_m(), "{ra:?}");
    assert!(rb.reference_from_query.distance_to(&pose_b) < grid.cell_m(), "{rb:?}");
    // Doubling every weight doubles the score and keeps the pose.
    let r2 = m.match_maps(&refs(&reference), &refs(&query), &[2.0, 0.0]).unwrap();
    assert!((r2.score - 2.0 * ra.score).abs() < 1e-4 * ra.score.abs());
    assert_eq!(r2.reference_from_query, ra.reference_from_query);
}

#[test]
fn empty_channels_are_skipped_without_changing_the_result() {
    let grid = LocalGrid::new(32, 32, 0.05);
    let world = World::random(&mut Rng::new(4), 3, 0.8);
    let reference = world.map(grid, Se2::IDENTITY, 0.8);
    let query = world.map(grid, Se2::new(0.1, 0.05, 0.4), 0.8);
    let zero = vec![0.0f32; grid.len()];
    let mut m = Matcher::new(grid, MatchConfig::default()).unwrap();
    let dense = m.match_maps(&refs(&reference), &refs(&query), &[1.0, 0.7, 0.3]).unwrap();
    let dense_volume = m.score_volume().clone();
    // Five channels: two extra empty ones in the reference, one empty in the query only, one
    // with zero weight.
    let r5: Vec<&[f32]> = vec![&reference[0], &zero, &reference[1], &reference[2], &zero];
    let q5: Vec<&[f32]> = vec![&query[0], &query[1], &query[1], &query[2], &query[0]];
    let prepared = m.prepare(&r5, &[1.0, 5.0, 0.7, 0.3, 2.0]).unwrap();
    assert_eq!(prepared.active_channels(), &[0, 2, 3]);
    let sparse = m.match_prepared(&q5, &prepared).unwrap();
    assert_eq!(sparse, dense);
    assert_eq!(m.score_volume(), &dense_volume);
    // A zero query channel drops a pair too.
    let q_partial: Vec<&[f32]> = vec![&query[0], &query[1], &zero, &query[2], &query[0]];
    let partial = m.match_prepared(&q_partial, &prepared).unwrap();
    let direct = m.match_maps(&refs(&reference), &refs(&query), &[1.0, 0.0, 0.3]).unwrap();
    assert_eq!(partial, direct);
    // Nothing in common: zero score, zero confidence.
    let none = m.match_prepared(&[&zero, &query[0], &zero, &zero, &query[1]], &prepared).unwrap();
    assert_eq!((none.score, none.confidence), (0.0, 0.0));
}

#[test]
fn from_scratch_equals_prepared_exactly_with_sparse_channels() {
    // A dense signed channel and sparse blob channels (several boxes per band), one empty.
    let n = 48;
    let grid = LocalGrid::new(n, n, 0.05);
    let mut rng = Rng::new(31);
    let map = |rng: &mut Rng| -> Vec<Vec<f32>> {
        let mut planes = vec![vec![0.0f32; n * n]; 4];
        for (i, v) in planes[0].iter_mut().enumerate() {
            let (x, z) = ((i % n) as f64 - 23.5, (i / n) as f64 - 23.5);
            if x.hypot(z) < 20.0 {
                *v = if rng.chance(0.2) { 2.0 } else { -0.7 };
            }
        }
        for plane in planes.iter_mut().skip(1).take(2) {
            for _ in 0..3 {
                let (bx, bz) = (rng.below(n - 5), rng.below(n - 5));
                for r in bz..bz + 5 {
                    for c in bx..bx + 5 {
                        plane[r * n + c] = rng.uniform(0.5, 3.0) as f32;
                    }
                }
            }
        }
        planes
    };
    let (a, b) = (map(&mut rng), map(&mut rng));
    let weights = [1.0, 0.5, 0.7, 1.0];
    let mut m = Matcher::new(grid, MatchConfig::default()).unwrap();
    let scratch = m.match_maps(&refs(&a), &refs(&b), &weights).unwrap();
    let volume = m.score_volume().clone();
    let prepared = m.prepare(&refs(&a), &weights).unwrap();
    assert_eq!(m.match_prepared(&refs(&b), &prepared).unwrap(), scratch);
    assert_eq!(m.score_volume(), &volume);
}
