//! Outbound episodes (docs/protocol.md, "Episodes"): a start on the navigable floor and a goal such that
//! the noisy expert takes 30–80 actions, 51 on average, recorded as true poses and commanded actions.
//!
//! Sampling: a target length T is drawn uniformly from [min, 2·mean − min] (mean 51 by default); a
//! goal is drawn among navigable cells whose geodesic distance from the start is close to
//! `k · T · 0.25 m`, where `k` (metres of path per action, learnt across tries) starts at 0.8; the
//! expert then walks there with noise. The episode is kept when its length is within
//! `length_tolerance` of T and within [min, max], which keeps the mean near 51 whatever the house.
//!
//! Long walks (`multi_leg`, used by the benchmark's length sweep up to 200 actions, longer than
//! any single geodesic in a house): the expert walks leg after leg, each to a goal drawn the same
//! way for the actions still wanted from where the last leg ended (or, when no cell is that far,
//! among the farthest ~40 % of what is reachable), until the length is within the tolerance; the
//! goals' `Stop`s are dropped, so the walk is one sequence of moves and turns.

use crate::error::{Result, SimError};
use crate::expert::{Expert, ExpertConfig};
use crate::motion::{Agent, NoiseModel};
use crate::nav_grid::NavGrid;
use serde::{Deserialize, Serialize};
use tlo2m_core::{Action, FORWARD_STEP_M, Rng, Se2};

/// Episode settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct EpisodeConfig {
    /// Fewest outbound actions (not counting `Stop`).
    pub min_actions: usize,
    /// Most outbound actions.
    pub max_actions: usize,
    /// Target mean number of actions.
    pub mean_actions: usize,
    /// Largest accepted difference between the drawn target length and the expert's.
    pub length_tolerance: usize,
    /// Actuation noise during the outbound walk.
    pub noise: NoiseModel,
    /// The expert.
    pub expert: ExpertConfig,
    /// Tries before giving up on a scene.
    pub max_tries: usize,
    /// Chain legs to several goals until the target length is reached (see the module docs).
    pub multi_leg: bool,
}

impl Default for EpisodeConfig {
    fn default() -> Self {
        Self {
            min_actions: 30,
            max_actions: 80,
            mean_actions: 51,
            length_tolerance: 6,
            noise: NoiseModel::default(),
            expert: ExpertConfig::default(),
            max_tries: 400,
            multi_leg: false,
        }
    }
}

/// An outbound episode. `poses[k]` is the true pose at which observation k is taken; `actions[k]`
/// is commanded after observation k (the last one is `Stop`), and `collided[k]` says whether the
/// action that led to pose k was blocked (false for k = 0).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Episode {
    /// Scene name.
    pub scene: String,
    /// Seed the episode was drawn from.
    pub seed: u64,
    /// Start pose (= `poses[0]`).
    pub start: Se2,
    /// The goal the expert walked to (of the last leg, for a multi-leg walk).
    pub goal: [f64; 2],
    /// Geodesic distance from start to goal, metres (summed over the legs of a multi-leg walk).
    pub geodesic_m: f64,
    /// True pose of each observation.
    pub poses: Vec<Se2>,
    /// Commanded action after each observation.
    pub actions: Vec<Action>,
    /// Whether the action leading to each pose collided.
    pub collided: Vec<bool>,
}

impl Episode {
    /// Number of outbound actions, `Stop` excluded.
    pub fn num_actions(&self) -> usize {
        self.actions.iter().filter(|a| **a != Action::Stop).count()
    }
}

