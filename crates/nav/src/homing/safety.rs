//! The homing agent's safety layer ([`Clearance`]): what the robot has seen lately, kept where
//! it saw it, and the check of every action against it before the action is taken.
//!
//! The node maps show what the outbound walk saw; the robot also sees now. Each frame's
//! obstacles (the occupied cells of its O2M near the robot) go into a short memory in the
//! frame of the agent's *odometry* — its dead reckoning, never corrected by a match — so that a
//! relocalisation jump does not move them: over the few actions they are kept, dead reckoning
//! is good to centimetres. The camera cannot see the floor within about its own height of the
//! robot (the panorama looks at most 45° down), so a low obstacle is seen from afar and then
//! remembered, not seen, as the robot closes in; this memory is what keeps it.
//!
//! The check: a forward step moves the robot's disc along its heading by at most the longest
//! step the actuation noise gives, and must end with [`SafetyConfig::margin_m`] beyond the
//! radius to every remembered obstacle ahead, so that the turns after it (which drift forward a
//! few centimetres) touch nothing either. A step that fails the check is not taken: the agent
//! looks again and re-plans with what it sees. If the new plan starts with such a step too, the
//! robot is in a tight spot: it takes the step when it touches nothing seen, and turns away when
//! it would (twice in a row at most: then the bumper, the last resort, decides).

use serde::{Deserialize, Serialize};
use tlo2m_core::Se2;
use tlo2m_mapping::{Channel, O2m};

/// A step "comes closer" to an obstacle when it passes it by this much less than the robot's
/// distance to it now, metres (a cell's half-width: less is quantisation).
const CLOSER_TOLERANCE_M: f64 = 0.025;

/// Settings of the safety layer.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SafetyConfig {
    /// Check actions against what the robot saw lately (off: today's bump-and-replan agent,
    /// kept as `tlo2m_bumper` for comparison).
    pub enabled: bool,
    /// Clearance kept beyond the agent's radius where a forward step ends, metres: the forward
    /// drift of the turns that may follow (up to 5 cm a turn under the default noise) and the
    /// error of dead reckoning over the actions an obstacle is remembered.
    pub margin_m: f64,
    /// The longest forward drift of a turn, metres (0.05 under the default noise).
    pub max_turn_drift_m: f64,
    /// Clearance beyond the radius below which a step counts as touching, metres: how far an
    /// obstacle's surface may lie in front of the centre of the map cell that shows it (half a
    /// 5 cm cell) plus the simulator's or the world's own rasterisation of it.
    pub contact_margin_m: f64,
    /// The longest forward step the actuation noise gives, metres (0.30: the default noise's
    /// 0.25 m ± 20 %).
    pub max_step_m: f64,
    /// Obstacles seen are remembered for this many actions.
    pub keep_actions: usize,
    /// Obstacles farther than this from the robot when seen are not remembered, metres (only
    /// what the next steps can reach matters).
    pub range_m: f64,
    /// A forward step whose last frame is older than this many actions takes a fresh frame for
    /// its check (the turns of a plan drift the robot by centimetres that dead reckoning does
    /// not know).
    pub max_frame_age_actions: usize,
    /// Extra clearance the planner keeps beyond the radius as a hard constraint (its first
    /// attempt; without a path it tries the bare radius, then less), metres.
    pub plan_margin_m: f64,
}

impl Default for SafetyConfig {
    /// Chosen on the training houses (docs/benchmark.md, "Collision-free homing").
    fn default() -> Self {
        Self {
            enabled: true,
            margin_m: 0.08,
            contact_margin_m: 0.05,
            max_turn_drift_m: 0.05,
            max_step_m: 0.30,
            keep_actions: 12,
            range_m: 1.5,
            max_frame_age_actions: 2,
            plan_margin_m: 0.0,
        }
    }
}

impl SafetyConfig {
    /// Today's agent: no checks, no planning margin.
    pub const OFF: SafetyConfig = SafetyConfig {
        enabled: false,
        margin_m: 0.0,
        contact_margin_m: 0.0,
        max_turn_drift_m: 0.0,
        max_step_m: 0.0,
        keep_actions: 0,
        range_m: 0.0,
        max_frame_age_actions: usize::MAX,
        plan_margin_m: 0.0,
    };
}

/// One remembered obstacle: a cell centre in the odometry frame and the action count when seen.
#[derive(Clone, Copy, Debug)]
struct Seen {
    x: f64,
    z: f64,
    at: usize,
}

