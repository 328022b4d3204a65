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

#[test]
fn shards_are_checksummed_and_the_first_format_still_reads() {
    let shard = PanoramaShard { first: 7, samples: vec![sample(1), sample(3)] };
    let bytes = shard.to_bytes().unwrap();
    assert_eq!(&bytes[..8], b"TLO2MDS2");
    // One bit flipped in the payload, where no length check would see it.
    let mut damaged = bytes.clone();
    let last = damaged.len() - 1;
    damaged[last] ^= 1;
    let e = PanoramaShard::from_bytes(Path::new("d.bin"), &damaged).unwrap_err();
    assert!(e.to_string().contains("d.bin") && e.to_string().contains("checksum"), "{e}");
    // The first format: the same header and payload without the checksum.
    let v1 = [b"TLO2MDS1".as_slice(), &bytes[8..16], &bytes[20..]].concat();
    assert_eq!(PanoramaShard::from_bytes(Path::new("v1.bin"), &v1).unwrap(), shard);
}

#[test]
fn shard_headers_whose_sizes_overflow_are_refused() {
    let header = br#"{"kind":"scores","first":0,"count":4611686018427387904,"refs":8}"#;
    let bytes = [b"TLO2MDS1".as_slice(), &(header.len() as u64).to_le_bytes(), header].concat();
    let e = ScoreShard::from_bytes(Path::new("o.bin"), &bytes).unwrap_err();
    assert!(e.to_string().contains("o.bin") && e.to_string().contains("overflow"), "{e}");
    let header = br#"{"kind":"panoramas","first":0,"count":0,"width":4294967296,"height":4294967296,"scenes":[],"poses":[]}"#;
    let bytes = [b"TLO2MDS1".as_slice(), &(header.len() as u64).to_le_bytes(), header].concat();
    let e = PanoramaShard::from_bytes(Path::new("o.bin"), &bytes).unwrap_err();
    assert!(e.to_string().contains("overflow"), "{e}");
}

#[test]
fn manifests_that_cannot_be_are_refused() {
    let dir = std::env::temp_dir().join(format!("tlo2m-learn-manifest-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = r#""format":"tlo2m-localizability","seed":1,"detector":"default","scoring":{}"#;
    let cases = [
        (r#""scenes":[],"samples":4,"refs":2,"shard_size":2"#, "no scenes"),
        (r#""scenes":["a"],"samples":4,"refs":2,"shard_size":0"#, "shard_size 0"),
        (r#""scenes":["a"],"samples":4,"refs":5,"shard_size":2"#, "refs 5"),
    ];
    for (fields, want) in cases {
        std::fs::write(dir.join("dataset.json"), format!("{{{good},{fields}}}")).unwrap();
        let e = tlo2m_learn::dataset::Manifest::read(&dir).unwrap_err().to_string();
        assert!(e.contains("dataset.json") && e.contains(want), "{e}");
    }
    // Sample indices near usize::MAX still give a scene in range.
    let huge = format!(r#"{{{good},"scenes":["a","b"],"samples":{},"refs":2,"shard_size":4}}"#, usize::MAX);
    std::fs::write(dir.join("dataset.json"), huge).unwrap();
    let m = tlo2m_learn::dataset::Manifest::read(&dir).unwrap();
    assert_eq!(m.scene_of(usize::MAX - 1), 1);
    assert_eq!(m.shard_range(usize::MAX), usize::MAX..usize::MAX);
    std::fs::remove_dir_all(&dir).ok();
}
