//! The crate's one error type.

use thiserror::Error;

/// What can go wrong when matching maps. Every variant names the offending input.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MatchError {
    /// A configuration value is out of range.
    #[error("invalid match config: {reason}")]
    InvalidConfig {
        /// What is wrong, in words.
        reason: String,
    },
    /// The grid has no cells.
    #[error("the local grid is empty ({width} × {height} cells)")]
    EmptyGrid {
        /// Columns.
        width: usize,
        /// Rows.
        height: usize,
    },
    /// A map has a different number of channels than there are weights (or than the prepared map).
    #[error("{map} map: expected {expected} channels, found {found}")]
    ChannelCount {
        /// Which input: `"reference"` or `"query"`.
        map: &'static str,
        /// Channels expected.
        expected: usize,
        /// Channels given.
        found: usize,
    },
    /// A channel plane does not have one value per grid cell.
    #[error(
        "{map} map, channel {channel}: expected {expected} values for a {width} × {height} grid, found {found}"
    )]
    PlaneSize {
        /// Which input.
        map: &'static str,
        /// Channel index.
        channel: usize,
        /// `width · height`.
        expected: usize,
        /// Values given.
        found: usize,
        /// Grid columns.
        width: usize,
        /// Grid rows.
        height: usize,
    },
    /// A map value is NaN or infinite.
    #[error("{map} map, channel {channel}: non-finite value {value} at cell (col {col}, row {row})")]
    NonFinite {
        /// Which input.
        map: &'static str,
        /// Channel index.
        channel: usize,
        /// Column of the first bad cell.
        col: usize,
        /// Row of the first bad cell.
        row: usize,
        /// The value found.
        value: f32,
    },
    /// A channel weight is NaN or infinite.
    #[error("weight of channel {channel} is not finite ({value})")]
    NonFiniteWeight {
        /// Channel index.
        channel: usize,
        /// The value found.
        value: f32,
    },
    /// A prepared map was made by a matcher with another grid or rotation stack.
    #[error(
        "prepared map does not fit this matcher: prepared for {prepared_grid:?} with {prepared_rotations} rotations \
         (FFT {prepared_fft:?}), matcher has {grid:?} with {rotations} rotations (FFT {fft:?})"
    )]
    IncompatiblePrepared {
        /// Grid of the prepared map.
        prepared_grid: tlo2m_core::LocalGrid,
        /// Rotations of the prepared map.
        prepared_rotations: usize,
        /// FFT size (columns, rows) of the prepared map.
        prepared_fft: (usize, usize),
        /// Grid of the matcher.
        grid: tlo2m_core::LocalGrid,
        /// Rotations of the matcher.
        rotations: usize,
        /// FFT size of the matcher.
        fft: (usize, usize),
    },
    /// A failure inside the FFT library (a bug here, not bad input).
    #[error("internal FFT error: {reason}")]
    Internal {
        /// The library's message.
        reason: String,
    },
}
