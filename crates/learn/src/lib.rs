//! The learned networks of tlo2m (paper §III-C), trained and run in Rust on the CPU with burn's
//! pure-Rust `flex` backend:
//! - **φ** ([`Phi`]): "is this place structurally unique?", a CNN binary classifier from the
//!   RGB-D panorama to the thresholded localizability `L(o_k)` of the paper's eq. 1
//!   ([`localizability`]), trained by [`train_phi`];
//! - **ψ** ([`Psi`]): a SimSiam encoder (backbone, projector and predictor MLPs, stop-gradient,
//!   symmetric negative cosine) whose embeddings give the feature similarity
//!   `S = (cos + 1) / 2` ([`Psi::similarity`]), trained by [`train_psi`].
//!
//! The networks ([`net`]) see the panorama as 4 planes (sRGB and range, [`input_planes`]) with
//! circular padding across the yaw seam and global average pooling, so that a yaw roll of the
//! panorama (a turn on the spot) barely changes their output. Weights are safetensors files
//! with the architecture in their metadata ([`Phi::load`], [`Psi::load`]); errors name the file.
//!
//! The localizability dataset's on-disk format is in [`dataset`]; making it needs the simulator
//! and lives in `tlo2m-eval` (this crate never depends on `tlo2m-sim`: the homing agent uses it).
//!
//! The shipped weights (`models/`, trained by `tlo2m train`; see `docs/models.md`) are compiled
//! in: [`Phi::shipped`] and [`Psi::shipped`] need no file at run time; [`Phi::load`] and
//! [`Psi::load`] read others.
//!
//! ```
//! use tlo2m_learn::{Phi, Psi};
//! # fn main() -> Result<(), tlo2m_learn::LearnError> {
//! let phi = Phi::shipped()?;
//! let psi = Psi::shipped()?;
//! let obs = tlo2m_sequence::Observation::blank(256, 64);
//! let p = phi.localizability(&obs)?; // probability in [0, 1]
//! let e = psi.embed(&obs)?;
//! assert!((Psi::similarity(&e, &e) - 1.0).abs() < 1e-5);
//! # let _ = p;
//! # Ok(())
//! # }
//! ```
#![deny(missing_docs)]

pub mod dataset;
mod error;
mod from_dataset;
mod input;
mod metrics;
mod model;
pub mod net;
mod train;

pub use dataset::{DatasetMasks, LabelSummary, localizability};
pub use error::{LearnError, Result};
pub use from_dataset::{SplitConfig, Trained, TrainingSet, train_phi_on, train_psi_on};
pub use input::{DEPTH_CLIP_M, INPUT_CHANNELS, input_planes, roll_columns};
pub use metrics::{BinaryMetrics, binary_metrics, roc_auc};
pub use model::{Embedding, Phi, Psi, cpu};
pub use net::NetConfig;
pub use train::{
    EpochLog, PhiExample, TrainConfig, embedding_spread, initial_models, phi_scores, psi_embeddings,
    train_phi, train_psi,
};

/// Where the shipped weights live, relative to the workspace root.
pub const DEFAULT_PHI_PATH: &str = "models/phi.safetensors";
/// Where the shipped weights of ψ live, relative to the workspace root.
pub const DEFAULT_PSI_PATH: &str = "models/psi.safetensors";
