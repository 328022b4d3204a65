//! Errors of the evaluations, each naming the file, folder or scene it is about.

use std::path::PathBuf;

/// Errors of the evaluations.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// A file or folder could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A file is not what it should be (malformed JSON, a wrong kind of file).
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the line where there is one.
        message: String,
    },
    /// Settings that cannot work.
    #[error("{0}")]
    Invalid(String),
    /// An episode could not run.
    #[error(transparent)]
    Homing(#[from] crate::homing::HomingError),
    /// The shards of a benchmark do not make one.
    #[error("cannot merge the shards: {0}")]
    Merge(#[from] crate::bench::MergeError),
    /// A map could not be built, drawn or read (the navigation crate's error).
    #[error(transparent)]
    Nav(#[from] tlo2m_nav::NavError),
    /// A file could not be written (the sequence crate's writers).
    #[error(transparent)]
    Sequence(#[from] tlo2m_sequence::SequenceError),
    /// A scene could not be loaded, or the simulator could not run it.
    #[error(transparent)]
    Sim(#[from] tlo2m_sim::SimError),
    /// A network or a dataset file failed (the learning crate's error).
    #[error(transparent)]
    Learn(#[from] tlo2m_learn::LearnError),
    /// An O2M could not be built (the mapping crate's error).
    #[error(transparent)]
    Mapping(#[from] tlo2m_mapping::MappingError),
    /// Maps could not be matched (the matching crate's error).
    #[error(transparent)]
    Matching(#[from] tlo2m_matching::MatchError),
    /// A map file could not be encoded or decoded.
    #[error(transparent)]
    MapFormat(#[from] tlo2m_nav::MapFormatError),
    /// The worker threads could not start.
    #[error("cannot start the worker threads: {0}")]
    Threads(#[from] rayon::ThreadPoolBuildError),
    /// A report could not be written as JSON.
    #[error("JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// Anything else that failed; the message names it.
    #[error("{0}")]
    Failed(String),
}

impl EvalError {
    /// An I/O error on `path`.
    pub(crate) fn io(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> Self + '_ {
        move |source| EvalError::Io { path: path.to_path_buf(), source }
    }
}
