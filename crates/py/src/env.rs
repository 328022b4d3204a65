//! The simulator side of `tlo2m.gym.HomingEnv`: an episode's outbound walk (rendered, and the
//! memory a method builds from it), then the homing run one action at a time, each step's view
//! rendered with the benchmark's seeds. Moves, views and scores are those of `tlo2m bench`
//! ([`tlo2m_eval::homing_run::HomingRun`] drives both).

use crate::convert::{Pose, action, observation_dict, pose};
use crate::error::{IntoPy, value};
use crate::homer::{Homer, homing_config};
use crate::memory::Memory;
use crate::scene::Scene;
use crate::settings;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;
use std::time::Instant;
use tlo2m_core::Action;
use tlo2m_eval::homing::{HomingRunConfig, Outbound, build_memory, judge_for, outbound};
use tlo2m_eval::homing_run::HomingRun;
use tlo2m_nav::Method;
use tlo2m_sequence::Observation;
use tlo2m_sim::{Observer, World};

/// One episode in progress.
struct Episode {
    out: Outbound,
    run: HomingRun,
    memory: Option<Py<Memory>>,
}

/// Homing episodes in one scene, stepped from Python.
#[pyclass(module = "tlo2m._native")]
pub struct HomingEnv {
    world: Arc<World>,
    config: HomingRunConfig,
    method: Option<Method>,
    episode: Option<Episode>,
}

impl HomingEnv {
    fn current(&self) -> PyResult<&Episode> {
        self.episode.as_ref().ok_or_else(|| PyRuntimeError::new_err("call reset() first"))
    }

    fn observer(&self) -> Observer<'_> {
        Observer::new(&self.world, self.config.render, self.config.detector.clone())
    }

    /// Draws episode `seed`, renders its walk and builds the method's memory, without the
    /// interpreter.
    fn start(&self, seed: u64) -> PyResult<(Outbound, HomingRun, Option<tlo2m_nav::Memory>)> {
        let (world, config) = (&*self.world, &self.config);
        let out = outbound(world, config, seed).input()?;
        let memory = match self.method {
            Some(m) => {
                let mut judge = judge_for(m, config).input()?;
                let judge = judge.as_mut().map(|j| j as &mut dyn tlo2m_nav::PlaceJudge);
                let camera = self.observer().camera_info();
                Some(build_memory(&out, m, &config.memory, camera, judge).input()?)
            }
            None => None,
        };
        let budget = config.budget(out.episode.num_actions());
        let run = HomingRun::new(world, &out, config.episode.noise, budget).input()?;
        Ok((out, run, memory))
    }
}

