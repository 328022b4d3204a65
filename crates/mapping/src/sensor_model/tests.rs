//! Unit tests of the sensor model's ray tracing, fast arithmetic and obstacle-band intervals.

use super::geometry::{fast_atan2, round_to_i64};
use super::marks::{band_interval, trace_segment};
use tlo2m_core::{LocalGrid, Rng};

/// The obvious reference of `trace_segment`: sample the segment finely and collect cells,
/// which must all be among the traced ones (the trace may add corner cells the samples skip).
#[test]
fn seeded_trace_covers_dense_samples_and_stays_on_the_segment() {
    let grid = LocalGrid::new(40, 30, 0.05);
    let mut rng = Rng::new(5);
    for _ in 0..500 {
        let origin = [rng.uniform(-1.5, 1.5), rng.uniform(-1.2, 1.2)];
        let a = rng.uniform(-3.2, 3.2);
        let dir = [a.cos(), a.sin()];
        let (t0, t1) = (rng.uniform(0.0, 0.5), rng.uniform(0.5, 3.0));
        let mut traced = Vec::new();
        trace_segment(&grid, origin, dir, t0, t1, |i| traced.push(i));
        let mut sorted = traced.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), traced.len(), "a cell visited twice");
        let steps = 4000;
        for k in 0..=steps {
            let t = t0 + (t1 - t0) * k as f64 / steps as f64;
            if let Some((c, r)) = grid.cell_of(origin[0] + dir[0] * t, origin[1] + dir[1] * t) {
                assert!(traced.contains(&(r * grid.width + c)), "sample {t} of {origin:?} {dir:?} missed");
            }
        }
        // Each traced cell comes within a float epsilon of the segment.
        for &i in &traced {
            let (c, r) = (i % grid.width, i / grid.width);
            let (cx, cz) = grid.center(c, r);
            let half = grid.cell_m() / 2.0 + 1e-9;
            // Distance from the cell's box to the segment, by sampling the segment.
            let near = (0..=steps).any(|k| {
                let t = t0 + (t1 - t0) * k as f64 / steps as f64;
                let (x, z) = (origin[0] + dir[0] * t, origin[1] + dir[1] * t);
                (x - cx).abs() <= half + 1e-3 && (z - cz).abs() <= half + 1e-3
            });
            assert!(near, "cell {c},{r} is off the segment");
        }
    }
}

#[test]
fn trace_outside_the_grid_and_degenerate_inputs() {
    let grid = LocalGrid::new(10, 10, 0.1);
    let mut n = 0;
    // Starts outside, enters, leaves.
    trace_segment(&grid, [-2.0, 0.05], [1.0, 0.0], 0.0, 4.0, |_| n += 1);
    assert_eq!(n, 10);
    n = 0;
    trace_segment(&grid, [-2.0, 0.05], [-1.0, 0.0], 0.0, 4.0, |_| n += 1);
    assert_eq!(n, 0);
    trace_segment(&grid, [0.0, 0.0], [f64::NAN, 0.0], 0.0, 1.0, |_| n += 1);
    trace_segment(&grid, [0.0, 0.0], [0.0, 0.0], 0.0, 1.0, |_| n += 1);
    trace_segment(&grid, [f64::INFINITY, 0.0], [1.0, 0.0], 0.0, 1.0, |_| n += 1);
    assert_eq!(n, 0);
    // An unbounded segment stops at the grid's edge.
    trace_segment(&grid, [0.0, 0.0], [1.0, 0.0], 0.0, f64::INFINITY, |_| n += 1);
    assert_eq!(n, 5);
}

#[test]
fn seeded_fast_atan2_is_within_1e7() {
    let mut rng = Rng::new(6);
    for _ in 0..100_000 {
        let (y, x) = (rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0));
        assert!((fast_atan2(y, x) - y.atan2(x)).abs() < 1e-7, "{y} {x}");
    }
    for (y, x) in [(0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0), (1.0, 1.0), (-1.0, -1.0)] {
        assert!((fast_atan2(y, x) - f64::atan2(y, x)).abs() < 1e-7);
    }
    assert_eq!(fast_atan2(0.0, 0.0), 0.0);
}

#[test]
fn seeded_round_to_i64_is_round() {
    let mut rng = Rng::new(7);
    let edges = [0.5, -0.5, 1.5, -1.5, 2.5, 0.49999999999999994, -0.49999999999999994, 0.0, -0.0, 127.5];
    let randoms = (0..100_000).map(|_| rng.uniform(-200.0, 200.0));
    for y in edges.into_iter().chain(randoms) {
        assert_eq!(round_to_i64(y), y.round() as i64, "{y}");
    }
    assert_eq!(round_to_i64(f64::NAN), 0);
}

/// The early exit of `contribution` (a segment leaving the band's side it starts on) is one
/// that `band_interval` agrees with, steep, flat and degenerate slopes included.
#[test]
fn seeded_segments_leaving_the_band_have_no_interval() {
    let mut rng = Rng::new(8);
    let (lo, hi) = (0.1, 0.88);
    for k in 0..200_000 {
        let y0 = match k % 4 {
            0 => hi,
            1 => lo,
            _ => rng.uniform(-0.5, 1.5),
        };
        let dy = match k % 5 {
            0 => rng.uniform(-1e-300, 1e-300),
            _ => rng.uniform(-3.0, 3.0),
        };
        let len = if k % 7 == 0 { 0.0 } else { rng.uniform(0.0, 5.0) };
        if (dy > 0.0 && y0 >= hi) || (dy < 0.0 && y0 <= lo) {
            assert_eq!(band_interval(y0, dy, len, lo, hi), None, "{y0} {dy} {len}");
        }
    }
}

#[test]
fn band_interval_cases() {
    // Camera at the band's top looking down at the floor 2 m away: in band for 2·(0.78/0.88).
    let (a, b) = band_interval(0.88, -0.88, 2.0, 0.1, 0.88).unwrap();
    assert!(a == 0.0 && (b - 2.0 * 0.78 / 0.88).abs() < 1e-12);
    // Looking up from the band's top: nothing.
    assert_eq!(band_interval(0.88, 0.5, 2.0, 0.1, 0.88), None);
    // A low camera looking up through the band.
    let (a, b) = band_interval(0.0, 2.0, 2.0, 0.1, 0.88).unwrap();
    assert!((a - 0.1).abs() < 1e-12 && (b - 0.88).abs() < 1e-12);
    assert_eq!(band_interval(0.5, 0.0, 1.0, 0.1, 0.88), Some((0.0, 1.0)));
    assert_eq!(band_interval(0.5, 0.0, 0.0, 0.1, 0.88), None);
}
