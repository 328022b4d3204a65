//! TUM RGB-D sequences: reading (see [`TumSequence`] for the layout and the conventions), the
//! list and trajectory formats, association, intrinsics presets and pose conventions.
//!
//! - `conventions`: intrinsics presets, pose conventions, the depth factor and [`TumOptions`].
//! - `format`: the list and trajectory text formats ([`parse_tum_list`], [`parse_tum_trajectory`]).
//! - `association`: pairing timestamps ([`associate`], [`nearest_within`]).
//! - `camera_file`: `camera.json` ([`TumCameraFile`]).
//! - `reader`: [`TumSequence`] and its frames.

mod association;
mod camera_file;
mod conventions;
mod format;
mod reader;

#[cfg(test)]
mod folder_tests;
#[cfg(test)]
mod tests;

pub use association::{associate, nearest_within};
pub use camera_file::{CAMERA_FILE, CAMERA_FILE_FORMAT, TumCameraFile, read_camera_file};
pub use conventions::{
    Axis, CameraAxes, DEFAULT_CAMERA_HEIGHT_M, PoseConvention, TUM_DEPTH_FACTOR, TUM_MAX_DIFFERENCE_S,
    TumIntrinsics, TumOptions, TumPreset,
};
pub use format::{
    TumEntry, TumPose, parse_tum_list, parse_tum_trajectory, read_tum_list, read_tum_trajectory,
    tum_trajectory_text,
};
pub use reader::{TumFrame, TumSequence, is_tum_dir};
