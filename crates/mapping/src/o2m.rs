//! The object occupancy map: 1 + 14 channels of clamped log-odds on a [`LocalGrid`].

use crate::config::O2mConfig;
use crate::error::{MappingError, Result};
use tlo2m_core::{LocalGrid, NUM_CLASSES, ObjectClass};

/// Channels of an O2M: occupancy, then one per class in id order (paper §III-B: `1 + c`).
pub const NUM_CHANNELS: usize = 1 + NUM_CLASSES;

/// What a known cell holds instead of a log-odds of exactly 0 (which means "never seen"): an
/// update that would land on 0 keeps the sign of its evidence by this much.
pub(crate) const KNOWN_EPSILON: f32 = 1e-6;

/// One channel of an O2M.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Channel {
    /// Probability that an obstacle stands in the cell (between the obstacle band's heights).
    Occupancy,
    /// Probability that an object of this class is in the cell (at any height).
    Class(ObjectClass),
}

impl Channel {
    /// Every channel, in storage order.
    pub fn all() -> impl Iterator<Item = Channel> {
        std::iter::once(Channel::Occupancy).chain(ObjectClass::ALL.into_iter().map(Channel::Class))
    }

    /// Storage index: 0 for occupancy, `1 + class.index()` for a class.
    pub fn index(self) -> usize {
        match self {
            Channel::Occupancy => 0,
            Channel::Class(c) => 1 + c.index(),
        }
    }
}

/// The probability of a log-odds value.
#[inline]
pub fn probability_from_log_odds(l: f32) -> f32 {
    1.0 / (1.0 + (-l).exp())
}

/// Adds `inc` to a log-odds value, clamped to `[lo, hi]`; a result of exactly 0 (unknown) is
/// replaced by [`KNOWN_EPSILON`] with the sign of `inc`, so a cell once seen stays known.
#[inline]
pub(crate) fn accumulate(l: &mut f32, inc: f32, lo: f32, hi: f32) {
    *l = accumulated(*l, inc, lo, hi);
}

/// [`accumulate`] as a value, written without branches (selects only) so that dense loops over
/// planes vectorise: the same result bit for bit, `f32::clamp` spelled out as its two selects.
#[inline(always)]
pub(crate) fn accumulated(l: f32, inc: f32, lo: f32, hi: f32) -> f32 {
    let mut v = l + inc;
    v = if v < lo { lo } else { v };
    v = if v > hi { hi } else { v };
    v = if v == 0.0 { KNOWN_EPSILON.copysign(inc) } else { v };
    if inc == 0.0 { l } else { v }
}

/// An object occupancy map (O2M, paper §III-B): for every cell of an agent-centred [`LocalGrid`],
/// the probability of an obstacle and of each of the 14 object classes, kept as clamped
/// log-odds in `f32`.
///
/// Storage is flat and channel-major: channel `k` (see [`Channel::index`]) is the plane
/// `log_odds()[k·n .. (k+1)·n]` with `n = width·height`, each plane row-major `r * width + c`
/// as [`LocalGrid`] lays it out (column along body X, row along body Z, the reference pose at the
/// grid's centre facing row 0).
///
/// A channel's log-odds is exactly 0 where it has never been observed (probability 0.5,
/// "unknown"), which is distinct from free (negative).
#[derive(Clone, Debug, PartialEq)]
pub struct O2m {
    config: O2mConfig,
    log_odds: Vec<f32>,
}

