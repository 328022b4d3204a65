//! O2Ms of rendered house panoramas against the scene's ground truth.

use crate::common::House;
use std::sync::OnceLock;
use tlo2m_core::Se2;
use tlo2m_mapping::{FeatureMode, O2m, O2mConfig, PanoramaView, QuantizedO2m, o2m_image};

fn house() -> &'static House {
    static HOUSE: OnceLock<House> = OnceLock::new();
    HOUSE.get_or_init(House::load)
}

fn map_at(pose: &Se2, seed: u64) -> O2m {
    let (obs, _, info) = house().observe(pose, seed);
    O2m::from_panorama(O2mConfig::default(), &PanoramaView::from_observation(&obs, &info).unwrap()).unwrap()
}

#[test]
fn house_maps_agree_with_the_true_obstacles() {
    let h = house();
    let (mut classes_seen, mut total_free, mut total_free_ok) = (0, 0, 0);
    for (k, pose) in h.poses(51, 6).iter().enumerate() {
        let map = map_at(pose, k as u64);
        let g = *map.grid();
        let (mut occ, mut occ_ok, mut free, mut free_ok, mut free_edge) = (0, 0, 0, 0, 0);
        for r in 0..g.height {
            for c in 0..g.width {
                let (x, z) = g.center(c, r);
                let w = pose.transform_point([x, z]);
                let clearance = h.world.nav.clearance_at(w[0], w[1]);
                if map.is_occupied(c, r) {
                    occ += 1;
                    occ_ok += (clearance <= 0.08) as usize;
                } else if map.is_free(c, r) {
                    free += 1;
                    free_ok += (clearance > 0.0) as usize;
                    if clearance == 0.0 {
                        // At an obstacle's edge (a nav cell beside it is free) or inside it?
                        let edge = [(-0.03, 0.0), (0.03, 0.0), (0.0, -0.03), (0.0, 0.03)]
                            .iter()
                            .any(|(dx, dz)| h.world.nav.clearance_at(w[0] + dx, w[1] + dz) > 0.0);
                        free_edge += edge as usize;
                    }
                }
                classes_seen += map.most_likely_class(c, r).is_some() as usize;
            }
        }
        eprintln!(
            "pose {k}: {occ_ok}/{occ} occupied near obstacles, {free_ok}/{free} free off them, {free_edge} at an edge"
        );
        assert!(occ > 50 && free > 500, "pose {k}: {occ} occupied, {free} free");
        assert!(
            occ_ok as f64 >= 0.95 * occ as f64,
            "pose {k}: {occ_ok} of {occ} occupied cells near obstacles"
        );
        // About 5 % of free cells lie on blocked ground (94.9 % and 90.4 % off it on poses 0 and 1,
        // 94.7 % over the six): floor seen under tables and beds, and low furniture that
        // near-horizontal rays pass over (the 2D model cannot tell that another height of the band
        // is blocked; limiting free space to rays below 0.5 m removes about 40 % of these), and
        // a few at obstacle edges.
        assert!(
            free_ok as f64 >= 0.88 * free as f64,
            "pose {k}: {free_ok} of {free} free cells off obstacles"
        );
        total_free += free;
        total_free_ok += free_ok;
    }
    assert!(classes_seen > 0, "no class in six views of a furnished house");
    assert!(total_free_ok as f64 >= 0.93 * total_free as f64, "{total_free_ok} of {total_free}");
}

#[test]
fn fast_path_equals_the_reference_on_a_house_panorama() {
    let h = house();
    let pose = h.poses(52, 1)[0];
    let (obs, _, info) = h.observe(&pose, 1);
    let view = PanoramaView::from_observation(&obs, &info).unwrap();
    for rel in [Se2::IDENTITY, Se2::new(0.4, -0.3, 0.7)] {
        let mut fast = O2m::new(O2mConfig::default()).unwrap();
        fast.integrate_panorama(&view, rel).unwrap();
        let mut slow = O2m::new(O2mConfig::default()).unwrap();
        slow.integrate_panorama_reference(&view, rel).unwrap();
        assert_eq!(fast.log_odds(), slow.log_odds());
    }
}

#[test]
fn quantised_house_map_keeps_its_structure() {
    let h = house();
    let map = map_at(&h.poses(53, 1)[0], 2);
    let q = QuantizedO2m::from_o2m(&map);
    assert_eq!(q.bytes(), map.bytes() / 4 + 3 * std::mem::size_of::<O2mConfig>() / 4);
    let back = QuantizedO2m::from_bytes(&q.to_bytes()).unwrap().to_o2m().unwrap();
    let g = *map.grid();
    for r in 0..g.height {
        for c in 0..g.width {
            assert_eq!(map.is_known(c, r), back.is_known(c, r));
            assert_eq!(map.is_occupied(c, r), back.is_occupied(c, r));
            assert_eq!(map.is_free(c, r), back.is_free(c, r));
            assert_eq!(map.most_likely_class(c, r), back.most_likely_class(c, r));
        }
    }
    for (a, b) in map.log_odds().iter().zip(back.log_odds()) {
        assert!((a - b).abs() <= 2.0 * q.max_error());
    }
}

#[test]
fn house_features_and_picture() {
    let h = house();
    let map = map_at(&h.poses(54, 1)[0], 3);
    let f = map.matching_channels(FeatureMode::Full);
    let g = *map.grid();
    // The blur spreads features by at most its radius (3 cells at σ = 0.7): farther from what
    // was seen, features are exactly 0; occupied cells stay positive; cells far from any
    // occupied cell stay non-positive.
    let radius = (3.0 * tlo2m_mapping::FEATURE_BLUR_CELLS).ceil() as i64;
    let near = |c: usize, r: usize, pred: &dyn Fn(usize, usize) -> bool| {
        (-radius..=radius).any(|dr| {
            (-radius..=radius).any(|dc| {
                let (cc, rr) = (c as i64 + dc, r as i64 + dr);
                cc >= 0
                    && rr >= 0
                    && (cc as usize) < g.width
                    && (rr as usize) < g.height
                    && pred(cc as usize, rr as usize)
            })
        })
    };
    for i in 0..g.len() {
        let (c, r) = (i % g.width, i / g.width);
        if !near(c, r, &|a, b| map.is_known(a, b)) {
            assert!(f.channels.iter().all(|ch| ch[i] == 0.0), "feature far from anything seen");
        }
        if map.is_occupied(c, r) {
            assert!(f.channels[0][i] > 0.0, "occupied cell without positive evidence");
        } else if !near(c, r, &|a, b| map.is_occupied(a, b)) {
            assert!(f.channels[0][i] <= 0.0);
        }
        assert!(f.channels[1..].iter().all(|ch| (0.0..=1.0).contains(&ch[i])));
    }
    let img = o2m_image(&map, 3);
    assert!(img.width > g.width * 3 && img.height >= g.height * 3);
    assert_eq!(img.rgb.len(), 3 * img.width * img.height);
    if let Some(dir) = std::env::var_os("TLO2M_MAPPING_IMAGES") {
        let path = std::path::Path::new(&dir).join("house_o2m.png");
        tlo2m_sequence::write_png_rgb8(&path, img.width, img.height, &img.rgb).unwrap();
    }
}
