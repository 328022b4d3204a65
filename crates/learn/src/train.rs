//! The training loops of φ (binary cross-entropy on eq. 1 labels) and ψ (SimSiam), written by
//! hand on burn's autodiff and AdamW (burn's `train` feature stays off).
//!
//! Examples are input planes from [`crate::input_planes`] (already pooled). Batches are drawn by
//! a seeded shuffle per epoch and augmented on the fly from [`tlo2m_core::Rng`] streams derived
//! per epoch and example, so a seed fixes the run (burn's `flex` backend is deterministic for
//! these operations at a fixed thread count).

use std::time::Instant;

use burn::optim::{AdamWConfig, GradientsParams};
use burn::prelude::*;
use serde::Serialize;
use tlo2m_core::Rng;

use crate::error::{LearnError, Result};
use crate::input::{INPUT_CHANNELS, roll_columns};
use crate::metrics::{BinaryMetrics, binary_metrics};
use crate::model::{Phi, Psi, cpu, module_bytes};
use crate::net::{NetConfig, PhiNet, PsiNet, cosine};

/// Settings of a training run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TrainConfig {
    /// The architecture.
    pub net: NetConfig,
    /// Passes over the training examples.
    pub epochs: usize,
    /// Examples per step.
    pub batch: usize,
    /// AdamW learning rate.
    pub lr: f64,
    /// AdamW weight decay.
    pub weight_decay: f32,
    /// Seed of the initialisation, the shuffles and the augmentations.
    pub seed: u64,
    /// Stop after this many steps in all (0: no limit), for smoke runs.
    pub max_steps: usize,
}

impl TrainConfig {
    /// φ's defaults.
    pub fn phi() -> Self {
        Self {
            net: NetConfig::phi(),
            epochs: 8,
            batch: 32,
            lr: 2e-3,
            weight_decay: 1e-4,
            seed: 1,
            max_steps: 0,
        }
    }

    /// ψ's defaults.
    pub fn psi() -> Self {
        Self {
            net: NetConfig::psi(),
            epochs: 8,
            batch: 32,
            lr: 1e-3,
            weight_decay: 1e-4,
            seed: 1,
            max_steps: 0,
        }
    }
}

/// One epoch of training.
#[derive(Clone, Debug, Serialize)]
pub struct EpochLog {
    /// 1-based.
    pub epoch: usize,
    /// Mean training loss.
    pub loss: f64,
    /// Seconds of the epoch (training and validation).
    pub seconds: f64,
    /// φ: the validation metrics (threshold 0.5).
    pub validation: Option<BinaryMetrics>,
    /// ψ: mean over dimensions of the per-dimension standard deviation of the unit-length
    /// embedding over the last batches (collapse guard: 0 is collapse, `1/√E` is the spread of
    /// a uniform distribution on the sphere).
    pub embedding_std: Option<f64>,
}

impl std::fmt::Display for EpochLog {
    /// `loss 0.5123 (41 s), validation acc … bal … auc … (n=…)` (φ) or `loss …, embedding std
    /// 0.0712` (ψ); the epoch's number is the caller's to print.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "loss {:.4} ({:.0} s)", self.loss, self.seconds)?;
        if let Some(m) = &self.validation {
            let (acc, bal, auc, n) = (m.accuracy, m.balanced_accuracy, m.roc_auc, m.n);
            write!(f, ", validation acc {acc:.3} bal {bal:.3} auc {auc:.3} (n={n})")?;
        }
        match self.embedding_std {
            Some(s) => write!(f, ", embedding std {s:.4}"),
            None => Ok(()),
        }
    }
}

/// An example of φ: input planes and the binary target.
pub type PhiExample = (Vec<f32>, bool);

