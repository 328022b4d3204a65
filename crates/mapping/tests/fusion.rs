//! Algorithm 1's Integrate: fusing maps and observations at relative poses.

use crate::common::{House, agreement};
use std::f64::consts::FRAC_PI_2;
use tlo2m_core::Se2;
use tlo2m_mapping::{O2m, O2mConfig, PanoramaView, Resampling, probability_from_log_odds};

fn house_view_map(seed: u64) -> (O2m, tlo2m_sequence::Observation, tlo2m_sequence::CameraInfo) {
    let h = House::load();
    let pose = h.poses(seed, 1)[0];
    let (obs, _, info) = h.observe(&pose, seed);
    let map = O2m::from_panorama(O2mConfig::default(), &PanoramaView::from_observation(&obs, &info).unwrap())
        .unwrap();
    (map, obs, info)
}

#[test]
fn integrating_a_map_with_itself_only_raises_confidence() {
    let (map, _, _) = house_view_map(61);
    for resampling in [Resampling::Nearest, Resampling::Bilinear] {
        let mut twice = map.clone();
        twice.integrate_map_with(&map, Se2::IDENTITY, resampling).unwrap();
        let g = *map.grid();
        for r in 0..g.height {
            for c in 0..g.width {
                assert_eq!(map.is_known(c, r), twice.is_known(c, r));
                assert_eq!(map.is_occupied(c, r), twice.is_occupied(c, r));
                assert_eq!(map.is_free(c, r), twice.is_free(c, r));
                assert_eq!(map.most_likely_class(c, r), twice.most_likely_class(c, r));
            }
        }
        let hi = map.config().max_log_odds;
        for (&a, &b) in map.log_odds().iter().zip(twice.log_odds()) {
            let (pa, pb) = (probability_from_log_odds(a), probability_from_log_odds(b));
            if a == 0.0 {
                assert_eq!(b, 0.0);
            } else if 2.0 * a.abs() <= hi {
                assert_eq!(b, 2.0 * a, "{resampling:?}");
                assert!((pb - 0.5).abs() > (pa - 0.5).abs());
            } else {
                assert!((pb - 0.5).abs() >= (pa - 0.5).abs());
            }
        }
    }
}

#[test]
fn fusing_a_map_at_a_pose_matches_integrating_its_observation_there() {
    let (map, obs, info) = house_view_map(62);
    let view = PanoramaView::from_observation(&obs, &info).unwrap();
    for node_from_obs in [Se2::new(0.3, -0.2, 0.4), Se2::new(-0.55, 0.35, -2.2)] {
        let mut direct = O2m::new(O2mConfig::default()).unwrap();
        direct.integrate_panorama(&view, node_from_obs).unwrap();
        for resampling in [Resampling::Nearest, Resampling::Bilinear] {
            let mut fused = O2m::new(O2mConfig::default()).unwrap();
            fused.integrate_map_with(&map, node_from_obs, resampling).unwrap();
            // Only where the observation's own map reaches (it is cropped to its grid).
            let obs_from_node = node_from_obs.inverse();
            let inside = |c, r| {
                let (x, z) = direct.grid().center(c, r);
                let p = obs_from_node.transform_point([x, z]);
                let (u, v) = map.grid().cell_coords(p[0], p[1]);
                (1.0..map.grid().width as f64 - 1.0).contains(&u)
                    && (1.0..map.grid().height as f64 - 1.0).contains(&v)
            };
            let (iou, occ, cls) = agreement(&direct, &fused, inside);
            eprintln!(
                "{resampling:?} at {node_from_obs:?}: known IoU {iou:.3}, occupancy {occ:.3}, classes {cls:.3}"
            );
            assert!(iou > 0.95 && occ > 0.97 && cls > 0.95, "{resampling:?}: {iou} {occ} {cls}");
        }
    }
}

#[test]
fn a_quarter_turn_resamples_exactly() {
    // A 90° turn about the grid's centre corner maps cell centres onto cell centres, and the
    // panorama's sectors onto sectors (W/4 columns): nearest resampling is then a permutation.
    let (map, obs, info) = house_view_map(63);
    let view = PanoramaView::from_observation(&obs, &info).unwrap();
    let quarter = Se2::new(0.0, 0.0, FRAC_PI_2);
    let mut direct = O2m::new(O2mConfig::default()).unwrap();
    direct.integrate_panorama(&view, quarter).unwrap();
    let mut fused = O2m::new(O2mConfig::default()).unwrap();
    fused.integrate_map_with(&map, quarter, Resampling::Nearest).unwrap();
    let differing = direct.log_odds().iter().zip(fused.log_odds()).filter(|(a, b)| a != b).count();
    // Only where a ray meets a cell or sector boundary within float rounding.
    assert!(differing <= 40, "{differing} values differ");
    // A return ahead in the observation is to the map's left (−X) after a left turn.
    let g = *map.grid();
    let ahead =
        (0..g.len()).find(|&i| map.log_odds()[i] > 0.0 && g.center(i % g.width, i / g.width).1 < -0.5);
    if let Some(i) = ahead {
        let (x, z) = g.center(i % g.width, i / g.width);
        let (c, r) = g.cell_of(z, -x).unwrap(); // rotate (x, z) by +90° about +Y: (z, −x)
        assert!(fused.is_occupied(c, r));
    }
}

#[test]
fn a_node_map_grows_as_the_agent_walks() {
    let h = House::load();
    let start = h.poses(64, 1)[0];
    let cfg = O2mConfig::default();
    let mut node = O2m::new(cfg).unwrap();
    let mut pose = start;
    let mut known = 0;
    for k in 0..6 {
        if !h.world.nav.is_free(pose.x, pose.z) {
            break;
        }
        let (obs, _, info) = h.observe(&pose, k);
        let view = PanoramaView::from_observation(&obs, &info).unwrap();
        let obs_map = O2m::from_panorama(cfg, &view).unwrap();
        node.integrate_map(&obs_map, start.inverse().compose(&pose)).unwrap();
        let now = node.known_cells();
        assert!(now >= known);
        known = now;
        pose = pose.advanced(0.25, if k % 2 == 0 { 0.5 } else { 0.0 });
    }
    assert!(known > 0);
}
