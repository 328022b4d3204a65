//! Pinhole observations (narrow field of view, z-depth) and cutting them out of panoramas.

use crate::observation::Observation;
use serde::{Deserialize, Serialize};
use tlo2m_core::{Equirect, Pinhole, Vec3};

/// The sensor of a pinhole sequence: intrinsics, how the camera sits on the agent, depth units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PinholeCameraInfo {
    /// Intrinsics and image size (OpenCV conventions, see [`Pinhole`]).
    pub pinhole: Pinhole,
    /// Camera centre above the floor, metres.
    pub height_m: f32,
    /// Tilt of the optical axis above the horizon, radians (negative looks down).
    pub pitch_rad: f32,
    /// Depth PNG units per metre of z-depth (TUM: 5000).
    pub depth_units_per_m: f32,
}

/// One pinhole RGB-D image with optional object masks: row-major `height × width`.
#[derive(Clone, Debug, PartialEq)]
pub struct PinholeObservation {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// sRGB, 3 bytes per pixel.
    pub rgb: Vec<u8>,
    /// z-depth (distance along the optical axis), metres; 0 = no return.
    pub depth_m: Vec<f32>,
    /// Class id per pixel (0 none, 1..14) when the sequence has masks; `None` when it has none
    /// (a segmenter may fill it in later).
    pub semantic: Option<Vec<u8>>,
}

impl PinholeObservation {
    /// A black image with no returns and no masks.
    pub fn blank(width: usize, height: usize) -> Self {
        let n = width * height;
        Self { width, height, rgb: vec![0; 3 * n], depth_m: vec![0.0; n], semantic: None }
    }

    /// Number of pixels.
    pub fn len(&self) -> usize {
        self.width * self.height
    }

    /// True for an image without pixels.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Cuts a level pinhole view out of a panorama: the view of `camera` looking `yaw_rad` to the left
/// of the panorama's straight ahead (0: the front view; `k · 30°` for the ring of twelve), from
/// the panorama's centre. Each pinhole pixel takes the panorama pixel nearest to its ray (nearest
/// neighbour: depth edges stay edges): its colour, its class, and as depth the z-depth of that
/// panorama pixel's point (its range along its own ray) along the view's optical axis. For a
/// level view this keeps every point's horizontal distance to within the azimuth offset between
/// the two rays (under a cell for 5-cm cells), however coarse the panorama's rows. Pixels whose
/// ray leaves the panorama's vertical field of view, or that see no return in front of the view,
/// get depth 0, black and class 0. The result always has masks (`semantic` is `Some`).
///
/// The panorama's buffers must match `pano`'s size; pixels beyond a short buffer read as empty.
pub fn pinhole_from_panorama(
    obs: &Observation,
    pano: &Equirect,
    camera: &Pinhole,
    yaw_rad: f32,
) -> PinholeObservation {
    let (w, h) = (camera.width, camera.height);
    let n = w * h;
    let mut out = PinholeObservation::blank(w, h);
    let (s, c) = yaw_rad.sin_cos();
    let mut semantic = vec![0u8; n];
    for j in 0..h {
        for i in 0..w {
            let ray = camera.ray_at_pixel(i, j);
            // The view's camera frame is the panorama's turned by `yaw` about +Y (as `Se2::rotate`).
            let in_pano = Vec3::new(ray.x * c + ray.z * s, ray.y, -ray.x * s + ray.z * c);
            let Some((u, v)) = pano.pixel_of(in_pano) else { continue };
            let src = v * pano.width + u;
            let k = j * w + i;
            let range = obs.depth_m.get(src).copied().unwrap_or(0.0);
            if range > 0.0 && range.is_finite() {
                // The panorama point, in the view's frame: the inverse turn of `in_pano`.
                let p = pano.ray_at_pixel(u, v) * range;
                let z = -(p.x * s + p.z * c);
                out.depth_m[k] = if z > 0.0 { z } else { 0.0 };
            }
            if let Some(rgb) = obs.rgb.get(3 * src..3 * src + 3) {
                out.rgb[3 * k..3 * k + 3].copy_from_slice(rgb);
            }
            semantic[k] = obs.semantic.get(src).copied().unwrap_or(0);
        }
    }
    out.semantic = Some(semantic);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn views_look_where_they_should() {
        // A panorama whose range encodes its column and whose class marks column 0 (ahead) and
        // the column 90° to the left.
        let pano = Equirect::new(64, 16, 45f32.to_radians());
        let mut obs = Observation::blank(pano.width, pano.height);
        for v in 0..pano.height {
            for u in 0..pano.width {
                obs.depth_m[v * pano.width + u] = 1.0 + u as f32;
                obs.semantic[v * pano.width + u] = if u == 0 {
                    1
                } else if u == 16 {
                    2
                } else {
                    0
                };
            }
        }
        let cam = Pinhole::from_hfov(9, 9, 20f32.to_radians());
        let front = pinhole_from_panorama(&obs, &pano, &cam, 0.0);
        let centre = 4 * 9 + 4;
        assert_eq!(front.semantic.as_ref().unwrap()[centre], 1);
        // The nearest panorama row to the axis is 2.8125° below it: z = range · cos.
        let cos = 2.8125f32.to_radians().cos();
        assert!((front.depth_m[centre] - cos).abs() < 1e-5, "{}", front.depth_m[centre]);
        let left = pinhole_from_panorama(&obs, &pano, &cam, 90f32.to_radians());
        assert_eq!(left.semantic.as_ref().unwrap()[centre], 2);
        assert!((left.depth_m[centre] - 17.0 * cos).abs() < 1e-4, "{}", left.depth_m[centre]);
        // The left edge of the front view looks left: larger columns.
        assert!(front.depth_m[4 * 9] > 1.0 && front.depth_m[4 * 9] < 8.0);
        assert!(front.depth_m[4 * 9 + 8] > 50.0);
        // A pinhole taller than the panorama's field of view sees nothing above it.
        let tall = Pinhole::from_hfov(5, 41, 20f32.to_radians());
        let cut = pinhole_from_panorama(&obs, &pano, &tall, 0.0);
        assert_eq!(cut.depth_m[2], 0.0);
        assert!(cut.depth_m[20 * 5 + 2] > 0.0);
    }
}
