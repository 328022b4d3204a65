//! Eq. 1 on hand-made scores, the metrics, and the shard formats.

use std::path::Path;
use tlo2m_learn::dataset::{PanoramaShard, Sample, ScoreShard, summarize_labels};
use tlo2m_learn::{LearnError, binary_metrics, localizability, roc_auc};
use tlo2m_sequence::Observation;

#[test]
fn eq1_on_hand_made_scores() {
    // A unique observation: every other score far below its own.
    let unique = [1.0, 0.1, 0.2, 0.0];
    // An ambiguous one: two others match as well as itself.
    let ambiguous = [1.0, 1.0, 1.0, 0.0];
    let t = 0.1;
    let lu = localizability(&unique, 0, t).unwrap();
    let la = localizability(&ambiguous, 0, t).unwrap();
    let want = 1.0 / (1.0 + (-9.0f64).exp() + (-8.0f64).exp() + (-10.0f64).exp());
    assert!((lu as f64 - want).abs() < 1e-6, "{lu} vs {want}");
    let want = 1.0 / (3.0 + (-10.0f64).exp());
    assert!((la as f64 - want).abs() < 1e-6);
    // The softmax taken at another index, and the bad cases.
    assert!((localizability(&[0.0, 0.0], 1, 1.0).unwrap() - 0.5).abs() < 1e-6);
    assert!(localizability(&unique, 9, t).is_none());
    assert!(localizability(&unique, 0, 0.0).is_none());
    // Huge scores stay finite (stable form).
    assert!((localizability(&[1000.0, 0.0], 0, 0.01).unwrap() - 1.0).abs() < 1e-6);
    let rows: Vec<&[f32]> = vec![&unique, &ambiguous];
    let s = summarize_labels(&rows, t, 0.5);
    assert_eq!(s.samples, 2);
    assert_eq!(s.histogram.iter().sum::<usize>(), 2);
    assert!(s.threshold > la && s.threshold < lu);
}

#[test]
fn metrics_on_known_cases() {
    assert_eq!(roc_auc(&[0.1, 0.2, 0.8, 0.9], &[false, false, true, true]), 1.0);
    assert_eq!(roc_auc(&[0.9, 0.8, 0.2, 0.1], &[false, false, true, true]), 0.0);
    assert_eq!(roc_auc(&[0.5, 0.5], &[false, true]), 0.5);
    let m = binary_metrics(&[0.1, 0.6, 0.7, 0.4], &[false, true, false, false], 0.5);
    assert_eq!(m.accuracy, 0.75);
    assert!((m.balanced_accuracy - (1.0 + 2.0 / 3.0) / 2.0).abs() < 1e-12);
}

fn sample(seed: u8) -> Sample {
    let mut o = Observation::blank(8, 4);
    for (i, v) in o.rgb.iter_mut().enumerate() {
        *v = (i as u8).wrapping_mul(seed);
    }
    for (i, d) in o.depth_m.iter_mut().enumerate() {
        *d = tlo2m_sequence::depth_m_from_mm((i as u16 + 1) * 37 * seed as u16);
    }
    o.semantic[3] = 5;
    Sample { scene: seed as u32, pose: [1.0, -2.0, 0.5], observation: o }
}

#[test]
fn shards_round_trip_and_refuse_garbage() {
    let dir = std::env::temp_dir().join(format!("tlo2m-learn-shards-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let shard = PanoramaShard { first: 7, samples: vec![sample(1), sample(3)] };
    let path = dir.join("p.bin");
    shard.write(&path).unwrap();
    assert_eq!(PanoramaShard::read(&path).unwrap(), shard);
    let scores = ScoreShard {
        first: 7,
        refs: 3,
        indices: vec![7, 1, 2, 8, 0, 1],
        scores: vec![1.0, 0.5, -0.1, 1.0, 0.2, 0.3],
    };
    let spath = dir.join("s.bin");
    scores.write(&spath).unwrap();
    let back = ScoreShard::read(&spath).unwrap();
    assert_eq!(back, scores);
    assert_eq!(back.row(1), &[1.0, 0.2, 0.3]);
    // Truncated and foreign files are refused, naming the file.
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() - 5]).unwrap();
    let e = PanoramaShard::read(&path).unwrap_err();
    assert!(matches!(e, LearnError::Format { .. }) && e.to_string().contains("p.bin"), "{e}");
    let e = ScoreShard::from_bytes(Path::new("x.bin"), b"hello world, not a shard").unwrap_err();
    assert!(e.to_string().contains("x.bin"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
