//! Matching benchmarks: the FFT matcher on 15-channel 128² maps (realistic sparsity and the
//! all-channels worst case), prepared and from scratch, beside the direct reference on a small
//! size, and the bare rustfft transforms that one real 128² 2-D FFT cannot do without (the floor
//! of a match's cost). Run with `cargo bench -p tlo2m-matching`.

// A benchmark with bad fixed inputs should stop loudly.
#![allow(clippy::panic)]

use divan::Bencher;
use realfft::RealFftPlanner;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex;
use tlo2m_core::{LocalGrid, Rng};
use tlo2m_matching::{FftFloor, MatchConfig, Matcher, PreparedMap, correlate_direct};

/// Cells per side of the benchmarked maps (the protocol's node maps).
const SIZE: usize = 128;
/// Cell edge, metres.
const CELL_M: f64 = 0.05;
/// Occupancy plus 14 classes.
const CHANNELS: usize = 15;
/// Non-empty class channels in the realistic case.
const REALISTIC_CLASSES: usize = 4;
/// Size of the direct-reference benchmark.
const DIRECT_SIZE: usize = 24;
/// Rotations of the direct-reference benchmark.
const DIRECT_ROTATIONS: usize = 8;

fn main() {
    divan::main();
}

/// A 15-channel map: occupancy signed and dense within a 2.8 m disc, `classes` class channels
/// with a few blobs each, the rest zero.
fn map(rng: &mut Rng, size: usize, classes: usize) -> Vec<Vec<f32>> {
    let mut planes = vec![vec![0.0f32; size * size]; CHANNELS];
    let c = size as f64 / 2.0;
    let view = 0.44 * size as f64;
    for r in 0..size {
        for col in 0..size {
            let (x, z) = (col as f64 + 0.5 - c, r as f64 + 0.5 - c);
            if x.hypot(z) < view {
                planes[0][r * size + col] = if rng.chance(0.15) { 2.0 } else { -0.7 };
            }
        }
    }
    for plane in planes.iter_mut().skip(1).take(classes) {
        for _ in 0..3 {
            let (bx, bz) = (rng.below(size - 8), rng.below(size - 8));
            for r in bz..bz + 8 {
                for col in bx..bx + 8 {
                    plane[r * size + col] = rng.uniform(0.5, 3.0) as f32;
                }
            }
        }
    }
    planes
}

fn refs(planes: &[Vec<f32>]) -> Vec<&[f32]> {
    planes.iter().map(|p| p.as_slice()).collect()
}

/// A matcher, two maps and unit weights.
type Setup = (Matcher, Vec<Vec<f32>>, Vec<Vec<f32>>, Vec<f32>);

fn setup(classes: usize) -> Setup {
    let grid = LocalGrid::new(SIZE, SIZE, CELL_M);
    let mut rng = Rng::new(2024);
    let a = map(&mut rng, SIZE, classes);
    let b = map(&mut rng, SIZE, classes);
    let weights = vec![1.0f32; CHANNELS];
    let matcher = Matcher::new(grid, MatchConfig::default()).unwrap_or_else(|e| panic!("{e}"));
    (matcher, a, b, weights)
}

/// Non-empty class channels: realistic (4 of 14) and worst case (all 14).
const CLASS_COUNTS: [usize; 2] = [REALISTIC_CLASSES, 14];

#[divan::bench(args = CLASS_COUNTS)]
fn match_prepared(bencher: Bencher, classes: usize) {
    let (mut matcher, a, b, weights) = setup(classes);
    let prepared: PreparedMap = matcher.prepare(&refs(&a), &weights).unwrap_or_else(|e| panic!("{e}"));
    let query = refs(&b);
    bencher.bench_local(|| matcher.match_prepared(divan::black_box(&query), &prepared));
}

#[divan::bench(args = CLASS_COUNTS)]
fn match_prepared_no_refinement(bencher: Bencher, classes: usize) {
    let (_, a, b, weights) = setup(classes);
    let grid = LocalGrid::new(SIZE, SIZE, CELL_M);
    let config = MatchConfig { refine_levels: 0, ..MatchConfig::default() };
    let mut matcher = Matcher::new(grid, config).unwrap_or_else(|e| panic!("{e}"));
    let prepared = matcher.prepare(&refs(&a), &weights).unwrap_or_else(|e| panic!("{e}"));
    let query = refs(&b);
    bencher.bench_local(|| matcher.match_prepared(divan::black_box(&query), &prepared));
}

#[divan::bench(args = CLASS_COUNTS)]
fn prepare(bencher: Bencher, classes: usize) {
    let (mut matcher, a, _, weights) = setup(classes);
    let reference = refs(&a);
    let mut prepared = PreparedMap::default();
    bencher.bench_local(|| matcher.prepare_into(divan::black_box(&reference), &weights, &mut prepared));
}

