//! Algorithm 1 with node maps on scripted walks, and the `.tlo2m` map file.

use std::path::Path;
use tlo2m_core::{Action, Equirect, FORWARD_STEP_M};
use tlo2m_nav::{
    Assignment, Homer, MAP_FORMAT_VERSION, Memory, MemoryBuilder, MemoryConfig, Method, ModelsIdentity,
    NavError, NodeRule, PlaceJudge, ReverseReplay, envelope,
};
use tlo2m_sequence::{CameraInfo, Observation};

fn camera() -> CameraInfo {
    CameraInfo {
        equirect: Equirect::default(),
        height_m: 0.88,
        depth_units_per_m: 1000.0,
        min_depth_m: 0.1,
        max_depth_m: 10.0,
    }
}

/// A panorama in a round room of radius 2.5 m (every ray meets the wall or the floor), with a
/// class on a quarter of the columns; `tag` is written into the first pixel's red channel so a
/// scripted judge can tell the observations apart.
fn observation(tag: u8) -> Observation {
    let cam = Equirect::default();
    let mut obs = Observation::blank(cam.width, cam.height);
    for v in 0..cam.height {
        for u in 0..cam.width {
            let d = cam.ray_at_pixel(u, v);
            let horiz = d.x.hypot(d.z);
            let t_wall = 2.5 / horiz;
            let t_floor = if d.y < 0.0 { 0.88 / -d.y } else { f32::INFINITY };
            let i = v * cam.width + u;
            obs.depth_m[i] = t_wall.min(t_floor);
            if t_wall < t_floor && u < cam.width / 4 {
                obs.semantic[i] = 1;
            }
        }
    }
    obs.rgb[0] = tag;
    obs
}

/// φ says yes on the listed tags; ψ embeds the tag, and two tags are alike (S = 1) when they
/// differ by less than `alike_within`.
struct Scripted {
    localizable: Vec<u8>,
    alike_within: f32,
    asked_phi: Vec<u8>,
}

impl PlaceJudge for Scripted {
    fn localizable(&mut self, obs: &Observation) -> tlo2m_nav::Result<bool> {
        self.asked_phi.push(obs.rgb[0]);
        Ok(self.localizable.contains(&obs.rgb[0]))
    }
    fn embed(&mut self, obs: &Observation) -> tlo2m_nav::Result<Vec<f32>> {
        Ok(vec![obs.rgb[0] as f32])
    }
    fn similarity(&self, a: &[f32], b: &[f32]) -> f32 {
        if (a[0] - b[0]).abs() < self.alike_within { 1.0 } else { 0.0 }
    }
    fn identity(&self) -> ModelsIdentity {
        ModelsIdentity { phi: Some("scripted-phi".into()), psi: Some("scripted-psi".into()) }
    }
}

/// Algorithm 1 at dead-reckoned poses: the scripted panoramas are all alike, so registering them
/// would (rightly) say the agent never moved.
fn dead_reckoning_only() -> MemoryConfig {
    let mut c = MemoryConfig::default();
    c.registration.enabled = false;
    c
}

/// 20 forward steps then `Stop`, one observation before each action.
fn walk(method: Method, judge: Option<&mut dyn PlaceJudge>) -> Memory {
    let mut b = MemoryBuilder::new(method, dead_reckoning_only(), camera(), judge).unwrap();
    for k in 0..=20u8 {
        b.observe(&observation(k)).unwrap();
        b.moved(if k < 20 { Action::MoveForward } else { Action::Stop }, false);
    }
    b.finish().unwrap()
}

#[test]
fn phi_rule_opens_nodes_where_phi_says_and_fuses_the_neighbours() {
    let mut judge = Scripted { localizable: vec![9], alike_within: 0.0, asked_phi: Vec::new() };
    let m = walk(Method::PhiOnly, Some(&mut judge));
    assert_eq!(m.config.selection.rule, NodeRule::LOCALIZABILITY);
    let frames: Vec<usize> = m.nodes.iter().map(|n| n.frame).collect();
    assert_eq!(frames, vec![0, 9, 20], "start, φ's place, and the end");
    // Node 0 fuses 1..=5 (closer than 1.5 m), node 1 fuses 10..=14, the end stands alone.
    let counts: Vec<usize> = m.nodes.iter().map(|n| n.observations).collect();
    assert_eq!(counts, vec![6, 6, 1]);
    assert_eq!(m.assignments[7], Assignment::Dropped);
    // φ is asked only beyond th_dist: never for 1..=5, nor 10..=14.
    assert!(judge.asked_phi.iter().all(|t| (6..=9).contains(t) || *t >= 15), "{:?}", judge.asked_phi);
    assert_eq!(m.models.phi.as_deref(), Some("scripted-phi"));
    assert_eq!(m.models.psi, None, "ψ was not used");
    assert_eq!(m.edges.len(), 2);
    assert!((m.edges[0].from_to.z + 9.0 * FORWARD_STEP_M).abs() < 1e-9);
    assert_eq!(m.outbound_actions(), 20);
}

#[test]
fn psi_rule_opens_a_node_where_the_view_stops_looking_like_the_last_node() {
    // Views alike within 8 tags: the first place beyond th_dist (tag 6, 7) still looks like
    // node 0 (tag 0) until tag 8.
    let mut judge = Scripted { localizable: vec![], alike_within: 8.0, asked_phi: Vec::new() };
    let m = walk(Method::PsiOnly, Some(&mut judge));
    let frames: Vec<usize> = m.nodes.iter().map(|n| n.frame).collect();
    assert_eq!(frames, vec![0, 8, 16], "the end (20) is fused into node 2");
    assert!(judge.asked_phi.is_empty(), "psi_only never asks φ");
}

