//! Pose pairs for the localization evaluation: two navigable poses a given distance apart with
//! independent headings, drawn from a seed.

use serde::Serialize;
use tlo2m_core::{Rng, Se2};
use tlo2m_sim::NavGrid;

/// Two poses in one scene.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PosePair {
    /// Where the reference map is built.
    pub reference: Se2,
    /// Where the query map is built.
    pub query: Se2,
    /// Distance between the two positions, metres.
    pub distance_m: f64,
}

impl PosePair {
    /// The true pose of the query in the reference's body frame (what matching estimates).
    pub fn reference_from_query(&self) -> Se2 {
        self.reference.inverse().compose(&self.query)
    }
}

/// Tries to draw one pair `distance_m` apart per pair, with the distance uniform in
/// `[0, max_distance_m]`; `None` when no navigable query pose is found near the reference after
/// a bounded number of tries (rare: a reference in a corridor end).
pub fn draw_pair(nav: &NavGrid, max_distance_m: f64, rng: &mut Rng) -> Option<PosePair> {
    const TRIES: usize = 64;
    let (rx, rz) = nav.random_navigable_point(rng);
    let reference = Se2::new(rx, rz, rng.uniform(-std::f64::consts::PI, std::f64::consts::PI));
    let d = rng.uniform(0.0, max_distance_m);
    for _ in 0..TRIES {
        let dir = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
        let (qx, qz) = (rx + d * dir.cos(), rz + d * dir.sin());
        if nav.is_navigable(qx, qz) && nav.is_free(qx, qz) {
            let query = Se2::new(qx, qz, rng.uniform(-std::f64::consts::PI, std::f64::consts::PI));
            return Some(PosePair { reference, query, distance_m: d });
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use tlo2m_sim::World;

    #[test]
    fn pairs_are_navigable_and_at_their_distance() {
        let w = World::from_scene(tlo2m_sim::two_rooms(0.9), Default::default()).unwrap();
        let mut rng = Rng::new(1);
        let mut n = 0;
        for _ in 0..200 {
            if let Some(p) = draw_pair(&w.nav, 1.5, &mut rng) {
                n += 1;
                assert!(w.nav.is_navigable(p.query.x, p.query.z));
                assert!((p.reference.distance_to(&p.query) - p.distance_m).abs() < 1e-9);
                assert!(p.distance_m <= 1.5);
                let rel = p.reference_from_query();
                let back = p.reference.compose(&rel);
                assert!((back.x - p.query.x).abs() < 1e-9 && (back.z - p.query.z).abs() < 1e-9);
            }
        }
        assert!(n > 150, "{n} of 200 pairs drawn");
    }
}