#[divan::bench(args = CLASS_COUNTS)]
fn match_maps(bencher: Bencher, classes: usize) {
    let (mut matcher, a, b, weights) = setup(classes);
    let (reference, query) = (refs(&a), refs(&b));
    bencher.bench_local(|| matcher.match_maps(divan::black_box(&reference), &query, &weights));
}

#[divan::bench]
fn correlate_direct_small(bencher: Bencher) {
    let grid = LocalGrid::new(DIRECT_SIZE, DIRECT_SIZE, CELL_M);
    let mut rng = Rng::new(7);
    let a = map(&mut rng, DIRECT_SIZE, 2);
    let b = map(&mut rng, DIRECT_SIZE, 2);
    let weights = vec![1.0f32; CHANNELS];
    let config = MatchConfig { rotations: DIRECT_ROTATIONS, ..MatchConfig::default() };
    let (reference, query) = (refs(&a), refs(&b));
    bencher.bench_local(|| correlate_direct(divan::black_box(&reference), &query, &weights, grid, &config));
}

#[divan::bench]
fn match_maps_small(bencher: Bencher) {
    let grid = LocalGrid::new(DIRECT_SIZE, DIRECT_SIZE, CELL_M);
    let mut rng = Rng::new(7);
    let a = map(&mut rng, DIRECT_SIZE, 2);
    let b = map(&mut rng, DIRECT_SIZE, 2);
    let weights = vec![1.0f32; CHANNELS];
    let config = MatchConfig { rotations: DIRECT_ROTATIONS, refine_levels: 0, ..MatchConfig::default() };
    let mut matcher = Matcher::new(grid, config).unwrap_or_else(|e| panic!("{e}"));
    let (reference, query) = (refs(&a), refs(&b));
    bencher.bench_local(|| matcher.match_maps(divan::black_box(&reference), &query, &weights));
}

/// The transforms alone of one real 128² 2-D FFT as the matcher lays it out ([`FftFloor`]: the
/// 64 complex 128-point row transforms that carry two real rows each, then the 65 column
/// transforms of the half spectrum, each batch in one rustfft call on data that stays in cache).
/// This is the floor of a dense transform: a match's inverse transforms cost at least this, its
/// forward transforms of sparse planes at least their column half ([`Matcher::transforms`]
/// counts them: 86 from scratch and 41 prepared for the realistic maps, 186 and 51 for the worst
/// case, before the refinement's).
// Batches of 20 calls a sample: one call is short enough for the timer's overhead to show.
#[divan::bench(sample_size = 20)]
fn rustfft_floor_packed_rows(bencher: Bencher) {
    let mut floor = FftFloor::new(LocalGrid::new(SIZE, SIZE, CELL_M), &MatchConfig::default());
    bencher.bench_local(|| floor.run());
}

/// [`rustfft_floor_packed_rows`] with the other layout: each of the 128 real rows through
/// realfft's real-to-complex transform (a 64-point complex FFT and a twiddle pass), then the
/// same 65 column transforms; on zeros, as [`FftFloor`].
#[divan::bench(sample_size = 20)]
fn rustfft_floor_real_rows(bencher: Bencher) {
    let mut real = RealFftPlanner::<f32>::new();
    let r2c = real.plan_fft_forward(SIZE);
    let mut planner = FftPlanner::<f32>::new();
    let fft = planner.plan_fft_forward(SIZE);
    let mut input = vec![0.0f32; SIZE * SIZE];
    let mut spectrum = vec![Complex::new(0.0f32, 0.0); (SIZE / 2 + 1) * SIZE];
    let mut cols = vec![Complex::new(0.0f32, 0.0); (SIZE / 2 + 1) * SIZE];
    let mut row_scratch = r2c.make_scratch_vec();
    let mut scratch = vec![Complex::new(0.0f32, 0.0); fft.get_inplace_scratch_len()];
    bencher.bench_local(|| {
        for (row, out) in input.chunks_exact_mut(SIZE).zip(spectrum.chunks_exact_mut(SIZE / 2 + 1)) {
            r2c.process_with_scratch(divan::black_box(row), out, &mut row_scratch)
                .unwrap_or_else(|e| panic!("{e}"));
        }
        fft.process_with_scratch(divan::black_box(&mut cols), &mut scratch);
    });
}

/// One 128 × 128 plane turned by 0.3 rad (bilinear, the matcher's rotation of a reference).
#[divan::bench]
fn rotate_plane_128(bencher: Bencher) {
    let plane: Vec<f32> = (0..SIZE * SIZE).map(|i| ((i * 7919) % 13) as f32).collect();
    let mut out = vec![0.0; SIZE * SIZE];
    bencher.bench_local(|| tlo2m_matching::rotate_plane(divan::black_box(&plane), SIZE, SIZE, 0.3, &mut out));
}
