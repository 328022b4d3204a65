//! [`PinholeRig`]: the pinhole cameras a robot carries, one frame of the rig being one image per
//! camera taken at the same pose.

use crate::pinhole::PinholeCameraInfo;
use serde::{Deserialize, Serialize};
use tlo2m_core::Pinhole;

/// The most cameras a rig may have (a frame holds one image of each).
pub const MAX_RIG_CAMERAS: usize = 8;

/// Pinhole cameras alike (intrinsics, height, tilt), their optical centres on the body's vertical
/// axis, each turned to its own yaw: one forward camera (`yaws_rad` = `[0]`), front and back
/// (`[0, π]`), four around. A frame of the rig is one image per camera, in `yaws_rad`'s order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PinholeRig {
    /// Every camera's intrinsics, height, tilt and depth units.
    pub camera: PinholeCameraInfo,
    /// Each camera's yaw, radians to the left of ahead.
    pub yaws_rad: Vec<f32>,
}

impl PinholeRig {
    /// The default camera of a robot: 87° × 58° (a RealSense D435-class depth field of view) at
    /// 160 × 120 pixels, level, at `height_m`, depth in millimetres.
    pub fn default_camera(height_m: f32) -> PinholeCameraInfo {
        Self::camera(160, 120, 87f32.to_radians(), 58f32.to_radians(), height_m)
    }

    /// A level, centred camera of `width × height` pixels spanning `hfov_rad × vfov_rad`
    /// (non-square pixels when the two disagree with the image's aspect), at `height_m`, depth
    /// in millimetres.
    pub fn camera(
        width: usize,
        height: usize,
        hfov_rad: f32,
        vfov_rad: f32,
        height_m: f32,
    ) -> PinholeCameraInfo {
        let fx = width as f32 / 2.0 / (hfov_rad / 2.0).tan();
        let fy = height as f32 / 2.0 / (vfov_rad / 2.0).tan();
        let pinhole = Pinhole { width, height, fx, fy, cx: width as f32 / 2.0, cy: height as f32 / 2.0 };
        PinholeCameraInfo { pinhole, height_m, pitch_rad: 0.0, depth_units_per_m: 1000.0 }
    }

    /// One camera looking ahead.
    pub fn forward(camera: PinholeCameraInfo) -> Self {
        Self { camera, yaws_rad: vec![0.0] }
    }

    /// Cameras at `yaws_rad`.
    pub fn at_yaws(camera: PinholeCameraInfo, yaws_rad: Vec<f32>) -> Self {
        Self { camera, yaws_rad }
    }

    /// The rig a memory or a recording names by its camera and its cameras' yaws, where no yaws
    /// means a single camera looking ahead (a TUM recording's).
    pub fn recorded(camera: PinholeCameraInfo, yaws_rad: &[f32]) -> Self {
        if yaws_rad.is_empty() { Self::forward(camera) } else { Self::at_yaws(camera, yaws_rad.to_vec()) }
    }

    /// Number of cameras.
    pub fn len(&self) -> usize {
        self.yaws_rad.len()
    }

    /// True for a rig without cameras (which [`PinholeRig::validate`] refuses).
    pub fn is_empty(&self) -> bool {
        self.yaws_rad.is_empty()
    }

    /// Checks that the rig can be rendered and mapped: 1 to [`MAX_RIG_CAMERAS`] cameras at
    /// finite yaws, an image of at least 2 × 2 pixels, finite positive focal lengths, a finite
    /// height and tilt. The message names what is wrong.
    pub fn validate(&self) -> Result<(), String> {
        let n = self.yaws_rad.len();
        if n == 0 || n > MAX_RIG_CAMERAS {
            return Err(format!("a rig of {n} cameras: expected 1 to {MAX_RIG_CAMERAS}"));
        }
        if let Some(y) = self.yaws_rad.iter().find(|y| !y.is_finite()) {
            return Err(format!("a camera yaw of {y}: expected a finite angle"));
        }
        let c = &self.camera;
        let p = &c.pinhole;
        if p.width < 2 || p.height < 2 {
            return Err(format!("a camera of {} × {} pixels: expected at least 2 × 2", p.width, p.height));
        }
        let finite = [p.fx, p.fy, p.cx, p.cy, c.height_m, c.pitch_rad].iter().all(|v| v.is_finite());
        if !finite || p.fx <= 0.0 || p.fy <= 0.0 {
            return Err(format!(
                "camera intrinsics fx {} fy {} cx {} cy {}, height {} m, pitch {} rad: expected finite values \
                 and positive focal lengths",
                p.fx, p.fy, p.cx, p.cy, c.height_m, c.pitch_rad
            ));
        }
        Ok(())
    }

    /// The camera's horizontal field of view, radians.
    pub fn hfov_rad(&self) -> f32 {
        let p = &self.camera.pinhole;
        2.0 * (p.width as f32 / 2.0 / p.fx).atan()
    }

    /// The camera's vertical field of view, radians.
    pub fn vfov_rad(&self) -> f32 {
        let p = &self.camera.pinhole;
        2.0 * (p.height as f32 / 2.0 / p.fy).atan()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_camera_spans_its_field_of_view() {
        let rig = PinholeRig::forward(PinholeRig::default_camera(0.88));
        assert!((rig.hfov_rad().to_degrees() - 87.0).abs() < 1e-3, "{}", rig.hfov_rad().to_degrees());
        assert!((rig.vfov_rad().to_degrees() - 58.0).abs() < 1e-3, "{}", rig.vfov_rad().to_degrees());
        assert_eq!((rig.camera.pinhole.width, rig.camera.pinhole.height), (160, 120));
        assert!(rig.validate().is_ok());
    }

    #[test]
    fn bad_rigs_are_refused_by_name() {
        let cam = PinholeRig::default_camera(0.88);
        assert!(PinholeRig::at_yaws(cam, vec![]).validate().unwrap_err().contains("0 cameras"));
        assert!(PinholeRig::at_yaws(cam, vec![0.0; 9]).validate().unwrap_err().contains("9 cameras"));
        assert!(PinholeRig::at_yaws(cam, vec![f32::NAN]).validate().unwrap_err().contains("yaw"));
        let mut bad = cam;
        bad.pinhole.fx = 0.0;
        assert!(PinholeRig::forward(bad).validate().unwrap_err().contains("focal"));
        bad = cam;
        bad.pinhole.width = 1;
        assert!(PinholeRig::forward(bad).validate().unwrap_err().contains("1 × 120"));
    }
}
