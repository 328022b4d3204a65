//! The homing benchmark: seeded episodes over a set of scenes, every method on each, and the
//! per-method aggregates of docs/protocol.md ("Metrics per method").
//!
//! A benchmark is a list of jobs, one per (scene, episode), each running every method on the
//! same outbound walk. A [`Shard`] `I/N` runs the jobs whose index is `I` modulo `N`, so that an
//! array job spreads the benchmark over machines; [`merge`] puts the shards' episodes back into
//! the one report a single run would have given (the same `results` up to the timings).

use crate::EvalError;
use crate::homing::{
    EpisodeResult, HomingError, HomingRunConfig, homing_world, in_homing_world, judge_for, outbound,
    run_method,
};
pub use crate::shard::{Shard, ShardError};
use crate::stats::quantile_sorted;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use tlo2m_core::Rng;
use tlo2m_nav::Method;
use tlo2m_sim::World;

mod compare;
mod faults;
mod figures;
mod merge;
mod output;
mod study;
mod sweep;
mod table;

pub use compare::{Paired, Rate, Rates};
pub use faults::{Fault, FaultReport, FaultSpec, FaultSpecError, run_faults};
pub use figures::write_figures;
pub use merge::{MergeError, Merged, merge, merge_dirs, read_shard};
pub use output::{episodes_jsonl, write_json, write_outputs};
pub use study::{Condition, LocalisationSummary, StudyReport, StudySpec, StudySpecError, run_study};
pub use sweep::{SweepKind, SweepReport, SweepSpec, SweepSpecError, run_sweep};
pub use table::table;

/// What to run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
    /// The slice of the jobs this run makes.
    #[serde(default)]
    pub shard: Shard,
}

impl BenchConfig {
    /// Checks that the benchmark can run: scenes, methods and episodes, no method twice.
    pub fn validate(&self) -> Result<(), EvalError> {
        self.run.faults.validate().map_err(EvalError::Invalid)?;
        if self.scenes.is_empty() || self.methods.is_empty() || self.episodes_per_scene == 0 {
            return Err(EvalError::Invalid(format!(
                "{} scenes, {} methods, {} episodes a scene: expected at least one of each",
                self.scenes.len(),
                self.methods.len(),
                self.episodes_per_scene
            )));
        }
        let twice =
            self.methods.iter().enumerate().find_map(|(k, m)| self.methods[..k].contains(m).then_some(m));
        match twice {
            Some(m) => Err(EvalError::Invalid(format!("method {m} is given twice"))),
            None => Ok(()),
        }
    }
}

/// A benchmark of one scene `s` with default settings, for the unit tests of reports.
#[cfg(test)]
pub(crate) fn test_config(episodes_per_scene: usize, methods: Vec<Method>) -> BenchConfig {
    BenchConfig {
        scenes: vec!["s".into()],
        episodes_per_scene,
        methods,
        seed: 0,
        run: Default::default(),
        shard: Default::default(),
    }
}

/// One episode's seed.
pub fn episode_seed(base: u64, scene_index: usize, episode: usize) -> u64 {
    Rng::derived(base, (scene_index as u64) << 32 | episode as u64).next_u64()
}

/// Aggregates of one method (the fields of `results.json`'s `methods.<name>`). Every field but
/// `ms_per_step` is a deterministic function of the seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
    /// Success without a single collision on the way home.
    pub collision_free_success: f64,
    /// Collisions while homing per run, mean (turns included).
    pub collisions_per_run: f64,
    /// Collisions of the outbound expert per run, mean (not the homing agent's doing).
    pub outbound_collisions_per_run: f64,
    /// Runs in which the agent claimed to be home more than 1 m from the start.
    pub false_stop_rate: f64,
    /// Runs the agent gave up: lost, or out of budget.
    pub gave_up_rate: f64,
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
        collision_free_success: rate(|e| e.success && e.collisions == 0),
        collisions_per_run: mean(eps.iter().map(|e| e.collisions as f64)),
        outbound_collisions_per_run: mean(eps.iter().map(|e| e.outbound_collisions as f64)),
        false_stop_rate: rate(|e| e.false_stop),
        gave_up_rate: rate(|e| !e.stopped),
        map_bytes_mean: mean(eps.iter().map(|e| e.map_bytes as f64)),
        bytes_per_node_mean: mean(
            eps.iter().filter(|e| e.nodes > 0).map(|e| e.map_bytes as f64 / e.nodes as f64),
        ),
        ms_per_step: mean(eps.iter().map(|e| e.ms_per_step)),
    }
}