fn check_examples(config: &TrainConfig, planes: &[&[f32]]) -> Result<[usize; 2]> {
    config.net.validate().map_err(|e| LearnError::Input(e.to_string()))?;
    if !(config.lr.is_finite() && config.lr > 0.0) {
        return Err(LearnError::Input(format!("learning rate {}: expected a finite number > 0", config.lr)));
    }
    if !(config.weight_decay.is_finite() && config.weight_decay >= 0.0) {
        return Err(LearnError::Input(format!(
            "weight decay {}: expected a finite number ≥ 0",
            config.weight_decay
        )));
    }
    if config.epochs == 0 || config.batch == 0 {
        return Err(LearnError::Input(format!(
            "{} epochs of batches of {}: expected at least 1 of each",
            config.epochs, config.batch
        )));
    }
    let [h, w] = config.net.input_size();
    if planes.is_empty() {
        return Err(LearnError::Input("no training examples".into()));
    }
    if let Some(p) = planes.iter().find(|p| p.len() != INPUT_CHANNELS * h * w) {
        return Err(LearnError::Input(format!(
            "an example of {} values, the network takes {INPUT_CHANNELS} × {h} × {w}",
            p.len()
        )));
    }
    if config.batch == 0 || config.epochs == 0 {
        return Err(LearnError::Input("batch and epochs must be positive".into()));
    }
    Ok([h, w])
}

/// Augmentations that keep the place: a yaw roll, colour gain and offset, range noise and, with
/// `masks`, up to two small blanked rectangles.
fn augment(planes: &mut [f32], h: usize, w: usize, rng: &mut Rng, masks: bool) {
    let n = h * w;
    roll_columns(planes, w, rng.below(w));
    for c in 0..3 {
        let gain = rng.uniform(0.8, 1.2) as f32;
        let offset = rng.uniform(-0.1, 0.1) as f32;
        for v in &mut planes[c * n..(c + 1) * n] {
            *v = (*v * gain + offset).clamp(-1.0, 1.0);
        }
    }
    let scale = rng.uniform(0.95, 1.05) as f32;
    for v in &mut planes[3 * n..4 * n] {
        *v = (((*v + 1.0) * scale - 1.0) + 0.02 * rng.standard_normal() as f32).clamp(-1.0, 1.0);
    }
    if masks {
        for _ in 0..rng.below(3) {
            let (mh, mw) = (1 + rng.below((h / 4).max(1)), 1 + rng.below((w / 8).max(1)));
            let (y0, x0) = (rng.below(h - mh + 1), rng.below(w));
            for c in 0..INPUT_CHANNELS {
                for y in y0..y0 + mh {
                    for dx in 0..mw {
                        planes[c * n + y * w + (x0 + dx) % w] = 0.0;
                    }
                }
            }
        }
    }
}

fn scalar(t: Tensor<1>) -> f64 {
    t.into_data().try_to_vec::<f32>().ok().and_then(|v| v.first().copied()).unwrap_or(f32::NAN) as f64
}

/// Binary cross-entropy with logits: `max(z, 0) − z·y + log(1 + e^{−|z|})`, averaged.
fn bce_with_logits(z: Tensor<1>, y: Tensor<1>) -> Tensor<1> {
    let a = z.clone().clamp_min(0.0) - z.clone() * y;
    let b = z.abs().neg().exp().add_scalar(1.0).log();
    (a + b).mean()
}

