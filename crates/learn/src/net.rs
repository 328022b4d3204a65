//! The networks: a small CNN backbone over the panorama with circular padding across the yaw
//! seam, φ's classifier head and ψ's SimSiam projector and predictor.
//!
//! Every parameter is initialised from [`tlo2m_core::Rng`] (Kaiming-uniform weights, zero
//! biases), so a seed fixes the network bit for bit, whatever burn's own generator does.

use burn::module::Param;
use burn::prelude::*;
use burn::tensor::activation::relu;
use burn::tensor::module::conv2d;
use burn::tensor::ops::ConvOptions;
use serde::{Deserialize, Serialize};
use tlo2m_core::Rng;

use crate::input::INPUT_CHANNELS;

/// The architecture, stored in the weights file's metadata.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NetConfig {
    /// `phi` or `psi`.
    pub kind: String,
    /// Panorama rows and columns the network takes (before pooling).
    pub panorama: [usize; 2],
    /// Average pooling of the panorama before the first layer (1 = none).
    pub pool: usize,
    /// Output channels of each convolution.
    pub channels: Vec<usize>,
    /// Kernel size of each convolution (odd).
    pub kernels: Vec<usize>,
    /// Stride of each convolution.
    pub strides: Vec<usize>,
    /// Hidden width of the heads.
    pub hidden: usize,
    /// ψ: embedding (projector output) width; φ: unused.
    pub embed: usize,
}

impl NetConfig {
    /// φ's default: 4 convolutions 16-32-64-64 (5×5 then 3×3, stride 2), global average pooling,
    /// a 32-unit hidden layer and one logit; on the panorama pooled to 32 × 128.
    pub fn phi() -> Self {
        Self {
            kind: "phi".into(),
            panorama: [64, 256],
            pool: 2,
            channels: vec![16, 32, 64, 64],
            kernels: vec![5, 3, 3, 3],
            strides: vec![2, 2, 2, 1],
            hidden: 32,
            embed: 0,
        }
    }

    /// ψ's default: φ's backbone, a projector 64 → 128 → 128 and a predictor 128 → 32 → 128
    /// (SimSiam's bottleneck).
    pub fn psi() -> Self {
        Self { kind: "psi".into(), hidden: 32, embed: 128, ..Self::phi() }
    }

    /// Input planes' rows and columns after pooling.
    pub fn input_size(&self) -> [usize; 2] {
        [self.panorama[0] / self.pool.max(1), self.panorama[1] / self.pool.max(1)]
    }

    /// Checks the shapes fit together.
    pub fn validate(&self) -> Result<(), ShapeError> {
        let n = self.channels.len();
        if n == 0 || self.kernels.len() != n || self.strides.len() != n {
            return Err(ShapeError("channels, kernels and strides need one entry per layer".into()));
        }
        if self.kernels.iter().any(|k| k.is_multiple_of(2)) || self.strides.contains(&0) {
            return Err(ShapeError("kernels must be odd and strides positive".into()));
        }
        if self.pool == 0
            || !self.panorama[0].is_multiple_of(self.pool)
            || !self.panorama[1].is_multiple_of(self.pool)
        {
            return Err(ShapeError(format!(
                "pool {} does not divide the panorama {:?}",
                self.pool, self.panorama
            )));
        }
        if self.channels.contains(&0) || self.hidden == 0 || (self.kind == "psi" && self.embed == 0) {
            return Err(ShapeError("widths must be positive".into()));
        }
        if self.kind != "phi" && self.kind != "psi" {
            return Err(ShapeError(format!("kind {:?}: expected phi or psi", self.kind)));
        }
        Ok(())
    }
}

/// Shapes of a network's layers that do not fit together.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct ShapeError(pub String);

/// Kaiming-uniform values for `fan_in`.
fn kaiming(rng: &mut Rng, n: usize, fan_in: usize) -> Vec<f32> {
    let b = (6.0 / fan_in.max(1) as f64).sqrt();
    (0..n).map(|_| rng.uniform(-b, b) as f32).collect()
}

