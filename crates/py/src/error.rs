//! Rust errors as Python exceptions: the whole chain of causes as the message (as the CLI prints
//! it), `FileNotFoundError` where a file was missing, `OSError` for other I/O failures,
//! `ValueError` for everything the caller handed in wrong (a damaged map file, a scene without
//! faces, an unknown method) and `RuntimeError` where the run itself failed.

use pyo3::PyErr;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyValueError};
use std::error::Error;

/// What kind of failure an error is, for the exception it becomes.
#[derive(Clone, Copy)]
pub enum Kind {
    /// The caller's input: a file, a value.
    Input,
    /// The run.
    Run,
}

/// `err` with its causes, `outer: inner: innermost`.
pub fn chain(err: &(dyn Error + 'static)) -> String {
    let mut message = err.to_string();
    let mut source = err.source();
    while let Some(e) = source {
        let s = e.to_string();
        if !message.contains(&s) {
            message.push_str(": ");
            message.push_str(&s);
        }
        source = e.source();
    }
    message
}

/// The Python exception for `err`.
pub fn to_py(err: &(dyn Error + 'static), kind: Kind) -> PyErr {
    let message = chain(err);
    let mut source = Some(err);
    while let Some(e) = source {
        if let Some(io) = e.downcast_ref::<std::io::Error>() {
            return match io.kind() {
                std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
                _ => PyOSError::new_err(message),
            };
        }
        source = e.source();
    }
    match kind {
        Kind::Input => PyValueError::new_err(message),
        Kind::Run => PyRuntimeError::new_err(message),
    }
}

/// `ValueError(message)`.
pub fn value(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// Maps a `Result`'s error into a Python exception.
pub trait IntoPy<T> {
    /// As an input error (`ValueError`, or the I/O error's class).
    fn input(self) -> pyo3::PyResult<T>;
    /// As a failure of the run (`RuntimeError`, or the I/O error's class).
    fn run(self) -> pyo3::PyResult<T>;
}

impl<T, E: Error + 'static> IntoPy<T> for Result<T, E> {
    fn input(self) -> pyo3::PyResult<T> {
        self.map_err(|e| to_py(&e, Kind::Input))
    }
    fn run(self) -> pyo3::PyResult<T> {
        self.map_err(|e| to_py(&e, Kind::Run))
    }
}