/// The short memory of obstacles seen, in the odometry frame, and the checks against it.
#[derive(Clone, Debug)]
pub struct Clearance {
    config: SafetyConfig,
    radius_m: f64,
    /// Dead-reckoned pose (nominal motions, bumps stopping forward steps), from the start of
    /// homing; never corrected.
    odometry: Se2,
    actions: usize,
    seen: Vec<Seen>,
    /// The node map's obstacles near the robot (and its bump marks), odometry frame, as
    /// [`Clearance::set_mapped`] placed them for this step.
    mapped: Vec<[f64; 2]>,
}

impl Clearance {
    /// An empty memory for an agent of `radius_m`.
    pub fn new(config: SafetyConfig, radius_m: f64) -> Self {
        Self { config, radius_m, odometry: Se2::IDENTITY, actions: 0, seen: Vec::new(), mapped: Vec::new() }
    }

    /// The settings.
    pub fn config(&self) -> &SafetyConfig {
        &self.config
    }

    /// The dead-reckoned pose.
    pub fn odometry(&self) -> Se2 {
        self.odometry
    }

    /// The agent moved (nominally) by `forward_m` and turned by `dyaw`: forget what is too old.
    pub fn moved(&mut self, forward_m: f64, dyaw: f64) {
        self.odometry = self.odometry.advanced(forward_m, dyaw);
        self.actions += 1;
        let oldest = self.actions.saturating_sub(self.config.keep_actions);
        self.seen.retain(|s| s.at >= oldest);
    }

    /// Remembers the occupied cells (log-odds above `occupied_log_odds`) of `current`, the O2M of
    /// the frame just taken (body frame), within `range_m`.
    pub fn observed(&mut self, current: &O2m, occupied_log_odds: f32) {
        if !self.config.enabled {
            return;
        }
        let g = *current.grid();
        let occ = current.plane(Channel::Occupancy);
        let range2 = self.config.range_m * self.config.range_m;
        for r in 0..g.height {
            for c in 0..g.width {
                if occ[r * g.width + c] <= occupied_log_odds {
                    continue;
                }
                let (x, z) = g.center(c, r);
                if x * x + z * z > range2 {
                    continue;
                }
                let p = self.odometry.transform_point([x, z]);
                self.seen.push(Seen { x: p[0], z: p[1], at: self.actions });
            }
        }
    }

    /// The obstacles the memory's map shows near the robot, in the frame whose pose of the agent
    /// is `belief` (the target node's): checked along with what the robot saw, until the next
    /// call. The node map saw low obstacles from afar on the way out that the camera cannot see
    /// up close.
    pub fn set_mapped(&mut self, belief: &Se2, obstacles: impl IntoIterator<Item = [f64; 2]>) {
        let to_odometry = self.odometry.compose(&belief.inverse());
        self.mapped.clear();
        self.mapped.extend(obstacles.into_iter().map(|p| to_odometry.transform_point(p)));
    }