/// Trains φ on `train`, reporting each epoch (with metrics on `validation` when given);
/// returns the network of the epoch with the best validation ROC-AUC (the last without
/// validation) and the logs.
pub fn train_phi(
    train: &[PhiExample],
    validation: &[PhiExample],
    config: &TrainConfig,
    log: &mut dyn FnMut(&EpochLog),
) -> Result<(Phi, Vec<EpochLog>)> {
    let planes: Vec<&[f32]> = train.iter().map(|(p, _)| p.as_slice()).collect();
    let [h, w] = check_examples(config, &planes)?;
    let device = cpu().autodiff();
    let mut net = PhiNet::new(&config.net, config.seed, &device);
    let mut optim = AdamWConfig::new().with_weight_decay(config.weight_decay).init();
    let mut order: Vec<usize> = (0..train.len()).collect();
    let mut logs = Vec::new();
    let mut best: Option<(f64, Vec<u8>)> = None;
    let mut steps = 0usize;
    let per = INPUT_CHANNELS * h * w;
    'epochs: for epoch in 1..=config.epochs {
        let t0 = Instant::now();
        Rng::derived(config.seed, 1000 + epoch as u64).shuffle(&mut order);
        let (mut loss_sum, mut batches) = (0.0f64, 0usize);
        for chunk in order.chunks(config.batch) {
            let mut data = Vec::with_capacity(chunk.len() * per);
            let mut labels = Vec::with_capacity(chunk.len());
            for &i in chunk {
                let mut p = train[i].0.clone();
                let mut rng = Rng::derived(config.seed ^ ((epoch as u64) << 40), i as u64);
                augment(&mut p, h, w, &mut rng, false);
                data.extend(p);
                labels.push(if train[i].1 { 1.0f32 } else { 0.0 });
            }
            let b = chunk.len();
            let x = Tensor::<4>::from_data(TensorData::new(data, [b, INPUT_CHANNELS, h, w]), &device);
            let y = Tensor::<1>::from_data(TensorData::new(labels, [b]), &device);
            let loss = bce_with_logits(net.forward(x), y);
            let grads = GradientsParams::from_grads(loss.backward(), &net);
            let value = scalar(loss);
            if !value.is_finite() {
                return Err(LearnError::Diverged { epoch, step: steps + 1, loss: value });
            }
            loss_sum += value;
            batches += 1;
            net = optim.step(config.lr, net, grads);
            steps += 1;
            if config.max_steps > 0 && steps >= config.max_steps {
                let entry = phi_epoch(&net, config, validation, epoch, loss_sum, batches, t0, &mut best)?;
                log(&entry);
                logs.push(entry);
                break 'epochs;
            }
        }
        let entry = phi_epoch(&net, config, validation, epoch, loss_sum, batches, t0, &mut best)?;
        log(&entry);
        logs.push(entry);
    }
    let bytes = match best {
        Some((_, bytes)) => bytes,
        None => module_bytes(&net, &config.net, &serde_json::Value::Null)?,
    };
    Ok((Phi::from_bytes(bytes)?, logs))
}

#[allow(clippy::too_many_arguments)]
fn phi_epoch(
    net: &PhiNet,
    config: &TrainConfig,
    validation: &[PhiExample],
    epoch: usize,
    loss_sum: f64,
    batches: usize,
    t0: Instant,
    best: &mut Option<(f64, Vec<u8>)>,
) -> Result<EpochLog> {
    let bytes = module_bytes(net, &config.net, &serde_json::Value::Null)?;
    let metrics = if validation.is_empty() {
        *best = Some((0.0, bytes));
        None
    } else {
        let phi = Phi::from_bytes(bytes.clone())?;
        let scores = phi_scores(&phi, validation)?;
        let labels: Vec<bool> = validation.iter().map(|(_, l)| *l).collect();
        let m = binary_metrics(&scores, &labels, 0.5);
        if best.as_ref().is_none_or(|(auc, _)| m.roc_auc > *auc) {
            *best = Some((m.roc_auc, bytes));
        }
        Some(m)
    };
    Ok(EpochLog {
        epoch,
        loss: loss_sum / batches.max(1) as f64,
        seconds: t0.elapsed().as_secs_f64(),
        validation: metrics,
        embedding_std: None,
    })
}

/// φ's probabilities on examples' planes (batched).
pub fn phi_scores(phi: &Phi, examples: &[PhiExample]) -> Result<Vec<f32>> {
    let [h, w] = phi.config().input_size();
    let device = cpu();
    let mut out = Vec::with_capacity(examples.len());
    for chunk in examples.chunks(64) {
        let mut data = Vec::with_capacity(chunk.len() * INPUT_CHANNELS * h * w);
        for (p, _) in chunk {
            if p.len() != INPUT_CHANNELS * h * w {
                return Err(LearnError::Input("example of the wrong size".into()));
            }
            data.extend_from_slice(p);
        }
        let x = Tensor::<4>::from_data(TensorData::new(data, [chunk.len(), INPUT_CHANNELS, h, w]), &device);
        let p = burn::tensor::activation::sigmoid(phi.net().forward(x));
        out.extend(p.into_data().try_to_vec::<f32>().map_err(|e| LearnError::Input(format!("{e:?}")))?);
    }
    Ok(out)
}

