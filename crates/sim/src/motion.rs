//! Agent motion: the discrete actions with actuation noise, and collisions without sliding.
//!
//! Noise models (docs/protocol.md, "Agent and actions"), both scaled by a multiplier (0 = noise-free):
//! - `rpf`: truncated Gaussians clipped at ±20 % of the nominal motion. Forward: distance
//!   N(0.25, 0.05) in [0.20, 0.30] m and heading change N(0°, 3°) in ±6°; turn: angle N(30°, 3°)
//!   in [24°, 36°] and a forward drift N(0, 0.02) in [0, 0.05] m. The multiplier scales the standard
//!   deviations and the distance of the clip bounds from the nominal value.
//! - `locobot` (habitat-sim's PyRobot LoCoBot model, Proportional controller): per-axis normals
//!   with the given means and variances, truncated at ±3σ; a linear motion adds (forward, lateral)
//!   translation noise and a rotation noise, a turn adds translation noise and rotation noise in
//!   the turn's direction (as habitat multiplies by the sign of the commanded amount).
//!
//! The translation of an action happens before its rotation. A blocked translation moves the agent
//! up to contact (found by bisection to a millimetre) and no further: no sliding along walls.

use crate::nav_grid::NavGrid;
use serde::{Deserialize, Serialize};
use tlo2m_core::{Action, FORWARD_STEP_M, Rng, Se2, TURN_STEP_RAD};

/// Which actuation-noise model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum NoiseKind {
    /// Truncated Gaussians at ±20 % of the nominal motion (default).
    #[default]
    Rpf,
    /// habitat-sim's PyRobot LoCoBot (Proportional) model.
    Locobot,
}

impl NoiseKind {
    /// Parses `rpf` or `locobot`.
    pub fn from_name(s: &str) -> Option<Self> {
        match s {
            "rpf" => Some(Self::Rpf),
            "locobot" => Some(Self::Locobot),
            _ => None,
        }
    }
}

/// Actuation noise: a model and a multiplier.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NoiseModel {
    /// The model.
    pub kind: NoiseKind,
    /// Scale of the noise (1 = as specified, 0 = none).
    pub multiplier: f64,
}

impl Default for NoiseModel {
    fn default() -> Self {
        Self { kind: NoiseKind::Rpf, multiplier: 1.0 }
    }
}

/// The actual motion of one action in the body frame before it: translation (forward, to the
/// right) in metres, then a yaw change in radians.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Motion {
    /// Translation along the facing direction, metres.
    pub forward_m: f64,
    /// Translation to the right, metres.
    pub right_m: f64,
    /// Yaw change, radians (positive = left).
    pub dyaw_rad: f64,
}

/// rpf: forward distance σ, m.
const RPF_FORWARD_STD_M: f64 = 0.05;
/// rpf: heading change of a forward step σ, radians (3°).
const RPF_FORWARD_YAW_STD_RAD: f64 = 3.0 * std::f64::consts::PI / 180.0;
/// rpf: turn angle σ, radians (3°).
const RPF_TURN_STD_RAD: f64 = 3.0 * std::f64::consts::PI / 180.0;
/// rpf: forward drift of a turn σ, m.
const RPF_TURN_DRIFT_STD_M: f64 = 0.02;
/// rpf: the ±20 % clip of the nominal motion.
const RPF_CLIP_FRACTION: f64 = 0.2;

/// locobot linear motion: translation (forward, lateral) means and variances, rotation mean and variance.
const LOCOBOT_LINEAR: ([f64; 2], [f64; 2], f64, f64) = ([0.017, 0.042], [0.007, 0.023], 0.031, 0.026);
/// locobot rotational motion: same layout.
const LOCOBOT_ROTATIONAL: ([f64; 2], [f64; 2], f64, f64) = ([0.001, 0.005], [0.001, 0.004], 0.043, 0.017);
/// locobot truncation, in standard deviations.
const LOCOBOT_TRUNCATION_SIGMAS: f64 = 3.0;

impl NoiseModel {
    /// No noise.
    pub const NONE: NoiseModel = NoiseModel { kind: NoiseKind::Rpf, multiplier: 0.0 };

