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
//! - [`TumSequence`]: TUM RGB-D folders (`rgb.txt`, `depth.txt`, 16-bit depth PNGs) read as
//!   [`PinholeObservation`]s, with optional masks and odometry from a poses file the caller names
//!   (see its docs: association, depth factor, intrinsics presets, pose conventions).
//! - [`TumWriter`], [`export_tum`]: TUM layout folders written frame by frame, and native sequences
//!   exported as pinhole views cut from their panoramas ([`pinhole_from_panorama`]).
//! - [`AnySequence`]: a folder of either kind, detected by its files ([`SequenceKind::detect`]).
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

mod any;
mod depth_bounds;
mod depth_check;
mod error;
mod io;
mod observation;
mod pinhole;
mod preview;
mod rig;
mod sequence;
mod staged;
mod tum;
mod tum_export;

pub use any::{AnySequence, FrameImage, SequenceFrame, SequenceKind};
pub use depth_check::{DepthScaleCheck, MAX_MEDIAN_DEPTH_M, MIN_MEDIAN_DEPTH_M};

pub use error::{EXCERPT_CHARS, MESSAGE_CHARS, SequenceError, excerpt, one_line};
pub use io::{
    MAX_INPUT_BYTES, read_input, read_input_to_string, read_png_gray8, read_png_rgb8, read_png_u16,
    write_atomically, write_png_gray8, write_png_rgb8, write_png_u16,
};
pub use observation::{Observation, depth_m_from_mm, depth_mm_from_m};
pub use pinhole::{PinholeCameraInfo, PinholeObservation, pinhole_from_panorama};
pub use rig::{MAX_RIG_CAMERAS, PinholeRig};
pub use sequence::{
    CameraInfo, FORMAT_NAME, FORMAT_VERSION, SequenceInfo, SequenceReader, SequenceWriter, StepRecord,
    is_frame_file,
};
pub use staged::replace_folder_when_done;
pub use tum::{
    Axis, CAMERA_FILE, CAMERA_FILE_FORMAT, CameraAxes, DEFAULT_CAMERA_HEIGHT_M, PoseConvention,
    TUM_DEPTH_FACTOR, TUM_MAX_DIFFERENCE_S, TumCameraFile, TumEntry, TumFrame, TumIntrinsics, TumOptions,
    TumPose, TumPreset, TumSequence, associate, is_tum_dir, nearest_within, parse_tum_list,
    parse_tum_trajectory, read_camera_file, read_tum_list, read_tum_trajectory, tum_trajectory_text,
};
pub use tum_export::{
    ExportViews, TumExport, TumExportOptions, TumWriter, ViewSource, depth_units_from_m, export_tum,
    export_tum_reporting, export_tum_with,
};