/// The per-method aggregates of `episodes`, in `methods`' order.
pub fn summarize(methods: &[Method], episodes: &[EpisodeResult]) -> BTreeMap<String, MethodSummary> {
    methods
        .iter()
        .map(|m| {
            let eps: Vec<&EpisodeResult> = episodes.iter().filter(|e| e.method == m.name()).collect();
            (m.name().to_string(), summarize_method(&eps))
        })
        .collect()
}

/// The benchmark's output.
#[derive(Clone, Debug)]
pub struct BenchReport {
    /// What ran.
    pub config: BenchConfig,
    /// Per method, by name.
    pub methods: BTreeMap<String, MethodSummary>,
    /// Every episode of every method, in (scene, episode, method) order.
    pub episodes: Vec<EpisodeResult>,
}

impl BenchReport {
    /// `results.json`: the configuration, the per-method aggregates, a digest of everything
    /// deterministic in them, the sensor's name, the rates' intervals, the paired tests, and
    /// `timing` (the caller's wall-clock fields, plus each method's `ms_per_step`). Two runs with
    /// one seed give the same file but for `timing` and each method's `ms_per_step` (so the same
    /// `digest`), whatever the thread count.
    pub fn results(&self, mut timing: serde_json::Value) -> serde_json::Value {
        let mut v = serde_json::json!({ "config": self.config, "methods": self.methods });
        let digest = fnv1a64(strip_timings(v.clone()).to_string().as_bytes());
        let agent_ms: BTreeMap<&str, f64> =
            self.methods.iter().map(|(k, m)| (k.as_str(), m.ms_per_step)).collect();
        if !timing.is_object() {
            timing = serde_json::json!({});
        }
        timing["ms_per_step"] = serde_json::json!(agent_ms);
        v["digest"] = serde_json::json!(format!("{digest:016x}"));
        // Derived from the config and the episodes after the digest, so that adding them changed none.
        v["sensor"] = serde_json::json!(self.config.run.sensor_name());
        v["intervals"] = serde_json::json!(self.rates());
        v["paired"] = serde_json::json!(self.paired());
        v["timing"] = timing;
        v
    }
}

/// A results value with its timings taken out: `timing` and every method's `ms_per_step`.
pub fn strip_timings(mut v: serde_json::Value) -> serde_json::Value {
    if let Some(o) = v.as_object_mut() {
        o.remove("timing");
        o.remove("digest");
    }
    if let Some(methods) = v.get_mut("methods").and_then(|m| m.as_object_mut()) {
        for m in methods.values_mut() {
            if let Some(o) = m.as_object_mut() {
                o.remove("ms_per_step");
            }
        }
    }
    v
}

/// 64-bit FNV-1a: a stable digest of the deterministic part of the results.
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// The jobs of `config` in its shard: (scene index, episode index).
pub fn jobs(config: &BenchConfig) -> Vec<(usize, usize)> {
    let e = config.episodes_per_scene;
    (0..config.scenes.len() * e).filter(|&j| config.shard.contains(j)).map(|j| (j / e, j % e)).collect()
}

