//! Argument groups and value sets shared by the subcommands: the closed sets as clap value enums
//! (so `--help` lists them and a wrong value is refused before anything runs), and the flags
//! that several commands take as one flattened group.

use clap::ValueEnum;
use clap::builder::PossibleValue;
use tlo2m_nav::Method;
use tlo2m_sim::{Detector, NoiseKind, NoiseModel};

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
}

impl From<DetectorArg> for Detector {
    fn from(d: DetectorArg) -> Self {
        match d {
            DetectorArg::Default => Detector::default(),
            DetectorArg::Oracle => Detector::Oracle,
        }
    }
}

/// A method of node selection and homing, by its name in the tables (`tlo2m`, `reverse_replay`, …).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MethodArg(pub Method);

/// Every method, in [`Method::ALL`]'s order.
const METHODS: [MethodArg; Method::ALL.len()] = {
    let mut out = [MethodArg(Method::ALL[0]); Method::ALL.len()];
    let mut k = 0;
    while k < out.len() {
        out[k] = MethodArg(Method::ALL[k]);
        k += 1;
    }
    out
};

impl ValueEnum for MethodArg {
    fn value_variants<'a>() -> &'a [Self] {
        &METHODS
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.0.name()))
    }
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
    /// The noise model.
    pub fn noise(&self) -> NoiseModel {
        NoiseModel { kind: self.noise.into(), multiplier: self.noise_multiplier }
    }

    /// The detector.
    pub fn detector(&self) -> Detector {
        self.detector.into()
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

/// A similarity in [0, 1].
pub fn unit_interval(s: &str) -> Result<f32, ValueError> {
    match s.parse::<f32>() {
        Ok(x) if (0.0..=1.0).contains(&x) => Ok(x),
        _ => Err(format!("{s:?}: expected a similarity in [0, 1]").into()),
    }
}
