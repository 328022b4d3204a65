//! The robot carried off: at the start of the return it is picked up and put down `distance_m`
//! away, turned by `turn_rad`, without being told (the fault `kidnap` of the benchmark).

use crate::nav_grid::NavGrid;
use serde::{Deserialize, Serialize};
use tlo2m_core::{Rng, Se2};

/// Directions tried around the robot (evenly spaced, in a seeded order).
const DIRECTIONS: usize = 72;

/// How far the robot is carried and turned.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Kidnap {
    /// Straight-line distance, metres.
    pub distance_m: f64,
    /// Turn, radians (left or right, drawn).
    pub turn_rad: f64,
}

impl Kidnap {
    /// Where the robot standing at `from` is put down: `distance_m` away in the first of
    /// 72 directions (in an order drawn from `rng`) where it can stand in the main
    /// navigable region and the way there is open floor (carried across the room, not through a
    /// wall), else in the first where it can stand at all; turned by `turn_rad` one way or the
    /// other. `None` when no direction has a spot (the distance is larger than the scene).
    pub fn place(&self, nav: &NavGrid, from: Se2, rng: &mut Rng) -> Option<Se2> {
        let sign = if rng.chance(0.5) { 1.0 } else { -1.0 };
        let mut order: Vec<usize> = (0..DIRECTIONS).collect();
        rng.shuffle(&mut order);
        let spots: Vec<Se2> = order
            .into_iter()
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / DIRECTIONS as f64;
                Se2::new(
                    from.x + self.distance_m * a.cos(),
                    from.z + self.distance_m * a.sin(),
                    tlo2m_core::wrap_angle(from.yaw + sign * self.turn_rad),
                )
            })
            .filter(|to| nav.check_pose(to).is_ok())
            .collect();
        let open = |to: &&Se2| nav.segment_is_free((from.x, from.z), (to.x, to.z));
        spots.iter().find(open).or(spots.first()).copied()
    }
}
