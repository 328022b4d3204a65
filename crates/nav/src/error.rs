//! Errors of the navigation crate.

use std::path::PathBuf;

/// Errors of map files and navigation.
#[derive(Debug, thiserror::Error)]
pub enum NavError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A map file is not one, is damaged, or is of an unsupported version.
    #[error("{path}: {message}")]
    MapFile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// Result alias of this crate.
pub type Result<T, E = NavError> = std::result::Result<T, E>;
