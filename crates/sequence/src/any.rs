//! A sequence of either kind, native (panoramas) or TUM RGB-D (pinhole), behind one API: what a
//! command that takes `--seq DIR` opens.

use crate::error::{Result, SequenceError};
use crate::observation::Observation;
use crate::pinhole::{PinholeCameraInfo, PinholeObservation};
use crate::sequence::{CameraInfo, SequenceReader, StepRecord};
use crate::tum::{TumOptions, TumSequence, is_tum_dir};
use std::path::Path;
use tlo2m_core::Se2;

/// Which layout a folder has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SequenceKind {
    /// tlo2m's panoramic layout (`sequence.json`).
    Native,
    /// TUM RGB-D (`rgb.txt` and `depth.txt`).
    Tum,
}

impl SequenceKind {
    /// Decides a folder's layout: native if it has `sequence.json` (even if it also has TUM lists),
    /// else TUM if it has both `rgb.txt` and `depth.txt`; otherwise an error that says what is
    /// missing.
    pub fn detect(dir: &Path) -> Result<Self> {
        let err = |m: &str| Err(SequenceError::Format { path: dir.to_path_buf(), message: m.into() });
        if !dir.is_dir() {
            return err("no such sequence folder");
        }
        if dir.join("sequence.json").is_file() {
            return Ok(SequenceKind::Native);
        }
        if is_tum_dir(dir) {
            return Ok(SequenceKind::Tum);
        }
        match (dir.join("rgb.txt").is_file(), dir.join("depth.txt").is_file()) {
            (true, false) => err("has rgb.txt but no depth.txt: an incomplete TUM RGB-D sequence"),
            (false, true) => err("has depth.txt but no rgb.txt: an incomplete TUM RGB-D sequence"),
            _ => {
                err("neither a tlo2m sequence (no sequence.json; an incomplete recording?) nor a TUM RGB-D \
                 sequence (no rgb.txt and depth.txt)")
            }
        }
    }

    /// `native` or `tum`.
    pub fn name(self) -> &'static str {
        match self {
            SequenceKind::Native => "native",
            SequenceKind::Tum => "tum",
        }
    }
}

/// The images of one frame.
#[derive(Clone, Debug, PartialEq)]
pub enum FrameImage {
    /// A panorama of a native sequence (range depth, masks always present).
    Panorama {
        /// The images.
        obs: Observation,
        /// The sequence's camera.
        camera: CameraInfo,
    },
    /// A pinhole image of a TUM sequence (z-depth, masks optional).
    Pinhole {
        /// The images.
        obs: PinholeObservation,
        /// The sequence's camera.
        camera: PinholeCameraInfo,
    },
}

/// One frame of a sequence of either kind.
#[derive(Clone, Debug, PartialEq)]
pub struct SequenceFrame {
    /// Index in the sequence.
    pub index: usize,
    /// Seconds (native: `index · frame_interval_s`; TUM: the RGB image's timestamp).
    pub timestamp_s: f64,
    /// The agent's odometry at this frame (native: dead reckoning from the commanded actions;
    /// TUM: the poses file the caller named, if any and close enough in time).
    pub odometry: Option<Se2>,
    /// The images.
    pub image: FrameImage,
}

#[derive(Clone, Debug)]
enum Inner {
    Native { reader: SequenceReader, odometry: Vec<Se2> },
    Tum(TumSequence),
}

/// A sequence folder of either kind, opened.
///
/// ```no_run
/// use tlo2m_sequence::{AnySequence, FrameImage};
/// let seq = AnySequence::open(std::path::Path::new("recordings/walk"))?;
/// for k in 0..seq.len() {
///     let frame = seq.frame(k)?;
///     match frame.image {
///         FrameImage::Panorama { obs, camera } => { /* PanoramaView::from_observation(&obs, &camera) */ }
///         FrameImage::Pinhole { obs, camera } => { /* PinholeView::from_observation(&obs, &camera) */ }
///     }
/// }
/// # Ok::<(), tlo2m_sequence::SequenceError>(())
/// ```
#[derive(Clone, Debug)]
pub struct AnySequence {
    inner: Inner,
}

impl AnySequence {
    /// Opens `dir` as whichever kind it is ([`SequenceKind::detect`]), a TUM folder with default
    /// [`TumOptions`] (no poses: no odometry).
    pub fn open(dir: &Path) -> Result<Self> {
        Self::open_with(dir, &TumOptions::default())
    }

    /// Opens `dir`, a TUM folder with `tum` (a native folder ignores them).
    pub fn open_with(dir: &Path, tum: &TumOptions) -> Result<Self> {
        let inner = match SequenceKind::detect(dir)? {
            SequenceKind::Native => {
                let reader = SequenceReader::open(dir)?;
                let odometry = reader.dead_reckoned_poses();
                Inner::Native { reader, odometry }
            }
            SequenceKind::Tum => Inner::Tum(TumSequence::open(dir, tum)?),
        };
        Ok(Self { inner })
    }

    /// The kind.
    pub fn kind(&self) -> SequenceKind {
        match self.inner {
            Inner::Native { .. } => SequenceKind::Native,
            Inner::Tum(_) => SequenceKind::Tum,
        }
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        match &self.inner {
            Inner::Native { reader, .. } => reader.len(),
            Inner::Tum(t) => t.len(),
        }
    }

    /// True without frames.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The native reader, for what only native sequences have (commanded actions, the bumper).
    pub fn as_native(&self) -> Option<&SequenceReader> {
        match &self.inner {
            Inner::Native { reader, .. } => Some(reader),
            Inner::Tum(_) => None,
        }
    }

    /// The TUM sequence, for what only TUM sequences have (timestamps of both images, SE(3) poses).
    pub fn as_tum(&self) -> Option<&TumSequence> {
        match &self.inner {
            Inner::Native { .. } => None,
            Inner::Tum(t) => Some(t),
        }
    }

    /// The commanded actions and bumper flags of a native sequence; `None` for TUM.
    pub fn steps(&self) -> Option<&[StepRecord]> {
        self.as_native().map(|r| r.steps())
    }

    /// Every frame's odometry (see [`SequenceFrame::odometry`]), without reading images.
    pub fn odometry(&self) -> Vec<Option<Se2>> {
        match &self.inner {
            Inner::Native { odometry, .. } => odometry.iter().copied().map(Some).collect(),
            Inner::Tum(t) => t.frames().iter().map(|f| f.odometry()).collect(),
        }
    }

    /// Reads frame `k`.
    pub fn frame(&self, k: usize) -> Result<SequenceFrame> {
        match &self.inner {
            Inner::Native { reader, odometry } => {
                let obs = reader.frame(k)?;
                Ok(SequenceFrame {
                    index: k,
                    timestamp_s: k as f64 * reader.info().frame_interval_s,
                    odometry: odometry.get(k).copied(),
                    image: FrameImage::Panorama { obs, camera: reader.info().camera },
                })
            }
            Inner::Tum(t) => {
                let obs = t.frame(k)?;
                let f = &t.frames()[k];
                Ok(SequenceFrame {
                    index: k,
                    timestamp_s: f.timestamp_s(),
                    odometry: f.odometry(),
                    image: FrameImage::Pinhole { obs, camera: *t.camera() },
                })
            }
        }
    }
}
