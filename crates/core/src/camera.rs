//! Camera models. Rays are unit vectors in the camera frame (X right, Y up, Z backwards: the body
//! frame raised to the camera height), so a ray's world direction is the body yaw applied to it.

use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::f32::consts::TAU;

/// Equirectangular panorama (docs/protocol.md, "Sensor"): 360° horizontally; column `u` looks at azimuth
/// `360°·u/W` to the left of straight ahead (column 0 exactly ahead, growing counter-clockwise);
/// row `v` looks at elevation `top − (v + ½)·(top − bottom)/H`, row 0 at the top.
///
/// Continuous pixel coordinates use the same formulas with real `u`, `v`, so pixel (u, v)'s centre
/// is at the integer column `u` and at row `v` (the half-row offset is inside the formula).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Equirect {
    /// Columns (360° of azimuth).
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Elevation of the top edge, radians.
    pub elev_top_rad: f32,
    /// Elevation of the bottom edge, radians (negative looks down).
    pub elev_bottom_rad: f32,
}

impl Default for Equirect {
    /// 64 × 256, elevation −45°…+45°.
    fn default() -> Self {
        Self {
            width: 256,
            height: 64,
            elev_top_rad: 45f32.to_radians(),
            elev_bottom_rad: -45f32.to_radians(),
        }
    }
}

impl Equirect {
    /// A panorama of `width × height` spanning `±half_vfov_rad` of elevation.
    pub fn new(width: usize, height: usize, half_vfov_rad: f32) -> Self {
        Self { width, height, elev_top_rad: half_vfov_rad, elev_bottom_rad: -half_vfov_rad }
    }

    /// Azimuth (radians, to the left of ahead) of continuous column `u`.
    pub fn azimuth_of(&self, u: f32) -> f32 {
        TAU * u / self.width as f32
    }

    /// Elevation (radians) of continuous row `v`.
    pub fn elevation_of(&self, v: f32) -> f32 {
        let span = self.elev_top_rad - self.elev_bottom_rad;
        self.elev_top_rad - (v + 0.5) * span / self.height as f32
    }

    /// Unit ray in the camera frame for continuous pixel coordinates.
    pub fn ray_in_camera(&self, u: f32, v: f32) -> Vec3 {
        let (sa, ca) = self.azimuth_of(u).sin_cos();
        let (se, ce) = self.elevation_of(v).sin_cos();
        Vec3::new(-sa * ce, se, -ca * ce)
    }

    /// Unit ray in the camera frame through the centre of pixel (u, v).
    pub fn ray_at_pixel(&self, u: usize, v: usize) -> Vec3 {
        self.ray_in_camera(u as f32, v as f32)
    }

    /// Every pixel's [`Equirect::ray_at_pixel`], row by row: the same rays, bit for bit, from a
    /// sine and cosine per column and per row instead of per pixel (a renderer makes them for
    /// each view it is created for).
    pub fn rays(&self) -> Vec<Vec3> {
        let columns: Vec<(f32, f32)> = (0..self.width).map(|u| self.azimuth_of(u as f32).sin_cos()).collect();
        let mut rays = Vec::with_capacity(self.width * self.height);
        for v in 0..self.height {
            let (se, ce) = self.elevation_of(v as f32).sin_cos();
            rays.extend(columns.iter().map(|&(sa, ca)| Vec3::new(-sa * ce, se, -ca * ce)));
        }
        rays
    }

    /// Continuous pixel coordinates (u in [0, W), v) of a direction in the camera frame, `None` for
    /// the zero vector or a direction outside the vertical field of view.
    pub fn project(&self, dir_in_camera: Vec3) -> Option<(f32, f32)> {
        let horiz = (dir_in_camera.x * dir_in_camera.x + dir_in_camera.z * dir_in_camera.z).sqrt();
        if horiz == 0.0 && dir_in_camera.y == 0.0 {
            return None;
        }
        let az = (-dir_in_camera.x).atan2(-dir_in_camera.z).rem_euclid(TAU);
        let el = dir_in_camera.y.atan2(horiz);
        if el > self.elev_top_rad || el < self.elev_bottom_rad {
            return None;
        }
        let mut u = az / TAU * self.width as f32;
        if u >= self.width as f32 {
            u -= self.width as f32;
        }
        let span = self.elev_top_rad - self.elev_bottom_rad;
        let v = (self.elev_top_rad - el) * self.height as f32 / span - 0.5;
        Some((u, v))
    }

    /// The pixel whose centre is nearest to a direction, `None` outside the field of view.
    pub fn pixel_of(&self, dir_in_camera: Vec3) -> Option<(usize, usize)> {
        let (u, v) = self.project(dir_in_camera)?;
        let col = (u.round() as usize) % self.width;
        let row = v.round().clamp(0.0, (self.height - 1) as f32) as usize;
        Some((col, row))
    }

    /// The 3D point (camera frame) seen at pixel (u, v) at range `range_m` along its ray.
    pub fn point_from_range(&self, u: usize, v: usize, range_m: f32) -> Vec3 {
        self.ray_at_pixel(u, v) * range_m
    }

    /// How many columns a yaw change of `dyaw_rad` shifts the panorama by (positive for a left turn:
    /// what was at column c is then at column c − shift).
    pub fn columns_per_radian(&self) -> f32 {
        self.width as f32 / TAU
    }
}

/// Pinhole camera with OpenCV intrinsics (optical frame: x right, y down, z forward), mounted
/// looking along the body's forward axis. Depth images of pinhole cameras hold z-depth.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pinhole {
    /// Image width, pixels.
    pub width: usize,
    /// Image height, pixels.
    pub height: usize,
    /// Focal length along x, pixels.
    pub fx: f32,
    /// Focal length along y, pixels.
    pub fy: f32,
    /// Principal point x, pixels.
    pub cx: f32,
    /// Principal point y, pixels.
    pub cy: f32,
}

