//! The vocabulary every tlo2m crate speaks: SE(2)/SE(3) poses, the panoramic and pinhole camera
//! models, the 14 object classes of the paper, a floor-plane grid index and a seeded RNG.
//!
//! Frames (stated once, here, and used everywhere):
//! - **world**: metres, Y up, right-handed, floor at y = 0 (glTF's convention).
//! - **body** (agent): origin on the floor under the agent, X right, Y up, Z backwards, so that the
//!   agent faces −Z. A body pose in the world is an [`Se2`]: position (x, z) on the floor and a yaw
//!   about +Y, positive counter-clockwise seen from above (a left turn).
//! - **camera**: the body frame raised to the camera height; the panorama's rays are expressed in it.
//!
//! ```
//! use tlo2m_core::{Se2, Equirect};
//! // An agent at (1, 2) facing yaw 90°, i.e. looking towards −X.
//! let world_from_body = Se2::new(1.0, 2.0, 90f64.to_radians());
//! let ahead = world_from_body.transform_point([0.0, -1.0]); // one metre ahead in the body frame
//! assert!((ahead[0] - 0.0).abs() < 1e-12 && (ahead[1] - 2.0).abs() < 1e-12);
//!
//! // Column 0 of the default panorama looks straight ahead.
//! let cam = Equirect::default();
//! let d = cam.ray_in_camera(0.0, cam.height as f32 / 2.0);
//! assert!(d.z < -0.999);
//! ```
#![deny(missing_docs)]

mod action;
pub mod budget;
mod camera;
mod class;
mod grid;
mod point;
mod pose;
mod rng;
pub mod skip;

pub use action::{Action, FORWARD_STEP_M, TURN_STEP_RAD};
pub use camera::{Equirect, Pinhole};
pub use class::{NUM_CLASSES, ObjectClass, class_from_object_name};
pub use grid::{GridSpec, LocalGrid};
pub use point::FloorPoint;
pub use pose::{Se2, Se3, wrap_angle};
pub use rng::Rng;

/// Re-exported vector types, so that downstream crates use the same `glam` as this one.
pub use glam::{DQuat, DVec3, Vec2, Vec3};
