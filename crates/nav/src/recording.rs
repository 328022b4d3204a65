//! Memories from recordings: a walk recorded earlier — a tlo2m sequence folder or a TUM RGB-D
//! folder — replayed through [`MemoryBuilder`] as if the agent were walking it now, with the
//! frames' depth scale checked on the way ([`DepthScaleCheck`]): a recording in the wrong depth
//! unit would otherwise build a map of rooms ten times too large or too small.

use crate::{Memory, MemoryBuilder, MemoryConfig, Method, NavError, PlaceJudge, Result};
use tlo2m_core::Se2;
use tlo2m_sequence::{DepthScaleCheck, PinholeObservation, SequenceReader, TumSequence};

/// Stops the build when the frames' depth is not at the scale of rooms; the hint, appended to
/// the error, says in which unit the depth was read and how to change it.
#[derive(Clone, Copy, Debug)]
pub enum DepthCheck<'a> {
    /// Check the depth scale, with this hint in the error.
    Check {
        /// Where the depth unit came from and how to override it.
        hint: &'a str,
    },
    /// Build whatever the depth says.
    Skip,
}

/// Builds the memory of a tlo2m sequence: Algorithm 1 over its panoramas, the actions between
/// them and their bumper.
pub fn map_sequence(
    reader: &SequenceReader,
    method: Method,
    config: MemoryConfig,
    judge: Option<&mut dyn PlaceJudge>,
    depth_check: DepthCheck,
) -> Result<Memory> {
    let mut builder = MemoryBuilder::new(method, config, reader.info().camera, judge)?;
    let steps = reader.steps();
    let mut depth = DepthScaleCheck::default();
    for (k, step) in steps.iter().enumerate() {
        let obs = reader.frame(k)?;
        depth.add(&obs.depth_m);
        builder.observe(&obs).map_err(|e| NavError::at_frame(reader.dir(), k, e))?;
        // The bumper of action k is recorded with the frame it led to.
        builder.moved(step.action, steps.get(k + 1).is_some_and(|s| s.bumped));
    }
    if let DepthCheck::Check { hint } = depth_check {
        depth.check(reader.dir(), hint)?;
    }
    builder.finish()
}

/// How a TUM RGB-D folder becomes a memory.
#[derive(Clone, Copy, Debug)]
pub struct TumMapping<'a> {
    /// Use every `stride`-th frame (1: all).
    pub stride: usize,
    /// The method; φ and ψ judge panoramas only, so its rule falls back to distance here.
    pub method: Method,
    /// The memory's settings.
    pub config: MemoryConfig,
    /// The depth-scale check.
    pub depth_check: DepthCheck<'a>,
}

/// What a TUM build used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TumMapped {
    /// The stride the frames were taken with.
    pub stride: usize,
    /// Frames mapped: those of the stride with a pose in the poses file.
    pub frames: usize,
    /// Frames of the stride, with a pose or without.
    pub taken: usize,
    /// Instances of the 14 classes the segmenter found, over all frames (0 without one).
    pub instances: usize,
}

/// Class masks for a pinhole frame, from an instance-segmentation model run by the caller: the
/// mask (one class id per pixel) and the number of instances of the 14 classes in it.
pub type Segment<'s> = dyn FnMut(
        &PinholeObservation,
    ) -> std::result::Result<(Vec<u8>, usize), Box<dyn std::error::Error + Send + Sync>>
    + 's;

/// Builds the memory of a TUM RGB-D folder opened with a poses file: its pinhole frames, the
/// poses file's motion between them as the odometry, the distance rule. With `segment`, each
/// frame's class mask comes from it instead of the folder's masks.
pub fn map_tum(
    seq: &TumSequence,
    mapping: TumMapping,
    mut segment: Option<&mut Segment>,
) -> Result<(Memory, TumMapped)> {
    let dir = seq.dir();
    if mapping.stride == 0 {
        return Err(NavError::Config("stride 0: expected 1 or more".into()));
    }
    if !mapping.method.uses_maps() {
        return Err(NavError::Config(format!(
            "method {}: remembers commanded actions only, and a TUM recording has none",
            mapping.method
        )));
    }
    let frames: Vec<(usize, Se2)> = seq
        .frames()
        .iter()
        .enumerate()
        .step_by(mapping.stride)
        .filter_map(|(k, f)| f.odometry().map(|o| (k, o)))
        .collect();
    let taken = seq.len().div_ceil(mapping.stride);
    if frames.is_empty() {
        return Err(NavError::Config(format!(
            "{}: no frame has a pose in the poses file within 0.02 s",
            dir.display()
        )));
    }
    let mut instances = 0;
    let mut depth = DepthScaleCheck::default();
    let mut builder = MemoryBuilder::for_pinhole(mapping.method, mapping.config, *seq.camera())?;
    let mut last: Option<Se2> = None;
    for &(k, odo) in &frames {
        if let Some(prev) = last {
            let delta = prev.inverse().compose(&odo);
            let sigma = builder.odometry_sigma(&delta);
            builder.moved_by(delta, sigma)?;
        }
        last = Some(odo);
        let mut obs = seq.frame(k)?;
        depth.add(&obs.depth_m);
        if let Some(segment) = segment.as_deref_mut() {
            let (mask, found) = segment(&obs).map_err(|e| NavError::at_frame(dir, k, e))?;
            obs.semantic = Some(mask);
            instances += found;
        }
        builder.observe_pinhole(&obs).map_err(|e| NavError::at_frame(dir, k, e))?;
    }
    if let DepthCheck::Check { hint } = mapping.depth_check {
        depth.check(dir, hint)?;
    }
    let memory = builder.finish()?;
    Ok((memory, TumMapped { stride: mapping.stride, frames: frames.len(), taken, instances }))
}

impl std::fmt::Display for TumMapped {
    /// `N frames (every K-th, all with a pose)` or `… M without a pose skipped)`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} frames (", self.frames)?;
        if self.stride > 1 {
            write!(f, "every {}-th, ", self.stride)?;
        }
        match self.taken - self.frames {
            0 => write!(f, "all with a pose)"),
            n => write!(f, "{n} without a pose skipped)"),
        }
    }
}