impl Pinhole {
    /// A centred camera with the given horizontal field of view and square pixels.
    pub fn from_hfov(width: usize, height: usize, hfov_rad: f32) -> Self {
        let fx = width as f32 / 2.0 / (hfov_rad / 2.0).tan();
        Self { width, height, fx, fy: fx, cx: width as f32 / 2.0, cy: height as f32 / 2.0 }
    }

    /// Unit ray in the camera frame (X right, Y up, Z backwards) through continuous pixel (u, v),
    /// where pixel (i, j)'s centre is at (i + ½, j + ½).
    pub fn ray_in_camera(&self, u: f32, v: f32) -> Vec3 {
        let x = (u - self.cx) / self.fx;
        let y = (v - self.cy) / self.fy;
        Vec3::new(x, -y, -1.0).normalize()
    }

    /// Unit ray through the centre of pixel (i, j).
    pub fn ray_at_pixel(&self, i: usize, j: usize) -> Vec3 {
        self.ray_in_camera(i as f32 + 0.5, j as f32 + 0.5)
    }

    /// Continuous pixel coordinates of a camera-frame point, `None` behind the camera.
    pub fn project(&self, p_in_camera: Vec3) -> Option<(f32, f32)> {
        let z = -p_in_camera.z;
        if z <= 1e-6 {
            return None;
        }
        Some((self.fx * p_in_camera.x / z + self.cx, self.fy * (-p_in_camera.y) / z + self.cy))
    }

    /// The camera-frame point seen at pixel (i, j) with z-depth `depth_m` (distance along the
    /// optical axis, as in TUM RGB-D depth images).
    pub fn point_from_depth(&self, i: usize, j: usize, depth_m: f32) -> Vec3 {
        let x = (i as f32 + 0.5 - self.cx) / self.fx;
        let y = (j as f32 + 0.5 - self.cy) / self.fy;
        Vec3::new(x * depth_m, -y * depth_m, -depth_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Rng;

    #[test]
    fn the_ray_table_is_every_pixel_s_ray_bit_for_bit() {
        for cam in [Equirect::default(), Equirect::new(37, 5, 1.2), Equirect::new(8, 2, 0.1)] {
            let rays = cam.rays();
            assert_eq!(rays.len(), cam.width * cam.height);
            for v in 0..cam.height {
                for u in 0..cam.width {
                    let (a, b) = (rays[v * cam.width + u], cam.ray_at_pixel(u, v));
                    assert_eq!(
                        a.to_array().map(f32::to_bits),
                        b.to_array().map(f32::to_bits),
                        "pixel ({u}, {v})"
                    );
                }
            }
        }
    }

    #[test]
    fn panorama_conventions() {
        let cam = Equirect::default();
        // Column W/4 is 90° to the left: −X.
        let left = cam.ray_in_camera(64.0, 31.5);
        assert!((left - Vec3::NEG_X).length() < 1e-5, "{left}");
        // Top row looks up, bottom row down, symmetric.
        let top = cam.ray_at_pixel(0, 0);
        let bottom = cam.ray_at_pixel(0, 63);
        assert!(top.y > 0.69 && bottom.y < -0.69 && (top.y + bottom.y).abs() < 1e-6);
        // A 30° left turn is a roll of W/12 columns.
        let a = cam.azimuth_of(256.0 / 12.0);
        assert!((a - 30f32.to_radians()).abs() < 1e-6);
    }

    #[test]
    fn seeded_pixel_ray_round_trips() {
        let mut rng = Rng::new(11);
        let cam = Equirect::new(256, 64, 45f32.to_radians());
        for _ in 0..2000 {
            let u = rng.below(cam.width);
            let v = rng.below(cam.height);
            assert_eq!(cam.pixel_of(cam.ray_at_pixel(u, v)), Some((u, v)));
            let r = rng.uniform(0.1, 10.0) as f32;
            let p = cam.point_from_range(u, v, r);
            assert!((p.length() - r).abs() < 1e-4);
            assert_eq!(cam.pixel_of(p), Some((u, v)));
            let (uf, vf) = (rng.uniform(0.0, 255.99) as f32, rng.uniform(-0.49, 63.49) as f32);
            let (pu, pv) = cam.project(cam.ray_in_camera(uf, vf)).unwrap();
            assert!((pu - uf).abs() < 2e-3 && (pv - vf).abs() < 2e-3, "{uf},{vf} -> {pu},{pv}");
        }
        assert_eq!(cam.pixel_of(Vec3::Y), None);
        assert_eq!(cam.project(Vec3::ZERO), None);
    }

    #[test]
    fn seeded_pinhole_round_trips() {
        let mut rng = Rng::new(12);
        let cam = Pinhole { width: 640, height: 480, fx: 525.0, fy: 525.0, cx: 319.5, cy: 239.5 };
        assert!((cam.ray_in_camera(cam.cx, cam.cy) - Vec3::NEG_Z).length() < 1e-6);
        for _ in 0..2000 {
            let i = rng.below(cam.width);
            let j = rng.below(cam.height);
            let d = rng.uniform(0.2, 8.0) as f32;
            let p = cam.point_from_depth(i, j, d);
            assert!((-p.z - d).abs() < 1e-5);
            let (u, v) = cam.project(p).unwrap();
            assert!((u - (i as f32 + 0.5)).abs() < 1e-3 && (v - (j as f32 + 0.5)).abs() < 1e-3);
            let ray = cam.ray_at_pixel(i, j);
            assert!((ray.normalize() - p.normalize()).length() < 1e-5);
        }
        assert!(cam.project(Vec3::Z).is_none());
    }
}
