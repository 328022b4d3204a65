//! The memory from Python: `MemoryBuilder` (Algorithm 1 run online: each panorama, then the
//! action that followed it) and `Memory` (the TLO2M: nodes with their O2Ms, edges; the `.tlo2m`
//! map file).

use crate::convert::{Pose, action, from_object, observation_from, pose, serialized};
use crate::error::{IntoPy, value};
use crate::settings;
use numpy::IntoPyArray;
use numpy::ndarray::Array3;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use tlo2m_mapping::{NUM_CHANNELS, probability_from_log_odds};
use tlo2m_nav::{Assignment, LearnedJudge, MemoryConfig, PlaceJudge};
use tlo2m_sequence::CameraInfo;

/// Builds a memory as the robot walks out: `observe` each panorama, then `moved` with the action
/// commanded after it and whether the bumper fired; `finish` once the walk ends.
#[pyclass(module = "tlo2m._native", frozen)]
pub struct MemoryBuilder {
    /// `None` once finished.
    builder: Mutex<Option<tlo2m_nav::MemoryBuilder<'static>>>,
}

#[pymethods]
impl MemoryBuilder {
    /// A builder for `method` (`tlo2m`, `o2m_dense`, …). The methods whose node rule asks φ or ψ
    /// get the shipped networks unless `use_models` is false (then they select by distance).
    /// `camera` describes the panoramas (a dict as `Scene.camera()` gives; the simulator's by
    /// default).
    #[new]
    #[pyo3(signature = (method = "tlo2m", use_models = true, camera = None))]
    fn new(method: &str, use_models: bool, camera: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let method = settings::method(method)?;
        let camera: CameraInfo = match camera {
            Some(c) => from_object(c.as_any(), "camera")?,
            None => tlo2m_sim::RenderConfig::default().camera_info(),
        };
        let judge: Option<Box<dyn PlaceJudge>> = if use_models && method.rule().uses_networks() {
            Some(Box::new(LearnedJudge::shipped(tlo2m_nav::DEFAULT_PHI_THRESHOLD).input()?))
        } else {
            None
        };
        let builder =
            tlo2m_nav::MemoryBuilder::owning(method, MemoryConfig::default(), camera, judge).input()?;
        Ok(Self { builder: Mutex::new(Some(builder)) })
    }

    /// Takes the panorama seen at the current pose (a dict of `rgb`, `depth`, `semantic`);
    /// returns what became of it: `("opened", node)` (it opens a new node), `("fused", node)`
    /// (fused into the node being grown) or `("dropped", None)`.
    fn observe(&self, py: Python<'_>, obs: &Bound<'_, PyDict>) -> PyResult<(&'static str, Option<usize>)> {
        let obs = observation_from(obs)?;
        let assignment = py.detach(|| self.with(|b| b.observe(&obs).input()))?;
        Ok(match assignment {
            Assignment::Opens(n) => ("opened", Some(n)),
            Assignment::FusedInto(n) => ("fused", Some(n)),
            Assignment::Dropped => ("dropped", None),
            Assignment::Missing => ("missing", None),
        })
    }

    /// No frame arrived at the current pose (the camera dropped it): the walk goes on by dead
    /// reckoning; call `moved` after it as after `observe`.
    fn missing_frame(&self) -> PyResult<()> {
        self.with(|b| {
            b.missing_frame();
            Ok(())
        })
    }

    /// The action commanded after the last observation, and whether the bumper stopped it.
    fn moved(&self, action_name: &str, bumped: bool) -> PyResult<()> {
        let a = action(action_name)?;
        self.with(|b| {
            b.moved(a, bumped);
            Ok(())
        })
    }

    /// The memory of the walk (the builder is spent).
    fn finish(&self, py: Python<'_>) -> PyResult<Memory> {
        let builder = self
            .builder
            .lock()
            .map_err(|_| PyRuntimeError::new_err("the builder failed earlier"))?
            .take()
            .ok_or_else(|| PyRuntimeError::new_err("the builder is finished already"))?;
        let memory = py.detach(|| builder.finish()).input()?;
        Ok(Memory { memory: Arc::new(memory) })
    }
}

