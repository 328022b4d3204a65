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
    /// A scene, map, matcher or network failed; the message names it.
    #[error("{0}")]
    Failed(String),
}

impl EvalError {
    /// Carries another crate's error as its message.
    pub(crate) fn failed(e: impl std::fmt::Display) -> Self {
        EvalError::Failed(e.to_string())
    }

    /// An I/O error on `path`.
    pub(crate) fn io(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> Self + '_ {
        move |source| EvalError::Io { path: path.to_path_buf(), source }
    }
}
