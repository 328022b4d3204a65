//! [`O2mBuilder`]: the fast panorama path with its scratch and geometry tables kept between calls.

use crate::config::O2mConfig;
use crate::error::{MappingError, Result};
use crate::o2m::O2m;
use crate::points::{PanoramaView, PinholeView};
use crate::sensor_model::{PanoramaScratch, PinholeScratch};
use std::cell::RefCell;
use tlo2m_core::Se2;

/// Builds O2Ms from panoramas (and pinhole images, [`O2mBuilder::from_pinhole`]), keeping what one
/// call can leave for the next (the executor pattern): the per-cell marks, the interval buffers,
/// the camera's `sin_cos` tables (for pinholes: every pixel's sector and horizontal scale) and, per
/// grid, camera width and pose, every cell's column and distance from the sensor. A warm builder
/// allocates nothing but the map it returns, and evaluates no `atan2` or `sqrt` per cell.
///
/// [`O2m::from_panorama`] and [`O2m::integrate_panorama`] use one builder per thread, so holding
/// one is only worth it to control where its memory (about 0.3 MB for a 128 × 128 grid) lives.
/// Its maps equal theirs, and [`O2m::integrate_panorama_reference`]'s, bit for bit.
///
/// ```
/// use tlo2m_core::Equirect;
/// use tlo2m_mapping::{O2m, O2mBuilder, O2mConfig, PanoramaView};
/// let cam = Equirect::default();
/// let depth = vec![2.0f32; cam.width * cam.height];
/// let view = PanoramaView::new(&depth, &[], cam, 0.88).unwrap();
/// let mut builder = O2mBuilder::new();
/// let map = builder.from_panorama(O2mConfig::default(), &view).unwrap();
/// assert_eq!(map, O2m::from_panorama(O2mConfig::default(), &view).unwrap());
/// ```
pub struct O2mBuilder {
    scratch: PanoramaScratch,
    pinhole: PinholeScratch,
}

impl Default for O2mBuilder {
    fn default() -> Self {
        Self::new()
    }
}

impl std::fmt::Debug for O2mBuilder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("O2mBuilder").finish_non_exhaustive()
    }
}

impl O2mBuilder {
    /// A builder with nothing cached yet (the first call fills its tables).
    pub fn new() -> Self {
        Self { scratch: PanoramaScratch::new(), pinhole: PinholeScratch::new() }
    }

    /// The map of one panorama, in the body frame of the pose it was taken from: as
    /// [`O2m::from_panorama`].
    pub fn from_panorama(&mut self, config: O2mConfig, view: &PanoramaView) -> Result<O2m> {
        config.validate()?;
        self.scratch.mark_panorama(&config, view, &Se2::IDENTITY);
        Ok(O2m::from_valid_parts(config, self.scratch.marks.fresh_planes(&config)))
    }

    /// Inserts a panorama taken at `map_from_body` into `map`: as [`O2m::integrate_panorama`].
    /// The cell geometry is cached for the last pose seen, so a sequence of calls at the same
    /// pose (the identity, for fresh maps) is the fast case; a new pose rebuilds it once.
    pub fn integrate_panorama(
        &mut self,
        map: &mut O2m,
        view: &PanoramaView,
        map_from_body: Se2,
    ) -> Result<()> {
        if !map_from_body.is_finite() {
            return Err(MappingError::NotFinite { what: "the relative pose" });
        }
        let config = *map.config();
        self.scratch.mark_panorama(&config, view, &map_from_body);
        self.scratch.marks.apply(map);
        Ok(())
    }

    /// The map of one pinhole image, in the body frame of the pose it was taken from: as
    /// [`O2m::from_pinhole`].
    pub fn from_pinhole(&mut self, config: O2mConfig, view: &PinholeView) -> Result<O2m> {
        config.validate()?;
        self.pinhole.mark_pinhole(&config, view, &Se2::IDENTITY);
        Ok(O2m::from_valid_parts(config, self.pinhole.marks.fresh_planes(&config)))
    }

    /// Inserts a pinhole image taken at `map_from_body` into `map`: as [`O2m::integrate_pinhole`].
    /// The camera's tables are cached for the last camera and mount, the cell geometry for the
    /// last pose.
    pub fn integrate_pinhole(&mut self, map: &mut O2m, view: &PinholeView, map_from_body: Se2) -> Result<()> {
        if !map_from_body.is_finite() {
            return Err(MappingError::NotFinite { what: "the relative pose" });
        }
        let config = *map.config();
        self.pinhole.mark_pinhole(&config, view, &map_from_body);
        self.pinhole.marks.apply(map);
        Ok(())
    }
}

thread_local! {
    /// The builder behind [`O2m::from_panorama`] and [`O2m::integrate_panorama`].
    static BUILDER: RefCell<O2mBuilder> = RefCell::new(O2mBuilder::new());
}

/// Runs `f` with this thread's builder (a fresh one if it is in use or already destroyed).
pub(crate) fn with_thread_builder<T>(mut f: impl FnMut(&mut O2mBuilder) -> T) -> T {
    match BUILDER.try_with(|cell| cell.try_borrow_mut().ok().map(|mut b| f(&mut b))) {
        Ok(Some(t)) => t,
        _ => f(&mut O2mBuilder::new()),
    }
}