/// Runs the benchmark once per configuration, in order (a sweep's points, a study's
/// conditions); `progress(done, total)` after each job, counted over all of them.
pub(crate) fn run_each(
    configs: &[BenchConfig],
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<BenchReport>, EvalError> {
    let per_run: Vec<usize> = configs.iter().map(|c| c.scenes.len() * c.episodes_per_scene).collect();
    let total = per_run.iter().sum();
    let mut offset = 0;
    let mut reports = Vec::with_capacity(configs.len());
    for (config, n) in configs.iter().zip(per_run) {
        reports.push(run_bench(config, &|d, _| progress(offset + d, total))?);
        offset += n;
    }
    Ok(reports)
}

/// Runs `base` changed by `apply` for each of `items`, in order, each item with its report (a
/// sweep's points, a study's conditions, the fault ladder's rungs); `progress` as [`run_each`].
pub(crate) fn run_rows<T: Copy>(
    base: &BenchConfig,
    items: &[T],
    apply: impl Fn(T, &BenchConfig) -> BenchConfig,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<(T, BenchReport)>, EvalError> {
    let configs: Vec<BenchConfig> = items.iter().map(|&t| apply(t, base)).collect();
    Ok(items.iter().copied().zip(run_each(&configs, progress)?).collect())
}

/// Runs the benchmark (the jobs of its shard); `progress(done, total)` after each job.
pub fn run_bench(
    config: &BenchConfig,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<BenchReport, EvalError> {
    config.validate()?;
    let jobs = jobs(config);
    // Load only the scenes this shard touches.
    let mut worlds: Vec<Option<World>> = config.scenes.iter().map(|_| None).collect();
    for (s, w) in worlds.iter_mut().enumerate() {
        if jobs.iter().any(|&(js, _)| js == s) {
            *w = Some(World::load(&config.scenes[s])?);
        }
    }
    let total = jobs.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let per_job: Vec<Result<Vec<EpisodeResult>, EvalError>> = jobs
        .par_iter()
        .map(|&(s, e)| {
            let world = worlds[s]
                .as_ref()
                .ok_or_else(|| EvalError::Failed(format!("{}: not loaded", config.scenes[s])))?;
            let seed = episode_seed(config.seed, s, e);
            let out = outbound(world, &config.run, seed)?;
            // One changed world per job: every method comes back to the same changes.
            let changed = homing_world(world, &out, &config.run)?;
            let (home_in, changes) = match &changed {
                Some((w, c)) => (w, c.as_slice()),
                None => (world, &[][..]),
            };
            let mut results = Vec::with_capacity(config.methods.len());
            for &m in &config.methods {
                let fail = |err: tlo2m_nav::NavError| HomingError {
                    scene: world.scene.name.clone(),
                    seed,
                    failure: err.into(),
                };
                let mut judge = judge_for(m, &config.run).map_err(fail)?;
                let judge = judge.as_mut().map(|j| j as &mut dyn tlo2m_nav::PlaceJudge);
                let (mut r, _) = run_method(home_in, &out, m, &config.run, judge)?;
                r.scene_index = s;
                r.episode = e;
                r.changes = changes.to_vec();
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
    let methods = summarize(&config.methods, &episodes);
    Ok(BenchReport { config: config.clone(), methods, episodes })
}

/// Runs episode `episode` of scene `scene_index` of a benchmark again with one method (the same
/// seeds, so the same episode), returning its memory too: for the figures.
pub fn rerun_episode(
    config: &BenchConfig,
    scene_index: usize,
    episode: usize,
    method: Method,
) -> Result<(EpisodeResult, tlo2m_nav::Memory), EvalError> {
    let name = config.scenes.get(scene_index).cloned().unwrap_or_default();
    let world = World::load(&name)?;
    let seed = episode_seed(config.seed, scene_index, episode);
    let out = outbound(&world, &config.run, seed)?;
    let mut judge = judge_for(method, &config.run).map_err(|e| HomingError {
        scene: name.clone(),
        seed,
        failure: e.into(),
    })?;
    let judge = judge.as_mut().map(|j| j as &mut dyn tlo2m_nav::PlaceJudge);
    let (mut r, memory, _) =
        in_homing_world(&world, &out, &config.run, |w| run_method(w, &out, method, &config.run, judge))?;
    r.scene_index = scene_index;
    r.episode = episode;
    Ok((r, memory))
}
