//! MapNet-style registration of multi-channel floor maps (Henriques & Vedaldi 2018, used by the
//! paper for its matching score `M(o_i, o_j)`): a dense cross-correlation over every translation
//! and a stack of rotations, computed with real 2D FFTs, its peak the score and its arg-max the
//! relative pose.
//!
//! Key types: [`Matcher`] (the executor: FFT plans and scratch), [`MatchConfig`],
//! [`PreparedMap`] (a reference map's rotation-stack spectra, computed once and matched against
//! many queries), [`BatchScorer`] (peak scores only, one map against many: eq. 1's dataset),
//! [`MatchResult`], [`ScoreVolume`] (all scores, for softmaxes such as the
//! paper's eq. 1), [`correlate_direct`] (the slow reference), [`rotate_plane`] (the resampler
//! both use) and [`FftFloor`] (the bare transforms a match's cost is measured against).
//!
//! # Inputs
//! A map is `&[&[f32]]`: C channel planes on a [`tlo2m_core::LocalGrid`], row-major
//! `row * width + col`, column = body X, row = body Z, the map's reference pose at the centre
//! corner; zero means unknown. Weights are one per channel.
//!
//! # Score and pose
//! For coarse rotation `θ_k = 2πk/R` and integer shift `s = (sx, sz)` (cells),
//!
//! `S(k, s) = Σ_c w_c Σ_p Q_c(p) · Ref_c(R_θk (p + s))`,
//!
//! `p` running over the query's cell centres in body coordinates, `R_θ` the rotation of
//! [`tlo2m_core::Se2::rotate`] and `Ref_c` read by bilinear interpolation ([`rotate_plane`]):
//! the **reference** map is the one rotated. Entry `(k, s)` scores the transform
//! `reference_from_query = (yaw θ_k, translation R_θk · s · cell_m)`, i.e. the query point `p`
//! lands on the reference point `R_θ p + t`; [`MatchResult::reference_from_query`] is the best
//! entry, refined below the rotation step and the cell. The correlation is circular over the
//! FFT size (see [`MatchConfig::pad_cells`]).
//!
//! ```
//! use tlo2m_core::{LocalGrid, Se2};
//! use tlo2m_matching::{MatchConfig, Matcher};
//!
//! let grid = LocalGrid::new(32, 32, 0.05);
//! // An L-shaped wall in the reference map.
//! let mut reference = vec![0.0f32; grid.len()];
//! for i in 8..24 {
//!     reference[8 * 32 + i] = 1.0;
//!     reference[i * 32 + 8] = 1.0;
//! }
//! // The query sees it from 3 cells further along +X (with the same heading).
//! let mut query = vec![0.0f32; grid.len()];
//! for r in 0..32 {
//!     for c in 3..32 {
//!         query[r * 32 + c - 3] = reference[r * 32 + c];
//!     }
//! }
//! let mut matcher = Matcher::new(grid, MatchConfig::default()).unwrap();
//! let m = matcher.match_maps(&[&reference], &[&query], &[1.0]).unwrap();
//! // Query point p is reference point p + (3 cells, 0).
//! let expected = Se2::new(0.15, 0.0, 0.0);
//! assert!(m.reference_from_query.distance_to(&expected) < 0.03);
//! assert!(m.reference_from_query.yaw.abs() < 2f64.to_radians());
//! assert!(m.score > 0.0 && m.confidence > 0.3);
//! ```
#![deny(missing_docs)]

mod batch;
mod config;
mod direct;
mod error;
mod fft2;
mod matcher;
mod rotate;
mod volume;

pub use batch::{BatchScorer, MapSpectrum, RotatedSpectra};
pub use config::{
    DEFAULT_CONFIDENCE_EXCLUSION_DEG, DEFAULT_CONFIDENCE_EXCLUSION_M, DEFAULT_REFINE_LEVELS,
    DEFAULT_ROTATIONS, MatchConfig,
};
pub use direct::correlate_direct;
pub use error::MatchError;
pub use fft2::FftFloor;
pub use matcher::{MatchResult, Matcher, PreparedMap};
pub use rotate::rotate_plane;
pub use volume::ScoreVolume;
