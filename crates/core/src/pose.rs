//! Rigid transforms: SE(2) on the floor plane and SE(3) in space.
//!
//! Names read right to left: a `world_from_body: Se2` maps body-frame points to world points.

use glam::{DQuat, DVec3};
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

/// Wraps an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let mut r = a.rem_euclid(TAU);
    if r > PI {
        r -= TAU;
    }
    r
}

/// A rigid transform of the floor plane: translation (x, z) in metres and a rotation `yaw` in
/// radians about +Y (counter-clockwise seen from above). As a pose, yaw 0 faces −Z and the facing
/// direction is (−sin yaw, −cos yaw) in (x, z).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
pub struct Se2 {
    /// Translation along world X, metres.
    pub x: f64,
    /// Translation along world Z, metres.
    pub z: f64,
    /// Rotation about +Y, radians.
    pub yaw: f64,
}

impl Se2 {
    /// The identity.
    pub const IDENTITY: Se2 = Se2 { x: 0.0, z: 0.0, yaw: 0.0 };

    /// A transform from its translation and yaw (radians).
    pub fn new(x: f64, z: f64, yaw: f64) -> Self {
        Self { x, z, yaw }
    }

    /// Applies the rotation only to a vector (x, z).
    pub fn rotate(&self, v: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.yaw.sin_cos();
        // Rotation about +Y: x' = x cos + z sin, z' = −x sin + z cos.
        [v[0] * c + v[1] * s, -v[0] * s + v[1] * c]
    }

    /// Maps a point (x, z) of the source frame into the target frame.
    pub fn transform_point(&self, p: [f64; 2]) -> [f64; 2] {
        let r = self.rotate(p);
        [r[0] + self.x, r[1] + self.z]
    }

    /// `self ∘ other`: first `other`, then `self` (`a_from_c = a_from_b.compose(&b_from_c)`).
    pub fn compose(&self, other: &Se2) -> Se2 {
        let t = self.transform_point([other.x, other.z]);
        Se2 { x: t[0], z: t[1], yaw: wrap_angle(self.yaw + other.yaw) }
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Se2 {
        let inv_rot = Se2 { x: 0.0, z: 0.0, yaw: -self.yaw };
        let t = inv_rot.rotate([self.x, self.z]);
        Se2 { x: -t[0], z: -t[1], yaw: wrap_angle(-self.yaw) }
    }

    /// The facing direction (−sin yaw, −cos yaw) of a pose, a unit vector in (x, z).
    pub fn forward(&self) -> [f64; 2] {
        [-self.yaw.sin(), -self.yaw.cos()]
    }

    /// Moves `distance_m` along the facing direction and then turns by `dyaw`.
    pub fn advanced(&self, distance_m: f64, dyaw: f64) -> Se2 {
        let f = self.forward();
        Se2 { x: self.x + f[0] * distance_m, z: self.z + f[1] * distance_m, yaw: wrap_angle(self.yaw + dyaw) }
    }

    /// Euclidean distance between the translations of two poses.
    pub fn distance_to(&self, other: &Se2) -> f64 {
        (self.x - other.x).hypot(self.z - other.z)
    }

    /// This floor pose raised to height `y_m`, as an SE(3) transform.
    pub fn to_se3(&self, y_m: f64) -> Se3 {
        Se3 { rotation: DQuat::from_rotation_y(self.yaw), translation: DVec3::new(self.x, y_m, self.z) }
    }

    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.z.is_finite() && self.yaw.is_finite()
    }
}

/// A rigid transform of space: `p' = rotation · p + translation`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Se3 {
    /// Unit quaternion.
    pub rotation: DQuat,
    /// Translation, metres.
    pub translation: DVec3,
}

impl Default for Se3 {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Se3 {
    /// The identity.
    pub const IDENTITY: Se3 = Se3 { rotation: DQuat::IDENTITY, translation: DVec3::ZERO };

    /// A transform from rotation and translation.
    pub fn new(rotation: DQuat, translation: DVec3) -> Self {
        Self { rotation: rotation.normalize(), translation }
    }

