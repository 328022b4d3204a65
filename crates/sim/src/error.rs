//! The simulator's error type. Every variant names the input it is about.

use std::path::PathBuf;

/// Errors of scene loading, validation and simulation set-up.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A scene file could be read but not understood.
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// A scene (built or loaded) is unusable.
    #[error("scene {scene}: {message}")]
    InvalidScene {
        /// Scene name or path.
        scene: String,
        /// What is wrong with it.
        message: String,
    },
    /// A scene name that is neither a built-in scene nor an existing file.
    #[error(
        "unknown scene {0:?}: expected house:train/0..19, house:test/0..11, house:seed/N, sh3d:NAME[@LEVEL], or a path to an .obj, .gltf, .glb, .sh3d or Home.xml file"
    )]
    UnknownScene(String),
    /// A recording could not be written (the sequence crate's error, naming the file).
    #[error(transparent)]
    Sequence(#[from] tlo2m_sequence::SequenceError),
    /// A setting out of its range.
    #[error("{name} = {value}: {message}")]
    Setting {
        /// The setting.
        name: &'static str,
        /// Its value, as given.
        value: String,
        /// The range it must be in.
        message: &'static str,
    },
    /// A list of scenes that names none.
    #[error("scene list {spec:?}: {message}")]
    SceneList {
        /// The list as written.
        spec: String,
        /// What is wrong with it.
        message: String,
    },
    /// A pose the agent cannot stand at.
    #[error("pose ({x_m:.3}, {z_m:.3}) is not navigable in scene {scene}: {reason}")]
    NotNavigable {
        /// Scene name.
        scene: String,
        /// World X, metres.
        x_m: f64,
        /// World Z, metres.
        z_m: f64,
        /// Why (inside an obstacle, off the floor, outside the scene).
        reason: String,
    },
    /// Episode generation failed to find a valid episode.
    #[error("scene {scene}: {message}")]
    Episode {
        /// Scene name.
        scene: String,
        /// What failed.
        message: String,
    },
}

/// Result alias of this crate.
pub type Result<T, E = SimError> = std::result::Result<T, E>;