#[pymethods]
impl HomingEnv {
    /// Episodes in `scene`; at each reset `method`'s memory (`None`: none) is built from the
    /// walk, with the shipped networks unless `use_models` is false. The settings are those of
    /// `tlo2m bench` and its flags.
    #[new]
    #[pyo3(
        signature = (scene, method = Some("tlo2m"), noise = "rpf", noise_multiplier = 1.0, detector = "default", use_models = true),
        text_signature = "(scene, method='tlo2m', noise='rpf', noise_multiplier=1.0, detector='default', use_models=True)"
    )]
    fn new(
        scene: &Scene,
        method: Option<&str>,
        noise: &str,
        noise_multiplier: f64,
        detector: &str,
        use_models: bool,
    ) -> PyResult<Self> {
        let config = settings::run_config(noise, noise_multiplier, detector, use_models)?;
        let method = method.map(settings::method).transpose()?;
        Ok(Self { world: Arc::clone(&scene.world), config, method, episode: None })
    }

    /// Starts episode `seed` (the benchmark's episode seeds: `tlo2m.episode_seed`): the walk
    /// out, the memory, the robot where the walk ended. Returns the first homing view.
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyDict>> {
        self.episode = None;
        let (out, run, memory) = py.detach(|| self.start(seed))?;
        let memory = memory.map(|m| Py::new(py, Memory { memory: Arc::new(m) })).transpose()?;
        let view = py.detach(|| run.view(&self.observer()));
        self.episode = Some(Episode { out, run, memory });
        observation_dict(py, view)
    }

    /// Executes `action` (`stop` ends the episode where the robot stands) and returns the next
    /// view and whether the bumper fired.
    fn step<'py>(&mut self, py: Python<'py>, action_name: &str) -> PyResult<(Bound<'py, PyDict>, bool)> {
        let a = action(action_name)?;
        let world = Arc::clone(&self.world);
        let observer = Observer::new(&world, self.config.render, self.config.detector.clone());
        let ep = self.episode.as_mut().ok_or_else(|| PyRuntimeError::new_err("call reset() first"))?;
        if ep.run.done() {
            return Err(value("the episode is over: call reset()"));
        }
        let run = &mut ep.run;
        let (bumped, view) = py.detach(|| {
            let bumped = run.step(&world, a).is_some_and(|o| o.collided);
            (bumped, run.view(&observer))
        });
        Ok((observation_dict(py, view)?, bumped))
    }

    /// The memory built at the last reset (`None` without a method).
    #[getter]
    fn memory(&self, py: Python<'_>) -> PyResult<Option<Py<Memory>>> {
        Ok(self.current()?.memory.as_ref().map(|m| m.clone_ref(py)))
    }

    /// The outbound walk of the last reset (its true poses: the evaluation's, not the agent's).
    #[getter]
    fn episode(&self) -> PyResult<crate::scene::Episode> {
        Ok(crate::scene::Episode { episode: self.current()?.out.episode.clone() })
    }

    /// The outbound walk's actions, `stop` excluded.
    #[getter]
    fn outbound_actions(&self) -> PyResult<usize> {
        Ok(self.current()?.out.episode.num_actions())
    }

    /// Actions taken while homing, `stop` included.
    #[getter]
    fn steps(&self) -> PyResult<usize> {
        Ok(self.current()?.run.steps())
    }

    /// Actions the episode allows (3 × the outbound walk's).
    #[getter]
    fn budget(&self) -> PyResult<usize> {
        Ok(self.current()?.run.budget())
    }

    /// `stop` was commanded or the budget is spent.
    #[getter]
    fn done(&self) -> PyResult<bool> {
        Ok(self.current()?.run.done())
    }

    /// Homing actions the bumper stopped.
    #[getter]
    fn collisions(&self) -> PyResult<usize> {
        Ok(self.current()?.run.collisions())
    }

    /// The robot's true pose (ground truth: for evaluation, never for the agent).
    #[getter]
    fn true_pose(&self) -> PyResult<Pose> {
        Ok(pose(self.current()?.run.pose()))
    }

    /// Distance from the robot to the start, metres (ground truth).
    #[getter]
    fn distance_to_start_m(&self) -> PyResult<f64> {
        Ok(self.current()?.run.distance_to_start_m())
    }

    /// Length travelled while homing, metres.
    #[getter]
    fn path_length_m(&self) -> PyResult<f64> {
        Ok(self.current()?.run.path_length_m())
    }

    /// Geodesic distance from where homing began to the start, metres.
    #[getter]
    fn geodesic_m(&self) -> PyResult<f64> {
        Ok(self.current()?.run.geodesic_m(&self.world))
    }

    /// `(success, spl)` of the run so far, given whether the agent's stop claims home: success
    /// is a claim within `success_m` (0.36 m) of the start.
    #[pyo3(signature = (claims_home, success_m = 0.36))]
    fn score(&self, claims_home: bool, success_m: f64) -> PyResult<(bool, f64)> {
        Ok(self.current()?.run.score(&self.world, claims_home, success_m))
    }

    /// The reference for the bindings' overhead: episode `seed` homed by the TLO2M agent in a
    /// loop that never leaves Rust but does what a Python loop over this environment does (each
    /// step's view rendered and handed to the agent). Returns `steps`, `success`, `seconds`
    /// (the loop, the reset excluded) and `agent_seconds`.
    #[pyo3(signature = (seed, config = None))]
    fn home_in_rust<'py>(
        &mut self,
        py: Python<'py>,
        seed: u64,
        config: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let homing = homing_config(config)?;
        self.reset(py, seed)?;
        let memory =
            self.memory(py)?.ok_or_else(|| value("home_in_rust needs an environment with a method"))?;
        let homer = Homer::for_memory(&memory.borrow(py), &homing)?;
        let world = Arc::clone(&self.world);
        let observer = Observer::new(&world, self.config.render, self.config.detector.clone());
        let ep = self.episode.as_mut().ok_or_else(|| PyRuntimeError::new_err("call reset() first"))?;
        let run = &mut ep.run;
        let t0 = Instant::now();
        let mut agent_s = 0.0;
        let mut view: Observation = run.view(&observer);
        let mut bumped = false;
        while !run.done() {
            let t = Instant::now();
            let a = homer.act_native(py, &view, bumped)?;
            agent_s += t.elapsed().as_secs_f64();
            bumped = run.step(&world, a).is_some_and(|o| o.collided);
            view = run.view(&observer);
            if a == Action::Stop {
                break;
            }
        }
        let seconds = t0.elapsed().as_secs_f64();
        let (success, spl) = run.score(&world, homer.claims_home()?, self.config.success_m);
        let d = PyDict::new(py);
        d.set_item("steps", run.steps())?;
        d.set_item("success", success)?;
        d.set_item("spl", spl)?;
        d.set_item("seconds", seconds)?;
        d.set_item("agent_seconds", agent_s)?;
        Ok(d)
    }
}