    /// Samples the motion that `action` actually produces.
    pub fn sample(&self, action: Action, rng: &mut Rng) -> Motion {
        let m = self.multiplier.max(0.0);
        let (nominal_fwd, nominal_yaw) = action.nominal();
        if action == Action::Stop {
            return Motion { forward_m: 0.0, right_m: 0.0, dyaw_rad: 0.0 };
        }
        match self.kind {
            NoiseKind::Rpf => {
                let tn = |rng: &mut Rng, mean: f64, std: f64, lo: f64, hi: f64| {
                    rng.truncated_normal(mean, std * m, lo, hi)
                };
                if action == Action::MoveForward {
                    let c = RPF_CLIP_FRACTION * FORWARD_STEP_M * m;
                    let yaw_clip = 2.0 * RPF_FORWARD_YAW_STD_RAD * m;
                    Motion {
                        forward_m: tn(rng, nominal_fwd, RPF_FORWARD_STD_M, nominal_fwd - c, nominal_fwd + c),
                        right_m: 0.0,
                        dyaw_rad: tn(rng, 0.0, RPF_FORWARD_YAW_STD_RAD, -yaw_clip, yaw_clip),
                    }
                } else {
                    let c = RPF_CLIP_FRACTION * TURN_STEP_RAD * m;
                    let turn = tn(rng, TURN_STEP_RAD, RPF_TURN_STD_RAD, TURN_STEP_RAD - c, TURN_STEP_RAD + c);
                    let drift = tn(rng, 0.0, RPF_TURN_DRIFT_STD_M, 0.0, 2.5 * RPF_TURN_DRIFT_STD_M * m);
                    Motion { forward_m: drift, right_m: 0.0, dyaw_rad: turn * nominal_yaw.signum() }
                }
            }
            NoiseKind::Locobot => {
                let (tmean, tvar, rmean, rvar) =
                    if action == Action::MoveForward { LOCOBOT_LINEAR } else { LOCOBOT_ROTATIONAL };
                let axis = |rng: &mut Rng, mean: f64, var: f64| {
                    let s = var.sqrt();
                    m * rng.truncated_normal(
                        mean,
                        s,
                        mean - LOCOBOT_TRUNCATION_SIGMAS * s,
                        mean + LOCOBOT_TRUNCATION_SIGMAS * s,
                    )
                };
                let fwd = axis(rng, tmean[0], tvar[0]);
                let lat = axis(rng, tmean[1], tvar[1]);
                let rot = axis(rng, rmean, rvar);
                if action == Action::MoveForward {
                    // habitat keeps a forward step moving forward: at least 5 % of the command.
                    Motion {
                        forward_m: (nominal_fwd + fwd).max(0.05 * nominal_fwd),
                        right_m: lat,
                        dyaw_rad: rot,
                    }
                } else {
                    let sign = nominal_yaw.signum();
                    Motion { forward_m: fwd, right_m: lat, dyaw_rad: sign * (TURN_STEP_RAD + rot) }
                }
            }
        }
    }
}

/// Result of executing one action.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepOutcome {
    /// The true pose after the action.
    pub pose: Se2,
    /// Whether the translation was blocked (the bumper fired).
    pub collided: bool,
}

/// Tolerance of the contact search, metres.
const CONTACT_TOLERANCE_M: f64 = 1e-3;

/// Applies `motion` from `pose` against the obstacles of `grid`.
pub fn apply_motion(grid: &NavGrid, pose: &Se2, motion: &Motion) -> StepOutcome {
    let f = pose.forward();
    // Right of the facing direction (−sin, −cos) is (cos, −sin) in (x, z).
    let right = [pose.yaw.cos(), -pose.yaw.sin()];
    let dx = f[0] * motion.forward_m + right[0] * motion.right_m;
    let dz = f[1] * motion.forward_m + right[1] * motion.right_m;
    let len = dx.hypot(dz);
    let at = |t: f64| (pose.x + t * dx, pose.z + t * dz);
    let mut reached = 1.0;
    let mut collided = false;
    if len > 0.0 {
        let n = (len / (0.4 * grid.spec().cell_m)).ceil().max(1.0) as usize;
        for k in 1..=n {
            let t = k as f64 / n as f64;
            let (x, z) = at(t);
            if !grid.is_free(x, z) {
                collided = true;
                // Bisect between the last free sample and this one.
                let (mut lo, mut hi) = ((k - 1) as f64 / n as f64, t);
                while (hi - lo) * len > CONTACT_TOLERANCE_M {
                    let mid = 0.5 * (lo + hi);
                    let (mx, mz) = at(mid);
                    if grid.is_free(mx, mz) { lo = mid } else { hi = mid }
                }
                reached = lo;
                break;
            }
        }
    }
    let (x, z) = at(reached);
    StepOutcome { pose: Se2::new(x, z, tlo2m_core::wrap_angle(pose.yaw + motion.dyaw_rad)), collided }
}

