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
    /// Settings that cannot work.
    #[error("invalid settings: {0}")]
    Config(String),
    /// A map could not be built or matched (the mapping or matching crate's message).
    #[error("{0}")]
    Map(String),
}

impl NavError {
    /// Wraps an error of the mapping or matching crates.
    pub(crate) fn mapping(e: impl std::fmt::Display) -> Self {
        NavError::Map(e.to_string())
    }
}

/// Result alias of this crate.
pub type Result<T, E = NavError> = std::result::Result<T, E>;