/// A 2D convolution, circular across the columns (the panorama's yaw seam), zero-padded
/// across the rows.
#[derive(Module, Debug)]
pub struct CircConv {
    weight: Param<Tensor<4>>,
    bias: Param<Tensor<1>>,
    #[module(skip)]
    stride: usize,
    #[module(skip)]
    kernel: usize,
}

impl CircConv {
    fn new(rng: &mut Rng, c_in: usize, c_out: usize, kernel: usize, stride: usize, device: &Device) -> Self {
        let w = kaiming(rng, c_out * c_in * kernel * kernel, c_in * kernel * kernel);
        Self {
            weight: Param::from_tensor(Tensor::from_data(
                TensorData::new(w, [c_out, c_in, kernel, kernel]),
                device,
            )),
            bias: Param::from_tensor(Tensor::zeros([c_out], device)),
            stride,
            kernel,
        }
    }

    fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        let p = self.kernel / 2;
        let x = circular_pad(x, p);
        let options =
            ConvOptions { stride: [self.stride; 2], padding: [(p, p), (0, 0)], dilation: [1, 1], groups: 1 };
        conv2d(x, self.weight.val(), Some(self.bias.val()), options)
    }
}

/// Pads the last axis circularly by `p` on each side.
fn circular_pad(x: Tensor<4>, p: usize) -> Tensor<4> {
    if p == 0 {
        return x;
    }
    let w = x.dims()[3];
    let left = x.clone().narrow(3, w - p, p);
    let right = x.clone().narrow(3, 0, p);
    Tensor::cat(vec![left, x, right], 3)
}

/// A fully connected layer.
#[derive(Module, Debug)]
pub struct Dense {
    weight: Param<Tensor<2>>,
    bias: Param<Tensor<1>>,
}

impl Dense {
    fn new(rng: &mut Rng, d_in: usize, d_out: usize, device: &Device) -> Self {
        let w = kaiming(rng, d_in * d_out, d_in);
        Self {
            weight: Param::from_tensor(Tensor::from_data(TensorData::new(w, [d_in, d_out]), device)),
            bias: Param::from_tensor(Tensor::zeros([d_out], device)),
        }
    }

    fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        let b = self.bias.val().unsqueeze::<2>();
        x.matmul(self.weight.val()) + b
    }
}

/// Per-example normalisation over the features (layer norm without gain, no batch statistics:
/// inference equals training).
fn normalize_features(x: Tensor<2>) -> Tensor<2> {
    let mean = x.clone().mean_dim(1);
    let centred = x - mean;
    let var = centred.clone().powf_scalar(2.0).mean_dim(1);
    centred / var.add_scalar(1e-5).sqrt()
}

/// The convolutional backbone: convolutions with ReLU, then global average pooling.
#[derive(Module, Debug)]
pub struct Backbone {
    convs: Vec<CircConv>,
}

impl Backbone {
    fn new(config: &NetConfig, rng: &mut Rng, device: &Device) -> Self {
        let mut c_in = INPUT_CHANNELS;
        let mut convs = Vec::new();
        for ((&c, &k), &s) in config.channels.iter().zip(&config.kernels).zip(&config.strides) {
            convs.push(CircConv::new(rng, c_in, c, k, s, device));
            c_in = c;
        }
        Self { convs }
    }

    /// `[B, 4, H, W]` → `[B, C]`.
    pub fn forward(&self, x: Tensor<4>) -> Tensor<2> {
        let mut x = x;
        for conv in &self.convs {
            x = relu(conv.forward(x));
        }
        let [b, c, h, w] = x.dims();
        x.reshape([b, c, h * w]).mean_dim(2).reshape([b, c])
    }
}

/// φ: backbone, hidden layer, one logit.
#[derive(Module, Debug)]
pub struct PhiNet {
    backbone: Backbone,
    hidden: Dense,
    out: Dense,
}

