//! tlo2m's indoor-home simulator: what the paper's agent sees and how it moves, without Habitat.
//!
//! Key types:
//! - [`Scene`], built with [`SceneBuilder`]: triangles grouped into objects with classes and
//!   materials; from procedural houses ([`house`]), OBJ/glTF files and Sweet Home 3D homes
//!   ([`import`]) or code.
//! - [`Bvh`]: the ray-casting acceleration structure (4-wide, collapsed from the binary SAH tree
//!   [`BinaryBvh`]); [`Renderer`] casts panoramas with it, or with anything that is [`CastRay`].
//! - [`NavGrid`]: what the agent's cylinder can stand on, geodesic distances, collisions.
//! - [`Agent`] motion with actuation noise ([`NoiseModel`]), the shortest-path [`Expert`], and
//!   outbound [`Episode`]s.
//!
//! Ground truth lives here and only here: the homing agent's crate does not depend on this one.
#![deny(missing_docs)]

mod bvh;
pub mod change;
pub mod detector;
mod episode;
mod error;
mod expert;
mod groundtruth;
pub mod house;
pub mod import;
mod kidnap;
mod motion;
mod nav_grid;
mod record;
mod render;
mod scene;
mod scenes;
mod topdown;
mod tum_render;
mod world;

pub use bvh::{BinaryBvh, Bvh, CastRay, FAN_PACKET, Hit, MAX_LEAF_TRIANGLES, Ray};
pub use change::{Change, ChangeKind, SceneChanges, change_world};
pub use detector::{Detector, DetectorConfig, DetectorStats, FrameGeometry, GroundTruthFrame, clutter_flags};
pub use episode::{Episode, EpisodeConfig, generate_episode};
pub use error::{Result, SimError};
pub use expert::{Expert, ExpertConfig};
pub use groundtruth::{StampedPose, read_groundtruth, tum_from_poses, write_groundtruth};
pub use kidnap::Kidnap;
pub use motion::{Agent, Body, Motion, NoiseKind, NoiseModel, StepOutcome, apply_motion};
pub use nav_grid::{DistanceField, NavGrid, NavGridConfig};
pub use record::{FRAME_INTERVAL_S, Observer, RecordConfig, record_episode};
pub use render::{
    CAMERA_HEIGHT_M, Frame, PinholeMount, RenderConfig, Renderer, face_normals, pinhole_rays, texture_color,
};
pub use scene::{
    Material, MaterialId, ObjectId, ObjectKind, Room, RoomKind, Scene, SceneBuilder, SceneObject, Texture,
    linear_to_srgb, srgb_to_linear,
};
pub use scenes::{Split, house_seed, load_scene, scene_list, sh3d_scene_names, two_rooms};
pub use topdown::TopDown;
pub use tum_render::{EPISODE_FILE, export_tum_rendered, has_episode, read_recorded_episode};
pub use world::{SceneInfo, World};
