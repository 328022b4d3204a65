//! The homing benchmark: seeded episodes over a set of scenes, every method on each, and the
//! per-method aggregates of PROTOCOL.md ("Metrics per method").

use crate::homing::{EpisodeResult, HomingError, HomingRunConfig, judge_for, outbound, run_method};
use crate::stats::quantile_sorted;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use tlo2m_core::Rng;
use tlo2m_nav::Method;
use tlo2m_sim::World;

/// What to run.
#[derive(Clone, Debug, Serialize)]
pub struct BenchConfig {
    /// Scene names.
    pub scenes: Vec<String>,
    /// Episodes per scene.
    pub episodes_per_scene: usize,
    /// Methods, in table order.
    pub methods: Vec<Method>,
    /// Base seed: episode `e` of scene `s` has seed `Rng::derived(seed, s << 32 | e)`.
    pub seed: u64,
    /// The episodes' settings.
    pub run: HomingRunConfig,
}

/// One episode's seed.
pub fn episode_seed(base: u64, scene_index: usize, episode: usize) -> u64 {
    Rng::derived(base, (scene_index as u64) << 32 | episode as u64).next_u64()
}

/// Aggregates of one method (the fields of `results.json`'s `methods.<name>`).
#[derive(Clone, Debug, Serialize)]
pub struct MethodSummary {
    /// Episodes run.
    pub episodes: usize,
    /// Success rate (`Stop` within the success radius).
    pub success: f64,
    /// Mean SPL.
    pub spl: f64,
    /// Mean outbound length, actions.
    pub avg_path_length: f64,
    /// Mean nodes / mean outbound actions (the paper's definition).
    pub sparsity: f64,
    /// Success within 0.2 m.
    pub success_0_2m: f64,
    /// Success within 1.0 m.
    pub success_1_0m: f64,
    /// Final distance to the start, mean, metres.
    pub final_distance_m_mean: f64,
    /// … median.
    pub final_distance_m_median: f64,
    /// Homing actions, mean.
    pub homing_actions_mean: f64,
    /// Collisions while homing, mean.
    pub collisions_mean: f64,
    /// Map file bytes, mean.
    pub map_bytes_mean: f64,
    /// Map file bytes per node, mean over episodes with nodes.
    pub bytes_per_node_mean: f64,
    /// Agent compute per homing step, ms (mean over episodes; a timing, not deterministic).
    pub ms_per_step: f64,
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    if n == 0 { f64::NAN } else { s / n as f64 }
}

/// Aggregates the episodes of one method.
pub fn summarize_method(eps: &[&EpisodeResult]) -> MethodSummary {
    let rate = |f: fn(&EpisodeResult) -> bool| mean(eps.iter().map(|e| f64::from(u8::from(f(e)))));
    let mut finals: Vec<f64> = eps.iter().map(|e| e.final_distance_m).collect();
    finals.sort_by(f64::total_cmp);
    let actions = mean(eps.iter().map(|e| e.outbound_actions as f64));
    MethodSummary {
        episodes: eps.len(),
        success: rate(|e| e.success),
        spl: mean(eps.iter().map(|e| e.spl)),
        avg_path_length: actions,
        sparsity: mean(eps.iter().map(|e| e.nodes as f64)) / actions,
        success_0_2m: rate(|e| e.success_0_2m),
        success_1_0m: rate(|e| e.success_1_0m),
        final_distance_m_mean: mean(finals.iter().copied()),
        final_distance_m_median: quantile_sorted(&finals, 0.5),
        homing_actions_mean: mean(eps.iter().map(|e| e.homing_actions as f64)),
        collisions_mean: mean(eps.iter().map(|e| e.collisions as f64)),
        map_bytes_mean: mean(eps.iter().map(|e| e.map_bytes as f64)),
        bytes_per_node_mean: mean(
            eps.iter().filter(|e| e.nodes > 0).map(|e| e.map_bytes as f64 / e.nodes as f64),
        ),
        ms_per_step: mean(eps.iter().map(|e| e.ms_per_step)),
    }
}

/// The benchmark's output.
#[derive(Clone, Debug, Serialize)]
pub struct BenchReport {
    /// What ran.
    pub config: BenchConfig,
    /// Per method, by name.
    pub methods: BTreeMap<String, MethodSummary>,
    /// Every episode of every method, in (scene, episode, method) order.
    pub episodes: Vec<EpisodeResult>,
}

/// Runs the benchmark; `progress(done, total)` after each episode (all its methods).
pub fn run_bench(
    config: &BenchConfig,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<BenchReport, HomingError> {
    let worlds: Vec<World> = config
        .scenes
        .iter()
        .map(|name| {
            World::load(name).map_err(|e| HomingError {
                scene: name.clone(),
                seed: 0,
                message: e.to_string(),
            })
        })
        .collect::<Result<_, _>>()?;
    let jobs: Vec<(usize, usize)> =
        (0..worlds.len()).flat_map(|s| (0..config.episodes_per_scene).map(move |e| (s, e))).collect();
    let total = jobs.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let per_job: Vec<Result<Vec<EpisodeResult>, HomingError>> = jobs
        .par_iter()
        .map(|&(s, e)| {
            let world = &worlds[s];
            let seed = episode_seed(config.seed, s, e);
            let out = outbound(world, &config.run, seed)?;
            let mut results = Vec::with_capacity(config.methods.len());
            for &m in &config.methods {
                let fail = |e: tlo2m_nav::NavError| HomingError {
                    scene: world.scene.name.clone(),
                    seed,
                    message: e.to_string(),
                };
                let mut judge = judge_for(m, &config.run).map_err(fail)?;
                let judge = judge.as_mut().map(|j| j as &mut dyn tlo2m_nav::PlaceJudge);
                let (r, _) = run_method(world, &out, m, &config.run, judge)?;
                results.push(r);
            }
            let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress(d, total);
            Ok(results)
        })
        .collect();
    let mut episodes = Vec::with_capacity(total * config.methods.len());
    for r in per_job {
        episodes.extend(r?);
    }
    let methods = config
        .methods
        .iter()
        .map(|m| {
            let eps: Vec<&EpisodeResult> = episodes.iter().filter(|e| e.method == m.name()).collect();
            (m.name().to_string(), summarize_method(&eps))
        })
        .collect();
    Ok(BenchReport { config: config.clone(), methods, episodes })
}
