//! Tests of the furniture builders: pieces stand on their base, face forward, and give the
//! floor outlines the placer expects.

use super::*;
use tlo2m_core::Rng;

#[test]
fn pieces_stand_on_their_base_and_face_forward() {
    let mut rng = Rng::new(3);
    for o in [
        chair(&mut rng),
        couch(&mut rng, 2.0),
        bed(&mut rng, 1.6, 2.0),
        toilet(&mut rng),
        refrigerator(&mut rng),
    ] {
        let (lo, hi) = o.bounds();
        assert!(lo.y.abs() < 1e-4, "{lo}");
        assert!(lo.z > -1e-3 && hi.z > 0.3, "{lo} {hi}");
        assert!((lo.x + hi.x).abs() < 0.1, "{lo} {hi}");
    }
    let (lo, hi) = clock(&mut rng).bounds();
    assert!(lo.z > -1e-3 && hi.z < 0.06, "clock sits on the wall: {lo} {hi}");
    let t = dining_table(&mut rng, 1.6, 0.9);
    let shapes = t.band_shapes(0.1, 0.88);
    let x0 = shapes.iter().map(|s| s.bounds().lo.x).fold(f32::INFINITY, f32::min);
    let x1 = shapes.iter().map(|s| s.bounds().hi.x).fold(f32::NEG_INFINITY, f32::max);
    assert!((x1 - x0 - 1.6).abs() < 1e-3);
    assert!(rug(&mut rng, 2.0, 1.5).band_shapes(0.1, 0.88).is_empty());
    let pot = potted_plant(&mut rng, false).band_shapes(0.1, 0.88);
    assert!(pot.iter().all(|s| matches!(s, Shape::Circle { .. })));
    // A blob of foliage reaching only its lower cap into the band is a small circle there.
    let mut o = Obj::new();
    o.ellipsoid(solid([0, 0, 0]), [0.0, 1.2, 0.0], [0.3, 0.4, 0.3]);
    match o.band_shapes(0.1, 0.88).as_slice() {
        [Shape::Circle { r, .. }] => assert!(*r > 0.0 && *r < 0.2, "{r}"),
        other => panic!("{other:?}"),
    }
}
