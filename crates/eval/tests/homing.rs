//! Homing episodes end to end in the two-room scene: outbound walk, memory, homing, metrics.

use tlo2m_eval::homing::{
    EpisodeResult, HomingRunConfig, home, homing_view_seed, judge_for, outbound, run_method,
};
use tlo2m_nav::{HomingEvent, Memory, Method, StopReason, homer_for};
use tlo2m_sim::{EpisodeConfig, NavGridConfig, NoiseModel, Observer, World, two_rooms};

fn world() -> World {
    World::from_scene(two_rooms(0.9), NavGridConfig::default()).unwrap()
}

fn config(noise_multiplier: f64) -> HomingRunConfig {
    HomingRunConfig {
        episode: EpisodeConfig {
            min_actions: 12,
            max_actions: 40,
            mean_actions: 24,
            noise: NoiseModel { multiplier: noise_multiplier, ..NoiseModel::default() },
            ..Default::default()
        },
        ..Default::default()
    }
}

fn run(world: &World, method: Method, seed: u64, cfg: &HomingRunConfig) -> (EpisodeResult, Memory) {
    let out = outbound(world, cfg, seed).unwrap();
    run_method(world, &out, method, cfg, None).unwrap()
}

/// The result with its timings zeroed (everything else is deterministic).
fn untimed(mut r: EpisodeResult) -> String {
    r.ms_per_step = 0.0;
    r.build_ms_per_step = 0.0;
    serde_json::to_string(&r).unwrap()
}

#[test]
fn tlo2m_homes_through_the_door_and_a_seeded_episode_replays_identically() {
    let w = world();
    let cfg = config(1.0);
    let mut successes = 0;
    for seed in 1..=3 {
        let (r, memory) = run(&w, Method::DistanceOnly, seed, &cfg);
        successes += usize::from(r.success);
        if r.success {
            assert_eq!(r.stop_reason, Some(StopReason::Home), "seed {seed}");
            assert_eq!(r.steps.last().map(|s| s.localization.name()), Some("tracking"), "seed {seed}");
        }
        assert!(r.nodes >= 2 && r.sparsity < 0.5, "{} nodes for {} actions", r.nodes, r.outbound_actions);
        assert!(r.homing_actions <= 3 * r.outbound_actions);
        // Bytes per node of real maps stay under the 64 KB.
        assert!(r.map_bytes / r.nodes < 64 * 1024, "{} bytes for {} nodes", r.map_bytes, r.nodes);
        // The map file reads back to the same memory.
        assert_eq!(Memory::from_bytes(&memory.to_bytes().unwrap()).unwrap(), memory);
        // The agent matched against its nodes and accepted some matches.
        assert!(r.events.iter().any(|e| matches!(e, HomingEvent::Match { accepted: true, .. })));
        if seed == 1 {
            let (again, _) = run(&w, Method::DistanceOnly, seed, &cfg);
            assert_eq!(untimed(again), untimed(r), "same seed, same episode");
        }
    }
    assert!(successes >= 2, "{successes}/3 homed within 0.36 m");
}

#[test]
fn the_agent_looks_only_between_plans_and_decides_as_if_handed_every_frame() {
    let w = world();
    let cfg = config(1.0);
    let out = outbound(&w, &cfg, 2).unwrap();
    let (r, memory) = run_method(&w, &out, Method::Tlo2m, &cfg, None).unwrap();
    assert!(r.frames > 0 && r.frames < r.homing_actions, "{} frames in {} steps", r.frames, r.homing_actions);
    // The same agent handed the rendered view at every step, along the logged true poses, with
    // the bumper the simulator reported: the same actions.
    let observer = Observer::new(&w, cfg.render, cfg.detector.clone());
    let mut homer = homer_for(&memory, &cfg.homing).unwrap();
    let mut bumped = false;
    for (k, step) in r.steps.iter().enumerate() {
        let (obs, _) = observer.observe(&step.true_pose, homing_view_seed(r.seed, k));
        assert_eq!(homer.act(&obs, bumped).unwrap(), step.action, "step {k}");
        bumped = step.bumped;
    }
    let (replay, _) = run_method(&w, &out, Method::ReverseReplay, &cfg, None).unwrap();
    assert_eq!(replay.frames, 0, "reverse_replay is blind");
}

