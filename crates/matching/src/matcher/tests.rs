//! Unit tests of the matcher's private parts: the map checks, the searched shift ranges, the
//! spatial refinement against the FFT correlation and the parabola vertex.

use super::peak::parabola_offset;
use super::*;

#[test]
fn check_map_sorts_values_at_the_edges_of_finite_and_zero() {
    let grid = LocalGrid { width: 9, height: 3, cell_mm: 50 };
    let mut nonzero = Vec::new();
    let finite = [0.0, -0.0, f32::MIN_POSITIVE, -f32::MIN_POSITIVE / 4.0, f32::MAX, f32::MIN, 1.0];
    // Every position of a 27-cell plane: the 8-lane blocks and the tail.
    for at in [0, 7, 8, 15, 24, 26] {
        for &v in &finite {
            let mut plane = vec![0.0f32; grid.len()];
            plane[at] = v;
            check_map(&[&plane], "q", 1, grid, &mut nonzero).unwrap();
            assert_eq!(nonzero, [v != 0.0], "{v} at {at}");
        }
        for v in [f32::INFINITY, f32::NEG_INFINITY, f32::NAN, -f32::NAN] {
            let mut plane = vec![-0.0f32; grid.len()];
            plane[at] = v;
            let e = check_map(&[&plane], "q", 1, grid, &mut nonzero).unwrap_err();
            assert!(
                matches!(e, MatchError::NonFinite { col, row, .. } if row * 9 + col == at),
                "{v} at {at}: {e}"
            );
        }
    }
}

#[test]
fn ranges_respect_radius_and_padding() {
    let r = shift_ranges(8, 8, 0, None);
    assert!(r.iter().all(|x| *x == Some((-4, 3))));
    let r = shift_ranges(12, 12, 2, None);
    assert_eq!(r.iter().filter(|x| x.is_some()).count(), 5);
    assert_eq!(r[6], Some((-2, 2)));
    let r = shift_ranges(16, 16, 0, Some(2.5));
    assert_eq!(r[8], Some((-2, 2)));
    assert_eq!(r[8 + 2], Some((-1, 1)));
    assert_eq!(r[8 + 3], None);
}

#[test]
fn spatial_refinement_equals_the_fft_correlation() {
    use tlo2m_core::Rng;
    let mut rng = Rng::new(17);
    for (size, pad) in [(24usize, 0usize), (20, 3)] {
        let grid = LocalGrid::new(size, size, 0.05);
        let plane = |rng: &mut Rng, keep: f64| -> Vec<f32> {
            (0..grid.len())
                .map(|_| if rng.chance(keep) { rng.uniform(-1.0, 1.0) as f32 } else { 0.0 })
                .collect()
        };
        let reference = [plane(&mut rng, 0.8), plane(&mut rng, 0.1)];
        let query = [plane(&mut rng, 0.8), plane(&mut rng, 0.1)];
        let (r, q): (Vec<&[f32]>, Vec<&[f32]>) =
            (reference.iter().map(|p| p.as_slice()).collect(), query.iter().map(|p| p.as_slice()).collect());
        let config = MatchConfig { rotations: 8, pad_cells: pad, ..MatchConfig::default() };
        let mut m = Matcher::new(grid, config).unwrap();
        let prepared = m.prepare(&r, &[1.0, 0.5]).unwrap();
        m.match_prepared(&q, &prepared).unwrap();
        let yaw = 0.37;
        let local = m.fine_local(&q, &prepared, yaw, [1.2, -0.6], 30.0);
        assert!(local.is_some());
        let local_map = m.fine_map.clone();
        m.fine(&prepared, yaw).unwrap();
        let scale = m.fine_map.iter().filter(|v| v.is_finite()).fold(0.0f32, |a, v| a.max(v.abs()));
        let mut compared = 0;
        for (i, (&a, &b)) in local_map.iter().zip(&m.fine_map).enumerate() {
            if a.is_finite() {
                compared += 1;
                assert!((a - b).abs() <= 1e-4 * scale, "{size} {pad} shift {i}: {a} vs {b}");
            }
        }
        assert!(compared >= 9);
    }
}

#[test]
fn parabola_vertex() {
    // y = −(x − 0.3)²
    let f = |x: f64| -((x - 0.3) * (x - 0.3)) as f32;
    assert!((parabola_offset(f(-1.0), f(0.0), f(1.0)) - 0.3).abs() < 1e-5);
    assert_eq!(parabola_offset(1.0, 0.0, 1.0), 0.0);
}
