//! Errors of building and converting object occupancy maps.

/// Errors of this crate; each says which input is wrong and how.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MappingError {
    /// Two buffers that describe the same image or grid have different lengths.
    #[error("{what}: expected {expected} values, found {found}")]
    SizeMismatch {
        /// Which buffer.
        what: &'static str,
        /// The length its geometry implies.
        expected: usize,
        /// Its actual length.
        found: usize,
    },
    /// An [`O2mConfig`](crate::O2mConfig) (or a camera mount) that cannot describe a map.
    #[error("invalid configuration: {0}")]
    InvalidConfig(String),
    /// A transform or camera parameter that is NaN or infinite.
    #[error("{what} is not finite")]
    NotFinite {
        /// Which value.
        what: &'static str,
    },
    /// A quantised map whose bytes cannot be decoded.
    #[error("quantised O2M: {0}")]
    Decode(String),
}

/// Result alias of this crate.
pub type Result<T, E = MappingError> = std::result::Result<T, E>;
