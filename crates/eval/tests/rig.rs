//! A pinhole rig's maps against the panorama's: the same walls in the same cells, whichever way
//! a camera is turned on the body and whichever earlier pose its frame is carried from.

use tlo2m_core::Se2;
use tlo2m_eval::homing::{HomingRunConfig, outbound, run_method};
use tlo2m_mapping::{Channel, O2m, O2mConfig, PanoramaView, PinholeView};
use tlo2m_nav::Method;
use tlo2m_sequence::PinholeRig;
use tlo2m_sim::{Detector, Observer, RenderConfig, World};

/// Occupied cells of `map` (log-odds above 0.5).
fn occupied(map: &O2m) -> Vec<(usize, usize)> {
    let g = *map.grid();
    let occ = map.plane(Channel::Occupancy);
    (0..g.height)
        .flat_map(|r| (0..g.width).map(move |c| (c, r)))
        .filter(|&(c, r)| occ[r * g.width + c] > 0.5)
        .collect()
}

/// The share of `map`'s occupied cells within one cell of an occupied cell of `reference`.
fn agreement(map: &O2m, reference: &O2m) -> f64 {
    let g = *reference.grid();
    let occ = reference.plane(Channel::Occupancy);
    let near = |c: usize, r: usize| {
        (r.saturating_sub(1)..=(r + 1).min(g.height - 1))
            .any(|rr| (c.saturating_sub(1)..=(c + 1).min(g.width - 1)).any(|cc| occ[rr * g.width + cc] > 0.5))
    };
    let cells = occupied(map);
    cells.iter().filter(|&&(c, r)| near(c, r)).count() as f64 / cells.len().max(1) as f64
}

#[test]
fn rig_maps_put_the_walls_where_the_panorama_does() {
    let world = World::load("house:train/1").unwrap();
    let observer = Observer::new(&world, RenderConfig::default(), Detector::Oracle);
    let camera = observer.camera_info();
    let config = O2mConfig::default();
    let pose = world.nav.random_navigable_pose(&mut tlo2m_core::Rng::new(3));
    let (pano, _) = observer.observe(&pose, 1);
    let reference =
        O2m::from_panorama(config, &PanoramaView::from_observation(&pano, &camera).unwrap()).unwrap();

    // Four 90° cameras round the body: what the panorama sees, left and right not swapped.
    let cam = PinholeRig::camera(120, 90, 90f32.to_radians(), 70f32.to_radians(), camera.height_m);
    let yaws = [0f32, 90f32.to_radians(), 180f32.to_radians(), 270f32.to_radians()];
    let rig = PinholeRig::at_yaws(cam, yaws.to_vec());
    let frame = observer.observe_rig(&pose, 1, &rig);
    let mut map = O2m::new(config).unwrap();
    for (obs, yaw) in frame.iter().zip(yaws) {
        let view = PinholeView::from_observation(obs, &rig.camera).unwrap();
        map.integrate_pinhole(&view, Se2::new(0.0, 0.0, f64::from(yaw))).unwrap();
    }
    let around = agreement(&map, &reference);
    assert!(around > 0.9, "the rig's walls agree with the panorama's in {around:.2} of its cells");

    // The left camera alone, turned the wrong way, must disagree: the check can fail.
    let left = PinholeView::from_observation(&frame[1], &rig.camera).unwrap();
    let mut wrong = O2m::new(config).unwrap();
    wrong.integrate_pinhole(&left, Se2::new(0.0, 0.0, -f64::from(yaws[1]))).unwrap();
    let mirrored = agreement(&wrong, &reference);
    assert!(mirrored < 0.6, "a camera turned the wrong way still agrees in {mirrored:.2}");

    // A forward camera's frames taken turned 60° either way, and 0.3 m ahead, carried to this
    // pose as the agent carries its recent frames; the turn carried the wrong way disagrees.
    let forward = PinholeRig::forward(cam);
    let carried = |then: Se2, body: Se2| {
        let obs = &observer.observe_rig(&then, 2, &forward)[0];
        let mut map = O2m::new(config).unwrap();
        map.integrate_pinhole(&PinholeView::from_observation(obs, &forward.camera).unwrap(), body).unwrap();
        agreement(&map, &reference)
    };
    for (dyaw, ahead) in [(60f64, 0.0), (-60.0, 0.0), (0.0, 0.3)] {
        let then = pose.compose(&Se2::new(0.0, 0.0, dyaw.to_radians())).advanced(ahead, 0.0);
        let a = carried(then, pose.inverse().compose(&then));
        assert!(
            a > 0.9,
            "a frame {dyaw}° and {ahead} m off, carried: its walls agree in {a:.2} of its cells"
        );
    }
    let then = pose.compose(&Se2::new(0.0, 0.0, 60f64.to_radians()));
    let a = carried(then, Se2::new(0.0, 0.0, -60f64.to_radians()));
    assert!(a < 0.6, "a frame carried the wrong way still agrees in {a:.2}");
}

#[test]
fn a_rig_walk_homes_and_its_memory_names_the_rig() {
    let world = World::load("house:train/0").unwrap();
    let cam = PinholeRig::default_camera(tlo2m_sim::CAMERA_HEIGHT_M);
    let rig = PinholeRig::at_yaws(cam, vec![0.0, std::f32::consts::PI]);
    let config = HomingRunConfig::default().with_rig(Some(rig.clone()));
    assert_eq!(config.memory.registration, tlo2m_nav::RegistrationConfig::for_partial_views());
    // Front and back relocalise as the panorama does; one forward camera does not.
    let defaults = HomingRunConfig::default().homing;
    assert_eq!(config.homing.relocalise_matches, defaults.relocalise_matches);
    let one = HomingRunConfig::default().with_rig(Some(PinholeRig::at_yaws(cam, vec![0.0])));
    assert_eq!(one.homing.relocalise_matches, 0);
    let out = outbound(&world, &config, 1).unwrap();
    assert!(out.observations.is_empty());
    assert_eq!(out.rig_frames.len(), out.episode.poses.len());
    assert_eq!(out.rig_frames[0].len(), 2);
    let (result, memory) = run_method(&world, &out, Method::Tlo2m, &config, None).unwrap();
    assert_eq!(memory.rig(), Some(rig.clone()));
    let back = tlo2m_nav::Memory::from_bytes(&memory.to_bytes().unwrap()).unwrap();
    assert_eq!(back.rig(), Some(rig));
    assert!(result.success, "{result}");
    assert_eq!(result.frames, result.homing_actions, "a rig agent takes a frame every step");
    // A panorama agent handed this memory is refused, naming why.
    let panoramas = HomingRunConfig::default();
    let out = outbound(&world, &panoramas, 1).unwrap();
    let err = tlo2m_eval::homing::home(&world, &out, &memory, &panoramas, 0.0).unwrap_err().to_string();
    assert!(err.contains("panorama given to an agent whose map was built from pinhole frames"), "{err}");
}
