//! Errors of reading and writing observations and sequences.

use std::path::PathBuf;

/// Errors of this crate; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum SequenceError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// An image could not be decoded, or has the wrong size or pixel type.
    #[error("{path}: {message}")]
    Image {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A sequence file is missing, malformed or inconsistent.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A line of a text file (a TUM `rgb.txt`, `depth.txt` or trajectory) is malformed or out of
    /// order, or names a file that is missing.
    #[error("{path}:{line}: {message}")]
    Line {
        /// The text file.
        path: PathBuf,
        /// The line, counted from 1.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The median depth of a recording's frames is not that of rooms seen by a robot (see
    /// [`crate::DepthScaleCheck`]): most likely its depth scale is wrong.
    #[error(
        "{path}: the median depth of its {frames} frames is {median} m, outside the \
         {min}–{max} m of rooms seen by a robot: is the depth scale right? {hint}",
        median = metres(*median_m),
        min = crate::depth_bounds::MIN_MEDIAN_DEPTH_M,
        max = crate::depth_bounds::MAX_MEDIAN_DEPTH_M
    )]
    ImplausibleDepth {
        /// The recording.
        path: PathBuf,
        /// The median valid depth, metres.
        median_m: f32,
        /// Frames checked.
        frames: usize,
        /// How the recording's depth scale was chosen (what to change).
        hint: String,
    },
    /// None of a recording's frames has a valid depth pixel.
    #[error("{path}: none of its {frames} frames has a valid depth pixel (all 0 or not finite)")]
    NoDepth {
        /// The recording.
        path: PathBuf,
        /// Frames checked.
        frames: usize,
    },
    /// A file listed at a line of a text file cannot be used (the source names the file).
    #[error("{list}:{line}: {source}")]
    Listed {
        /// The list (`rgb.txt`, `depth.txt`).
        list: PathBuf,
        /// The line of the list, counted from 1.
        line: usize,
        /// What is wrong with the listed file.
        #[source]
        source: Box<SequenceError>,
    },
}

/// A depth for a message: three decimals, or three significant digits in scientific notation
/// when that would print 0.000 or a long number.
fn metres(m: f32) -> String {
    if (0.01..1000.0).contains(&m) { format!("{m:.3}") } else { format!("{m:.2e}") }
}

/// Result alias of this crate.
pub type Result<T, E = SequenceError> = std::result::Result<T, E>;
