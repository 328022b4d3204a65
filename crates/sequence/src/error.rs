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
}

/// Result alias of this crate.
pub type Result<T, E = SequenceError> = std::result::Result<T, E>;