/// A simulated agent: its true pose, the scene's navigability and its actuation noise.
#[derive(Clone, Debug)]
pub struct Agent<'a> {
    grid: &'a NavGrid,
    body: Body,
}

impl<'a> Agent<'a> {
    /// An agent standing at `pose` (checked to be navigable).
    pub fn new(grid: &'a NavGrid, pose: Se2, noise: NoiseModel, seed: u64) -> crate::Result<Self> {
        Ok(Self { grid, body: Body::new(grid, pose, noise, seed)? })
    }

    /// The true pose (ground truth: for the simulator and the evaluation only).
    pub fn pose(&self) -> Se2 {
        self.body.pose()
    }

    /// Executes an action with noise and collisions.
    pub fn step(&mut self, action: Action) -> StepOutcome {
        self.body.step(self.grid, action)
    }
}

/// An [`Agent`] without its scene: the true pose and the noise's random stream, moved through a
/// grid handed to each step, for a caller that owns the scene elsewhere (the Python bindings
/// keep both in one object). The same seed makes the same moves as an [`Agent`].
#[derive(Clone, Debug)]
pub struct Body {
    noise: NoiseModel,
    rng: Rng,
    pose: Se2,
}

impl Body {
    /// A body standing at `pose` (checked to be navigable in `grid`).
    pub fn new(grid: &NavGrid, pose: Se2, noise: NoiseModel, seed: u64) -> crate::Result<Self> {
        grid.check_pose(&pose)?;
        Ok(Self { noise, rng: Rng::new(seed), pose })
    }

    /// The true pose.
    pub fn pose(&self) -> Se2 {
        self.pose
    }

    /// The same body (its noise and the noise's stream) put down at `pose`, checked to be
    /// navigable in `grid`: a robot carried off.
    pub fn carried_to(&self, grid: &NavGrid, pose: Se2) -> crate::Result<Self> {
        grid.check_pose(&pose)?;
        Ok(Self { pose, ..self.clone() })
    }

