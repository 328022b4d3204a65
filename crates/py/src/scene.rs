//! Scenes and the simulator from Python: `Scene` (a loaded scene with its BVH and navigability
//! grid; renders and the agent's views), `Robot` (the noisy discrete motion with its bumper) and
//! `Episode` (an outbound walk drawn as the benchmark draws it).

use crate::convert::{Pose, image, observation_dict, pose, se2, serialized};
use crate::error::IntoPy;
use crate::settings;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;
use tlo2m_sim::{Body, EpisodeConfig, Observer, PinholeMount, RenderConfig, World};

/// A scene ready to simulate: a procedural house (`house:test/3`, `house:train/0`), a Sweet Home
/// 3D home (`sh3d:SweetHome3DExample`) or a file (`.obj`, `.gltf`, `.glb`, `.sh3d`).
#[pyclass(module = "tlo2m._native", frozen)]
pub struct Scene {
    pub world: Arc<World>,
}

#[pymethods]
impl Scene {
    /// Loads a scene by name or path (the BVH and the navigability grid are built here).
    #[staticmethod]
    fn load(py: Python<'_>, name: &str) -> PyResult<Self> {
        let world = py.detach(|| World::load(name)).input()?;
        Ok(Self { world: Arc::new(world) })
    }

    /// The scene names of a list, as `tlo2m bench --scenes` takes it: `test`, `train`, `sh3d`, a
    /// folder, or names and files separated by commas.
    #[staticmethod]
    fn names(spec: &str) -> PyResult<Vec<String>> {
        tlo2m_sim::scene_list(spec).input()
    }

    /// The scene's name.
    #[getter]
    fn name(&self) -> &str {
        &self.world.scene.name
    }

    /// What `tlo2m scene info` prints: bounds, objects per class, rooms, navigable area.
    fn info<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        serialized(py, &self.world.info())
    }

    /// The ground-truth panorama at `pose`: `rgb` (H, W, 3) uint8, `depth` (H, W) float32
    /// metres, `class_id` (H, W) uint8 (0 none, 1–14), `instance` (H, W) uint32 (object + 1, 0
    /// where nothing was hit). `seed` fixes the depth noise (none by default).
    #[pyo3(signature = (pose, seed = 0))]
    fn render<'py>(&self, py: Python<'py>, pose: Pose, seed: u64) -> PyResult<Bound<'py, PyDict>> {
        let p = se2(pose)?;
        let frame = py.detach(|| {
            let observer = Observer::new(&self.world, RenderConfig::default(), tlo2m_sim::Detector::Oracle);
            observer.observe(&p, seed).1
        });
        let (h, w) = (frame.height, frame.width);
        let d = PyDict::new(py);
        d.set_item("rgb", image(py, h, w, 3, frame.rgb)?)?;
        d.set_item("depth", image(py, h, w, 1, frame.depth_m)?)?;
        d.set_item("class_id", image(py, h, w, 1, frame.class_id)?)?;
        d.set_item("instance", image(py, h, w, 1, frame.instance)?)?;
        Ok(d)
    }

    /// What the agent observes at `pose`: `rgb`, `depth` and `semantic` (the detector's masks,
    /// `default` or `oracle`), drawn with `seed` as the benchmark draws each view.
    #[pyo3(signature = (pose, seed = 0, detector = "default"))]
    fn observe<'py>(
        &self,
        py: Python<'py>,
        pose: Pose,
        seed: u64,
        detector: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (p, detector) = (se2(pose)?, settings::detector(detector)?);
        let obs =
            py.detach(|| Observer::new(&self.world, RenderConfig::default(), detector).observe(&p, seed).0);
        observation_dict(py, obs)
    }

    /// What a pinhole RGB-D camera on the robot at `pose` sees, rendered through its own rays:
    /// `rgb` (H, W, 3) uint8, `depth` (H, W) float32 z-depth in metres (0: no return), `semantic`
    /// (H, W) uint8 (the detector applied to this view). A centred camera of `width × height`
    /// pixels and `hfov_deg` of horizontal field of view (a RealSense-class 87° at 160 × 120 by
    /// default), at the panorama's height, turned `yaw` radians left of ahead and tilted
    /// `pitch` radians up.
    #[pyo3(signature = (pose, seed = 0, width = 160, height = 120, hfov_deg = 87.0, yaw = 0.0, pitch = 0.0, detector = "default"))]
    #[allow(clippy::too_many_arguments)]
    fn observe_pinhole<'py>(
        &self,
        py: Python<'py>,
        pose: Pose,
        seed: u64,
        width: usize,
        height: usize,
        hfov_deg: f32,
        yaw: f32,
        pitch: f32,
        detector: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (p, detector) = (se2(pose)?, settings::detector(detector)?);
        if !(1..=4096).contains(&width) || !(1..=4096).contains(&height) {
            return Err(crate::error::value(format!(
                "{width} × {height} pixels: expected 1 to 4096 each way"
            )));
        }
        if !(hfov_deg > 1.0 && hfov_deg < 179.0 && yaw.is_finite() && pitch.is_finite()) {
            return Err(crate::error::value(format!(
                "hfov {hfov_deg}°, yaw {yaw}, pitch {pitch}: expected a field of view of 1°–179° and finite angles"
            )));
        }
        let config = RenderConfig::default();
        let mount = PinholeMount {
            camera: tlo2m_core::Pinhole::from_hfov(width, height, hfov_deg.to_radians()),
            height_m: config.camera_height_m,
            yaw_rad: yaw,
            pitch_rad: pitch,
        };
        let obs =
            py.detach(|| Observer::new(&self.world, config, detector).observe_pinhole(&p, seed, &mount).0);
        let d = PyDict::new(py);
        d.set_item("rgb", image(py, height, width, 3, obs.rgb)?)?;
        d.set_item("depth", image(py, height, width, 1, obs.depth_m)?)?;
        let semantic = obs.semantic.unwrap_or_else(|| vec![0; width * height]);
        d.set_item("semantic", image(py, height, width, 1, semantic)?)?;
        Ok(d)
    }

    /// The camera the views come from, as the memory is told of it.
    #[staticmethod]
    fn camera<'py>(py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        serialized(py, &RenderConfig::default().camera_info())
    }

    /// The plan view (walls black, objects in their class colours, floor faded where the robot
    /// cannot stand) at `m_per_px` metres a pixel: `(image, (min_x, min_z))`, the image
    /// `(rows, cols, 3)` uint8 with rows along world Z and columns along X from that corner.
    #[pyo3(signature = (m_per_px = 0.05))]
    fn plan<'py>(&self, py: Python<'py>, m_per_px: f64) -> PyResult<(Bound<'py, PyAny>, (f64, f64))> {
        if !(m_per_px.is_finite() && m_per_px >= 0.01) {
            return Err(crate::error::value(format!("m_per_px {m_per_px}: expected at least 0.01")));
        }
        let top = py.detach(|| tlo2m_sim::TopDown::render(&self.world, m_per_px));
        let (h, w) = (top.spec.height, top.spec.width);
        Ok((image(py, h, w, 3, top.rgb)?, (top.spec.min_x, top.spec.min_z)))
    }

    /// Whether the robot can stand at `(x, z)` (world metres).
    fn navigable(&self, x: f64, z: f64) -> bool {
        self.world.nav.check_pose(&tlo2m_core::Se2::new(x, z, 0.0)).is_ok()
    }

    fn __repr__(&self) -> String {
        format!("Scene({:?})", self.world.scene.name)
    }
}