impl O2m {
    /// An empty (all unknown) map.
    pub fn new(config: O2mConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self { config, log_odds: vec![0.0; NUM_CHANNELS * config.grid.len()] })
    }

    /// A map from planes that are already valid for `config` (validated, of the right size,
    /// clamped, no NaN): no checks but a debug assertion.
    pub(crate) fn from_valid_parts(config: O2mConfig, log_odds: Vec<f32>) -> Self {
        debug_assert_eq!(log_odds.len(), NUM_CHANNELS * config.grid.len());
        Self { config, log_odds }
    }

    /// A map from raw channel-major log-odds (the layout of [`O2m::log_odds`]); values are clamped
    /// to the config's range; NaN is refused.
    pub fn from_log_odds(config: O2mConfig, mut log_odds: Vec<f32>) -> Result<Self> {
        config.validate()?;
        let n = NUM_CHANNELS * config.grid.len();
        if log_odds.len() != n {
            return Err(MappingError::SizeMismatch {
                what: "O2M log-odds",
                expected: n,
                found: log_odds.len(),
            });
        }
        if log_odds.iter().any(|l| l.is_nan()) {
            return Err(MappingError::NotFinite { what: "an O2M log-odds value" });
        }
        for l in &mut log_odds {
            *l = l.clamp(config.min_log_odds, config.max_log_odds);
        }
        Ok(Self { config, log_odds })
    }

    /// The config.
    pub fn config(&self) -> &O2mConfig {
        &self.config
    }

    /// The grid.
    pub fn grid(&self) -> &LocalGrid {
        &self.config.grid
    }

    /// All log-odds, channel-major.
    pub fn log_odds(&self) -> &[f32] {
        &self.log_odds
    }

    /// One channel's plane of log-odds, row-major.
    pub fn plane(&self, channel: Channel) -> &[f32] {
        let n = self.config.grid.len();
        let k = channel.index();
        &self.log_odds[k * n..(k + 1) * n]
    }

    pub(crate) fn log_odds_mut(&mut self) -> &mut [f32] {
        &mut self.log_odds
    }

    fn index(&self, col: usize, row: usize) -> Option<usize> {
        let g = &self.config.grid;
        (col < g.width && row < g.height).then(|| row * g.width + col)
    }

    /// A channel's log-odds at a cell; 0 (unknown) outside the grid.
    pub fn log_odds_at(&self, channel: Channel, col: usize, row: usize) -> f32 {
        self.index(col, row).map_or(0.0, |i| self.plane(channel)[i])
    }

    /// Probability that the cell is occupied; 0.5 where unknown and outside the grid.
    pub fn occupancy(&self, col: usize, row: usize) -> f32 {
        probability_from_log_odds(self.log_odds_at(Channel::Occupancy, col, row))
    }

    /// Probability that an object of `class` is in the cell; 0.5 where unknown and outside the grid.
    pub fn class_probability(&self, class: ObjectClass, col: usize, row: usize) -> f32 {
        probability_from_log_odds(self.log_odds_at(Channel::Class(class), col, row))
    }

    /// Whether any channel of the cell has been observed (false outside the grid).
    pub fn is_known(&self, col: usize, row: usize) -> bool {
        Channel::all().any(|ch| self.log_odds_at(ch, col, row) != 0.0)
    }

    /// Whether the cell is more likely occupied than not.
    pub fn is_occupied(&self, col: usize, row: usize) -> bool {
        self.log_odds_at(Channel::Occupancy, col, row) > 0.0
    }

    /// Whether the cell's occupancy is known and more likely free than not.
    pub fn is_free(&self, col: usize, row: usize) -> bool {
        self.log_odds_at(Channel::Occupancy, col, row) < 0.0
    }

    /// The class most likely in the cell, among those more likely present than not (p > 0.5);
    /// ties go to the lower class id. `None` where no class is likely.
    pub fn most_likely_class(&self, col: usize, row: usize) -> Option<ObjectClass> {
        let i = self.index(col, row)?;
        most_likely_class_at(&self.log_odds, self.config.grid.len(), i)
    }

    /// Number of cells with any channel observed.
    pub fn known_cells(&self) -> usize {
        let n = self.config.grid.len();
        (0..n).filter(|&i| (0..NUM_CHANNELS).any(|k| self.log_odds[k * n + i] != 0.0)).count()
    }

    /// Number of cells more likely occupied than not.
    pub fn occupied_cells(&self) -> usize {
        self.plane(Channel::Occupancy).iter().filter(|&&l| l > 0.0).count()
    }

    /// Number of cells whose occupancy is known and more likely free.
    pub fn free_cells(&self) -> usize {
        self.plane(Channel::Occupancy).iter().filter(|&&l| l < 0.0).count()
    }

    /// Size of the map in memory: its log-odds and its config, bytes.
    pub fn bytes(&self) -> usize {
        self.log_odds.len() * std::mem::size_of::<f32>() + std::mem::size_of::<O2mConfig>()
    }
}

/// The most likely class at flat cell `i` of channel-major planes of `n` cells.
pub(crate) fn most_likely_class_at(log_odds: &[f32], n: usize, i: usize) -> Option<ObjectClass> {
    let mut best: Option<(ObjectClass, f32)> = None;
    for class in ObjectClass::ALL {
        let l = log_odds[(1 + class.index()) * n + i];
        if l > 0.0 && best.is_none_or(|(_, b)| l > b) {
            best = Some((class, l));
        }
    }
    best.map(|(c, _)| c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn channels_are_in_id_order() {
        let all: Vec<Channel> = Channel::all().collect();
        assert_eq!(all.len(), NUM_CHANNELS);
        for (k, ch) in all.iter().enumerate() {
            assert_eq!(ch.index(), k);
        }
        assert_eq!(Channel::Class(ObjectClass::Vase).index(), 14);
    }

    #[test]
    fn accumulate_clamps_and_never_returns_to_unknown() {
        let (lo, hi) = (-2.0, 3.5);
        let mut l = 0.0;
        accumulate(&mut l, 0.5, lo, hi);
        accumulate(&mut l, -0.5, lo, hi);
        assert_eq!(l, -KNOWN_EPSILON);
        for _ in 0..20 {
            accumulate(&mut l, 0.85, lo, hi);
        }
        assert_eq!(l, hi);
        let mut u = 0.0;
        accumulate(&mut u, 0.0, lo, hi);
        assert_eq!(u, 0.0);
    }

    #[test]
    fn empty_map_is_unknown_everywhere() {
        let m = O2m::new(O2mConfig::default()).unwrap();
        assert_eq!(m.known_cells(), 0);
        assert_eq!(m.occupancy(3, 4), 0.5);
        assert!(!m.is_known(3, 4) && !m.is_free(3, 4) && !m.is_occupied(3, 4));
        assert_eq!(m.occupancy(1000, 0), 0.5);
        assert_eq!(m.most_likely_class(1000, 0), None);
        assert!(O2m::from_log_odds(O2mConfig::default(), vec![0.0; 3]).is_err());
    }
}
