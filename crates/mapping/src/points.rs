//! Back-projection: depth and class images to labelled 3D points in the agent's body frame
//! (X right, Y up from the floor, Z backwards; the agent faces −Z).
//!
//! Panoramas carry range along each pixel's ray (docs/protocol.md, "Sensor"), pinhole images z-depth.
//! Pixels without a usable depth are skipped rather than refused: 0 is the sensor's "no return",
//! and NaN, infinite or negative depths (a corrupt frame, a bad driver) are read the same way, so
//! that one bad pixel never costs the whole observation.

use crate::error::{MappingError, Result};
use glam::Vec3;
use tlo2m_core::{Equirect, ObjectClass, Pinhole};
use tlo2m_sequence::{CameraInfo, Observation, PinholeCameraInfo, PinholeObservation};

/// One back-projected return: where it is and which class the detector gave its pixel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LabelledPoint {
    /// Position in the body frame, metres (Y is the height above the floor).
    pub position_in_body: Vec3,
    /// The pixel's class; `None` for class id 0 and for ids above 14.
    pub class: Option<ObjectClass>,
}

/// The returns of one observation and the sensor they were seen from (both in the body frame):
/// the free space of the inverse sensor model lies between the two.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct PointCloud {
    /// The camera centre in the body frame (x = z = 0 for the cameras here; y = camera height).
    pub sensor_in_body: Vec3,
    /// The returns, in row-major pixel order of the image they came from.
    pub points: Vec<LabelledPoint>,
}

/// Whether a depth value is a return: positive and finite. 0 is "no return"; NaN, infinite and
/// negative values are treated the same way (skipped, never an error).
#[inline]
pub(crate) fn is_return(depth_m: f32) -> bool {
    depth_m > 0.0 && depth_m.is_finite()
}

/// The class of a semantic id: 1..=14 a class, anything else none.
#[inline]
pub(crate) fn class_of_id(id: u8) -> Option<ObjectClass> {
    ObjectClass::from_id(id)
}

/// A borrowed panorama ready to back-project: range depth and class ids, row-major
/// `camera.height × camera.width`, and the camera's height above the floor.
#[derive(Clone, Copy, Debug)]
pub struct PanoramaView<'a> {
    depth_m: &'a [f32],
    semantic: &'a [u8],
    camera: Equirect,
    camera_height_m: f32,
}

impl<'a> PanoramaView<'a> {
    /// A view of `depth_m` (range along each ray, metres) and `semantic` (class ids; an empty slice
    /// means "no classes"), checked against the camera's size.
    pub fn new(
        depth_m: &'a [f32],
        semantic: &'a [u8],
        camera: Equirect,
        camera_height_m: f32,
    ) -> Result<Self> {
        let n = camera.width * camera.height;
        if depth_m.len() != n {
            return Err(MappingError::SizeMismatch {
                what: "panorama depth",
                expected: n,
                found: depth_m.len(),
            });
        }
        if !semantic.is_empty() && semantic.len() != n {
            return Err(MappingError::SizeMismatch {
                what: "panorama semantics",
                expected: n,
                found: semantic.len(),
            });
        }
        let angles = [camera.elev_top_rad, camera.elev_bottom_rad, camera_height_m];
        if angles.iter().any(|v| !v.is_finite()) {
            return Err(MappingError::NotFinite { what: "panorama camera" });
        }
        Ok(Self { depth_m, semantic, camera, camera_height_m })
    }

    /// A view of an observation taken with `camera` (as written in `sequence.json`).
    pub fn from_observation(obs: &'a Observation, camera: &CameraInfo) -> Result<Self> {
        let cam = camera.equirect;
        if (obs.width, obs.height) != (cam.width, cam.height) {
            return Err(MappingError::SizeMismatch {
                what: "observation pixels (its width × height against the camera's)",
                expected: cam.width * cam.height,
                found: obs.width * obs.height,
            });
        }
        Self::new(&obs.depth_m, &obs.semantic, cam, camera.height_m)
    }