    /// The remembered obstacles, in the frame whose pose of the agent is `belief` (e.g. the
    /// target node's): for the planner.
    pub fn obstacles_in(&self, belief: &Se2) -> impl Iterator<Item = [f64; 2]> + '_ {
        let to = belief.compose(&self.odometry.inverse());
        self.seen.iter().map(move |s| to.transform_point([s.x, s.z]))
    }

    /// Whether a forward step from here keeps its clearance to every remembered obstacle: the
    /// disc swept along the heading for `max_step_m` stays `margin_m` beyond the radius of each
    /// obstacle ahead (those behind the robot's centre cannot be reached moving forward), or at
    /// least touches nothing ([`Clearance::forward_is_clear`]) and comes no closer to anything
    /// than the robot stands now (a robot that starts in a tight spot may leave it along a wall,
    /// but not towards one, nor towards something else farther off: being close to one thing
    /// already is no licence to close in on another).
    pub fn forward_is_safe(&self) -> bool {
        let (swept, now) = self.forward_distances();
        swept >= self.radius_m + self.config.margin_m
            || (swept >= now - CLOSER_TOLERANCE_M && swept >= self.radius_m + self.config.contact_margin_m)
    }

    /// Whether a forward step from here touches nothing remembered: the swept disc stays
    /// `contact_margin_m` beyond the radius of everything ahead (a tight spot's way out).
    pub fn forward_is_clear(&self) -> bool {
        self.forward_distances().0 >= self.radius_m + self.config.contact_margin_m
    }

    /// Whether a turn started `offset_rad` from the current heading (positive: to the left)
    /// touches nothing remembered with its forward drift (up to `max_turn_drift_m`).
    pub fn turn_is_clear(&self, offset_rad: f64) -> bool {
        self.turn_clearance(offset_rad) >= self.radius_m + self.config.contact_margin_m
    }

    /// The least distance from the path of a turn's drift, started `offset_rad` from the current
    /// heading, to a remembered obstacle that the drift comes closer to (∞ when none), metres.
    pub fn turn_clearance(&self, offset_rad: f64) -> f64 {
        let (c, s) = (offset_rad.cos(), offset_rad.sin());
        let mut least = f64::INFINITY;
        for (along, lateral) in self.ahead_all() {
            // Rotate into the turned heading (positive offsets turn left, where lateral < 0).
            let a = along * c - lateral * s;
            let l = along * s + lateral * c;
            if a < 0.0 {
                continue;
            }
            let swept = (a - a.min(self.config.max_turn_drift_m)).hypot(l);
            if swept < a.hypot(l) - CLOSER_TOLERANCE_M {
                least = least.min(swept);
            }
        }
        least
    }

    /// The least distance from the disc's centre, swept along the heading for `max_step_m`, to a
    /// remembered obstacle ahead, and the least distance to one now (∞ when none), metres.
    fn forward_distances(&self) -> (f64, f64) {
        let (mut swept, mut now) = (f64::INFINITY, f64::INFINITY);
        for (along, lateral) in self.ahead() {
            let t = along.min(self.config.max_step_m);
            swept = swept.min((along - t).hypot(lateral));
            now = now.min(along.hypot(lateral));
        }
        (swept, now)
    }

    /// Of the two turns, the one towards the side with fewer remembered obstacles within reach
    /// ahead: `true` for left.
    pub fn freer_side_is_left(&self) -> bool {
        let reach = self.radius_m + self.config.margin_m + self.config.max_step_m;
        let (mut left, mut right) = (0usize, 0usize);
        for (along, lateral) in self.ahead() {
            if along.hypot(lateral) < reach {
                // Body frame: +x is to the right.
                if lateral > 0.0 { right += 1 } else { left += 1 }
            }
        }
        left <= right
    }

    /// The remembered and mapped obstacles ahead of the robot's centre, as (along the heading, to the
    /// right), metres.
    fn ahead(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.ahead_all().filter(|&(along, _)| along >= 0.0)
    }

    /// Every remembered and mapped obstacle in the body frame, as (along the heading, to the
    /// right), metres.
    fn ahead_all(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        let to_body = self.odometry.inverse();
        self.seen.iter().map(|s| [s.x, s.z]).chain(self.mapped.iter().copied()).map(move |q| {
            let p = to_body.transform_point(q);
            // The body faces −Z; +X is to the right.
            (-p[1], p[0])
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tlo2m_core::LocalGrid;
    use tlo2m_mapping::O2mConfig;

    /// An O2M of 5 cm cells whose only occupied cell holds the body-frame point (x, z).
    fn one_obstacle(x: f64, z: f64) -> O2m {
        obstacle_on(0.05, x, z)
    }

    /// As [`one_obstacle`] with cells of `cell_m` (64 × 64 of them, centred on the robot).
    fn obstacle_on(cell_m: f64, x: f64, z: f64) -> O2m {
        let config = O2mConfig { grid: LocalGrid::new(64, 64, cell_m), ..O2mConfig::default() };
        let (c, r) = config.grid.cell_of(x, z).unwrap();
        let mut log_odds = O2m::new(config).unwrap().log_odds().to_vec();
        log_odds[Channel::Occupancy.index() * config.grid.len() + r * config.grid.width + c] = 2.0;
        O2m::from_log_odds(config, log_odds).unwrap()
    }

    #[test]
    fn a_step_towards_a_seen_obstacle_is_refused_and_one_beside_it_is_not() {
        let mut c = Clearance::new(SafetyConfig::default(), 0.18);
        assert!(c.forward_is_safe(), "nothing seen");
        // An obstacle 0.5 m ahead: a 0.3 m step would end 0.2 m from it, inside 0.18 + 0.05.
        c.observed(&one_obstacle(0.0, -0.5), 0.1);
        assert!(!c.forward_is_safe());
        // Turned 90° left, it is beside the robot: a step forward passes it at 0.5 m.
        c.moved(0.0, std::f64::consts::FRAC_PI_2);
        assert!(c.forward_is_safe());
        // Turned back and stepped away from it? No: turned right twice, it is behind.
        c.moved(0.0, -std::f64::consts::PI);
        assert!(c.forward_is_safe(), "behind the robot");
    }

    #[test]
    fn a_robot_in_a_tight_spot_may_leave_along_a_wall_but_not_towards_it() {
        let mut c = Clearance::new(SafetyConfig::default(), 0.18);
        // A wall 0.25 m to the right (cell centres, 2 cm cells), beside and ahead: inside the
        // margin (0.18 + 0.08), beyond contact (0.18 + 0.05), and a step along it comes no closer.
        for k in 0..10 {
            c.observed(&obstacle_on(0.02, 0.25, -0.05 * f64::from(k) - 0.01), 0.1);
        }
        assert!(c.forward_is_clear());
        assert!(c.forward_is_safe(), "along the wall");
        // Turned 30° towards it, the step closes in on the wall: neither safe nor clear.
        c.moved(0.0, -30f64.to_radians());
        assert!(!c.forward_is_safe());
        assert!(!c.forward_is_clear());
        assert!(c.freer_side_is_left(), "the wall is on the right");
    }

    #[test]
    fn standing_close_to_one_thing_is_no_licence_to_close_in_on_another() {
        let mut c = Clearance::new(SafetyConfig::default(), 0.18);
        // A chair 0.49 m ahead: a 0.3 m step ends 0.19 m from its cell, touching.
        c.observed(&obstacle_on(0.02, 0.01, -0.49), 0.1);
        assert!(!c.forward_is_clear() && !c.forward_is_safe());
        // The robot stands 0.21 m from a wall on its right as well: the step comes only 2 cm
        // closer to anything than the robot is now (within the 2.5 cm tolerance), yet it would
        // touch the chair, so it stays refused.
        c.observed(&obstacle_on(0.02, 0.21, -0.01), 0.1);
        assert!(!c.forward_is_clear());
        assert!(!c.forward_is_safe(), "being close to the wall is no licence to touch the chair");
    }

    #[test]
    fn obstacles_are_kept_where_they_were_seen_and_then_forgotten() {
        let config = SafetyConfig { keep_actions: 3, ..SafetyConfig::default() };
        let mut c = Clearance::new(config, 0.18);
        // 1.0 m ahead: out of a step's reach now, within it after two 0.25 m steps.
        c.observed(&one_obstacle(0.0, -1.0), 0.1);
        assert!(c.forward_is_safe());
        c.moved(0.25, 0.0);
        c.moved(0.25, 0.0);
        assert!(!c.forward_is_safe(), "0.5 m ahead now");
        // The left side is as free as the right for an obstacle straight ahead.
        assert!(c.freer_side_is_left());
        c.moved(0.0, 0.0);
        c.moved(0.0, 0.0);
        assert!(c.forward_is_safe(), "forgotten after 3 actions");
        // Off: nothing is remembered.
        let mut off = Clearance::new(SafetyConfig::OFF, 0.18);
        off.observed(&one_obstacle(0.0, -0.3), 0.1);
        assert!(off.forward_is_safe());
    }

    #[test]
    fn a_turn_drifts_along_the_heading_it_starts_from() {
        let mut c = Clearance::new(SafetyConfig::default(), 0.18);
        // Something 0.25 m to the left: a turn from the current heading drifts past it, one
        // started after a 90° turn left drifts into it (0.25 − 0.05 < 0.18 + 0.05).
        c.observed(&one_obstacle(-0.25, 0.0), 0.1);
        assert!(c.turn_is_clear(0.0));
        assert!(!c.turn_is_clear(std::f64::consts::FRAC_PI_2));
        assert!(c.turn_is_clear(-std::f64::consts::FRAC_PI_2), "turned right, it is behind");
        let towards = c.turn_clearance(std::f64::consts::FRAC_PI_2);
        assert!((towards - 0.20).abs() < 0.03, "{towards}");
        assert_eq!(c.turn_clearance(-std::f64::consts::FRAC_PI_2), f64::INFINITY);
    }

    #[test]
    fn obstacles_reach_the_planner_in_the_frame_asked_for() {
        let mut c = Clearance::new(SafetyConfig::default(), 0.18);
        c.observed(&one_obstacle(0.0, -1.0), 0.1);
        // The agent believes it stands at (2, 0) facing −Z in the target's frame.
        let p: Vec<_> = c.obstacles_in(&Se2::new(2.0, 0.0, 0.0)).collect();
        assert_eq!(p.len(), 1);
        assert!((p[0][0] - 2.0).abs() < 0.03 && (p[0][1] + 1.0).abs() < 0.03, "{p:?}");
    }
}
