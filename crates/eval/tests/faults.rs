//! Faults of the benchmark: each reaches the agent as it says (a lost frame as no frame, a dead
//! bumper as silence, a kidnap as a robot put down elsewhere, changed furniture as a changed
//! world for every method alike), and the fault ladder is the same at any thread count.

use tlo2m_eval::bench::{BenchConfig, Fault, FaultSpec, run_bench, run_faults};
use tlo2m_eval::faults::Faults;
use tlo2m_eval::homing::{HomingRunConfig, homing_world, outbound, run_method};
use tlo2m_nav::{Assignment, HomingEvent, Method};
use tlo2m_sim::{EpisodeConfig, Kidnap, SceneChanges, World};

/// Short walks in a training house, so that a test runs in seconds.
fn config(faults: Faults) -> HomingRunConfig {
    HomingRunConfig {
        episode: EpisodeConfig { min_actions: 30, max_actions: 60, mean_actions: 45, ..Default::default() },
        use_models: false,
        faults,
        ..Default::default()
    }
}

fn bench(faults: Faults, methods: Vec<Method>, episodes: usize) -> BenchConfig {
    BenchConfig {
        scenes: vec!["house:train/3".into()],
        episodes_per_scene: episodes,
        methods,
        seed: 7,
        run: config(faults),
        shard: Default::default(),
    }
}

#[test]
fn a_lost_frame_reaches_the_memory_and_the_agent_as_no_frame() {
    let world = World::load("house:train/3").unwrap();
    let faults = Faults { dropped: 0.4, ..Default::default() };
    let cfg = config(faults);
    let out = outbound(&world, &cfg, 11).unwrap();
    assert!(!out.dropped[0], "the walk's first frame always arrives");
    let lost: Vec<usize> = (0..out.dropped.len()).filter(|&k| out.dropped[k]).collect();
    assert!(lost.len() > 5, "{lost:?}");
    let (r, memory) = run_method(&world, &out, Method::Tlo2m, &cfg, None).unwrap();
    // The memory knows which poses had no frame, and nothing else about them.
    let missing: Vec<usize> =
        (0..memory.assignments.len()).filter(|&k| memory.assignments[k] == Assignment::Missing).collect();
    assert_eq!(missing, lost);
    assert!(memory.nodes.iter().all(|n| !out.dropped[n.frame]), "a node opened at a lost frame");
    assert_eq!(r.outbound_frames_dropped, lost.len());
    // On the way home the agent asked on steps whose frame was lost, and matched on none of them.
    assert!(r.homing_frames_dropped > 0, "{r}");
    for e in &r.events {
        if let HomingEvent::Match { step, .. } = e {
            assert!(
                !faults.homing_frame_dropped(r.seed, *step),
                "a match at step {step}, whose frame was lost"
            );
        }
    }
    // Dense nodes pass by faster than lost frames let them be matched: a node reached while the
    // agent tracks is not searched for (only the start always is), and the run comes home.
    let (dense, _) = run_method(&world, &out, Method::O2mDense, &cfg, None).unwrap();
    for e in &dense.events {
        if let HomingEvent::Search { step, node } = e {
            let state = dense.steps[*step].localization.name();
            assert!(
                *node == 0 || state != "tracking",
                "node {node} searched for at step {step} while {state}"
            );
        }
    }
    assert!(dense.success, "{dense}");
    // Frames rendered and frames lost are the steps the agent asked on.
    let cfg_clean = config(Faults::default());
    let (clean, _) =
        run_method(&world, &outbound(&world, &cfg_clean, 11).unwrap(), Method::Tlo2m, &cfg_clean, None)
            .unwrap();
    assert_eq!((clean.outbound_frames_dropped, clean.homing_frames_dropped), (0, 0));
}

