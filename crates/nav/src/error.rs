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
    #[error("{path}: {source}")]
    MapFile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        #[source]
        source: MapFormatError,
    },
    /// Settings that cannot work.
    #[error("invalid settings: {0}")]
    Config(String),
    /// A map could not be built or matched (the mapping or matching crate's message).
    #[error("{0}")]
    Map(String),
    /// A recording could not be read, or its depth is not at the scale of rooms.
    #[error(transparent)]
    Sequence(#[from] tlo2m_sequence::SequenceError),
    /// A size past the memory budget ([`tlo2m_core::budget`]).
    #[error(transparent)]
    OverBudget(#[from] tlo2m_core::budget::OverBudget),
    /// One frame of a recording could not be mapped (or segmented).
    #[error("{path}: frame {frame}")]
    Frame {
        /// The recording's folder.
        path: PathBuf,
        /// The frame's index.
        frame: usize,
        /// What went wrong.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

impl NavError {
    /// Wraps an error of the mapping or matching crates.
    pub(crate) fn mapping(e: impl std::fmt::Display) -> Self {
        NavError::Map(e.to_string())
    }

    /// Names the recording and frame an error happened at.
    pub(crate) fn at_frame(
        path: &std::path::Path,
        frame: usize,
        source: impl Into<Box<dyn std::error::Error + Send + Sync>>,
    ) -> Self {
        NavError::Frame { path: path.to_path_buf(), frame, source: source.into() }
    }
}

/// Why bytes are not a map file, or a memory cannot be encoded as one.
#[derive(Debug, thiserror::Error)]
pub enum MapFormatError {
    /// The body could not be encoded.
    #[error("cannot encode the map: {0}")]
    Encode(#[source] rmp_serde::encode::Error),
    /// No `TLO2MMAP` header.
    #[error("not a tlo2m map file (no TLO2MMAP header)")]
    NoHeader,
    /// A format version this build does not read.
    #[error("format version {version} is not supported (this build reads 1 to {max_version})")]
    Version {
        /// The file's version.
        version: u32,
        /// The newest this build reads.
        max_version: u32,
    },
    /// The body is not as long as the header says.
    #[error("truncated or padded: the header announces {announced} body bytes, the file has {have}")]
    Length {
        /// Body bytes the header announces.
        announced: u64,
        /// Body bytes the file has.
        have: u64,
    },
    /// The body's CRC-32 is not the header's.
    #[error("checksum mismatch: the file is damaged")]
    Checksum,
    /// The body does not decode.
    #[error("unreadable map body: {}", tlo2m_sequence::one_line(.0))]
    Body(#[source] rmp_serde::decode::Error),
    /// A node's map does not decode.
    #[error("node {node}: {message}")]
    Node {
        /// The node.
        node: usize,
        /// What is wrong with its map.
        message: String,
    },
    /// The body decodes but does not hold together (an edge to a missing node, actions without
    /// bumper flags).
    #[error("{0}")]
    Inconsistent(String),
}

/// Result alias of this crate.
pub type Result<T, E = NavError> = std::result::Result<T, E>;
