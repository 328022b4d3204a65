//! What the agent observes, and how a walk is stored on disk.
//!
//! - [`Observation`]: one panorama: sRGB, range depth in metres, per-pixel class ids.
//! - [`SequenceWriter`] / [`SequenceReader`]: the native sequence format, one folder:
//!
//! ```text
//! DIR/sequence.json      format, version, camera, frame count, free-form source info
//! DIR/actions.txt        one line per frame: index, commanded action after it, bumper before it
//! DIR/rgb/000000.png     8-bit sRGB
//! DIR/depth/000000.png   16-bit range in millimetres (0 = no return)
//! DIR/semantic/000000.png 8-bit class id (0 none, 1..14 in the paper's order)
//! ```
//!
//! Ground truth (the simulator writes a TUM-style `groundtruth.txt` beside these) is deliberately
//! not read by this crate: the homing agent sees only what is here. Every file is written to a
//! temporary name and renamed, and `sequence.json` is written last, so a folder without it is an
//! incomplete recording and is refused.
//!
//! ```
//! use tlo2m_sequence::{Observation, depth_mm_from_m, depth_m_from_mm};
//! assert_eq!(depth_mm_from_m(1.2345), 1235);
//! assert_eq!(depth_m_from_mm(0), 0.0);
//! let obs = Observation::blank(4, 2);
//! assert_eq!(obs.depth_m.len(), 8);
//! ```
#![deny(missing_docs)]

mod error;
mod io;
mod observation;
mod sequence;

pub use error::SequenceError;
pub use io::{
    crc32, read_png_gray8, read_png_rgb8, read_png_u16, write_atomically, write_png_gray8, write_png_rgb8,
    write_png_u16,
};
pub use observation::{Observation, depth_m_from_mm, depth_mm_from_m};
pub use sequence::{
    CameraInfo, FORMAT_NAME, FORMAT_VERSION, SequenceInfo, SequenceReader, SequenceWriter, StepRecord,
};