/// ψ's unit embeddings of input planes (batched), `E` values each.
pub fn psi_embeddings(psi: &Psi, planes: &[&[f32]]) -> Result<Vec<Vec<f32>>> {
    let [h, w] = psi.config().input_size();
    let device = cpu();
    let mut out = Vec::with_capacity(planes.len());
    for chunk in planes.chunks(64) {
        let mut data = Vec::with_capacity(chunk.len() * INPUT_CHANNELS * h * w);
        for p in chunk {
            if p.len() != INPUT_CHANNELS * h * w {
                return Err(LearnError::Input("example of the wrong size".into()));
            }
            data.extend_from_slice(p);
        }
        let x = Tensor::<4>::from_data(TensorData::new(data, [chunk.len(), INPUT_CHANNELS, h, w]), &device);
        let z = psi.net().embed(x);
        let e = z.dims()[1];
        let flat = z
            .reshape([chunk.len() * e])
            .into_data()
            .try_to_vec::<f32>()
            .map_err(|e| LearnError::Input(format!("{e:?}")))?;
        for c in flat.chunks_exact(e) {
            let n = c.iter().map(|v| v * v).sum::<f32>().sqrt().max(1e-12);
            out.push(c.iter().map(|v| v / n).collect());
        }
    }
    Ok(out)
}

/// Mean over dimensions of the standard deviation over rows of unit vectors.
pub fn embedding_spread(rows: &[Vec<f32>]) -> f64 {
    let Some(e) = rows.first().map(|r| r.len()) else { return 0.0 };
    let n = rows.len() as f64;
    let mut total = 0.0;
    for d in 0..e {
        let mean = rows.iter().map(|r| r[d] as f64).sum::<f64>() / n;
        let var = rows.iter().map(|r| (r[d] as f64 - mean).powi(2)).sum::<f64>() / n;
        total += var.sqrt();
    }
    total / e as f64
}

/// Trains ψ with SimSiam on `train` (input planes), reporting each epoch with the embedding's
/// spread on `probe` (planes, unaugmented; empty: no spread).
pub fn train_psi(
    train: &[Vec<f32>],
    probe: &[Vec<f32>],
    config: &TrainConfig,
    log: &mut dyn FnMut(&EpochLog),
) -> Result<(Psi, Vec<EpochLog>)> {
    let planes: Vec<&[f32]> = train.iter().map(Vec::as_slice).collect();
    let [h, w] = check_examples(config, &planes)?;
    if config.batch < 2 {
        return Err(LearnError::Input("SimSiam needs batches of at least 2".into()));
    }
    let device = cpu().autodiff();
    let mut net = PsiNet::new(&config.net, config.seed, &device);
    let mut optim = AdamWConfig::new().with_weight_decay(config.weight_decay).init();
    let mut order: Vec<usize> = (0..train.len()).collect();
    let mut logs = Vec::new();
    let mut steps = 0usize;
    let per = INPUT_CHANNELS * h * w;
    let probe_refs: Vec<&[f32]> = probe.iter().map(Vec::as_slice).collect();
    'epochs: for epoch in 1..=config.epochs {
        let t0 = Instant::now();
        Rng::derived(config.seed, 2000 + epoch as u64).shuffle(&mut order);
        let (mut loss_sum, mut batches) = (0.0f64, 0usize);
        let mut stop = false;
        for chunk in order.chunks(config.batch) {
            if chunk.len() < 2 {
                continue;
            }
            let b = chunk.len();
            let mut data = Vec::with_capacity(2 * b * per);
            for view in 0..2u64 {
                for &i in chunk {
                    let mut p = train[i].clone();
                    let mut rng = Rng::derived(config.seed ^ ((epoch as u64) << 40) ^ (view << 36), i as u64);
                    augment(&mut p, h, w, &mut rng, true);
                    data.extend(p);
                }
            }
            let x = Tensor::<4>::from_data(TensorData::new(data, [2 * b, INPUT_CHANNELS, h, w]), &device);
            // Each view's batch standardised on its own, as SimSiam's per-view forward passes.
            let z = net.raw_embed(x);
            let standardise = |t: Tensor<2>| {
                let mean = t.clone().mean_dim(0);
                let centred = t - mean;
                let var = centred.clone().powf_scalar(2.0).mean_dim(0);
                centred / var.add_scalar(1e-5).sqrt()
            };
            let z =
                Tensor::cat(vec![standardise(z.clone().narrow(0, 0, b)), standardise(z.narrow(0, b, b))], 0);
            let p = net.predict(z.clone());
            let z1 = z.clone().narrow(0, 0, b).detach();
            let z2 = z.narrow(0, b, b).detach();
            let p1 = p.clone().narrow(0, 0, b);
            let p2 = p.narrow(0, b, b);
            let loss = (cosine(p1, z2).mean() + cosine(p2, z1).mean()).mul_scalar(-0.5);
            let grads = GradientsParams::from_grads(loss.backward(), &net);
            let value = scalar(loss);
            if !value.is_finite() {
                return Err(LearnError::Diverged { epoch, step: steps + 1, loss: value });
            }
            loss_sum += value;
            batches += 1;
            net = optim.step(config.lr, net, grads);
            steps += 1;
            if config.max_steps > 0 && steps >= config.max_steps {
                stop = true;
                break;
            }
        }
        let bytes = module_bytes(
            &calibrate(&net, &planes, &config.net, h, w)?,
            &config.net,
            &serde_json::Value::Null,
        )?;
        let spread = if probe_refs.is_empty() {
            None
        } else {
            let psi = Psi::from_bytes(bytes)?;
            Some(embedding_spread(&psi_embeddings(&psi, &probe_refs)?))
        };
        let entry = EpochLog {
            epoch,
            loss: loss_sum / batches.max(1) as f64,
            seconds: t0.elapsed().as_secs_f64(),
            validation: None,
            embedding_std: spread,
        };
        log(&entry);
        logs.push(entry);
        if stop {
            break 'epochs;
        }
    }
    let bytes =
        module_bytes(&calibrate(&net, &planes, &config.net, h, w)?, &config.net, &serde_json::Value::Null)?;
    let psi = Psi::from_bytes(bytes)?;
    Ok((psi, logs))
}