    /// The camera.
    pub fn camera(&self) -> &Equirect {
        &self.camera
    }

    /// Camera height above the floor, metres.
    pub fn camera_height_m(&self) -> f32 {
        self.camera_height_m
    }

    /// Range depth, row-major.
    pub fn depth_m(&self) -> &'a [f32] {
        self.depth_m
    }

    /// The class of pixel `i` (flat index).
    #[inline]
    pub(crate) fn class_at(&self, i: usize) -> Option<ObjectClass> {
        self.semantic.get(i).copied().and_then(class_of_id)
    }

    /// The camera centre in the body frame.
    pub fn sensor_in_body(&self) -> Vec3 {
        Vec3::new(0.0, self.camera_height_m, 0.0)
    }
}

/// Back-projects a panorama: one point per pixel with a return, at `range · ray` from the camera.
/// The points are bit-identical to `camera.point_from_range(u, v, range)` raised by the camera
/// height, which is what the fast O2M path computes too.
pub fn points_from_panorama(view: &PanoramaView) -> PointCloud {
    let cam = view.camera;
    let sensor = view.sensor_in_body();
    let mut points = Vec::with_capacity(view.depth_m.len());
    for v in 0..cam.height {
        for u in 0..cam.width {
            let i = v * cam.width + u;
            let d = view.depth_m[i];
            if !is_return(d) {
                continue;
            }
            let p = cam.point_from_range(u, v, d) + sensor;
            points.push(LabelledPoint { position_in_body: p, class: view.class_at(i) });
        }
    }
    PointCloud { sensor_in_body: sensor, points }
}

/// How a pinhole camera sits on the agent: on the body's vertical axis at `height_m`, looking
/// along −Z tilted up by `pitch_rad` (negative looks down).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PinholeMount {
    /// Camera centre above the floor, metres.
    pub height_m: f32,
    /// Rotation about the body's +X axis, radians: positive tilts the view up.
    pub pitch_rad: f32,
}

impl PinholeMount {
    /// A level camera at `height_m`.
    pub fn level(height_m: f32) -> Self {
        Self { height_m, pitch_rad: 0.0 }
    }

    /// Maps a point of the camera frame (X right, Y up, Z backwards) into the body frame.
    pub fn body_from_camera(&self, p_in_camera: Vec3) -> Vec3 {
        let (s, c) = self.pitch_rad.sin_cos();
        Vec3::new(p_in_camera.x, p_in_camera.y * c - p_in_camera.z * s, p_in_camera.y * s + p_in_camera.z * c)
            + Vec3::new(0.0, self.height_m, 0.0)
    }

    /// The inverse of [`PinholeMount::body_from_camera`].
    pub fn camera_from_body(&self, p_in_body: Vec3) -> Vec3 {
        let q = p_in_body - Vec3::new(0.0, self.height_m, 0.0);
        let (s, c) = self.pitch_rad.sin_cos();
        Vec3::new(q.x, q.y * c + q.z * s, -q.y * s + q.z * c)
    }
}

/// A borrowed pinhole image ready to map: z-depth and class ids, row-major
/// `camera.height × camera.width`, and how the camera sits on the agent.
#[derive(Clone, Copy, Debug)]
pub struct PinholeView<'a> {
    depth_m: &'a [f32],
    semantic: &'a [u8],
    camera: Pinhole,
    mount: PinholeMount,
}