    /// Executes an action with noise and collisions in `grid` (the one the body was placed in).
    pub fn step(&mut self, grid: &NavGrid, action: Action) -> StepOutcome {
        let motion = self.noise.sample(action, &mut self.rng);
        let out = apply_motion(grid, &self.pose, &motion);
        self.pose = out.pose;
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Bvh;
    use crate::nav_grid::{NavGridConfig, tests::two_rooms};

    fn stats(xs: &[f64]) -> (f64, f64, f64) {
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let lo = xs.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        (mean, lo, hi)
    }

    #[test]
    fn rpf_statistics_match_the_protocol() {
        let model = NoiseModel::default();
        let mut rng = Rng::new(1);
        let n = 100_000;
        let fwd: Vec<Motion> = (0..n).map(|_| model.sample(Action::MoveForward, &mut rng)).collect();
        let (m, lo, hi) = stats(&fwd.iter().map(|x| x.forward_m).collect::<Vec<_>>());
        assert!(
            (m - 0.25).abs() < 1e-3 && lo >= 0.20 && hi <= 0.30 && lo < 0.21 && hi > 0.29,
            "{m} {lo} {hi}"
        );
        let (m, lo, hi) = stats(&fwd.iter().map(|x| x.dyaw_rad.to_degrees()).collect::<Vec<_>>());
        assert!(m.abs() < 0.05 && lo >= -6.0 && hi <= 6.0 && lo < -5.5, "{m} {lo} {hi}");
        let left: Vec<Motion> = (0..n).map(|_| model.sample(Action::TurnLeft, &mut rng)).collect();
        let (m, lo, hi) = stats(&left.iter().map(|x| x.dyaw_rad.to_degrees()).collect::<Vec<_>>());
        assert!((m - 30.0).abs() < 0.05 && lo >= 24.0 && hi <= 36.0, "{m} {lo} {hi}");
        let (m, lo, hi) = stats(&left.iter().map(|x| x.forward_m).collect::<Vec<_>>());
        // Half-normal σ = 0.02 truncated at 0.05: mean σ·(φ(0) − φ(2.5)) / (Φ(2.5) − ½) = 0.01545.
        assert!((m - 0.01545).abs() < 3e-4 && lo >= 0.0 && hi <= 0.05, "{m} {lo} {hi}");
        let right = model.sample(Action::TurnRight, &mut rng);
        assert!(right.dyaw_rad < 0.0);
        // Multiplier 0: exact.
        let exact = NoiseModel { multiplier: 0.0, ..model };
        assert_eq!(
            exact.sample(Action::MoveForward, &mut rng),
            Motion { forward_m: 0.25, right_m: 0.0, dyaw_rad: 0.0 }
        );
        // Multiplier 2 doubles the clip band.
        let double = NoiseModel { multiplier: 2.0, ..model };
        let d: Vec<f64> = (0..n).map(|_| double.sample(Action::MoveForward, &mut rng).forward_m).collect();
        let (_, lo, hi) = stats(&d);
        assert!(lo >= 0.15 && hi <= 0.35 && lo < 0.16 && hi > 0.34);
    }

    #[test]
    fn locobot_statistics_match_the_protocol() {
        let model = NoiseModel { kind: NoiseKind::Locobot, multiplier: 1.0 };
        let mut rng = Rng::new(2);
        let n = 100_000;
        let fwd: Vec<Motion> = (0..n).map(|_| model.sample(Action::MoveForward, &mut rng)).collect();
        let (m, lo, hi) = stats(&fwd.iter().map(|x| x.right_m).collect::<Vec<_>>());
        let s = 0.023f64.sqrt();
        assert!(
            (m - 0.042).abs() < 2e-3 && lo >= 0.042 - 3.0 * s - 1e-9 && hi <= 0.042 + 3.0 * s + 1e-9,
            "{m} {lo} {hi}"
        );
        let (m, _, _) = stats(&fwd.iter().map(|x| x.dyaw_rad).collect::<Vec<_>>());
        assert!((m - 0.031).abs() < 3e-3, "{m}");
        let turns: Vec<Motion> = (0..n).map(|_| model.sample(Action::TurnRight, &mut rng)).collect();
        let (m, _, _) = stats(&turns.iter().map(|x| x.dyaw_rad).collect::<Vec<_>>());
        assert!((m + TURN_STEP_RAD + 0.043).abs() < 2e-3, "{m}");
    }

    #[test]
    fn blocked_step_stops_at_contact_without_sliding() {
        let scene = two_rooms(0.9);
        let bvh = Bvh::build(&scene);
        let grid = NavGrid::build(&scene, &bvh, NavGridConfig::default()).unwrap();
        // Facing −Z (yaw 0) 0.3 m from the wall at z = 0: a 0.25 m step hits the wall at 0.18 m.
        let pose = Se2::new(0.8, 0.3, 0.0);
        let out = apply_motion(&grid, &pose, &Motion { forward_m: 0.25, right_m: 0.0, dyaw_rad: 0.1 });
        assert!(out.collided);
        assert!((out.pose.x - 0.8).abs() < 1e-9, "no sliding");
        assert!(out.pose.z > 0.18 - 0.03 && out.pose.z < 0.3 - 0.05, "{}", out.pose.z);
        assert!(grid.is_free(out.pose.x, out.pose.z));
        assert!((out.pose.yaw - 0.1).abs() < 1e-12, "the rotation still happens");
        // A free step moves the full distance.
        let free = apply_motion(
            &grid,
            &Se2::new(0.8, 2.0, 0.0),
            &Motion { forward_m: 0.25, right_m: 0.0, dyaw_rad: 0.0 },
        );
        assert!(!free.collided && (free.pose.z - 1.75).abs() < 1e-9);
        // An agent cannot be created in a wall.
        assert!(Agent::new(&grid, Se2::new(3.0, 0.5, 0.0), NoiseModel::default(), 0).is_err());
    }
}
