//! The conventions a TUM RGB-D folder is read with: TUM's published intrinsics presets and where
//! a sequence's intrinsics come from, the axes of a poses file and how its poses become tlo2m's
//! frames, the depth factor and time tolerances, and the options of
//! [`TumSequence::open`](crate::TumSequence::open) that gather them.

use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use tlo2m_core::{DQuat, DVec3, Pinhole, Se3};

/// TUM's depth factor: depth PNG units per metre.
pub const TUM_DEPTH_FACTOR: f64 = 5000.0;
/// The default largest time difference of an associated pair, seconds (`associate.py`'s default).
pub const TUM_MAX_DIFFERENCE_S: f64 = 0.02;
/// Camera height assumed when neither the options nor a `camera.json` give one: the protocol's
/// 0.88 m. TUM sequences are hand-held or on a robot, and their floor is not recorded.
pub const DEFAULT_CAMERA_HEIGHT_M: f32 = 0.88;

/// One of TUM's published calibrations (see the module docs for the values and their source).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TumPreset {
    /// The ROS default, 525 / 525 / 319.5 / 239.5, which TUM recommends for every sequence.
    Ros,
    /// Freiburg 1 RGB camera.
    Fr1,
    /// Freiburg 2 RGB camera.
    Fr2,
    /// Freiburg 3 RGB camera (undistorted images).
    Fr3,
}

impl TumPreset {
    /// All presets.
    pub const ALL: [TumPreset; 4] = [TumPreset::Ros, TumPreset::Fr1, TumPreset::Fr2, TumPreset::Fr3];

    /// The intrinsics, 640 × 480.
    pub fn pinhole(self) -> Pinhole {
        let (fx, fy, cx, cy) = match self {
            TumPreset::Ros => (525.0, 525.0, 319.5, 239.5),
            TumPreset::Fr1 => (517.3, 516.5, 318.6, 255.3),
            TumPreset::Fr2 => (520.9, 521.0, 325.1, 249.7),
            TumPreset::Fr3 => (535.4, 539.2, 320.1, 247.6),
        };
        Pinhole { width: 640, height: 480, fx, fy, cx, cy }
    }

    /// Short name: `ros`, `fr1`, `fr2`, `fr3`.
    pub fn name(self) -> &'static str {
        match self {
            TumPreset::Ros => "ros",
            TumPreset::Fr1 => "fr1",
            TumPreset::Fr2 => "fr2",
            TumPreset::Fr3 => "fr3",
        }
    }

    /// Parses a short name, or `freiburg1`…`freiburg3` (any case).
    pub fn from_name(name: &str) -> Option<Self> {
        let n = name.trim().to_ascii_lowercase();
        let n = n.strip_prefix("freiburg").map(|k| format!("fr{k}")).unwrap_or(n);
        Self::ALL.into_iter().find(|p| p.name() == n)
    }

    /// The preset a TUM folder name implies (`rgbd_dataset_freiburg2_desk` → fr2), if any.
    pub fn from_dataset_name(name: &str) -> Option<Self> {
        let n = name.to_ascii_lowercase();
        [("freiburg1", TumPreset::Fr1), ("freiburg2", TumPreset::Fr2), ("freiburg3", TumPreset::Fr3)]
            .into_iter()
            .find(|(k, _)| n.contains(k))
            .map(|(_, p)| p)
    }
}

/// Where a TUM sequence's intrinsics come from.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum TumIntrinsics {
    /// `camera.json` in the folder if there is one, else the preset of the folder's name, else
    /// [`TumPreset::Ros`].
    #[default]
    Auto,
    /// A named preset.
    Preset(TumPreset),
    /// Given by the caller.
    Explicit(Pinhole),
}

/// A world axis of a poses file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[allow(missing_docs)]
pub enum Axis {
    PosX,
    NegX,
    PosY,
    NegY,
    #[default]
    PosZ,
    NegZ,
}

impl Axis {
    /// The unit vector.
    pub fn vector(self) -> DVec3 {
        match self {
            Axis::PosX => DVec3::X,
            Axis::NegX => DVec3::NEG_X,
            Axis::PosY => DVec3::Y,
            Axis::NegY => DVec3::NEG_Y,
            Axis::PosZ => DVec3::Z,
            Axis::NegZ => DVec3::NEG_Z,
        }
    }

