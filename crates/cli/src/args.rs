//! Argument groups and value sets shared by the subcommands: the closed sets as clap value enums
//! (so `--help` lists them and a wrong value is refused before anything runs), and the flags
//! that several commands take as one flattened group.

use clap::ValueEnum;
use clap::builder::{PossibleValuesParser, TypedValueParser};
use tlo2m_core::Se2;
use tlo2m_eval::homing::HomingRunConfig;
use tlo2m_nav::{MemoryConfig, Method};
use tlo2m_sequence::PinholeRig;
use tlo2m_sim::{Detector, EpisodeConfig, NoiseKind, NoiseModel};

/// Actuation noise models (docs/protocol.md, "Agent and actions").
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum NoiseArg {
    /// Truncated Gaussians at ±20 % of the nominal motion.
    Rpf,
    /// habitat-sim's PyRobot LoCoBot (proportional) model.
    Locobot,
}

impl From<NoiseArg> for NoiseKind {
    fn from(n: NoiseArg) -> Self {
        match n {
            NoiseArg::Rpf => NoiseKind::Rpf,
            NoiseArg::Locobot => NoiseKind::Locobot,
        }
    }
}

/// Where the object masks come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum DetectorArg {
    /// The simulated detector model, with its misses, false classes and ragged masks.
    Default,
    /// Ground-truth masks.
    Oracle,
    /// No masks at all: the maps keep occupancy only (a fault).
    Off,
    /// The model with its miss rates and confusions doubled (a fault).
    Degraded,
}

impl From<DetectorArg> for Detector {
    fn from(d: DetectorArg) -> Self {
        match d {
            DetectorArg::Default => Detector::default(),
            DetectorArg::Oracle => Detector::Oracle,
            DetectorArg::Off => Detector::Off,
            DetectorArg::Degraded => Detector::Model(tlo2m_sim::DetectorConfig::degraded()),
        }
    }
}

/// Where the masks of a localizability dataset come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum DatasetMasksArg {
    /// The simulated detector model.
    Default,
    /// Ground-truth masks.
    Oracle,
}

impl From<DatasetMasksArg> for tlo2m_learn::DatasetMasks {
    fn from(d: DatasetMasksArg) -> Self {
        match d {
            DatasetMasksArg::Default => Self::Default,
            DatasetMasksArg::Oracle => Self::Oracle,
        }
    }
}

/// Whether the bumper reports blocked actions.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BumperArg {
    /// It fires when an action is blocked.
    On,
    /// It never fires (a fault): the simulator still stops the robot and counts the bump.
    Off,
}

/// What goes wrong on the episodes (none by default): the fault flags of `bench`
/// (docs/benchmark.md, "Faults").
#[derive(clap::Args, Clone, Debug)]
pub struct FaultArgs {
    /// Movable objects (chairs, couches, plants, tables, …, boxes) moved 0.3–1.0 m and turned
    /// between the walk and the return.
    #[arg(long, default_value_t = 0, value_parser = object_count())]
    pub moved: u16,
    /// Movable objects taken away between the walk and the return.
    #[arg(long, default_value_t = 0, value_parser = object_count())]
    pub removed: u16,
    /// Unlabelled boxes put down off the walked path between the walk and the return.
    #[arg(long, default_value_t = 0, value_parser = object_count())]
    pub added: u16,
    /// Probability that a camera frame is lost, out and home (the walk's first always arrives).
    #[arg(long, default_value_t = 0.0, value_parser = probability)]
    pub dropped: f64,
    /// Carry the robot away at the start of homing: `D,T`, D metres and T degrees (`1,45`).
    #[arg(long, value_parser = kidnap)]
    pub kidnap: Option<tlo2m_sim::Kidnap>,
    /// The bumper: `off` never fires.
    #[arg(long, value_enum, default_value_t = BumperArg::On)]
    pub bumper: BumperArg,
}

impl FaultArgs {
    /// The faults of these flags.
    pub fn faults(&self) -> tlo2m_eval::faults::Faults {
        tlo2m_eval::faults::Faults {
            changes: tlo2m_sim::SceneChanges {
                moved: self.moved.into(),
                removed: self.removed.into(),
                added: self.added.into(),
            },
            dropped: self.dropped,
            kidnap: self.kidnap,
            bumper_off: self.bumper == BumperArg::Off,
        }
    }
}

/// A count of objects changed: 0 to `MAX_CHANGES`.
fn object_count() -> clap::builder::RangedI64ValueParser<u16> {
    clap::value_parser!(u16).range(0..=tlo2m_eval::faults::MAX_CHANGES as i64)
}

/// A probability in [0, 1).
pub fn probability(s: &str) -> Result<f64, ValueError> {
    match s.parse::<f64>() {
        Ok(x) if (0.0..1.0).contains(&x) => Ok(x),
        _ => Err(format!("{s:?}: expected a probability in [0, 1)").into()),
    }
}