/// A robot in a scene: its true pose, moved by discrete actions with the protocol's actuation
/// noise; a step that would enter an obstacle stops short and reports the bump.
#[pyclass(module = "tlo2m._native")]
pub struct Robot {
    world: Arc<World>,
    body: Body,
}

#[pymethods]
impl Robot {
    /// A robot standing at `pose` in `scene` (which must be navigable there), its noise drawn
    /// from `seed`.
    #[new]
    #[pyo3(signature = (scene, pose, seed = 0, noise = "rpf", noise_multiplier = 1.0))]
    fn new(scene: &Scene, pose: Pose, seed: u64, noise: &str, noise_multiplier: f64) -> PyResult<Self> {
        let noise = settings::noise(noise, noise_multiplier)?;
        let body = Body::new(&scene.world.nav, se2(pose)?, noise, seed).input()?;
        Ok(Self { world: Arc::clone(&scene.world), body })
    }

    /// The true pose `(x, z, yaw)`.
    #[getter]
    fn pose(&self) -> Pose {
        pose(self.body.pose())
    }

    /// Executes an action (`move_forward`, `turn_left`, `turn_right`; `stop` does not move):
    /// returns the new pose and whether the bumper fired.
    fn step(&mut self, action: &str) -> PyResult<(Pose, bool)> {
        let a = crate::convert::action(action)?;
        if a == tlo2m_core::Action::Stop {
            return Ok((pose(self.body.pose()), false));
        }
        let o = self.body.step(&self.world.nav, a);
        Ok((pose(o.pose), o.collided))
    }
}

/// An outbound walk: the expert's way from a random start to a random goal, with the actuation
/// noise, drawn from `seed` as `tlo2m bench` and `tlo2m record` draw it.
#[pyclass(module = "tlo2m._native", frozen)]
pub struct Episode {
    pub episode: tlo2m_sim::Episode,
}

#[pymethods]
impl Episode {
    /// Draws episode `seed` in `scene`.
    #[staticmethod]
    #[pyo3(signature = (scene, seed, noise = "rpf", noise_multiplier = 1.0))]
    fn sample(
        py: Python<'_>,
        scene: &Scene,
        seed: u64,
        noise: &str,
        noise_multiplier: f64,
    ) -> PyResult<Self> {
        let config = EpisodeConfig { noise: settings::noise(noise, noise_multiplier)?, ..Default::default() };
        let world = &scene.world;
        let episode = py
            .detach(|| tlo2m_sim::generate_episode(&world.nav, &world.scene.name, &config, seed))
            .input()?;
        Ok(Self { episode })
    }

    /// The seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.episode.seed
    }

    /// The start pose (where homing must end).
    #[getter]
    fn start(&self) -> Pose {
        pose(self.episode.start)
    }

    /// Geodesic distance from start to goal, metres.
    #[getter]
    fn geodesic_m(&self) -> f64 {
        self.episode.geodesic_m
    }

    /// True pose of each observation, `(N, 3)`: x, z, yaw.
    #[getter]
    fn poses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let flat: Vec<f64> = self.episode.poses.iter().flat_map(|p| [p.x, p.z, p.yaw]).collect();
        image(py, self.episode.poses.len(), 3, 1, flat)
    }

    /// The action commanded after each observation (the last one `stop`).
    #[getter]
    fn actions(&self) -> Vec<&'static str> {
        self.episode.actions.iter().map(|a| a.name()).collect()
    }

    /// Whether the action leading to each pose bumped.
    #[getter]
    fn collided(&self) -> Vec<bool> {
        self.episode.collided.clone()
    }

    fn __len__(&self) -> usize {
        self.episode.poses.len()
    }
}
