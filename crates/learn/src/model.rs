//! The inference API ([`Phi`], [`Psi`]) and the safetensors weights files.
//!
//! A weights file is a standard safetensors file (burn-store's writer) whose metadata holds the
//! architecture ([`NetConfig`], key `tlo2m.net`) and training notes (`tlo2m.train`). Loading
//! builds the network from the metadata, checks every tensor's name and shape against it (so a
//! wrong file is refused with the tensor named), and applies the weights.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use burn::prelude::*;
use burn::store::{ModuleSnapshot, SafetensorsStore};
use tlo2m_sequence::Observation;

use crate::error::{LearnError, Result};
use crate::input::{INPUT_CHANNELS, input_planes};
use crate::net::{NetConfig, PhiNet, PsiNet};

const NET_KEY: &str = "tlo2m.net";
const SHIPPED_PHI: &[u8] = include_bytes!("../../../models/phi.safetensors");
const SHIPPED_PHI_NAME: &str = "<shipped models/phi.safetensors>";
const SHIPPED_PSI: &[u8] = include_bytes!("../../../models/psi.safetensors");
const SHIPPED_PSI_NAME: &str = "<shipped models/psi.safetensors>";
const TRAIN_KEY: &str = "tlo2m.train";

/// The CPU device the networks run on (burn's pure-Rust `flex` backend).
pub fn cpu() -> Device {
    Device::flex()
}

/// The header of a safetensors file: tensor shapes by name, and the metadata.
pub(crate) struct Header {
    pub(crate) shapes: BTreeMap<String, Vec<usize>>,
    pub(crate) metadata: BTreeMap<String, String>,
}

/// Parses a safetensors header (8-byte little-endian length, JSON).
pub(crate) fn parse_header(path: &Path, bytes: &[u8]) -> Result<Header> {
    if bytes.len() < 8 {
        return Err(LearnError::format(path, "not a safetensors file (shorter than 8 bytes)"));
    }
    let mut n = [0u8; 8];
    n.copy_from_slice(&bytes[..8]);
    let n = u64::from_le_bytes(n) as usize;
    let Some(json) = bytes.get(8..8usize.saturating_add(n)) else {
        return Err(LearnError::format(path, "not a safetensors file (header runs past the end)"));
    };
    let value: serde_json::Value = serde_json::from_slice(json)
        .map_err(|e| LearnError::format(path, format!("not a safetensors file (header: {e})")))?;
    let Some(obj) = value.as_object() else {
        return Err(LearnError::format(path, "not a safetensors file (header is not an object)"));
    };
    let mut shapes = BTreeMap::new();
    let mut metadata = BTreeMap::new();
    for (k, v) in obj {
        if k == "__metadata__" {
            if let Some(m) = v.as_object() {
                for (mk, mv) in m {
                    metadata.insert(mk.clone(), mv.as_str().unwrap_or_default().to_string());
                }
            }
            continue;
        }
        let shape = v
            .get("shape")
            .and_then(|s| s.as_array())
            .map(|a| a.iter().filter_map(|d| d.as_u64().map(|d| d as usize)).collect())
            .ok_or_else(|| LearnError::format(path, format!("tensor {k} has no shape")))?;
        shapes.insert(k.clone(), shape);
    }
    Ok(Header { shapes, metadata })
}

/// The weights file of a module, with the architecture and training notes in its metadata.
pub(crate) fn module_bytes<M: ModuleSnapshot>(
    module: &M,
    config: &NetConfig,
    notes: &serde_json::Value,
) -> Result<Vec<u8>> {
    let net = serde_json::to_string(config).map_err(|e| LearnError::Input(e.to_string()))?;
    let mut store = SafetensorsStore::from_bytes(None)
        .clear_metadata()
        .metadata(NET_KEY, net)
        .metadata(TRAIN_KEY, notes.to_string());
    module.save_into(&mut store).map_err(|e| LearnError::Input(format!("cannot serialise weights: {e}")))?;
    store.get_bytes().map_err(|e| LearnError::Input(format!("cannot serialise weights: {e}")))
}

/// Loads weights into `module` (built from the file's own config) after checking names and
/// shapes against it.
fn apply_bytes<M: ModuleSnapshot>(
    module: &mut M,
    config: &NetConfig,
    path: &Path,
    bytes: Vec<u8>,
    file: &Header,
) -> Result<()> {
    let expected = parse_header(path, &module_bytes(module, config, &serde_json::Value::Null)?)?;
    for (name, shape) in &expected.shapes {
        match file.shapes.get(name) {
            None => {
                return Err(LearnError::Tensor {
                    path: path.into(),
                    tensor: name.clone(),
                    reason: "missing".into(),
                });
            }
            Some(found) if found != shape => {
                return Err(LearnError::Tensor {
                    path: path.into(),
                    tensor: name.clone(),
                    reason: format!("shape {found:?}, expected {shape:?}"),
                });
            }
            Some(_) => {}
        }
    }
    if let Some(extra) = file.shapes.keys().find(|k| !expected.shapes.contains_key(*k)) {
        return Err(LearnError::Tensor {
            path: path.into(),
            tensor: extra.clone(),
            reason: "not a tensor of this network".into(),
        });
    }
    let mut store = SafetensorsStore::from_bytes(Some(bytes));
    let result = module.load_from(&mut store).map_err(|e| LearnError::format(path, e.to_string()))?;
    if let Some(e) = result.errors.first() {
        return Err(LearnError::format(path, format!("{e:?}")));
    }
    if let Some((name, _)) = result.missing.first() {
        return Err(LearnError::Tensor { path: path.into(), tensor: name.clone(), reason: "missing".into() });
    }
    Ok(())
}

