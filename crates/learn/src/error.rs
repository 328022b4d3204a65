//! The crate's one error type.

use std::path::PathBuf;

/// What can go wrong when loading, training or running the networks, or reading a dataset.
/// Every variant names the file (or the input) involved.
#[derive(Debug, thiserror::Error)]
pub enum LearnError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A file is not what it claims to be (bad magic, truncated, bad header, wrong format).
    #[error("{path}: {reason}")]
    Format {
        /// The file (`<memory>` for bytes).
        path: PathBuf,
        /// What is wrong, in words.
        reason: String,
    },
    /// A weights file holds a tensor of the wrong shape, or lacks one.
    #[error("{path}: tensor {tensor}: {reason}")]
    Tensor {
        /// The file.
        path: PathBuf,
        /// The tensor's name.
        tensor: String,
        /// What is wrong (expected and found shapes, or missing).
        reason: String,
    },
    /// An input does not fit the network or the training setup.
    #[error("invalid input: {0}")]
    Input(String),
    /// Training diverged: a step's loss is not finite, so the weights no longer are.
    #[error(
        "training diverged at epoch {epoch}, step {step}: the loss is {loss} (a lower --lr, or another --seed); no model written"
    )]
    Diverged {
        /// The epoch, from 1.
        epoch: usize,
        /// The step, from 1, over all epochs.
        step: usize,
        /// The loss of that step.
        loss: f64,
    },
    /// A dataset folder does not match what was asked of it.
    #[error("{path}: {reason}")]
    Dataset {
        /// The folder or file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
}

impl LearnError {
    pub(crate) fn format(path: impl Into<PathBuf>, reason: impl Into<String>) -> Self {
        Self::Format { path: path.into(), reason: reason.into() }
    }

    pub(crate) fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> Self {
        let path = path.into();
        move |source| Self::Io { path, source }
    }
}

/// The crate's result type.
pub type Result<T, E = LearnError> = std::result::Result<T, E>;
