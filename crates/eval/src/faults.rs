//! Faults of a homing episode: what goes wrong between the walk out and the return, or on the
//! way, applied by the simulator and never told to the agent. Every method of a benchmark job
//! meets the same faults (one draw per episode, from the episode's seed).
//!
//! - **Scene changes** ([`SceneChanges`], `tlo2m_sim::change`): furniture moved, removed, or
//!   boxes added after the walk, before homing.
//! - **Dropped frames**: each camera frame is lost with probability `dropped`, on the way out
//!   and home; the sensor gives nothing and the agent goes on by dead reckoning. The walk's first
//!   frame always arrives (a teach run begins when the camera has given its first frame: it is
//!   the start node, home).
//! - **Kidnap** ([`Kidnap`]): at the start of homing the robot is carried off and turned.
//! - **Bumper off**: the bumper never fires, out or home (the simulator still stops a blocked
//!   action and counts it).
//!
//! The detector's faults (`Detector::Off`, `DetectorConfig::degraded`) and heavier actuation
//! noise are settings of their own in [`crate::homing::HomingRunConfig`].

use serde::{Deserialize, Serialize};
use tlo2m_core::Rng;
use tlo2m_sim::{Kidnap, SceneChanges};

/// Stream tag of the walk's dropped frames.
const OUTBOUND_DROP_STREAM: u64 = 0x4452_4f50;
/// Stream tag of the homing run's dropped frames.
const HOMING_DROP_STREAM: u64 = 0x4844_5250;
/// Stream tag of the scene changes.
pub(crate) const CHANGE_STREAM: u64 = 0x4348_414e;
/// Stream tag of the kidnap.
pub(crate) const KIDNAP_STREAM: u64 = 0x4b49_444e;

/// The most objects one change (moved, removed, added) may touch: a house has a few dozen.
pub const MAX_CHANGES: usize = 50;

/// The faults of an episode; the default is none. Each field is left out of the resolved config
/// while it has its default, so a run without faults has the config (and digest) it had before
/// faults existed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Faults {
    /// Objects moved, removed or added between the walk and the return.
    #[serde(default, skip_serializing_if = "SceneChanges::is_none")]
    pub changes: SceneChanges,
    /// Probability that a camera frame is lost (out and home; not the walk's first).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub dropped: f64,
    /// The robot carried off at the start of homing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kidnap: Option<Kidnap>,
    /// The bumper never fires.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub bumper_off: bool,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl Faults {
    /// No fault at all.
    pub fn is_none(&self) -> bool {
        *self == Self::default()
    }

    /// Checks the settings: at most [`MAX_CHANGES`] objects of each change, a probability in
    /// [0, 1), a finite distance ≥ 0 and turn.
    pub fn validate(&self) -> Result<(), String> {
        let c = &self.changes;
        if c.moved.max(c.removed).max(c.added) > MAX_CHANGES {
            return Err(format!(
                "moved {}, removed {}, added {}: at most {MAX_CHANGES} objects of each",
                c.moved, c.removed, c.added
            ));
        }
        if !(0.0..1.0).contains(&self.dropped) {
            return Err(format!("dropped = {}: expected a probability in [0, 1)", self.dropped));
        }
        if let Some(k) = self.kidnap
            && !(k.distance_m.is_finite() && k.distance_m >= 0.0 && k.turn_rad.is_finite())
        {
            return Err(format!(
                "kidnap {} m, {} rad: expected a finite distance ≥ 0 and a finite turn",
                k.distance_m, k.turn_rad
            ));
        }
        Ok(())
    }

    /// Whether frame `k` of episode `seed`'s walk is lost.
    pub fn outbound_frame_dropped(&self, seed: u64, k: usize) -> bool {
        k > 0
            && self.dropped > 0.0
            && Rng::derived(seed ^ OUTBOUND_DROP_STREAM, k as u64).chance(self.dropped)
    }

    /// Whether the frame of homing step `k` of episode `seed` is lost (the same for every
    /// method at that step).
    pub fn homing_frame_dropped(&self, seed: u64, k: usize) -> bool {
        self.dropped > 0.0 && Rng::derived(seed ^ HOMING_DROP_STREAM, k as u64).chance(self.dropped)
    }

    /// What the agent's bumper reports of an action the simulator blocked (`collided`).
    pub fn bumper(&self, collided: bool) -> bool {
        collided && !self.bumper_off
    }
}
