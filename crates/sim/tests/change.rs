//! Scene changes and the kidnap: each changes what it says and nothing else.

use tlo2m_core::{Rng, Se2};
use tlo2m_sim::{
    ChangeKind, EpisodeConfig, Kidnap, ObjectKind, Scene, SceneChanges, World, change_world, generate_episode,
};

fn walk(world: &World, seed: u64) -> Vec<Se2> {
    generate_episode(&world.nav, &world.scene.name, &EpisodeConfig::default(), seed).unwrap().poses
}

/// Triangle `t` as the object, material and vertex coordinates it has.
fn triangle(s: &Scene, t: usize) -> (u32, u32, [[f32; 3]; 3]) {
    (s.triangle_object[t], s.triangle_material[t], s.triangle(t).map(|v| v.to_array()))
}

#[test]
fn moved_objects_move_rigidly_and_every_other_triangle_stays_bit_identical() {
    let world = World::load("house:train/3").unwrap();
    let poses = walk(&world, 5);
    let (start, end) = (poses[0], *poses.last().unwrap());
    let changes = SceneChanges { moved: 3, ..Default::default() };
    let (changed, made) = change_world(&world, &changes, &poses, start, end, 9).unwrap();
    assert_eq!(made.len(), 3, "{made:?}");
    let (a, b) = (&world.scene, &changed.scene);
    assert_eq!(a.triangles.len(), b.triangles.len());
    let moved: Vec<u32> =
        made.iter().flat_map(|c| std::iter::once(c.object).chain(c.carried.iter().copied())).collect();
    for c in &made {
        assert_eq!(c.kind, ChangeKind::Moved);
        let shift = (c.to[0] - c.from[0]).hypot(c.to[1] - c.from[1]);
        assert!((0.3..=1.0).contains(&shift), "{c:?}");
        let o = &a.objects[c.object as usize];
        assert_ne!(o.kind, ObjectKind::Structure, "{c:?}");
    }
    let mut moved_triangles = 0;
    for t in 0..a.triangles.len() {
        let (oa, ma, va) = triangle(a, t);
        let (ob, mb, vb) = triangle(b, t);
        assert_eq!((oa, ma), (ob, mb), "triangle {t} changed object or material");
        if !moved.contains(&oa) {
            assert_eq!(va, vb, "triangle {t} of an unmoved object moved");
            continue;
        }
        moved_triangles += 1;
        // A rigid motion about the vertical: heights and edge lengths kept.
        for k in 0..3 {
            assert!((va[k][1] - vb[k][1]).abs() < 1e-5, "triangle {t} changed height");
            let (ea, eb) = (
                a.triangle(t)[k] - a.triangle(t)[(k + 1) % 3],
                b.triangle(t)[k] - b.triangle(t)[(k + 1) % 3],
            );
            assert!((ea.length() - eb.length()).abs() < 1e-4, "triangle {t} changed shape");
        }
    }
    assert!(moved_triangles > 0);
    // The start is still reachable from where the robot stands, and the same seed draws the same.
    assert!(changed.nav.distances_from(start.x, start.z).unwrap().at(end.x, end.z).is_some());
    let (_, again) = change_world(&world, &changes, &poses, start, end, 9).unwrap();
    assert_eq!(again, made);
    let (_, other) = change_world(&world, &changes, &poses, start, end, 10).unwrap();
    assert_ne!(other, made);
}

#[test]
fn removed_objects_vanish_with_what_rests_on_them_and_added_boxes_keep_off_the_walk() {
    let world = World::load("house:train/3").unwrap();
    let poses = walk(&world, 6);
    let (start, end) = (poses[0], *poses.last().unwrap());
    let changes = SceneChanges { removed: 3, added: 5, ..Default::default() };
    let (changed, made) = change_world(&world, &changes, &poses, start, end, 4).unwrap();
    let (a, b) = (&world.scene, &changed.scene);
    let gone: Vec<u32> = made
        .iter()
        .filter(|c| c.kind == ChangeKind::Removed)
        .flat_map(|c| std::iter::once(c.object).chain(c.carried.iter().copied()))
        .collect();
    assert_eq!(made.iter().filter(|c| c.kind == ChangeKind::Removed).count(), 3, "{made:?}");
    let kept: Vec<_> = (0..a.triangles.len())
        .filter(|&t| !gone.contains(&a.triangle_object[t]))
        .map(|t| triangle(a, t))
        .collect();
    assert!(kept.len() < a.triangles.len());
    // The kept triangles come first, in order and bit-identical; the boxes' after them.
    let now: Vec<_> = (0..b.triangles.len()).map(|t| triangle(b, t)).collect();
    assert_eq!(now[..kept.len()], kept[..]);
    let boxes: Vec<_> = made.iter().filter(|c| c.kind == ChangeKind::Added).collect();
    assert_eq!(boxes.len(), 5, "{made:?}");
    assert_eq!(now.len() - kept.len(), 5 * 12, "a box is 12 triangles");
    for c in &boxes {
        let o = &b.objects[c.object as usize];
        assert_eq!((o.kind, o.class), (ObjectKind::Clutter, None));
        let near = poses.iter().map(|p| (p.x - c.to[0]).hypot(p.z - c.to[1])).fold(f64::INFINITY, f64::min);
        assert!(near >= 0.5, "a box {near:.2} m from the walk: {c:?}");
        // The box stands where it says: no robot stands where it is (its faces block the cells
        // round its middle, which the navigable floor no longer reaches).
        assert!(!changed.nav.is_navigable(c.to[0], c.to[1]), "{c:?}");
        let spec = world.nav.spec();
        let (col, row) = spec.cell_of(c.to[0], c.to[1]).unwrap();
        assert!(!world.nav.is_blocked_index(spec.index(col, row)), "a box put on something: {c:?}");
    }
    assert!(changed.nav.distances_from(start.x, start.z).unwrap().at(end.x, end.z).is_some());
    // No change asked: the scene comes back as it was.
    let (same, none) = change_world(&world, &SceneChanges::default(), &poses, start, end, 4).unwrap();
    assert!(none.is_empty());
    assert_eq!(same.scene.triangles, a.triangles);
    assert_eq!(same.scene.positions, a.positions);
}

#[test]
fn a_kidnapped_robot_lands_on_navigable_floor_at_the_distance_and_turn_asked() {
    let world = World::load("house:train/3").unwrap();
    let poses = walk(&world, 5);
    let from = *poses.last().unwrap();
    let kidnap = Kidnap { distance_m: 1.0, turn_rad: 45f64.to_radians() };
    for seed in 0..10 {
        let to = kidnap.place(&world.nav, from, &mut Rng::new(seed)).expect("a spot 1 m away");
        assert!((from.distance_to(&to) - 1.0).abs() < 1e-9, "{from:?} → {to:?}");
        let turn = tlo2m_core::wrap_angle(to.yaw - from.yaw).abs();
        assert!((turn - 45f64.to_radians()).abs() < 1e-9, "{turn}");
        world.nav.check_pose(&to).unwrap();
        assert_eq!(kidnap.place(&world.nav, from, &mut Rng::new(seed)), Some(to));
    }
    let far = Kidnap { distance_m: 500.0, turn_rad: 0.0 };
    assert_eq!(far.place(&world.nav, from, &mut Rng::new(0)), None);
}