impl<'a> PinholeView<'a> {
    /// A view of `depth_m` (z-depth, metres) and `semantic` (class ids; an empty slice means "no
    /// classes"), checked against the camera's size; the intrinsics and the mount must be finite,
    /// the focal lengths positive.
    pub fn new(depth_m: &'a [f32], semantic: &'a [u8], camera: Pinhole, mount: PinholeMount) -> Result<Self> {
        let n = camera.width * camera.height;
        if depth_m.len() != n {
            return Err(MappingError::SizeMismatch {
                what: "pinhole depth",
                expected: n,
                found: depth_m.len(),
            });
        }
        if !semantic.is_empty() && semantic.len() != n {
            return Err(MappingError::SizeMismatch {
                what: "pinhole semantics",
                expected: n,
                found: semantic.len(),
            });
        }
        let params = [camera.fx, camera.fy, camera.cx, camera.cy, mount.height_m, mount.pitch_rad];
        if params.iter().any(|v| !v.is_finite()) || camera.fx <= 0.0 || camera.fy <= 0.0 {
            return Err(MappingError::NotFinite { what: "pinhole intrinsics or mount" });
        }
        Ok(Self { depth_m, semantic, camera, mount })
    }

    /// A view of a pinhole observation taken with `camera` (a TUM sequence's, or a cut view's);
    /// an observation without masks has no classes.
    pub fn from_observation(obs: &'a PinholeObservation, camera: &PinholeCameraInfo) -> Result<Self> {
        let cam = camera.pinhole;
        if (obs.width, obs.height) != (cam.width, cam.height) {
            return Err(MappingError::SizeMismatch {
                what: "pinhole observation pixels (its width × height against the camera's)",
                expected: cam.width * cam.height,
                found: obs.width * obs.height,
            });
        }
        let mount = PinholeMount { height_m: camera.height_m, pitch_rad: camera.pitch_rad };
        Self::new(&obs.depth_m, obs.semantic.as_deref().unwrap_or(&[]), cam, mount)
    }

    /// The camera.
    pub fn camera(&self) -> &Pinhole {
        &self.camera
    }

    /// The mount.
    pub fn mount(&self) -> PinholeMount {
        self.mount
    }

    /// z-depth, row-major.
    pub fn depth_m(&self) -> &'a [f32] {
        self.depth_m
    }

    /// Class ids, row-major; empty for "no classes".
    pub fn semantic(&self) -> &'a [u8] {
        self.semantic
    }

    /// The camera centre in the body frame.
    pub fn sensor_in_body(&self) -> Vec3 {
        Vec3::new(0.0, self.mount.height_m, 0.0)
    }

    /// Back-projects the view: as [`points_from_pinhole`].
    pub fn points(&self) -> PointCloud {
        back_project_pinhole(self.depth_m, self.semantic, &self.camera, self.mount)
    }
}

/// Back-projects a pinhole depth image (z-depth in metres, row-major `height × width`) with its
/// class ids (an empty slice means "no classes") through a camera mounted as `mount`.
pub fn points_from_pinhole(
    depth_m: &[f32],
    semantic: &[u8],
    camera: &Pinhole,
    mount: PinholeMount,
) -> Result<PointCloud> {
    let n = camera.width * camera.height;
    if depth_m.len() != n {
        return Err(MappingError::SizeMismatch { what: "pinhole depth", expected: n, found: depth_m.len() });
    }
    if !semantic.is_empty() && semantic.len() != n {
        return Err(MappingError::SizeMismatch {
            what: "pinhole semantics",
            expected: n,
            found: semantic.len(),
        });
    }
    let params = [camera.fx, camera.fy, camera.cx, camera.cy, mount.height_m, mount.pitch_rad];
    if params.iter().any(|v| !v.is_finite()) || camera.fx == 0.0 || camera.fy == 0.0 {
        return Err(MappingError::NotFinite { what: "pinhole intrinsics or mount" });
    }
    Ok(back_project_pinhole(depth_m, semantic, camera, mount))
}

