//! The homing agent from Python: `Homer` takes the memory of a walk and, each step, the view and
//! the bumper, and answers with the next action; it reports its localisation state (tracking,
//! uncertain, lost), its belief and its events.

use crate::convert::{Pose, from_object, observation_from, pose, serialized, to_object};
use crate::error::{IntoPy, value};
use crate::memory::Memory;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Mutex;
use tlo2m_core::Action;
use tlo2m_nav::{HomingConfig, homer_owning};

/// `HomingConfig`'s defaults with the keys of `overrides` (a dict as `Homer.default_config()`
/// gives, or part of one) set; an unknown key is an error.
pub fn homing_config(overrides: Option<&Bound<'_, PyDict>>) -> PyResult<HomingConfig> {
    let Some(overrides) = overrides else { return Ok(HomingConfig::default()) };
    let patch: serde_json::Value = from_object(overrides.as_any(), "config")?;
    let mut config = serde_json::to_value(HomingConfig::default()).run()?;
    merge(&mut config, &patch, "config")?;
    serde_json::from_value(config).map_err(|e| value(format!("config: {e}")))
}

/// Sets `patch`'s keys in `base`, recursively, refusing keys `base` does not have.
fn merge(base: &mut serde_json::Value, patch: &serde_json::Value, at: &str) -> PyResult<()> {
    match (base.as_object_mut(), patch.as_object()) {
        (Some(b), Some(p)) => {
            for (k, v) in p {
                let here = format!("{at}.{k}");
                let slot = b.get_mut(k).ok_or_else(|| value(format!("{here}: no such setting")))?;
                if slot.is_object() { merge(slot, v, &here)? } else { *slot = v.clone() }
            }
            Ok(())
        }
        _ => {
            *base = patch.clone();
            Ok(())
        }
    }
}

/// The homing agent of a memory (the TLO2M agent for map-based methods, the replay of the
/// actions for `reverse_replay`), standing where the walk ended.
#[pyclass(module = "tlo2m._native", frozen)]
pub struct Homer {
    homer: Mutex<Box<dyn tlo2m_nav::Homer + Send>>,
}

impl Homer {
    fn with<T>(&self, f: impl FnOnce(&mut (dyn tlo2m_nav::Homer + Send)) -> T) -> PyResult<T> {
        let mut guard = self.homer.lock().map_err(|_| PyRuntimeError::new_err("the agent failed earlier"))?;
        Ok(f(guard.as_mut()))
    }

    /// The next action for `obs` (already converted), without the interpreter.
    pub fn act_native(
        &self,
        py: Python<'_>,
        obs: &tlo2m_sequence::Observation,
        bumped: bool,
    ) -> PyResult<Action> {
        py.detach(|| self.with(|h| h.act(obs, bumped).run()))?
    }

    /// Whether the agent's `stop` claims it is home (not "gave up").
    pub fn claims_home(&self) -> PyResult<bool> {
        self.with(|h| h.stop_reason().is_some_and(tlo2m_nav::StopReason::claims_home))
    }

    /// A new agent for `memory`.
    pub fn for_memory(memory: &Memory, config: &HomingConfig) -> PyResult<Self> {
        let homer = homer_owning((*memory.memory).clone(), config).input()?;
        Ok(Self { homer: Mutex::new(homer) })
    }
}

#[pymethods]
impl Homer {
    /// An agent for `memory`, with `HomingConfig`'s defaults or the settings in `config`.
    #[new]
    #[pyo3(signature = (memory, config = None))]
    fn new(memory: &Memory, config: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Self::for_memory(memory, &homing_config(config)?)
    }

    /// Every setting of the agent with its default value.
    #[staticmethod]
    fn default_config<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        serialized(py, &HomingConfig::default())
    }

    /// The next action (`move_forward`, `turn_left`, `turn_right`, `stop`) given this step's
    /// view (a dict of `rgb`, `depth`, `semantic`; `None` when the camera gave no frame) and
    /// whether the last action bumped. The agent looks at the view only on the steps it
    /// localises and plans; without one it goes on by dead reckoning.
    fn act(&self, py: Python<'_>, obs: Option<&Bound<'_, PyDict>>, bumped: bool) -> PyResult<&'static str> {
        match obs {
            Some(obs) => {
                let obs = observation_from(obs)?;
                Ok(self.act_native(py, &obs, bumped)?.name())
            }
            None => {
                let action =
                    py.detach(|| self.with(|h| h.act_with(&mut tlo2m_nav::NoFrame, bumped).run()))??;
                Ok(action.name())
            }
        }
    }

    /// How sure the agent is of where it stands after its last action: `{"state": "tracking" |
    /// "uncertain" | "lost", "sigma_m": …}`.
    #[getter]
    fn localization<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let l = self.with(|h| h.localization())?;
        serialized(py, &l)
    }

    /// Where the agent believes it is `(x, z, yaw)`, in the frame of the walk's first pose.
    #[getter]
    fn believed_pose(&self) -> PyResult<Pose> {
        self.with(|h| pose(h.believed_pose()))
    }

    /// Why it stopped (`home`, `home_by_dead_reckoning`, `replayed`: it claims to be home;
    /// `lost`, `budget`: it gave up), `None` while it has not.
    #[getter]
    fn stop_reason(&self) -> PyResult<Option<&'static str>> {
        self.with(|h| h.stop_reason().map(|r| r.name()))
    }

    /// What it did so far: matches, plans, nodes reached, bumps, searches, its stop.
    #[getter]
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let events = self.with(|h| serde_json::to_value(h.events()))?.run()?;
        to_object(py, &events)
    }
}
