//! Tiny training runs: φ on a separable toy set (loss falls, accuracy beats chance) and ψ
//! (loss falls, the embedding does not collapse).

use tlo2m_learn::{NetConfig, TrainConfig, input_planes, train_phi, train_psi};

use crate::models::panorama;

/// A small network for fast tests, on 16 × 64 inputs.
fn tiny(kind: &str) -> NetConfig {
    NetConfig {
        kind: kind.into(),
        panorama: [64, 256],
        pool: 4,
        channels: vec![8, 8],
        kernels: vec![3, 3],
        strides: vec![2, 2],
        hidden: 8,
        embed: if kind == "psi" { 16 } else { 0 },
    }
}

/// Toy set: positives have near range (depth planes low), negatives far; colours vary.
fn toy(n: usize) -> Vec<(Vec<f32>, bool)> {
    (0..n)
        .map(|i| {
            let mut o = panorama(i as u32);
            let positive = i % 2 == 0;
            for d in &mut o.depth_m {
                *d = if positive { 0.5 + *d * 0.1 } else { 3.5 + *d * 0.1 };
            }
            (input_planes(&o, 4).unwrap(), positive)
        })
        .collect()
}

#[test]
fn phi_learns_a_separable_toy_set() {
    let train = toy(32);
    let val = toy(16);
    let config = TrainConfig { net: tiny("phi"), epochs: 6, batch: 8, lr: 5e-3, ..TrainConfig::phi() };
    let (phi, logs) = train_phi(&train, &val, &config, &mut |_| {}).unwrap();
    let first = logs.first().unwrap().loss;
    let last = logs.last().unwrap().loss;
    assert!(last < first, "loss {first} → {last}");
    let best = logs.iter().filter_map(|l| l.validation).map(|m| m.accuracy).fold(0.0, f64::max);
    assert!(best > 0.75, "validation accuracy {best}");
    assert_eq!(phi.config().kind, "phi");
}

#[test]
fn psi_trains_without_collapse() {
    let train: Vec<Vec<f32>> = toy(24).into_iter().map(|(p, _)| p).collect();
    let config = TrainConfig { net: tiny("psi"), epochs: 3, batch: 8, lr: 2e-3, ..TrainConfig::psi() };
    let (psi, logs) = train_psi(&train, &train[..12], &config, &mut |_| {}).unwrap();
    let first = logs.first().unwrap().loss;
    let last = logs.last().unwrap().loss;
    assert!(last <= first + 0.05 && last >= -1.0 - 1e-6, "loss {first} → {last}");
    let spread = logs.last().unwrap().embedding_std.unwrap();
    assert!(spread > 0.01, "embedding spread {spread}");
    assert_eq!(psi.config().embed, 16);
}