fn back_project_pinhole(
    depth_m: &[f32],
    semantic: &[u8],
    camera: &Pinhole,
    mount: PinholeMount,
) -> PointCloud {
    let n = camera.width * camera.height;
    let mut points = Vec::with_capacity(n);
    for j in 0..camera.height {
        for i in 0..camera.width {
            let k = j * camera.width + i;
            let d = depth_m[k];
            if !is_return(d) {
                continue;
            }
            let p = mount.body_from_camera(camera.point_from_depth(i, j, d));
            points.push(LabelledPoint {
                position_in_body: p,
                class: semantic.get(k).copied().and_then(class_of_id),
            });
        }
    }
    PointCloud { sensor_in_body: Vec3::new(0.0, mount.height_m, 0.0), points }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tlo2m_core::Rng;

    #[test]
    fn seeded_panorama_back_projection_returns_the_pixel() {
        let cam = Equirect::default();
        let h = 0.88;
        let mut rng = Rng::new(21);
        let n = cam.width * cam.height;
        let depth: Vec<f32> = (0..n).map(|_| rng.uniform(0.1, 10.0) as f32).collect();
        let sem: Vec<u8> = (0..n).map(|_| rng.below(16) as u8).collect();
        let view = PanoramaView::new(&depth, &sem, cam, h).unwrap();
        let cloud = points_from_panorama(&view);
        assert_eq!(cloud.points.len(), n);
        for (i, p) in cloud.points.iter().enumerate() {
            let in_camera = p.position_in_body - cloud.sensor_in_body;
            assert_eq!(cam.pixel_of(in_camera), Some((i % cam.width, i / cam.width)));
            assert!((in_camera.length() - depth[i]).abs() < 1e-4 * depth[i]);
            assert_eq!(p.class, ObjectClass::from_id(sem[i]));
        }
    }

    #[test]
    fn seeded_pinhole_back_projection_returns_the_pixel() {
        let cam = Pinhole::from_hfov(64, 48, 70f32.to_radians());
        let mut rng = Rng::new(22);
        for pitch_deg in [-20.0f32, 0.0, 15.0] {
            let mount = PinholeMount { height_m: 1.2, pitch_rad: pitch_deg.to_radians() };
            let n = cam.width * cam.height;
            let depth: Vec<f32> = (0..n).map(|_| rng.uniform(0.2, 6.0) as f32).collect();
            let cloud = points_from_pinhole(&depth, &[], &cam, mount).unwrap();
            assert_eq!(cloud.points.len(), n);
            for (k, p) in cloud.points.iter().enumerate() {
                let (u, v) = cam.project(mount.camera_from_body(p.position_in_body)).unwrap();
                let (i, j) = (k % cam.width, k / cam.width);
                assert!((u - (i as f32 + 0.5)).abs() < 1e-3 && (v - (j as f32 + 0.5)).abs() < 1e-3);
                assert_eq!(p.class, None);
            }
        }
        // Pitch up: the optical axis points up in the body frame.
        let up = PinholeMount { height_m: 1.0, pitch_rad: 0.3 }.body_from_camera(Vec3::NEG_Z);
        assert!(up.y > 1.0 && up.z < 0.0);
    }

    #[test]
    fn bad_depths_are_skipped_and_bad_sizes_refused() {
        let cam = Equirect::new(8, 4, 0.7);
        let mut depth = vec![1.0f32; 32];
        depth[0] = f32::NAN;
        depth[1] = -1.0;
        depth[2] = 0.0;
        depth[3] = f32::INFINITY;
        let view = PanoramaView::new(&depth, &[], cam, 0.88).unwrap();
        assert_eq!(points_from_panorama(&view).points.len(), 28);
        assert!(matches!(
            PanoramaView::new(&depth[..31], &[], cam, 0.88),
            Err(MappingError::SizeMismatch { expected: 32, found: 31, .. })
        ));
        assert!(PanoramaView::new(&depth, &[0; 5], cam, 0.88).is_err());
        assert!(PanoramaView::new(&depth, &[], cam, f32::NAN).is_err());
        let pin = Pinhole::from_hfov(4, 4, 1.0);
        assert!(points_from_pinhole(&[1.0; 15], &[], &pin, PinholeMount::level(1.0)).is_err());
        let cloud = points_from_pinhole(&[f32::NAN; 16], &[], &pin, PinholeMount::level(1.0)).unwrap();
        assert!(cloud.points.is_empty());
    }
}