/// Examples used to measure the population statistics of the projector's output.
const CALIBRATION_EXAMPLES: usize = 2048;

/// `net` (on the plain CPU device) with the population mean and standard deviation of its raw
/// projector output over (an evenly spaced subset of at most [`CALIBRATION_EXAMPLES`] of) the
/// training examples, unaugmented.
fn calibrate(net: &PsiNet, planes: &[&[f32]], config: &NetConfig, h: usize, w: usize) -> Result<PsiNet> {
    let device = cpu();
    let bytes = module_bytes(net, config, &serde_json::Value::Null)?;
    let plain = Psi::from_bytes(bytes)?;
    let step = planes.len().div_ceil(CALIBRATION_EXAMPLES).max(1);
    let chosen: Vec<&[f32]> = planes.iter().step_by(step).copied().collect();
    let e = config.embed;
    let (mut sum, mut sq) = (vec![0.0f64; e], vec![0.0f64; e]);
    for chunk in chosen.chunks(64) {
        let mut data = Vec::with_capacity(chunk.len() * INPUT_CHANNELS * h * w);
        for p in chunk {
            data.extend_from_slice(p);
        }
        let x = Tensor::<4>::from_data(TensorData::new(data, [chunk.len(), INPUT_CHANNELS, h, w]), &device);
        let raw = plain.net().raw_embed(x);
        let flat = raw
            .reshape([chunk.len() * e])
            .into_data()
            .try_to_vec::<f32>()
            .map_err(|e| LearnError::Input(format!("{e:?}")))?;
        for row in flat.chunks_exact(e) {
            for (d, &v) in row.iter().enumerate() {
                sum[d] += v as f64;
                sq[d] += (v as f64) * (v as f64);
            }
        }
    }
    let n = chosen.len().max(1) as f64;
    let mean: Vec<f32> = sum.iter().map(|s| (s / n) as f32).collect();
    let std: Vec<f32> =
        sum.iter().zip(&sq).map(|(s, q)| ((q / n - (s / n).powi(2)).max(0.0).sqrt() + 1e-5) as f32).collect();
    Ok(plain.into_net().with_statistics(mean, std, &device))
}

/// Wraps nets for tests: a φ and a ψ straight from their seeded initialisation.
pub fn initial_models(seed: u64) -> Result<(Phi, Psi)> {
    let device = cpu();
    let phi = Phi::from_net(PhiNet::new(&NetConfig::phi(), seed, &device), NetConfig::phi());
    let psi = Psi::from_net(PsiNet::new(&NetConfig::psi(), seed, &device), NetConfig::psi());
    Ok((phi, psi))
}
