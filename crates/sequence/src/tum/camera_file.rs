//! `camera.json`, the camera file of a TUM layout folder: the intrinsics, mount and depth factor
//! that [`crate::TumWriter`] records beside the images, and the masks folder if there is one.

use crate::error::{Result, SequenceError};
use crate::pinhole::PinholeCameraInfo;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Name of the camera file [`crate::TumWriter`] writes and
/// [`TumIntrinsics::Auto`](crate::TumIntrinsics::Auto) reads.
pub const CAMERA_FILE: &str = "camera.json";
/// `format` of [`TumCameraFile`].
pub const CAMERA_FILE_FORMAT: &str = "tlo2m-tum-camera";

/// Contents of `camera.json` (written by [`crate::TumWriter`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TumCameraFile {
    /// Always [`CAMERA_FILE_FORMAT`].
    pub format: String,
    /// Version of the layout (1).
    pub version: u32,
    /// The camera.
    pub camera: PinholeCameraInfo,
    /// The masks folder, relative to the sequence folder, if the sequence has masks.
    #[serde(default)]
    pub masks: Option<String>,
    /// Free-form description of where the sequence came from.
    #[serde(default)]
    pub source: serde_json::Value,
}

/// Reads `DIR/camera.json` if there is one.
pub fn read_camera_file(dir: &Path) -> Result<Option<TumCameraFile>> {
    let path = dir.join(CAMERA_FILE);
    let bytes = match crate::read_input(&path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => return Err(SequenceError::Io { path, source }),
    };
    let file: TumCameraFile = serde_json::from_slice(&bytes).map_err(|e| SequenceError::Format {
        path: path.clone(),
        message: format!("malformed: {}", crate::one_line(e)),
    })?;
    if file.format != CAMERA_FILE_FORMAT || file.version > 1 {
        return Err(SequenceError::Format {
            path,
            message: format!(
                "format {} version {}, expected {CAMERA_FILE_FORMAT:?} version 1",
                crate::excerpt(&file.format),
                file.version
            ),
        });
    }
    Ok(Some(file))
}

impl crate::TumOptions {
    /// Sets the camera from a command line's `--camera`: a preset name (`fr1`, `fr2`, `fr3`,
    /// `ros`), a `camera.json` as [`crate::TumWriter`] writes (its intrinsics, pitch and — unless
    /// one is set already — height), or a JSON file of bare intrinsics
    /// (`{"width":…,"height":…,"fx":…,"fy":…,"cx":…,"cy":…}`).
    pub fn set_camera(&mut self, spec: &str) -> Result<()> {
        if let Some(p) = crate::TumPreset::from_name(spec) {
            self.intrinsics = crate::TumIntrinsics::Preset(p);
            return Ok(());
        }
        let path = Path::new(spec);
        if !spec.ends_with(".json") {
            return Err(SequenceError::Format {
                path: path.to_path_buf(),
                message: "expected fr1, fr2, fr3, ros or a .json file".into(),
            });
        }
        let bytes = crate::read_input(path)
            .map_err(|source| SequenceError::Io { path: path.to_path_buf(), source })?;
        if let Ok(f) = serde_json::from_slice::<TumCameraFile>(&bytes) {
            self.intrinsics = crate::TumIntrinsics::Explicit(f.camera.pinhole);
            self.camera_height_m = self.camera_height_m.or(Some(f.camera.height_m));
            self.pitch_rad = Some(f.camera.pitch_rad);
        } else {
            let p =
                serde_json::from_slice::<tlo2m_core::Pinhole>(&bytes).map_err(|e| SequenceError::Format {
                    path: path.to_path_buf(),
                    message: format!(
                        "neither a camera.json nor width/height/fx/fy/cx/cy: {}",
                        crate::one_line(e)
                    ),
                })?;
            self.intrinsics = crate::TumIntrinsics::Explicit(p);
        }
        Ok(())
    }
}
