//! The shortest-path expert that drives the noisy agent to a goal on the true map, re-planning
//! from its true pose after every action (docs/protocol.md, "Episodes").

use crate::nav_grid::{DistanceField, NavGrid};
use serde::{Deserialize, Serialize};
use tlo2m_core::{Action, Se2, TURN_STEP_RAD, wrap_angle};

/// Expert settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ExpertConfig {
    /// Stop when the geodesic distance to the goal is below this, metres.
    pub goal_radius_m: f64,
    /// How far along the shortest path the expert looks for a visible waypoint, metres.
    pub lookahead_m: f64,
    /// Turn instead of moving forward when the heading error exceeds this, radians (half a turn).
    pub heading_tolerance_rad: f64,
    /// Clearance beyond the agent's radius that the expert prefers, metres: its path pays for
    /// coming closer to obstacles and its line of sight keeps this margin, so that noisy steps
    /// seldom bump.
    pub margin_m: f64,
    /// Relative extra cost of a step right at the agent's radius from an obstacle.
    pub wall_penalty: f64,
}

impl Default for ExpertConfig {
    fn default() -> Self {
        Self {
            goal_radius_m: 0.2,
            lookahead_m: 1.0,
            heading_tolerance_rad: TURN_STEP_RAD / 2.0,
            margin_m: 0.12,
            wall_penalty: 4.0,
        }
    }
}

/// A shortest-path expert towards one goal.
#[derive(Clone, Debug)]
pub struct Expert<'a> {
    grid: &'a NavGrid,
    to_goal: DistanceField,
    goal: (f64, f64),
    config: ExpertConfig,
}

impl<'a> Expert<'a> {
    /// An expert towards `goal` (must be navigable).
    pub fn new(grid: &'a NavGrid, goal: (f64, f64), config: ExpertConfig) -> crate::Result<Self> {
        let to_goal = grid.weighted_distances_from(goal.0, goal.1, config.margin_m, config.wall_penalty)?;
        Ok(Self { grid, to_goal, goal, config })
    }

    /// Clearance-weighted path length from (x, z) to the goal, metres (at least the geodesic distance).
    pub fn distance_to_goal(&self, x: f64, z: f64) -> Option<f64> {
        self.to_goal.at(x, z)
    }

    /// The goal.
    pub fn goal(&self) -> (f64, f64) {
        self.goal
    }

    /// The action the expert takes at true pose `pose`.
    pub fn act(&self, pose: &Se2) -> Action {
        let Some(d) = self.to_goal.at(pose.x, pose.z) else {
            return Action::Stop;
        };
        if d < self.config.goal_radius_m {
            return Action::Stop;
        }
        // The farthest point along the descent path, within the look-ahead, in straight view.
        let path = self.to_goal.descent_path(pose.x, pose.z, self.config.lookahead_m);
        let here = (pose.x, pose.z);
        let mut target = path.first().copied().unwrap_or(self.goal);
        for p in path.iter().rev() {
            if self.grid.segment_has_clearance(
                here,
                *p,
                self.grid.config().agent_radius_m + self.config.margin_m,
            ) {
                target = *p;
                break;
            }
        }
        let (dx, dz) = (target.0 - pose.x, target.1 - pose.z);
        if dx.hypot(dz) < 1e-9 {
            return Action::MoveForward;
        }
        // Facing (−sin yaw, −cos yaw) = (dx, dz) / |d|.
        let desired = (-dx).atan2(-dz);
        let err = wrap_angle(desired - pose.yaw);
        if err > self.config.heading_tolerance_rad {
            Action::TurnLeft
        } else if err < -self.config.heading_tolerance_rad {
            Action::TurnRight
        } else {
            Action::MoveForward
        }
    }
}