impl PhiNet {
    /// A seeded network.
    pub fn new(config: &NetConfig, seed: u64, device: &Device) -> Self {
        let mut rng = Rng::derived(seed, 0xF1);
        let backbone = Backbone::new(config, &mut rng, device);
        let c = config.channels.last().copied().unwrap_or(1);
        Self {
            backbone,
            hidden: Dense::new(&mut rng, c, config.hidden, device),
            out: Dense::new(&mut rng, config.hidden, 1, device),
        }
    }

    /// `[B, 4, H, W]` → logits `[B]`.
    pub fn forward(&self, x: Tensor<4>) -> Tensor<1> {
        let f = self.backbone.forward(x);
        let h = relu(self.hidden.forward(f));
        let z = self.out.forward(h);
        let b = z.dims()[0];
        z.reshape([b])
    }
}

/// ψ: backbone, projector MLP (the embedding `z`), predictor MLP (`p`).
///
/// The projector's output is standardised per dimension, as SimSiam's final batch
/// normalisation does: over the batch while training (which is what keeps the embedding from
/// collapsing to a constant: a standardised output cannot be one), with population statistics
/// (`z_mean`, `z_std`, measured on the training panoramas after training and stored with the
/// weights) at inference, so that an embedding does not depend on what else is in the batch.
#[derive(Module, Debug)]
pub struct PsiNet {
    backbone: Backbone,
    proj1: Dense,
    proj2: Dense,
    pred1: Dense,
    pred2: Dense,
    z_mean: Param<Tensor<1>>,
    z_std: Param<Tensor<1>>,
}

impl PsiNet {
    /// A seeded network.
    pub fn new(config: &NetConfig, seed: u64, device: &Device) -> Self {
        let mut rng = Rng::derived(seed, 0x51);
        let backbone = Backbone::new(config, &mut rng, device);
        let c = config.channels.last().copied().unwrap_or(1);
        let e = config.embed;
        Self {
            backbone,
            proj1: Dense::new(&mut rng, c, e, device),
            proj2: Dense::new(&mut rng, e, e, device),
            pred1: Dense::new(&mut rng, e, config.hidden, device),
            pred2: Dense::new(&mut rng, config.hidden, e, device),
            z_mean: Param::from_tensor(Tensor::zeros([e], device)),
            z_std: Param::from_tensor(Tensor::ones([e], device)),
        }
    }

    /// The projector's output before standardisation, `[B, 4, H, W]` → `[B, E]`.
    pub fn raw_embed(&self, x: Tensor<4>) -> Tensor<2> {
        let f = self.backbone.forward(x);
        let h = relu(normalize_features(self.proj1.forward(f)));
        self.proj2.forward(h)
    }

    /// The embedding `z` at inference: the projector's output standardised with the stored
    /// population statistics.
    pub fn embed(&self, x: Tensor<4>) -> Tensor<2> {
        let raw = self.raw_embed(x);
        (raw - self.z_mean.val().unsqueeze::<2>()) / self.z_std.val().unsqueeze::<2>()
    }

    /// The same network with population statistics `mean` and `std` (E values each).
    pub fn with_statistics(mut self, mean: Vec<f32>, std: Vec<f32>, device: &Device) -> Self {
        let e = mean.len();
        self.z_mean = Param::from_tensor(Tensor::from_data(TensorData::new(mean, [e]), device));
        self.z_std = Param::from_tensor(Tensor::from_data(TensorData::new(std, [e]), device));
        self
    }

    /// The predictor `p` of an embedding.
    pub fn predict(&self, z: Tensor<2>) -> Tensor<2> {
        let h = relu(normalize_features(self.pred1.forward(z)));
        self.pred2.forward(h)
    }
}

/// Row-wise cosine similarity of `[B, E]` tensors → `[B]`.
pub fn cosine(a: Tensor<2>, b: Tensor<2>) -> Tensor<1> {
    let dot = (a.clone() * b.clone()).sum_dim(1);
    let na = a.powf_scalar(2.0).sum_dim(1).add_scalar(1e-8).sqrt();
    let nb = b.powf_scalar(2.0).sum_dim(1).add_scalar(1e-8).sqrt();
    let c = dot / (na * nb);
    let n = c.dims()[0];
    c.reshape([n])
}
