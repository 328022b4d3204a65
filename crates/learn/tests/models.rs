//! Shapes, seeding, weights files and their errors, and the shipped weights' recorded outputs
//! (re-record `RECORDED` when the shipped weights are retrained).

use std::path::Path;
use tlo2m_learn::{LearnError, NetConfig, Phi, Psi, initial_models, input_planes, roll_columns};
use tlo2m_sequence::Observation;

/// A deterministic test panorama.
pub fn panorama(seed: u32) -> Observation {
    let (w, h) = (256, 64);
    let mut o = Observation::blank(w, h);
    for y in 0..h {
        for x in 0..w {
            let p = y * w + x;
            let v = ((x as u32 * 7 + y as u32 * 13 + seed * 101) % 255) as u8;
            o.rgb[3 * p] = v;
            o.rgb[3 * p + 1] = v / 2;
            o.rgb[3 * p + 2] = 255 - v;
            o.depth_m[p] = 0.5 + ((x + seed as usize) % 40) as f32 * 0.1;
        }
    }
    o
}

#[test]
fn input_planes_shape_and_roll() {
    let o = panorama(1);
    let p = input_planes(&o, 2).unwrap();
    assert_eq!(p.len(), 4 * 32 * 128);
    assert!(p.iter().all(|v| (-1.0..=1.0).contains(v)));
    let mut rolled = p.clone();
    roll_columns(&mut rolled, 128, 5);
    assert_eq!(rolled[5], p[0]);
    assert!(input_planes(&o, 3).is_err());
}

#[test]
fn seeded_init_is_deterministic_and_outputs_are_probabilities() {
    let o = panorama(2);
    let (phi_a, psi_a) = initial_models(5).unwrap();
    let (phi_b, psi_b) = initial_models(5).unwrap();
    let (phi_c, _) = initial_models(6).unwrap();
    let pa = phi_a.localizability(&o).unwrap();
    assert_eq!(pa, phi_b.localizability(&o).unwrap());
    assert_ne!(pa, phi_c.localizability(&o).unwrap());
    assert!((0.0..=1.0).contains(&pa));
    let ea = psi_a.embed(&o).unwrap();
    assert_eq!(ea, psi_b.embed(&o).unwrap());
    assert_eq!(ea.as_slice().len(), NetConfig::psi().embed);
    let other = psi_a.embed(&panorama(9)).unwrap();
    let s = Psi::similarity(&ea, &other);
    assert!((0.0..=1.0).contains(&s));
    assert!((Psi::similarity(&ea, &ea) - 1.0).abs() < 1e-5);
    // Batches give the single results.
    let batch = phi_a.localizability_batch(&[&o, &panorama(3)]).unwrap();
    assert!((batch[0] - pa).abs() < 1e-6);
    // A panorama of the wrong size is refused.
    assert!(phi_a.localizability(&Observation::blank(128, 32)).is_err());
}

#[test]
fn safetensors_round_trip_is_exact() {
    let (phi, psi) = initial_models(11).unwrap();
    let o = panorama(4);
    let bytes = phi.to_bytes(&serde_json::json!({"note": "test"})).unwrap();
    let back = Phi::from_bytes(bytes.clone()).unwrap();
    assert_eq!(back.localizability(&o).unwrap(), phi.localizability(&o).unwrap());
    assert!(back.notes().contains("test"));
    // The tensors' bytes (after the header) are identical.
    let again = back.to_bytes(&serde_json::json!({"note": "test"})).unwrap();
    let body = |b: &[u8]| b[8 + u64::from_le_bytes(b[..8].try_into().unwrap()) as usize..].to_vec();
    assert!(body(&again) == body(&bytes), "weights changed in the round trip");
    let dir = std::env::temp_dir().join(format!("tlo2m-learn-models-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("psi.safetensors");
    std::fs::write(&path, psi.to_bytes(&serde_json::Value::Null).unwrap()).unwrap();
    let loaded = Psi::load(&path).unwrap();
    assert_eq!(loaded.embed(&o).unwrap(), psi.embed(&o).unwrap());
    assert_eq!(loaded.source(), path.as_path());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_weights_files_are_refused_naming_the_file() {
    // Missing file.
    let e = Phi::load(Path::new("/nonexistent/phi.safetensors")).unwrap_err();
    assert!(
        matches!(e, LearnError::Io { .. }) && e.to_string().contains("/nonexistent/phi.safetensors"),
        "{e}"
    );
    // Corrupt bytes.
    let dir = std::env::temp_dir().join(format!("tlo2m-learn-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("corrupt.safetensors");
    std::fs::write(&path, b"\xff\xff\xff\xff\xff\xff\xff\x7fgarbage").unwrap();
    let e = Phi::load(&path).unwrap_err();
    assert!(matches!(e, LearnError::Format { .. }) && e.to_string().contains("corrupt.safetensors"), "{e}");
    // A ψ file given as φ.
    let (phi, psi) = initial_models(1).unwrap();
    let e = Phi::from_bytes(psi.to_bytes(&serde_json::Value::Null).unwrap()).unwrap_err();
    assert!(e.to_string().contains("expected phi"), "{e}");
    // Wrong tensor shapes: a φ file whose metadata claims wider layers.
    let bytes = phi.to_bytes(&serde_json::Value::Null).unwrap();
    let n = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
    let header = std::str::from_utf8(&bytes[8..8 + n]).unwrap();
    let widened = header.replace(r#"\"channels\":[16,32,64,64]"#, r#"\"channels\":[16,32,64,96]"#);
    assert_ne!(widened, header, "metadata layout changed: {header}");
    let mut forged = Vec::new();
    forged.extend_from_slice(&(widened.len() as u64).to_le_bytes());
    forged.extend_from_slice(widened.as_bytes());
    forged.extend_from_slice(&bytes[8 + n..]);
    let path = dir.join("wrong-shape.safetensors");
    std::fs::write(&path, &forged).unwrap();
    let e = Phi::load(&path).unwrap_err();
    assert!(matches!(e, LearnError::Tensor { .. }), "{e}");
    assert!(e.to_string().contains("wrong-shape.safetensors") && e.to_string().contains("shape"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn shipped_weights_load_and_give_the_recorded_outputs() {
    let phi = Phi::shipped().unwrap();
    let psi = Psi::shipped().unwrap();
    let o = panorama(1);
    let p = phi.localizability(&o).unwrap();
    let e = psi.embed(&o).unwrap();
    let s = Psi::similarity(&e, &psi.embed(&panorama(2)).unwrap());
    assert!(phi.notes().contains("threshold") && psi.notes().contains("training_seconds"));
    let (want_p, want_e0, want_s) = RECORDED;
    assert!((p - want_p).abs() < 1e-5, "phi {p} vs recorded {want_p}");
    assert!((e.as_slice()[0] - want_e0).abs() < 1e-5, "psi {} vs recorded {want_e0}", e.as_slice()[0]);
    assert!((s - want_s).abs() < 1e-5, "S {s} vs recorded {want_s}");
}

/// φ on `panorama(1)`, ψ's first embedding value on it, S(panorama(1), panorama(2)).
const RECORDED: (f32, f32, f32) = (0.437_670_8, -0.189_451_16, 0.985_196);

#[test]
fn models_are_send_and_sync() {
    fn send<T: Send + Sync>() {}
    send::<Phi>();
    send::<Psi>();
    send::<tlo2m_learn::Embedding>();
}