/// A kidnap `D,T`: metres (0–20) and degrees (within ±180).
pub fn kidnap(s: &str) -> Result<tlo2m_sim::Kidnap, ValueError> {
    let v: Vec<f64> = s.split(',').filter_map(|p| p.trim().parse::<f64>().ok()).collect();
    match v[..] {
        [d, t] if s.split(',').count() == 2 && (0.0..=20.0).contains(&d) && (-180.0..=180.0).contains(&t) => {
            Ok(tlo2m_sim::Kidnap { distance_m: d, turn_rad: t.to_radians() })
        }
        _ => Err(format!("{s:?}: expected D,T: metres 0–20 and degrees within ±180 (e.g. 1,45)").into()),
    }
}

/// A method of node selection and homing, by its name in the tables (`tlo2m`, `reverse_replay`,
/// …): `--help` lists them all, and another name is refused.
pub fn method() -> impl TypedValueParser<Value = Method> {
    PossibleValuesParser::new(Method::ALL.map(Method::name))
        .try_map(|m| Method::from_name(&m).ok_or("no such method"))
}

/// The outbound walk's actuation noise and the object masks: the flags of `record`, `home` and
/// `bench`.
#[derive(clap::Args, Clone, Debug)]
pub struct EpisodeArgs {
    /// Actuation noise model.
    #[arg(long, value_enum, default_value_t = NoiseArg::Rpf)]
    pub noise: NoiseArg,
    /// Noise multiplier (0 = noise-free).
    #[arg(long, default_value_t = 1.0, value_parser = non_negative)]
    pub noise_multiplier: f64,
    /// Object masks.
    #[arg(long, value_enum, default_value_t = DetectorArg::Default)]
    pub detector: DetectorArg,
}

impl EpisodeArgs {
    /// The outbound episode's settings.
    pub fn episode(&self) -> EpisodeConfig {
        let noise = NoiseModel { kind: self.noise.into(), multiplier: self.noise_multiplier };
        EpisodeConfig { noise, ..Default::default() }
    }

    /// The detector.
    pub fn detector(&self) -> Detector {
        self.detector.into()
    }

    /// A walk out and home with these flags and `memory`'s.
    pub fn run_config(&self, memory: &MemoryArgs) -> HomingRunConfig {
        let mut config =
            HomingRunConfig::with_settings(self.episode().noise, self.detector(), !memory.no_models);
        memory.apply(&mut config.memory);
        config
    }
}

/// The agent's sensor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum CameraArg {
    /// The paper's 360° RGB-D panorama (64 × 256).
    Panorama,
    /// One forward pinhole RGB-D camera (`--fov`, `--resolution`).
    Pinhole,
    /// Pinhole cameras at `--rig-yaws` (default front and back).
    Rig,
}

/// The agent's camera: the flags of `home` and `bench`.
#[derive(clap::Args, Clone, Debug)]
pub struct CameraArgs {
    /// The agent's camera, on the way out and home.
    #[arg(long, value_enum, default_value_t = CameraArg::Panorama)]
    pub camera: CameraArg,
    /// Pinhole field of view, horizontal × vertical, degrees (`--camera pinhole|rig`).
    #[arg(long, default_value = "87x58", value_parser = fov)]
    pub fov: (f32, f32),
    /// Pinhole image size, pixels, width × height (`--camera pinhole|rig`).
    #[arg(long, default_value = "160x120", value_parser = resolution)]
    pub resolution: (usize, usize),
    /// Yaws of the rig's cameras, degrees to the left of ahead, comma-separated (`--camera rig`).
    #[arg(long, default_value = "0,180", value_delimiter = ',', allow_hyphen_values = true, value_parser = yaw_deg)]
    pub rig_yaws: Vec<f32>,
}

impl CameraArgs {
    /// The rig the flags name (`None`: the panorama), at `height_m`.
    pub fn rig(&self, height_m: f32) -> Option<PinholeRig> {
        let (w, h) = self.resolution;
        let (hfov, vfov) = (self.fov.0.to_radians(), self.fov.1.to_radians());
        let camera = PinholeRig::camera(w, h, hfov, vfov, height_m);
        match self.camera {
            CameraArg::Panorama => None,
            CameraArg::Pinhole => Some(PinholeRig::forward(camera)),
            CameraArg::Rig => {
                Some(PinholeRig::at_yaws(camera, self.rig_yaws.iter().map(|y| y.to_radians()).collect()))
            }
        }
    }

    /// `config` with the sensor the flags name (a pinhole camera at the panorama's height), see
    /// [`HomingRunConfig::with_rig`].
    pub fn apply(&self, config: HomingRunConfig) -> HomingRunConfig {
        let rig = self.rig(config.render.camera_height_m);
        config.with_rig(rig)
    }
}