    /// Maps a point.
    pub fn transform_point(&self, p: DVec3) -> DVec3 {
        self.rotation * p + self.translation
    }

    /// Rotates a vector.
    pub fn transform_vector(&self, v: DVec3) -> DVec3 {
        self.rotation * v
    }

    /// `self ∘ other`.
    pub fn compose(&self, other: &Se3) -> Se3 {
        Se3 {
            rotation: (self.rotation * other.rotation).normalize(),
            translation: self.transform_point(other.translation),
        }
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Se3 {
        let r = self.rotation.inverse();
        Se3 { rotation: r, translation: -(r * self.translation) }
    }

    /// Projects onto the floor plane: the translation's (x, z) and the yaw of the rotated −Z axis.
    /// Exact for rotations about +Y, the heading for any other.
    pub fn to_se2(&self) -> Se2 {
        let f = self.rotation * DVec3::NEG_Z;
        Se2 { x: self.translation.x, z: self.translation.z, yaw: (-f.x).atan2(-f.z) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Rng;

    fn close(a: &Se2, b: &Se2) -> bool {
        (a.x - b.x).abs() < 1e-9 && (a.z - b.z).abs() < 1e-9 && wrap_angle(a.yaw - b.yaw).abs() < 1e-9
    }

    fn random_se2(rng: &mut Rng) -> Se2 {
        Se2::new(rng.uniform(-10.0, 10.0), rng.uniform(-10.0, 10.0), rng.uniform(-PI, PI))
    }

    #[test]
    fn forward_matches_protocol() {
        let p = Se2::new(0.0, 0.0, 0.0);
        assert_eq!(p.forward(), [-0.0, -1.0]);
        // A left turn (positive yaw) from facing −Z faces −X.
        let l = Se2::new(0.0, 0.0, PI / 2.0).forward();
        assert!((l[0] + 1.0).abs() < 1e-12 && l[1].abs() < 1e-12);
        // The body's forward point (0, −1) maps to the facing direction.
        let q = Se2::new(3.0, 4.0, 0.7);
        let a = q.transform_point([0.0, -1.0]);
        let f = q.forward();
        assert!((a[0] - 3.0 - f[0]).abs() < 1e-12 && (a[1] - 4.0 - f[1]).abs() < 1e-12);
    }

    #[test]
    fn seeded_group_laws() {
        let mut rng = Rng::new(7);
        for _ in 0..1000 {
            let a = random_se2(&mut rng);
            let b = random_se2(&mut rng);
            let c = random_se2(&mut rng);
            assert!(close(&a.compose(&a.inverse()), &Se2::IDENTITY));
            assert!(close(&a.compose(&b).compose(&c), &a.compose(&b.compose(&c))));
            let p = [rng.uniform(-5.0, 5.0), rng.uniform(-5.0, 5.0)];
            let q = a.inverse().transform_point(a.transform_point(p));
            assert!((p[0] - q[0]).abs() < 1e-9 && (p[1] - q[1]).abs() < 1e-9);
            // SE(2) embeds in SE(3) as a homomorphism.
            let ab3 = a.to_se3(0.0).compose(&b.to_se3(0.0)).to_se2();
            assert!(close(&ab3, &a.compose(&b)));
            let a3 = a.to_se3(0.5);
            let pw = a3.transform_point(DVec3::new(p[0], 0.0, p[1]));
            let p2 = a.transform_point(p);
            assert!((pw.x - p2[0]).abs() < 1e-9 && (pw.z - p2[1]).abs() < 1e-9 && (pw.y - 0.5).abs() < 1e-12);
            let back = a3.inverse().transform_point(pw);
            assert!((back - DVec3::new(p[0], 0.0, p[1])).length() < 1e-9);
        }
    }

    #[test]
    fn wrap_is_in_range() {
        let mut rng = Rng::new(3);
        for _ in 0..1000 {
            let a = rng.uniform(-100.0, 100.0);
            let w = wrap_angle(a);
            assert!(w > -PI - 1e-12 && w <= PI + 1e-12);
            assert!(((a - w) / TAU - ((a - w) / TAU).round()).abs() < 1e-9);
        }
    }
}
