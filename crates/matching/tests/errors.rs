//! Bad input is an error value, never a panic.

use tlo2m_core::LocalGrid;
use tlo2m_matching::{MatchConfig, MatchError, Matcher, correlate_direct};

#[test]
fn bad_inputs_are_errors() {
    let grid = LocalGrid::new(16, 16, 0.05);
    let good = vec![1.0f32; grid.len()];
    let short = vec![1.0f32; grid.len() - 1];
    let mut nan = good.clone();
    nan[3 * 16 + 5] = f32::NAN;
    let mut inf = good.clone();
    inf[7] = f32::INFINITY;
    let mut m = Matcher::new(grid, MatchConfig::default()).unwrap();

    let e = m.match_maps(&[&good, &good], &[&good, &good], &[1.0]).unwrap_err();
    assert!(matches!(e, MatchError::ChannelCount { map: "reference", expected: 1, found: 2 }), "{e}");
    let e = m.match_maps(&[&good], &[&good, &good], &[1.0]).unwrap_err();
    assert!(matches!(e, MatchError::ChannelCount { map: "query", expected: 1, found: 2 }), "{e}");
    let e = m.match_maps(&[&short], &[&good], &[1.0]).unwrap_err();
    assert!(matches!(e, MatchError::PlaneSize { map: "reference", channel: 0, found: 255, .. }), "{e}");
    let e = m.match_maps(&[&good], &[&short], &[1.0]).unwrap_err();
    assert!(matches!(e, MatchError::PlaneSize { map: "query", .. }), "{e}");
    let e = m.match_maps(&[&good], &[&nan], &[1.0]).unwrap_err();
    assert!(matches!(e, MatchError::NonFinite { map: "query", channel: 0, col: 5, row: 3, .. }), "{e}");
    let e = m.match_maps(&[&inf], &[&good], &[1.0]).unwrap_err();
    assert!(matches!(e, MatchError::NonFinite { map: "reference", col: 7, row: 0, .. }), "{e}");
    let e = m.match_maps(&[&good], &[&good], &[f32::NAN]).unwrap_err();
    assert!(matches!(e, MatchError::NonFiniteWeight { channel: 0, .. }), "{e}");

    // A prepared map from another grid or rotation stack.
    let mut other = Matcher::new(LocalGrid::new(8, 8, 0.05), MatchConfig::default()).unwrap();
    let small = vec![1.0f32; 64];
    let prepared = other.prepare(&[&small], &[1.0]).unwrap();
    let e = m.match_prepared(&[&good], &prepared).unwrap_err();
    assert!(matches!(e, MatchError::IncompatiblePrepared { .. }), "{e}");
    let mut coarse = Matcher::new(grid, MatchConfig { rotations: 12, ..MatchConfig::default() }).unwrap();
    let prepared = coarse.prepare(&[&good], &[1.0]).unwrap();
    assert!(matches!(m.match_prepared(&[&good], &prepared), Err(MatchError::IncompatiblePrepared { .. })));
    let e = m.match_prepared(&[&good], &Default::default()).unwrap_err();
    assert!(matches!(e, MatchError::IncompatiblePrepared { .. }), "{e}");

    // Configs and grids.
    assert!(matches!(
        Matcher::new(grid, MatchConfig { rotations: 0, ..MatchConfig::default() }),
        Err(MatchError::InvalidConfig { .. })
    ));
    assert!(matches!(
        Matcher::new(grid, MatchConfig { max_translation_m: Some(f64::NAN), ..MatchConfig::default() }),
        Err(MatchError::InvalidConfig { .. })
    ));
    assert!(matches!(
        Matcher::new(LocalGrid::new(0, 16, 0.05), MatchConfig::default()),
        Err(MatchError::EmptyGrid { .. })
    ));
    let e = correlate_direct(&[&good], &[&nan], &[1.0], grid, &MatchConfig::default()).unwrap_err();
    assert!(matches!(e, MatchError::NonFinite { .. }));

    // The matcher still works after errors.
    let ok = m.match_maps(&[&good], &[&good], &[1.0]).unwrap();
    assert!(ok.score > 0.0);
}

#[test]
fn config_round_trips_and_defaults_fill_in() {
    let c: MatchConfig = serde_json_like();
    assert_eq!(c.rotations, 72);
    assert_eq!(c.refine_levels, MatchConfig::default().refine_levels);
}

/// serde_json is not a dependency of this crate; deserialize through serde's value-free
/// `IntoDeserializer` instead.
fn serde_json_like() -> MatchConfig {
    use serde::Deserialize;
    use serde::de::IntoDeserializer;
    use serde::de::value::{Error, MapDeserializer};
    let fields = vec![("rotations", 72usize)];
    let de: MapDeserializer<'_, _, Error> =
        MapDeserializer::new(fields.into_iter().map(|(k, v)| (k, v.into_deserializer())));
    MatchConfig::deserialize(de).unwrap()
}
