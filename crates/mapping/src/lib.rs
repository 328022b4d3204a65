//! Back-projection and the object occupancy map (O2M) of the paper's §III-B, with its fusion
//! (Algorithm 1's `Integrate`), compact storage, matching features and pictures.
//!
//! Key types and functions:
//! - [`PanoramaView`], [`points_from_panorama`], [`points_from_pinhole`]: depth and class images
//!   to a [`PointCloud`] of [`LabelledPoint`]s in the body frame (X right, Y up from the floor,
//!   Z backwards; the agent faces −Z).
//! - [`O2m`]: 1 + 14 channels (occupancy, then the classes in id order) of clamped log-odds on a
//!   [`LocalGrid`](tlo2m_core::LocalGrid); built by the inverse sensor model of [`O2mConfig`]
//!   from panoramas ([`O2m::from_panorama`], fast) or any point cloud ([`O2m::from_points`]), and
//!   grown with [`O2m::integrate_points`], [`O2m::integrate_panorama`] and [`O2m::integrate_map`].
//! - [`PinholeView`], [`O2m::from_pinhole`], [`O2m::integrate_pinhole`]: the same for pinhole
//!   images (narrow field of view, z-depth: TUM RGB-D frames, views cut from panoramas), fused
//!   into one local map at their relative SE(2) poses.
//! - [`O2mBuilder`]: the fast panorama path with its scratch and per-cell geometry kept between
//!   calls (what [`O2m::from_panorama`] uses, one per thread).
//! - [`QuantizedO2m`]: one byte per channel and cell, unknown kept exact.
//! - [`O2m::matching_channels`]: the planes and weights the matcher correlates.
//! - [`o2m_image`]: a Fig. 1-style picture with a legend.
//!
//! ```
//! use tlo2m_core::{Equirect, ObjectClass};
//! use tlo2m_mapping::{O2m, O2mConfig, PanoramaView};
//! // A panorama that sees a chair 1 m ahead (columns 0, 1, 2 and W − 1, W − 2: within ±3° of
//! // straight ahead), just below the horizon, and nothing else.
//! let cam = Equirect::default();
//! let mut depth = vec![0.0f32; cam.width * cam.height];
//! let mut semantic = vec![0u8; cam.width * cam.height];
//! let v = cam.height / 2;
//! for u in [0, 1, 2, cam.width - 1, cam.width - 2] {
//!     depth[v * cam.width + u] = 1.0;
//!     semantic[v * cam.width + u] = ObjectClass::Chair.id();
//! }
//! let view = PanoramaView::new(&depth, &semantic, cam, 0.88).unwrap();
//! let map = O2m::from_panorama(O2mConfig::default(), &view).unwrap();
//! let (c, r) = map.grid().cell_of(0.01, -1.0).unwrap(); // 1 m ahead in the body frame
//! assert!(map.occupancy(c, r) > 0.5);
//! assert_eq!(map.most_likely_class(c, r), Some(ObjectClass::Chair));
//! let (cf, rf) = map.grid().cell_of(0.01, -0.5).unwrap(); // seen through: free
//! assert!(map.is_free(cf, rf));
//! assert!(!map.is_known(10, 10)); // never seen: unknown
//! ```
#![deny(missing_docs)]

mod builder;
mod config;
mod error;
mod features;
pub mod font;
mod fuse;
mod image;
mod integrate;
mod o2m;
mod points;
mod quantize;
mod sensor_model;

pub use builder::O2mBuilder;
pub use config::O2mConfig;
pub use error::{MappingError, Result};
pub use features::{
    CLASS_FEATURE_WEIGHT, FEATURE_BLUR_CELLS, FREE_FEATURE_SCALE, FeatureMode, MatchingFeatures,
    OCCUPANCY_FEATURE_WEIGHT, class_feature, occupancy_feature,
};
pub use fuse::Resampling;
pub use image::{MAX_PX_PER_CELL, MapImage, MapPoint, Overlay, o2m_image, o2m_image_with};
pub use o2m::{Channel, NUM_CHANNELS, O2m, probability_from_log_odds};
pub use points::{
    LabelledPoint, PanoramaView, PinholeMount, PinholeView, PointCloud, points_from_panorama,
    points_from_pinhole,
};
pub use quantize::{QuantizedO2m, UNKNOWN_CODE};
