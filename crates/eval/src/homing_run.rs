//! The simulator's side of one homing run, one action at a time: the robot's true pose and its
//! actuation noise, the step count against the budget, the view of each step, and the scores
//! at the end (docs/protocol.md, "Episodes"). It owns its state and borrows the world only for
//! the call that needs it, so that [`crate::homing::home`] and a caller that keeps the world
//! elsewhere (the Python environment, `tlo2m.gym`) make the same moves and see the same views.

use crate::homing::{HomingError, HomingFailure, Outbound, homing_view_seed};
use tlo2m_core::{Action, Rng, Se2};
use tlo2m_sequence::Observation;
use tlo2m_sim::{Body, NoiseModel, Observer, StepOutcome, World};

/// Stream tag of the homing phase's actuation noise.
const HOMING_MOTION_STREAM: u64 = 0x484F_4D45;

/// One homing run in the simulator: where the robot truly is, how far it went, how many of its
/// actions are left.
#[derive(Clone, Debug)]
pub struct HomingRun {
    seed: u64,
    start: Se2,
    end: Se2,
    body: Body,
    budget: usize,
    steps: usize,
    collisions: usize,
    path_length_m: f64,
    stopped: bool,
}

impl HomingRun {
    /// The robot placed where `out`'s walk ended, with the walk's actuation noise drawn from the
    /// episode's homing stream, and `budget` actions (`Stop` included).
    pub fn new(world: &World, out: &Outbound, noise: NoiseModel, budget: usize) -> Result<Self, HomingError> {
        let ep = &out.episode;
        let fail =
            |failure: HomingFailure| HomingError { scene: world.scene.name.clone(), seed: ep.seed, failure };
        let end = *ep.poses.last().ok_or_else(|| fail(HomingFailure::EmptyEpisode))?;
        let body = Body::new(&world.nav, end, noise, Rng::derived(ep.seed, HOMING_MOTION_STREAM).next_u64())
            .map_err(|e| fail(e.into()))?;
        Ok(Self {
            seed: ep.seed,
            start: ep.start,
            end,
            body,
            budget,
            steps: 0,
            collisions: 0,
            path_length_m: 0.0,
            stopped: false,
        })
    }

    /// Carries the robot to `to` before its first action, without a word to the agent (the
    /// fault `kidnap`): homing then begins there, for the geodesic and SPL too.
    pub fn carry_to(&mut self, world: &World, to: Se2) -> Result<(), tlo2m_sim::SimError> {
        self.body = self.body.carried_to(&world.nav, to)?;
        self.end = to;
        Ok(())
    }

    /// The robot's true pose (ground truth: the simulator's and the evaluation's only).
    pub fn pose(&self) -> Se2 {
        self.body.pose()
    }

    /// Actions taken so far, `Stop` included.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Actions the run may take, `Stop` included.
    pub fn budget(&self) -> usize {
        self.budget
    }

    /// `Stop` was commanded.
    pub fn stopped(&self) -> bool {
        self.stopped
    }

    /// The run is over: `Stop` was commanded, or the budget is spent.
    pub fn done(&self) -> bool {
        self.stopped || self.steps >= self.budget
    }

    /// Actions the bumper stopped.
    pub fn collisions(&self) -> usize {
        self.collisions
    }

    /// The detector seed of this step's view.
    pub fn view_seed(&self) -> u64 {
        homing_view_seed(self.seed, self.steps)
    }

    /// What the robot sees before its next action.
    pub fn view(&self, observer: &Observer) -> Observation {
        observer.observe(&self.pose(), self.view_seed()).0
    }

    /// Executes `action` (`Stop` ends the run where the robot stands); `None` once the run is
    /// over.
    pub fn step(&mut self, world: &World, action: Action) -> Option<StepOutcome> {
        if self.done() {
            return None;
        }
        self.steps += 1;
        let before = self.pose();
        if action == Action::Stop {
            self.stopped = true;
            return Some(StepOutcome { pose: before, collided: false });
        }
        let o = self.body.step(&world.nav, action);
        self.path_length_m += before.distance_to(&o.pose);
        self.collisions += usize::from(o.collided);
        Some(o)
    }

    /// Length travelled, metres.
    pub fn path_length_m(&self) -> f64 {
        self.path_length_m
    }

    /// Distance from the robot to the start, metres.
    pub fn distance_to_start_m(&self) -> f64 {
        self.pose().distance_to(&self.start)
    }

    /// Geodesic distance from where homing began to the start, metres (straight where the
    /// navigability grid finds no path).
    pub fn geodesic_m(&self, world: &World) -> f64 {
        world
            .nav
            .distances_from(self.start.x, self.start.z)
            .ok()
            .and_then(|f| f.at(self.end.x, self.end.z))
            .unwrap_or_else(|| self.end.distance_to(&self.start))
    }

    /// Success (a claim to be home within `success_m` of the start) and its SPL,
    /// `d / max(d, p)` with `d` the geodesic and `p` the path travelled.
    pub fn score(&self, world: &World, claims_home: bool, success_m: f64) -> (bool, f64) {
        let success = claims_home && self.distance_to_start_m() <= success_m;
        let d = self.geodesic_m(world);
        (success, if success { d / d.max(self.path_length_m).max(1e-9) } else { 0.0 })
    }
}
