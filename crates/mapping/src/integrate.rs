//! Building and growing an [`O2m`] from observations (Algorithm 1's `Integrate` with a fresh
//! observation, paper §III-B): point clouds, panoramas and pinhole images through the inverse
//! sensor model, the fast paths by this thread's [`O2mBuilder`](crate::O2mBuilder), and their
//! slow references.

use crate::builder::with_thread_builder;
use crate::config::O2mConfig;
use crate::error::{MappingError, Result};
use crate::o2m::O2m;
use crate::points::{PanoramaView, PinholeView, PointCloud};
use crate::sensor_model;
use tlo2m_core::Se2;
use tlo2m_sequence::FrameImage;

impl O2m {
    /// The map of one observation's points, in the body frame of the pose it was taken from.
    pub fn from_points(config: O2mConfig, cloud: &PointCloud) -> Result<Self> {
        let mut m = Self::new(config)?;
        m.integrate_points(cloud, Se2::IDENTITY)?;
        Ok(m)
    }

    /// The map of one panorama, in the body frame of the pose it was taken from (the fast path:
    /// see [`O2m::integrate_panorama`]).
    ///
    /// Uses this thread's [`O2mBuilder`](crate::O2mBuilder), so that repeated calls reuse its
    /// scratch and cell geometry.
    pub fn from_panorama(config: O2mConfig, view: &PanoramaView) -> Result<Self> {
        with_thread_builder(|b| b.from_panorama(config, view))
    }

    /// The map of one frame of a recording, panorama or pinhole, in the body frame of the pose
    /// it was taken from ([`O2m::from_panorama`], [`O2m::from_pinhole`]).
    pub fn from_frame(config: O2mConfig, image: &FrameImage) -> Result<Self> {
        match image {
            FrameImage::Panorama { obs, camera } => {
                Self::from_panorama(config, &PanoramaView::from_observation(obs, camera)?)
            }
            FrameImage::Pinhole { obs, camera } => {
                Self::from_pinhole(config, &PinholeView::from_observation(obs, camera)?)
            }
        }
    }

    /// Inserts an observation's points, taken at `map_from_body` relative to this map's reference
    /// pose (Algorithm 1's Integrate with a fresh observation). Every point's ray is traced on its
    /// own from the cloud's sensor along its line (Amanatides–Woo): the general path, for any
    /// camera. Sparse clouds leave unknown gaps between their rays far away; for panoramas prefer
    /// [`O2m::integrate_panorama`]. Points with NaN or infinite coordinates are skipped.
    pub fn integrate_points(&mut self, cloud: &PointCloud, map_from_body: Se2) -> Result<()> {
        check_finite(&map_from_body)?;
        if !cloud.sensor_in_body.is_finite() {
            return Err(MappingError::NotFinite { what: "the point cloud's sensor position" });
        }
        let mut marks = sensor_model::marks_from_points(self.config(), cloud, &map_from_body);
        marks.apply(self);
        Ok(())
    }

    /// Inserts a panorama taken at `map_from_body`: the fast path. All pixels of a panorama column
    /// share one azimuth, so the column is treated as one beam of the width of a column: its
    /// pixels' free intervals are merged and every cell whose centre lies in the column's azimuth
    /// sector and inside the merged intervals is free, while hits are splatted per pixel. Unlike
    /// [`O2m::integrate_points`] (one line per pixel), this leaves no unknown stripes between
    /// columns far from the camera. Its oracle is [`O2m::integrate_panorama_reference`], which it
    /// equals exactly.
    ///
    /// Uses this thread's [`O2mBuilder`](crate::O2mBuilder), whose cell geometry is cached for the
    /// last pose it saw.
    pub fn integrate_panorama(&mut self, view: &PanoramaView, map_from_body: Se2) -> Result<()> {
        with_thread_builder(|b| b.integrate_panorama(self, view, map_from_body))
    }

    /// The map of one pinhole image (narrow field of view, z-depth), in the body frame of the pose
    /// it was taken from: see [`O2m::integrate_pinhole`].
    pub fn from_pinhole(config: O2mConfig, view: &PinholeView) -> Result<Self> {
        with_thread_builder(|b| b.from_pinhole(config, view))
    }

    /// Inserts a pinhole image taken at `map_from_body` (the agent's pose relative to this map's
    /// reference pose, e.g. from odometry): the fast pinhole path. The camera's azimuth is cut into
    /// sectors about one pixel wide, and each sector is one beam of the panorama path's model:
    /// a cell is free when its centre lies in a sector inside the union of the free intervals of
    /// that sector's pixels; hits are splatted per pixel (see the sensor model's docs). So frames
    /// of a narrow camera fused at their relative poses cover what a panorama would, without the
    /// unknown stripes that [`O2m::integrate_points`]' per-ray lines leave far away. Its oracle is
    /// [`O2m::integrate_pinhole_reference`], which it equals exactly.
    ///
    /// Uses this thread's [`O2mBuilder`](crate::O2mBuilder).
    pub fn integrate_pinhole(&mut self, view: &PinholeView, map_from_body: Se2) -> Result<()> {
        with_thread_builder(|b| b.integrate_pinhole(self, view, map_from_body))
    }

    /// The slow, obvious reference of [`O2m::integrate_pinhole`], for tests: every pixel's free
    /// interval tested against every cell on its own.
    pub fn integrate_pinhole_reference(&mut self, view: &PinholeView, map_from_body: Se2) -> Result<()> {
        check_finite(&map_from_body)?;
        let mut marks = sensor_model::marks_from_pinhole_reference(self.config(), view, &map_from_body);
        marks.apply(self);
        Ok(())
    }

    /// The slow, obvious reference of [`O2m::integrate_panorama`], for tests and benchmarks:
    /// every pixel's free interval is tested against every cell on its own (no merging, no cached
    /// geometry), a few hundred times slower.
    pub fn integrate_panorama_reference(&mut self, view: &PanoramaView, map_from_body: Se2) -> Result<()> {
        check_finite(&map_from_body)?;
        let mut marks = sensor_model::marks_from_panorama_reference(self.config(), view, &map_from_body);
        marks.apply(self);
        Ok(())
    }
}

fn check_finite(t: &Se2) -> Result<()> {
    if t.is_finite() { Ok(()) } else { Err(MappingError::NotFinite { what: "the relative pose" }) }
}