#[test]
fn with_the_bumper_off_the_agent_hears_no_bump_but_every_bump_is_counted() {
    let faults = Faults { bumper_off: true, ..Default::default() };
    let off = run_bench(&bench(faults, vec![Method::Tlo2mBumper], 3), &|_, _| {}).unwrap();
    let on = run_bench(&bench(Faults::default(), vec![Method::Tlo2mBumper], 3), &|_, _| {}).unwrap();
    let bumps = |r: &tlo2m_eval::bench::BenchReport| r.episodes.iter().map(|e| e.collisions).sum::<usize>();
    let heard = |r: &tlo2m_eval::bench::BenchReport| {
        r.episodes.iter().flat_map(|e| &e.events).filter(|e| matches!(e, HomingEvent::Bump { .. })).count()
    };
    assert!(bumps(&on) > 0 && heard(&on) > 0, "the agent without its safety layer bumps here");
    assert!(bumps(&off) > 0, "bumps are still counted");
    assert_eq!(heard(&off), 0, "the agent heard a bump from a dead bumper");
}

#[test]
fn a_kidnapped_robot_starts_homing_where_it_was_put_and_changes_are_the_same_for_every_method() {
    let kidnap = Kidnap { distance_m: 1.0, turn_rad: 45f64.to_radians() };
    let faults = Faults {
        kidnap: Some(kidnap),
        changes: SceneChanges { moved: 2, removed: 1, added: 2 },
        ..Default::default()
    };
    let report = run_bench(&bench(faults, vec![Method::O2mDense, Method::Tlo2m], 3), &|_, _| {}).unwrap();
    for pair in report.episodes.chunks(2) {
        let (a, b) = (&pair[0], &pair[1]);
        assert_eq!(a.changes, b.changes, "two methods of one job came back to different changes");
        assert_eq!(a.changes.len(), 5, "{:?}", a.changes);
        let to = a.kidnapped_to.unwrap();
        assert_eq!(b.kidnapped_to, Some(to));
        let end = *a.outbound.last().unwrap();
        assert!((end.distance_to(&to) - 1.0).abs() < 1e-9);
        assert_eq!(a.steps[0].true_pose, to, "homing began elsewhere");
    }
    // The agent finds itself again by confident matches that agree, against its belief, and
    // those are mostly right (the truth in the node's frame: the node's true pose, then the
    // step's). A consistent wrong peak can win now and then (3 of 104 relocalisations over the
    // training runs that chose the setting; 7 of 86 in the test houses' kidnap row of the fault
    // ladder), so not every one need be: of the few here, most.
    let (mut relocalised, mut right) = (0, 0);
    for e in &report.episodes {
        for ev in &e.events {
            if let HomingEvent::Match { step, node, pose, relocalised: true, .. } = ev {
                let truth = e.node_true_poses[*node].inverse().compose(&e.steps[*step].true_pose);
                relocalised += 1;
                right += usize::from(pose.distance_to(&truth) < 0.3);
            }
        }
    }
    assert!(relocalised > 0, "no relocalisation after a kidnap");
    assert!(2 * right > relocalised, "{right} of {relocalised} relocalisations within 0.3 m of the truth");
    // The changed world is the one the methods homed in: it is drawn again the same.
    let world = World::load("house:train/3").unwrap();
    let cfg = config(faults);
    let out = outbound(&world, &cfg, report.episodes[0].seed).unwrap();
    let (_, changes) = homing_world(&world, &out, &cfg).unwrap().unwrap();
    assert_eq!(changes, report.episodes[0].changes);
    assert!(homing_world(&world, &out, &config(Faults::default())).unwrap().is_none());
}

#[test]
fn the_fault_ladder_is_the_same_at_one_and_two_threads() {
    let base = bench(Faults::default(), vec![Method::Tlo2m], 1);
    let spec = FaultSpec { faults: Fault::LADDER.to_vec() };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let report = pool.install(|| run_faults(&base, &spec, &|_, _| {})).unwrap();
        let mut json = report.to_json(serde_json::json!({})).unwrap();
        for row in json["faults"].as_array_mut().unwrap() {
            for m in row["methods"].as_object_mut().unwrap().values_mut() {
                m.as_object_mut().unwrap().remove("ms_per_step");
            }
        }
        (json, report.table())
    };
    let (one, table) = run(1);
    let (two, _) = run(2);
    assert_eq!(one, two);
    assert_eq!(one["faults"].as_array().unwrap().len(), Fault::LADDER.len());
    // The fault-free row is the benchmark run alone.
    let alone = run_bench(&base, &|_, _| {}).unwrap().results(serde_json::json!({}));
    assert_eq!(one["faults"][0]["digest"], alone["digest"], "{table}");
}