fn read_config(path: &Path, header: &Header, kind: &str) -> Result<NetConfig> {
    let Some(json) = header.metadata.get(NET_KEY) else {
        return Err(LearnError::format(path, format!("no {NET_KEY} metadata: not a tlo2m network")));
    };
    let config: NetConfig =
        serde_json::from_str(json).map_err(|e| LearnError::format(path, format!("{NET_KEY}: {e}")))?;
    config.validate().map_err(|e| LearnError::format(path, e.to_string()))?;
    if config.kind != kind {
        return Err(LearnError::format(path, format!("a {} network, expected {kind}", config.kind)));
    }
    Ok(config)
}

/// A network read from a weights file, with what the file says of it.
struct Weights<M> {
    net: M,
    config: NetConfig,
    device: Device,
    /// The training notes of the file's metadata.
    notes: String,
}

/// Reads φ's or ψ's weights (`kind`): the header, the configuration (checked to be of `kind`),
/// the network `make` builds for it, and every tensor checked and loaded into it.
fn load_weights<M: ModuleSnapshot>(
    path: &Path,
    bytes: Vec<u8>,
    kind: &str,
    make: impl FnOnce(&NetConfig, &Device) -> M,
) -> Result<Weights<M>> {
    let header = parse_header(path, &bytes)?;
    let config = read_config(path, &header, kind)?;
    let device = cpu();
    let mut net = make(&config, &device);
    apply_bytes(&mut net, &config, path, bytes, &header)?;
    let notes = header.metadata.get(TRAIN_KEY).cloned().unwrap_or_default();
    Ok(Weights { net, config, device, notes })
}

fn read_file(path: &Path) -> Result<Vec<u8>> {
    tlo2m_sequence::read_input(path).map_err(LearnError::io(path))
}

/// A batch of observations as one input tensor.
fn batch_tensor(config: &NetConfig, observations: &[&Observation], device: &Device) -> Result<Tensor<4>> {
    let [h, w] = config.input_size();
    let mut data = Vec::with_capacity(observations.len() * INPUT_CHANNELS * h * w);
    for obs in observations {
        if [obs.height, obs.width] != config.panorama {
            return Err(LearnError::Input(format!(
                "a {} × {} panorama, the network takes {} × {}",
                obs.height, obs.width, config.panorama[0], config.panorama[1]
            )));
        }
        data.extend(input_planes(obs, config.pool)?);
    }
    Ok(Tensor::from_data(TensorData::new(data, [observations.len(), INPUT_CHANNELS, h, w]), device))
}

fn to_vec(t: Tensor<1>) -> Result<Vec<f32>> {
    t.into_data().try_to_vec::<f32>().map_err(|e| LearnError::Input(format!("{e:?}")))
}

/// φ, the localizability classifier: the probability that a panorama's place is structurally
/// unique (its eq. 1 label above the training threshold).
#[derive(Debug)]
pub struct Phi {
    net: PhiNet,
    config: NetConfig,
    device: Device,
    source: PathBuf,
    notes: String,
}

impl Phi {
    /// Loads a weights file.
    pub fn load(path: &Path) -> Result<Self> {
        Self::from_bytes_named(path, read_file(path)?)
    }

    /// Loads weights from bytes (`<memory>` in errors).
    pub fn from_bytes(bytes: Vec<u8>) -> Result<Self> {
        Self::from_bytes_named(Path::new("<memory>"), bytes)
    }

    /// The shipped weights (`models/phi.safetensors`, compiled into the binary: no file needed
    /// at run time).
    pub fn shipped() -> Result<Self> {
        Self::from_bytes_named(Path::new(SHIPPED_PHI_NAME), SHIPPED_PHI.to_vec())
    }

    fn from_bytes_named(path: &Path, bytes: Vec<u8>) -> Result<Self> {
        let w = load_weights(path, bytes, "phi", |config, device| PhiNet::new(config, 0, device))?;
        Ok(Self { net: w.net, config: w.config, device: w.device, source: path.into(), notes: w.notes })
    }

    /// Wraps a trained network.
    pub(crate) fn from_net(net: PhiNet, config: NetConfig) -> Self {
        Self { net, config, device: cpu(), source: PathBuf::from("<trained>"), notes: String::new() }
    }

    /// The network's weights file with `notes` in its metadata.
    pub fn to_bytes(&self, notes: &serde_json::Value) -> Result<Vec<u8>> {
        module_bytes(&self.net, &self.config, notes)
    }

    /// The architecture.
    pub fn config(&self) -> &NetConfig {
        &self.config
    }