/// Draws the outbound episode of `seed` in a scene.
pub fn generate_episode(
    grid: &NavGrid,
    scene_name: &str,
    config: &EpisodeConfig,
    seed: u64,
) -> Result<Episode> {
    let mut rng = Rng::derived(seed, 0xE915);
    let mut metres_per_action = 0.8 * FORWARD_STEP_M;
    let hi_target = (2 * config.mean_actions).saturating_sub(config.min_actions).min(config.max_actions);
    for attempt in 0..config.max_tries {
        let target = rng.range_inclusive(config.min_actions as i64, hi_target as i64) as usize;
        let (sx, sz) = grid.random_episode_point(&mut rng);
        let start = Se2::new(sx, sz, rng.uniform(-std::f64::consts::PI, std::f64::consts::PI));
        let mut agent: Option<Agent> = None;
        let mut poses = vec![start];
        let mut actions = Vec::new();
        let mut collided = vec![false];
        let mut geodesic_m = 0.0;
        let mut goal = (start.x, start.z);
        // One leg per pass; a single-goal walk is the first pass alone.
        let done = loop {
            let here = poses.last().copied().unwrap_or(start);
            let n0 = actions.len();
            let from_here = grid.distances_from(here.x, here.z)?;
            let want = metres_per_action * target.saturating_sub(n0) as f64;
            // Goals at about the wanted geodesic distance (±10 %).
            let mut candidates: Vec<u32> = grid
                .episode_cells()
                .iter()
                .copied()
                .filter(|&i| {
                    let d = from_here.at_index(i as usize) as f64;
                    (d - want).abs() <= 0.1 * want
                })
                .collect();
            if candidates.is_empty() && config.multi_leg {
                // Nothing that far from here: one of the farthest reachable cells (at least 1 m).
                let far = grid
                    .episode_cells()
                    .iter()
                    .map(|&i| from_here.at_index(i as usize) as f64)
                    .filter(|d| d.is_finite())
                    .fold(0.0, f64::max);
                candidates = grid
                    .episode_cells()
                    .iter()
                    .copied()
                    .filter(|&i| {
                        let d = from_here.at_index(i as usize) as f64;
                        d.is_finite() && d >= (0.6 * far).max(1.0)
                    })
                    .collect();
            }
            let Some(&goal_cell) = rng.choose(&candidates) else {
                break false;
            };
            let (gc, gr) = grid.spec().cell_from_index(goal_cell as usize);
            goal = grid.spec().center(gc, gr);
            geodesic_m += from_here.at_index(goal_cell as usize) as f64;
            let expert = Expert::new(grid, goal, config.expert)?;
            if agent.is_none() {
                agent = Some(Agent::new(grid, start, config.noise, rng.next_u64())?);
            }
            let Some(walker) = agent.as_mut() else {
                break false;
            };
            let mut reached = false;
            while actions.len() <= config.max_actions + config.length_tolerance {
                let a = expert.act(&walker.pose());
                if a == Action::Stop {
                    reached = true;
                    break;
                }
                actions.push(a);
                let out = walker.step(a);
                poses.push(out.pose);
                collided.push(out.collided);
            }
            if !reached {
                break false;
            }
            let n = actions.len();
            if !config.multi_leg || n + config.length_tolerance >= target || n == n0 {
                break true;
            }
        };
        if !done {
            continue;
        }
        actions.push(Action::Stop);
        let n = actions.len() - 1;
        if n > 0 {
            // Learn the path length per action of this scene and noise from every walk.
            let rate = geodesic_m / n as f64;
            metres_per_action = 0.7 * metres_per_action + 0.3 * rate.clamp(0.05, FORWARD_STEP_M);
        }
        if n < config.min_actions || n > config.max_actions || n.abs_diff(target) > config.length_tolerance {
            continue;
        }
        let _ = attempt;
        return Ok(Episode {
            scene: scene_name.to_string(),
            seed,
            start,
            goal: [goal.0, goal.1],
            geodesic_m,
            poses,
            actions,
            collided,
        });
    }
    Err(SimError::Episode {
        scene: scene_name.to_string(),
        message: format!(
            "no outbound episode of {}–{} actions found in {} tries (is the navigable region large enough?)",
            config.min_actions, config.max_actions, config.max_tries
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Bvh;
    use crate::nav_grid::{NavGridConfig, tests::two_rooms};

    #[test]
    fn expert_reaches_the_goal_in_a_small_scene() {
        let scene = two_rooms(0.9);
        let bvh = Bvh::build(&scene);
        let grid = NavGrid::build(&scene, &bvh, NavGridConfig::default()).unwrap();
        let cfg = EpisodeConfig { min_actions: 10, max_actions: 40, mean_actions: 20, ..Default::default() };
        let a = generate_episode(&grid, "two_rooms", &cfg, 3).unwrap();
        assert_eq!(a, generate_episode(&grid, "two_rooms", &cfg, 3).unwrap(), "same seed, same episode");
        assert_eq!(*a.actions.last().unwrap(), Action::Stop);
        assert_eq!(a.poses.len(), a.actions.len());
        assert!((10..=40).contains(&a.num_actions()));
        let end = a.poses.last().unwrap();
        assert!((end.x - a.goal[0]).hypot(end.z - a.goal[1]) < 0.4);
        for p in &a.poses {
            assert!(grid.is_free(p.x, p.z));
        }
    }

    #[test]
    fn multi_leg_walks_are_longer_than_any_single_goal_and_move_throughout() {
        let scene = two_rooms(0.9);
        let bvh = Bvh::build(&scene);
        let grid = NavGrid::build(&scene, &bvh, NavGridConfig::default()).unwrap();
        // Two 3 m rooms: no geodesic is longer than ~6 m, about 30 actions.
        let cfg = EpisodeConfig {
            min_actions: 90,
            max_actions: 110,
            mean_actions: 100,
            length_tolerance: 10,
            multi_leg: true,
            ..Default::default()
        };
        let a = generate_episode(&grid, "two_rooms", &cfg, 5).unwrap();
        assert_eq!(a, generate_episode(&grid, "two_rooms", &cfg, 5).unwrap(), "same seed, same walk");
        assert!((90..=110).contains(&a.num_actions()), "{} actions", a.num_actions());
        assert!(a.geodesic_m > 10.0, "legs sum to {} m", a.geodesic_m);
        // One Stop, at the end.
        assert_eq!(a.actions.iter().filter(|x| **x == Action::Stop).count(), 1);
        assert_eq!(*a.actions.last().unwrap(), Action::Stop);
        assert_eq!(a.poses.len(), a.actions.len());
        // Without legs the same length cannot be had in this scene.
        let single = EpisodeConfig { multi_leg: false, max_tries: 40, ..cfg };
        assert!(generate_episode(&grid, "two_rooms", &single, 5).is_err());
    }
}