impl MemoryBuilder {
    fn with<T>(&self, f: impl FnOnce(&mut tlo2m_nav::MemoryBuilder<'static>) -> PyResult<T>) -> PyResult<T> {
        let mut guard =
            self.builder.lock().map_err(|_| PyRuntimeError::new_err("the builder failed earlier"))?;
        f(guard.as_mut().ok_or_else(|| PyRuntimeError::new_err("the builder is finished already"))?)
    }
}

/// A TLO2M: the nodes (representative places, each with its object occupancy map), the edges
/// between consecutive nodes (dead-reckoned relative poses), and what the walk did.
#[pyclass(module = "tlo2m._native", frozen)]
pub struct Memory {
    pub memory: Arc<tlo2m_nav::Memory>,
}

#[pymethods]
impl Memory {
    /// Reads a `.tlo2m` map file (`tlo2m map build`, `Memory.save`); a missing file raises
    /// `FileNotFoundError`, a damaged one `ValueError`, naming the file.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let memory = py.detach(|| tlo2m_nav::Memory::read_file(&path)).input()?;
        Ok(Self { memory: Arc::new(memory) })
    }

    /// Writes the map file (atomically: a failure leaves the old file whole).
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| self.memory.write_file(&path)).input()
    }

    /// The map file's bytes.
    fn to_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        Ok(PyBytes::new(py, &self.memory.to_bytes().run()?))
    }

    /// A memory from a map file's bytes.
    #[staticmethod]
    fn from_bytes(data: &[u8]) -> PyResult<Self> {
        Ok(Self { memory: Arc::new(tlo2m_nav::Memory::from_bytes(data).input()?) })
    }

    /// The method that built it.
    #[getter]
    fn method(&self) -> &'static str {
        self.memory.method.name()
    }

    /// Outbound actions (`stop` excluded).
    #[getter]
    fn outbound_actions(&self) -> usize {
        self.memory.outbound_actions()
    }

    /// The dead-reckoned pose where the walk ended, in the frame of its first pose.
    #[getter]
    fn end_pose(&self) -> Pose {
        pose(self.memory.end_pose)
    }

    /// The nodes, in walk order: `pose` (dead-reckoned, frame of the walk's first pose),
    /// `frame` (the observation that opened it), `observations` (fused into its map).
    #[getter]
    fn nodes<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.memory
            .nodes
            .iter()
            .map(|n| {
                let d = PyDict::new(py);
                d.set_item("pose", pose(n.pose))?;
                d.set_item("frame", n.frame)?;
                d.set_item("observations", n.observations)?;
                Ok(d)
            })
            .collect()
    }

    /// The edges between consecutive nodes: `from`, `to`, `from_to` (the pose of `to` in the
    /// frame of `from`), its deviations and the actions walked.
    #[getter]
    fn edges<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        serialized(py, &self.memory.edges)
    }

    /// The settings, the camera and the networks, as the map file records them.
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let d = PyDict::new(py);
        d.set_item("memory", serialized(py, &self.memory.config)?)?;
        d.set_item("camera", serialized(py, &self.memory.camera)?)?;
        d.set_item("models", serialized(py, &self.memory.models)?)?;
        Ok(d.into_any())
    }

    /// Node `i`'s O2M as a `(15, H, W)` float32 array: channel 0 is occupancy, 1–14 the classes
    /// (`tlo2m.CLASSES`); rows along the node's body Z, columns along X, the node at the centre.
    /// Probabilities by default, the stored log-odds with `log_odds=True` (0: unknown).
    #[pyo3(signature = (i, log_odds = false))]
    fn node_map<'py>(&self, py: Python<'py>, i: usize, log_odds: bool) -> PyResult<Bound<'py, PyAny>> {
        let node =
            self.memory.nodes.get(i).ok_or_else(|| {
                value(format!("node {i}: the memory has {} nodes", self.memory.nodes.len()))
            })?;
        let map = node.map.to_o2m().input()?;
        let g = *map.grid();
        let mut data = map.log_odds().to_vec();
        if !log_odds {
            data.iter_mut().for_each(|l| *l = probability_from_log_odds(*l));
        }
        Ok(Array3::from_shape_vec((NUM_CHANNELS, g.height, g.width), data)
            .input()?
            .into_pyarray(py)
            .into_any())
    }

    /// Cell size of the node maps, metres.
    #[getter]
    fn cell_m(&self) -> f64 {
        self.memory.config.o2m.grid.cell_m()
    }

    fn __len__(&self) -> usize {
        self.memory.nodes.len()
    }

    fn __repr__(&self) -> String {
        self.memory.summary("actions")
    }
}