    /// Where it was loaded from.
    pub fn source(&self) -> &Path {
        &self.source
    }

    /// The training notes of the file (JSON text; empty when none).
    pub fn notes(&self) -> &str {
        &self.notes
    }

    /// The eq. 1 label threshold φ was trained at (`L ≥ threshold` is localizable), from its
    /// training notes; `None` for weights without them.
    pub fn label_threshold(&self) -> Option<f32> {
        serde_json::from_str::<serde_json::Value>(&self.notes)
            .ok()
            .and_then(|v| v.get("threshold").and_then(|t| t.as_f64()))
            .map(|t| t as f32)
    }

    /// The probability that `obs`'s place is localizable, in [0, 1].
    pub fn localizability(&self, obs: &Observation) -> Result<f32> {
        Ok(self.localizability_batch(&[obs])?.first().copied().unwrap_or(0.0))
    }

    /// [`Phi::localizability`] of several observations at once.
    pub fn localizability_batch(&self, observations: &[&Observation]) -> Result<Vec<f32>> {
        if observations.is_empty() {
            return Ok(Vec::new());
        }
        let x = batch_tensor(&self.config, observations, &self.device)?;
        to_vec(burn::tensor::activation::sigmoid(self.net.forward(x)))
    }

    pub(crate) fn net(&self) -> &PhiNet {
        &self.net
    }
}

/// An embedding of ψ (unit length).
#[derive(Clone, Debug, PartialEq)]
pub struct Embedding(pub Vec<f32>);

impl Embedding {
    /// Its values.
    pub fn as_slice(&self) -> &[f32] {
        &self.0
    }
}

/// ψ, the SimSiam feature-similarity encoder.
#[derive(Debug)]
pub struct Psi {
    net: PsiNet,
    config: NetConfig,
    device: Device,
    source: PathBuf,
    notes: String,
}

impl Psi {
    /// Loads a weights file.
    pub fn load(path: &Path) -> Result<Self> {
        Self::from_bytes_named(path, read_file(path)?)
    }

    /// Loads weights from bytes (`<memory>` in errors).
    pub fn from_bytes(bytes: Vec<u8>) -> Result<Self> {
        Self::from_bytes_named(Path::new("<memory>"), bytes)
    }

    /// The shipped weights (`models/psi.safetensors`, compiled into the binary).
    pub fn shipped() -> Result<Self> {
        Self::from_bytes_named(Path::new(SHIPPED_PSI_NAME), SHIPPED_PSI.to_vec())
    }

    fn from_bytes_named(path: &Path, bytes: Vec<u8>) -> Result<Self> {
        let w = load_weights(path, bytes, "psi", |config, device| PsiNet::new(config, 0, device))?;
        Ok(Self { net: w.net, config: w.config, device: w.device, source: path.into(), notes: w.notes })
    }

    pub(crate) fn from_net(net: PsiNet, config: NetConfig) -> Self {
        Self { net, config, device: cpu(), source: PathBuf::from("<trained>"), notes: String::new() }
    }

    /// The network's weights file with `notes` in its metadata.
    pub fn to_bytes(&self, notes: &serde_json::Value) -> Result<Vec<u8>> {
        module_bytes(&self.net, &self.config, notes)
    }

    /// The architecture.
    pub fn config(&self) -> &NetConfig {
        &self.config
    }

    /// Where it was loaded from.
    pub fn source(&self) -> &Path {
        &self.source
    }

    /// The training notes of the file (JSON text; empty when none).
    pub fn notes(&self) -> &str {
        &self.notes
    }

    /// The embedding of `obs` (the projector output, unit length).
    pub fn embed(&self, obs: &Observation) -> Result<Embedding> {
        self.embed_batch(&[obs])?
            .into_iter()
            .next()
            .ok_or_else(|| LearnError::Input("no embedding computed".into()))
    }

    /// [`Psi::embed`] of several observations at once.
    pub fn embed_batch(&self, observations: &[&Observation]) -> Result<Vec<Embedding>> {
        if observations.is_empty() {
            return Ok(Vec::new());
        }
        let x = batch_tensor(&self.config, observations, &self.device)?;
        let z = self.net.embed(x);
        let e = z.dims()[1];
        let flat = to_vec(z.reshape([observations.len() * e]))?;
        Ok(flat.chunks_exact(e).map(|c| Embedding(unit(c))).collect())
    }

    /// `S = (cos + 1) / 2` in [0, 1]: 1 for the same direction, ½ for orthogonal embeddings.
    pub fn similarity(a: &Embedding, b: &Embedding) -> f32 {
        let dot: f32 = a.0.iter().zip(&b.0).map(|(x, y)| x * y).sum();
        ((dot.clamp(-1.0, 1.0)) + 1.0) / 2.0
    }

    pub(crate) fn net(&self) -> &PsiNet {
        &self.net
    }

    pub(crate) fn into_net(self) -> PsiNet {
        self.net
    }
}

fn unit(v: &[f32]) -> Vec<f32> {
    let n = v.iter().map(|x| x * x).sum::<f32>().sqrt();
    if n > 0.0 { v.iter().map(|x| x / n).collect() } else { v.to_vec() }
}