#[test]
fn distance_rule_is_the_fallback_without_networks_and_dense_makes_every_step_a_node() {
    let m = walk(Method::Tlo2m, None);
    assert_eq!(m.config.selection.rule, NodeRule::DISTANCE_ONLY);
    assert_eq!(m.models, ModelsIdentity::default());
    let frames: Vec<usize> = m.nodes.iter().map(|n| n.frame).collect();
    assert_eq!(frames, vec![0, 6, 12, 18]);
    let dense = walk(Method::O2mDense, None);
    assert_eq!(dense.nodes.len(), 21);
    let replay = walk(Method::ReverseReplay, None);
    assert!(replay.nodes.is_empty());
    assert_eq!(replay.actions.len(), 21);
}

#[test]
fn node_maps_grow_with_fused_observations() {
    let m = walk(Method::DistanceOnly, None);
    let known = |i: usize| m.nodes[i].map.to_o2m().unwrap().known_cells();
    let single = {
        let mut b = MemoryBuilder::new(Method::DistanceOnly, dead_reckoning_only(), camera(), None).unwrap();
        b.observe(&observation(0)).unwrap();
        b.moved(Action::Stop, false);
        b.finish().unwrap().nodes[0].map.to_o2m().unwrap().known_cells()
    };
    // The walk leaves the room's 2.5 m wall behind: fused observations see more floor.
    assert!(known(0) > single, "{} vs {single}", known(0));
}

fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("tlo2m-nav-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn map_file_round_trips_bit_exactly_and_damage_is_refused() {
    let mut judge = Scripted { localizable: vec![9], alike_within: 0.0, asked_phi: Vec::new() };
    let m = walk(Method::Tlo2m, Some(&mut judge));
    let bytes = m.to_bytes().unwrap();
    let back = Memory::from_bytes(&bytes).unwrap();
    assert_eq!(back, m);
    assert_eq!(back.to_bytes().unwrap(), bytes, "re-encoding gives the same bytes");
    for n in &m.nodes {
        assert!(bytes.len() / m.nodes.len() < 64 * 1024, "a node's stored map is over 64 KB");
        assert_eq!(n.map.codes().len(), 15 * 128 * 128);
    }
    let path = temp("walk.tlo2m");
    m.write_file(&path).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), bytes);
    assert_eq!(Memory::read_file(&path).unwrap(), m);

    let refused = |b: &[u8], name: &str, needle: &str| {
        let p = temp(name);
        std::fs::write(&p, b).unwrap();
        let e = Memory::read_file(&p).unwrap_err();
        let text = e.to_string();
        assert!(matches!(e, NavError::MapFile { .. }), "{text}");
        assert!(text.contains(name) && text.contains(needle), "{text}");
    };
    refused(&bytes[..bytes.len() / 2], "truncated.tlo2m", "");
    let mut flipped = bytes.clone();
    let mid = flipped.len() - 100;
    flipped[mid] ^= 0x10;
    refused(&flipped, "flipped.tlo2m", "checksum");
    let future = envelope::encode(MAP_FORMAT_VERSION + 1, &"x").unwrap();
    refused(&future, "future.tlo2m", "version");
    refused(b"hello", "notamap.tlo2m", "not a tlo2m map file");
    // Damage under a valid checksum (a node's deflated map scrambled, the CRC made to fit): one
    // short line naming the file, not a dump of the bytes inflated so far.
    let mut damaged = bytes.clone();
    let at = 24 + (damaged.len() - 24) * 2 / 3;
    for b in &mut damaged[at..at + 64] {
        *b ^= 0x5A;
    }
    let crc = crc32fast::hash(&damaged[24..]);
    damaged[20..24].copy_from_slice(&crc.to_le_bytes());
    let p = temp("damaged.tlo2m");
    std::fs::write(&p, &damaged).unwrap();
    let text = Memory::read_file(&p).unwrap_err().to_string();
    assert!(
        text.len() < 400 && text.contains("damaged.tlo2m"),
        "{} bytes: {}",
        text.len(),
        &text[..text.len().min(400)]
    );
    let missing = Memory::read_file(Path::new("/nonexistent/x.tlo2m")).unwrap_err().to_string();
    assert!(missing.contains("/nonexistent/x.tlo2m"), "{missing}");
}

#[test]
fn reverse_replay_turns_round_and_replays_backwards_with_turns_swapped() {
    let mut b = MemoryBuilder::new(Method::ReverseReplay, MemoryConfig::default(), camera(), None).unwrap();
    let walk =
        [Action::MoveForward, Action::TurnLeft, Action::MoveForward, Action::MoveForward, Action::Stop];
    let bumped = [false, false, false, true, false];
    for (a, bump) in walk.iter().zip(bumped) {
        b.observe(&observation(0)).unwrap();
        b.moved(*a, bump);
    }
    let m = b.finish().unwrap();
    let mut r = ReverseReplay::new(&m);
    let obs = observation(0);
    let actions: Vec<Action> = (0..12).map(|_| r.act(&obs, false).unwrap()).collect();
    let mut expected = vec![Action::TurnLeft; 6];
    // The bumped forward step did not move the agent: left out.
    expected.extend([Action::MoveForward, Action::TurnRight, Action::MoveForward, Action::Stop]);
    assert_eq!(&actions[..expected.len()], &expected[..]);
}
