//! Outbound episodes follow the protocol: 30–80 actions, mean near 51, deterministic.

use tlo2m_core::Action;
use tlo2m_sim::{EpisodeConfig, Split, World, generate_episode};

#[test]
fn hundred_seeded_episodes_have_protocol_lengths() {
    let names = Split::Train.scene_names();
    let worlds: Vec<World> = names.iter().take(5).map(|n| World::load(n).unwrap()).collect();
    let cfg = EpisodeConfig::default();
    let mut lengths = Vec::new();
    let mut bumps = 0;
    for seed in 0..100u64 {
        let w = &worlds[seed as usize % worlds.len()];
        let ep = generate_episode(&w.nav, &w.scene.name, &cfg, seed).unwrap();
        let n = ep.num_actions();
        assert!((30..=80).contains(&n), "seed {seed}: {n} actions");
        assert_eq!(ep.actions.last(), Some(&Action::Stop));
        assert_eq!(ep.poses.len(), ep.actions.len());
        lengths.push(n as f64);
        bumps += ep.collided.iter().filter(|c| **c).count();
    }
    let mean = lengths.iter().sum::<f64>() / lengths.len() as f64;
    assert!((45.0..=57.0).contains(&mean), "mean outbound length {mean:.1}");
    // The expert keeps a margin from walls: without it, noisy steps bumped about twice an
    // episode; with it, 38 bumps in these 100 episodes when this test was written.
    assert!(bumps <= 60, "{bumps} bumps in 100 expert episodes");
}

#[test]
fn same_seed_same_episode() {
    let w = World::load("house:train/3").unwrap();
    let cfg = EpisodeConfig::default();
    let a = generate_episode(&w.nav, &w.scene.name, &cfg, 11).unwrap();
    let b = generate_episode(&w.nav, &w.scene.name, &cfg, 11).unwrap();
    assert_eq!(a, b);
    let c = generate_episode(&w.nav, &w.scene.name, &cfg, 12).unwrap();
    assert_ne!(a.poses, c.poses);
}