#[test]
fn without_noise_reverse_replay_retraces_an_unobstructed_walk() {
    let w = world();
    let cfg = config(0.0);
    let (r, _) = run(&w, Method::ReverseReplay, 4, &cfg);
    assert!(r.stopped);
    assert!(r.final_distance_m < 0.05, "final distance {:.3} m", r.final_distance_m);
    assert!(r.success && r.spl > 0.5, "{}", r.spl);
}

/// Heading error of each edge (degrees): the believed relative pose of consecutive nodes against
/// the true one.
fn edge_yaw_errors_deg(r: &EpisodeResult) -> Vec<f64> {
    (1..r.node_true_poses.len())
        .map(|i| {
            let truth = r.node_true_poses[i - 1].inverse().compose(&r.node_true_poses[i]);
            let belief = r.node_believed_poses[i - 1].inverse().compose(&r.node_believed_poses[i]);
            tlo2m_core::wrap_angle(truth.yaw - belief.yaw).abs().to_degrees()
        })
        .collect()
}

#[test]
fn registering_observations_keeps_the_edges_true_under_heavy_noise() {
    let w = world();
    let on = config(2.0);
    let mut off = config(2.0);
    off.memory.registration.enabled = false;
    let (mut with, mut without) = (Vec::new(), Vec::new());
    let (mut registered, mut frames) = (0, 0);
    for seed in 1..=4 {
        let out = outbound(&w, &on, seed).unwrap();
        let (r_on, m_on) = run_method(&w, &out, Method::DistanceOnly, &on, None).unwrap();
        let (r_off, m_off) = run_method(&w, &out, Method::DistanceOnly, &off, None).unwrap();
        assert_eq!(m_off.registered, 0);
        registered += m_on.registered;
        frames += m_on.assignments.len();
        with.extend(edge_yaw_errors_deg(&r_on));
        without.extend(edge_yaw_errors_deg(&r_off));
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    // Dead reckoning at twice the noise of docs/protocol.md drifts by about 6° per action; registration
    // holds the edges to the matcher's accuracy.
    assert!(!with.is_empty() && !without.is_empty());
    assert!(
        mean(&with) < 0.5 * mean(&without),
        "edge heading error {:.1}° registered vs {:.1}° dead-reckoned",
        mean(&with),
        mean(&without)
    );
    assert!(registered * 10 >= frames * 8, "{registered} of {frames} frames registered");
}

#[test]
fn an_agent_handed_another_houses_maps_ends_lost_rather_than_claiming_home() {
    let w = world();
    let cfg = config(1.0);
    let other = World::load("house:train/0").unwrap();
    for seed in 1..=3 {
        let out = outbound(&w, &cfg, seed).unwrap();
        let (_, mut memory) = run_method(&w, &out, Method::DistanceOnly, &cfg, None).unwrap();
        let (_, foreign) = run(&other, Method::DistanceOnly, seed, &cfg);
        for (k, node) in memory.nodes.iter_mut().enumerate() {
            node.map = foreign.nodes[k % foreign.nodes.len()].map.clone();
        }
        let r = home(&w, &out, &memory, &cfg, 0.0).unwrap();
        assert!(!r.false_stop, "seed {seed}: claimed home {:.2} m from the start", r.final_distance_m);
        assert_eq!(r.stop_reason, Some(StopReason::Lost), "seed {seed}");
        assert!(!r.success && !r.stopped);
        // Never a fix, so never tracking: uncertain, then lost once it searched in vain.
        assert!(r.steps.iter().all(|s| s.localization.name() != "tracking"), "seed {seed}");
        assert!(
            !r.events.iter().any(|e| matches!(e, HomingEvent::Match { accepted: true, .. })),
            "seed {seed}: a foreign map was taken for this house"
        );
    }
}

/// The true pose of homing step `k` in node `node`'s frame.
fn truth_in_node(r: &EpisodeResult, k: usize, node: usize) -> tlo2m_core::Se2 {
    r.node_true_poses[node].inverse().compose(&r.steps[k].true_pose)
}

#[test]
fn matches_that_agree_from_different_places_localise_an_agent_whose_single_matches_are_refused() {
    let w = world();
    let mut cfg = config(1.0);
    // No single match is confident enough for any tier: only a consensus can fix the belief.
    cfg.homing.weak_confidence = 2.0;
    cfg.homing.min_confidence = 2.0;
    cfg.homing.strong_confidence = 2.0;
    // Nor a relocalisation, which takes agreeing matches of confidence 0.1 against the belief.
    cfg.homing.relocalise_matches = 0;
    let mut off = cfg.clone();
    off.homing.consensus_matches = 0;
    let mut fixes = 0;
    for seed in 1..=3 {
        let out = outbound(&w, &cfg, seed).unwrap();
        let (r_off, _) = run_method(&w, &out, Method::DistanceOnly, &off, None).unwrap();
        assert!(
            !r_off.events.iter().any(|e| matches!(e, HomingEvent::Match { accepted: true, .. })),
            "seed {seed}: a match was accepted with every tier and the consensus off"
        );
        let (r, _) = run_method(&w, &out, Method::DistanceOnly, &cfg, None).unwrap();
        for e in &r.events {
            if let HomingEvent::Match { step, node, pose, accepted, consensus, fallback: false, .. } = e {
                assert_eq!(accepted, consensus, "seed {seed} step {step}: only the consensus accepts");
                if *consensus {
                    fixes += 1;
                    let truth = truth_in_node(&r, *step, *node);
                    let err = truth.distance_to(pose);
                    assert!(err < 0.3, "seed {seed} step {step}: a consensus {err:.2} m from the truth");
                }
            }
        }
        assert!(!r.false_stop, "seed {seed}");
    }
    assert!(fixes > 0, "no consensus in three episodes");
}

#[test]
fn a_belief_that_recent_matches_confirm_is_not_relocalised_onto_a_peak_that_stays_put() {
    // Training house 3, episode 3 of `tlo2m bench --scenes train --episodes 5 --seed 13`: the
    // agent tracks its node, and confident matches from three places agree on a pose 2.4 m
    // from the truth (a consistent wrong peak). Taken, it ends lost; refused, the agent homes.
    let world = World::load("house:train/3").unwrap();
    let cfg = HomingRunConfig::with_settings(NoiseModel::default(), tlo2m_sim::Detector::default(), true);
    let out = outbound(&world, &cfg, tlo2m_eval::bench::episode_seed(13, 3, 3)).unwrap();
    let wrong_relocalisations = |r: &EpisodeResult| {
        r.events
            .iter()
            .filter(|e| match e {
                HomingEvent::Match { step, node, pose, relocalised: true, .. } => {
                    truth_in_node(r, *step, *node).distance_to(pose) > 1.0
                }
                _ => false,
            })
            .count()
    };
    let mut unguarded = cfg.clone();
    unguarded.homing.relocalise_unless_confirmed = 0;
    let mut results = Vec::new();
    for c in [&unguarded, &cfg] {
        let mut judge = judge_for(Method::Tlo2m, c).unwrap();
        let judge = judge.as_mut().map(|j| j as &mut dyn tlo2m_nav::PlaceJudge);
        results.push(run_method(&world, &out, Method::Tlo2m, c, judge).unwrap().0);
    }
    assert!(wrong_relocalisations(&results[0]) > 0, "the episode no longer offers the wrong peak");
    assert!(!results[0].success, "taking the wrong peak no longer costs the run");
    assert_eq!(wrong_relocalisations(&results[1]), 0, "a confirmed belief was relocalised");
    assert!(results[1].success, "refusing the peak, the agent did not come home");
}