/// A field of view `HxV` in degrees, each in (0°, 170°].
pub fn fov(s: &str) -> Result<(f32, f32), ValueError> {
    let v: Vec<f32> = s.split('x').filter_map(|p| p.trim().parse::<f32>().ok()).collect();
    match v[..] {
        [h, v] if s.split('x').count() == 2 && [h, v].iter().all(|a| *a > 0.0 && *a <= 170.0) => Ok((h, v)),
        _ => Err(format!("{s:?}: expected HxV in degrees, each above 0 and at most 170 (e.g. 87x58)").into()),
    }
}

/// An image size `WxH` in pixels, each 2 to 4096.
pub fn resolution(s: &str) -> Result<(usize, usize), ValueError> {
    let v: Vec<usize> = s.split('x').filter_map(|p| p.trim().parse::<usize>().ok()).collect();
    match v[..] {
        [w, h] if s.split('x').count() == 2 && [w, h].iter().all(|n| (2..=4096).contains(n)) => Ok((w, h)),
        _ => Err(format!("{s:?}: expected WxH in pixels, each 2 to 4096 (e.g. 160x120)").into()),
    }
}

/// A camera yaw in degrees, within ±360°.
pub fn yaw_deg(s: &str) -> Result<f32, ValueError> {
    match s.trim().parse::<f32>() {
        Ok(y) if y.is_finite() && y.abs() <= 360.0 => Ok(y),
        _ => Err(format!("{s:?}: expected a yaw in degrees within ±360").into()),
    }
}

/// How the memory selects its nodes and places its observations: the flags of `home`, `bench`
/// and `map build`.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct MemoryArgs {
    /// Do not use the shipped φ and ψ: methods that ask for them select nodes by distance.
    #[arg(long)]
    pub no_models: bool,
    /// `th_dist`: least dead-reckoned distance between nodes, metres.
    #[arg(long, value_parser = non_negative)]
    pub th_dist: Option<f64>,
    /// `th_sim`: ψ opens a node where the similarity to the last node falls below this.
    #[arg(long, value_parser = unit_interval)]
    pub th_sim: Option<f32>,
    /// Integrate observations at their dead-reckoned poses, as the paper does, instead of
    /// registering each against the node being grown first (see docs/benchmark.md).
    #[arg(long)]
    pub no_registration: bool,
}

impl MemoryArgs {
    /// Sets the flags given in `config`.
    pub fn apply(&self, config: &mut MemoryConfig) {
        if let Some(t) = self.th_dist {
            config.selection.th_dist_m = t;
        }
        if let Some(t) = self.th_sim {
            config.selection.th_sim = t;
        }
        config.registration.enabled &= !self.no_registration;
    }

    /// The memory's settings: the defaults with the flags.
    pub fn config(&self) -> MemoryConfig {
        let mut config = MemoryConfig::default();
        self.apply(&mut config);
        config
    }
}

/// Why a flag's value is refused (clap prints it after the flag's name).
type ValueError = Box<dyn std::error::Error + Send + Sync>;

/// A finite number ≥ 0.
pub fn non_negative(s: &str) -> Result<f64, ValueError> {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
        _ => Err(format!("{s:?}: expected a finite number ≥ 0").into()),
    }
}

/// The scenes of a `--scenes` list, in order.
#[derive(Clone, Debug)]
pub struct Scenes(pub Vec<String>);

/// A scene list: `test`, `train`, `sh3d`, a folder of scene files, or names and files separated
/// by commas ([`tlo2m_sim::scene_list`]).
pub fn scenes(s: &str) -> Result<Scenes, ValueError> {
    Ok(Scenes(tlo2m_sim::scene_list(s)?))
}

/// A pose `X,Z,YAW_DEG`: metres, metres, degrees.
pub fn pose(s: &str) -> Result<Se2, ValueError> {
    let v: Vec<f64> = s.split(',').filter_map(|p| p.trim().parse::<f64>().ok()).collect();
    match v[..] {
        [x, z, yaw] if v.iter().all(|c| c.is_finite()) && s.split(',').count() == 3 => {
            Ok(Se2::new(x, z, tlo2m_core::wrap_angle(yaw.to_radians())))
        }
        _ => {
            Err(format!("{s:?}: expected three finite numbers X,Z,YAW_DEG (metres, metres, degrees)").into())
        }
    }
}

/// A finite number > 0.
pub fn positive<T: std::str::FromStr + Into<f64> + Copy>(s: &str) -> Result<T, ValueError> {
    match s.parse::<T>() {
        Ok(x) if x.into().is_finite() && x.into() > 0.0 => Ok(x),
        _ => Err(format!("{s:?}: expected a finite number > 0").into()),
    }
}

/// A similarity in [0, 1].
pub fn unit_interval(s: &str) -> Result<f32, ValueError> {
    match s.parse::<f32>() {
        Ok(x) if (0.0..=1.0).contains(&x) => Ok(x),
        _ => Err(format!("{s:?}: expected a similarity in [0, 1]").into()),
    }
}