    /// Parses `x`, `+x`, `-x`, … (any case).
    pub fn from_name(name: &str) -> Option<Self> {
        let n = name.trim().to_ascii_lowercase();
        Some(match n.as_str() {
            "x" | "+x" => Axis::PosX,
            "-x" => Axis::NegX,
            "y" | "+y" => Axis::PosY,
            "-y" => Axis::NegY,
            "z" | "+z" => Axis::PosZ,
            "-z" => Axis::NegZ,
            _ => return None,
        })
    }
}

/// The axes a poses file gives the camera.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum CameraAxes {
    /// TUM's (and OpenCV's) optical frame: x right, y down, z forward.
    #[default]
    Optical,
    /// tlo2m's camera frame: x right, y up, looking along −z (the simulator's `groundtruth.txt`).
    Tlo2m,
}

/// How to read a poses file's frames: which of its world axes is up, and its camera's axes.
/// The default is TUM's convention (world +Z up, as in the benchmark's motion-capture frame;
/// optical camera axes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct PoseConvention {
    /// The file's world axis that points up (against gravity).
    pub up: Axis,
    /// The camera axes of the file's poses.
    pub camera: CameraAxes,
}

impl PoseConvention {
    /// tlo2m's own convention (world +Y up, tlo2m camera axes): the simulator's trajectories.
    pub const TLO2M: PoseConvention = PoseConvention { up: Axis::PosY, camera: CameraAxes::Tlo2m };

    /// The rotation taking the file's world into tlo2m's (its up axis onto +Y; the least rotation
    /// that does, a half turn about X for −Y).
    fn world_rotation(&self) -> DQuat {
        match self.up {
            Axis::NegY => DQuat::from_rotation_x(std::f64::consts::PI),
            up => DQuat::from_rotation_arc(up.vector(), DVec3::Y),
        }
    }

    /// The rotation taking tlo2m camera axes into the file's camera axes.
    fn camera_rotation(&self) -> DQuat {
        match self.camera {
            // (x, y, z)_tlo2m = (x, −y, −z)_optical: a half turn about X.
            CameraAxes::Optical => DQuat::from_rotation_x(std::f64::consts::PI),
            CameraAxes::Tlo2m => DQuat::IDENTITY,
        }
    }

    /// A pose of the file (file world from file camera) as tlo2m's world from camera.
    pub fn to_tlo2m(&self, file_world_from_camera: &Se3) -> Se3 {
        let w = Se3::new(self.world_rotation(), DVec3::ZERO);
        let c = Se3::new(self.camera_rotation(), DVec3::ZERO);
        w.compose(file_world_from_camera).compose(&c)
    }

    /// The inverse of [`PoseConvention::to_tlo2m`].
    pub fn from_tlo2m(&self, world_from_camera: &Se3) -> Se3 {
        let w = Se3::new(self.world_rotation(), DVec3::ZERO);
        let c = Se3::new(self.camera_rotation(), DVec3::ZERO);
        w.inverse().compose(world_from_camera).compose(&c.inverse())
    }
}

/// Settings of [`TumSequence::open`](crate::TumSequence::open). `Default` is TUM's conventions
/// without poses or masks.
#[derive(Clone, Debug, PartialEq)]
pub struct TumOptions {
    /// Intrinsics.
    pub intrinsics: TumIntrinsics,
    /// Depth PNG units per metre; `None`: `camera.json`'s, else [`TUM_DEPTH_FACTOR`].
    pub depth_factor: Option<f64>,
    /// Largest time difference of an RGB–depth pair, seconds.
    pub max_difference_s: f64,
    /// A TUM trajectory file giving the odometry; `None`: no odometry.
    pub poses: Option<PathBuf>,
    /// Largest time difference between a frame and its pose, seconds.
    pub pose_max_difference_s: f64,
    /// The frames of the poses file.
    pub pose_convention: PoseConvention,
    /// A folder of per-frame class masks; `None`: the masks folder `camera.json` names, if any.
    pub masks: Option<PathBuf>,
    /// Camera height above the floor, metres; `None`: `camera.json`'s, else
    /// [`DEFAULT_CAMERA_HEIGHT_M`].
    pub camera_height_m: Option<f32>,
    /// Camera pitch, radians (negative looks down); `None`: `camera.json`'s, else 0.
    pub pitch_rad: Option<f32>,
}

impl Default for TumOptions {
    fn default() -> Self {
        Self {
            intrinsics: TumIntrinsics::Auto,
            depth_factor: None,
            max_difference_s: TUM_MAX_DIFFERENCE_S,
            poses: None,
            pose_max_difference_s: TUM_MAX_DIFFERENCE_S,
            pose_convention: PoseConvention::default(),
            masks: None,
            camera_height_m: None,
            pitch_rad: None,
        }
    }
}
