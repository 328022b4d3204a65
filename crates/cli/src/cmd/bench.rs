//! `tlo2m bench`: the homing benchmark (paper Table I) on held-out scenes, its sweeps, and the
//! merging of shards run apart. The runs, tables and figures are [`tlo2m_eval::bench`]'s.

use crate::args::{EpisodeArgs, MethodArg, unit_interval};
use crate::util::{parse_scenes, progress, write_json};
use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use tlo2m_eval::bench::{
    BenchConfig, BenchReport, Shard, SweepSpec, merge_dirs, run_bench, run_sweep, table, write_figures,
    write_outputs,
};
use tlo2m_eval::homing::HomingRunConfig;
use tlo2m_nav::Method;
use tlo2m_sim::EpisodeConfig;

/// Run the homing benchmark: seeded outbound episodes in each scene, every method homing on
/// each, and a Table-I-style table (success at 0.36 m, SPL, path length, sparsity, …).
///
/// Examples:
///   tlo2m bench --out out/bench                      (12 test houses × 10 episodes, 4 methods)
///   tlo2m bench --sweep length --out out/sweep-length
///   tlo2m bench --full --shard 3/8 --out out/shard3   (then: tlo2m bench merge out/shard*)
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    #[command(subcommand)]
    sub: Option<Sub>,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(clap::Subcommand)]
enum Sub {
    /// Merge the output folders of the shards of one benchmark (`--shard I/N`) into the tables
    /// and files of a single run.
    ///
    /// Example: tlo2m bench merge out/shard0 out/shard1 out/shard2 --out out/bench
    Merge {
        /// The shards' `--out` folders (each with config.json and episodes.jsonl).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output folder for the merged results.json, episodes.jsonl, config.json and figures.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write the merged results.json here as well.
        #[arg(long)]
        json: Option<PathBuf>,
    },
}

#[derive(clap::Args)]
struct RunArgs {
    /// `test`, `train`, `sh3d` (Sweet Home 3D's example homes), a folder of scene files (.obj,
    /// .gltf, .glb, .sh3d), or a comma-separated list of scene names or files.
    #[arg(long, default_value = "test")]
    scenes: String,
    /// Episodes per scene (default 10; 2 per sweep point with --sweep; 100 with --full).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    episodes: Option<u64>,
    /// 100 episodes per scene (the paper's scale).
    #[arg(long, conflicts_with = "episodes")]
    full: bool,
    /// Comma-separated methods (default: the four of Table I).
    #[arg(long, value_enum, value_delimiter = ',')]
    methods: Vec<MethodArg>,
    #[command(flatten)]
    episode: EpisodeArgs,
    /// Base seed of the episodes.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Do not use the shipped φ and ψ: methods that ask for them select nodes by distance.
    #[arg(long)]
    no_models: bool,
    /// `th_dist`: least dead-reckoned distance between nodes, metres.
    #[arg(long, value_parser = crate::args::non_negative)]
    th_dist: Option<f64>,
    /// `th_sim`: ψ opens a node where the similarity to the last node falls below this.
    #[arg(long, value_parser = unit_interval)]
    th_sim: Option<f32>,
    /// Integrate observations at their dead-reckoned poses, as the paper does, instead of
    /// registering each against the node being grown first (see docs/benchmark.md).
    #[arg(long)]
    no_registration: bool,
    /// Run only shard I of N (`I/N`, 0-based): jobs (scene, episode) whose index is I mod N.
    #[arg(long)]
    shard: Option<Shard>,
    /// Sweep beyond the paper: `length` (outbound walks of 20–200 actions) or `noise`
    /// (actuation-noise multiplier 0–2), or chosen points (`length=160,200`); a table, and with
    /// --out sweep.json, episodes.jsonl (each line tagged with its `sweep_value`) and a plot.
    #[arg(long, conflicts_with = "shard")]
    sweep: Option<SweepSpec>,
    /// Worker threads (default: every core).
    #[arg(long)]
    threads: Option<usize>,
    /// Output folder: results.json, episodes.jsonl, config.json and figures (PNG).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write results.json (or sweep.json) here as well.
    #[arg(long)]
    json: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    match a.sub {
        Some(Sub::Merge { dirs, out, json }) => run_merge(&dirs, out.as_deref(), json.as_deref()),
        None => {
            let a = a.run;
            match &a.sweep {
                None => run_one(&a),
                Some(spec) => run_sweep_cmd(&a, spec),
            }
        }
    }
}

fn config_from(a: &RunArgs, default_episodes: usize) -> Result<BenchConfig> {
    let episodes = if a.full { 100 } else { a.episodes.map_or(default_episodes, |e| e as usize) };
    let methods =
        if a.methods.is_empty() { Method::TABLE.to_vec() } else { a.methods.iter().map(|m| m.0).collect() };
    let mut config = BenchConfig {
        scenes: parse_scenes(&a.scenes)?,
        episodes_per_scene: episodes,
        methods,
        seed: a.seed,
        run: HomingRunConfig {
            episode: EpisodeConfig { noise: a.episode.noise(), ..Default::default() },
            detector: a.episode.detector(),
            use_models: !a.no_models,
            ..Default::default()
        },
        shard: a.shard.unwrap_or_default(),
    };
    let sel = &mut config.run.memory.selection;
    if let Some(t) = a.th_dist {
        sel.th_dist_m = t;
    }
    if let Some(t) = a.th_sim {
        sel.th_sim = t;
    }
    if a.no_registration {
        config.run.memory.registration.enabled = false;
    }
    Ok(config)
}

fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        pool = pool.num_threads(t.max(1));
    }
    pool.build().context("cannot start the worker threads")
}

fn run_one(a: &RunArgs) -> Result<()> {
    let config = config_from(a, 10)?;
    let pool = pool(a.threads)?;
    let total = tlo2m_eval::bench::jobs(&config).len();
    if total == 0 {
        bail!(
            "shard {} of {} jobs holds none",
            config.shard,
            config.scenes.len() * config.episodes_per_scene
        );
    }
    let pb = progress(total as u64, "episodes");
    let t0 = std::time::Instant::now();
    let report = pool.install(|| run_bench(&config, &|d, _| pb.set_position(d as u64)))?;
    pb.finish_and_clear();
    let wall_s = t0.elapsed().as_secs_f64();
    print!("{}", table(&report));
    println!(
        "{} episodes × {} methods in {} scenes{}, {:.0} s wall on {} threads",
        total,
        config.methods.len(),
        config.scenes.len(),
        if config.shard.is_whole() { String::new() } else { format!(" (shard {})", config.shard) },
        wall_s,
        pool.current_num_threads()
    );
    let results = report.results(serde_json::json!({
        "wall_s": wall_s,
        "threads": pool.current_num_threads(),
    }));
    println!("digest {}", results["digest"].as_str().unwrap_or("?"));
    write_run(&report, &results, a.out.as_deref(), a.json.as_deref(), Some(&pool))
}

/// Writes a run's folder and figures, and its results.json where `--json` says.
fn write_run(
    report: &BenchReport,
    results: &serde_json::Value,
    out: Option<&Path>,
    json: Option<&Path>,
    pool: Option<&rayon::ThreadPool>,
) -> Result<()> {
    if let Some(dir) = out {
        write_outputs(dir, report, results)?;
        match pool {
            Some(pool) => pool.install(|| write_figures(dir, report))?,
            None => write_figures(dir, report)?,
        }
        println!("wrote {}", dir.display());
    }
    if let Some(path) = json {
        write_json(path, results)?;
    }
    Ok(())
}

fn run_merge(dirs: &[PathBuf], out: Option<&Path>, json: Option<&Path>) -> Result<()> {
    let merged = merge_dirs(dirs)?;
    let report = &merged.report;
    print!("{}", table(report));
    let results = report
        .results(serde_json::json!({ "wall_s_sum_of_shards": merged.wall_s_sum, "shards": dirs.len() }));
    println!(
        "{} shards merged: {} episodes × {} methods; digest {}",
        dirs.len(),
        report.config.scenes.len() * report.config.episodes_per_scene,
        report.config.methods.len(),
        results["digest"].as_str().unwrap_or("?")
    );
    write_run(report, &results, out, json, None)
}

fn run_sweep_cmd(a: &RunArgs, spec: &SweepSpec) -> Result<()> {
    let base = config_from(a, 2)?;
    let pool = pool(a.threads)?;
    let total = base.scenes.len() * base.episodes_per_scene * spec.points.len();
    let pb = progress(total as u64, "episodes");
    let t0 = std::time::Instant::now();
    let sweep = pool.install(|| run_sweep(&base, spec, &|d, _| pb.set_position(d as u64)))?;
    pb.finish_and_clear();
    let wall_s = t0.elapsed().as_secs_f64();
    print!("{}", sweep.table());
    println!("{:.0} s wall on {} threads", wall_s, pool.current_num_threads());
    let json =
        sweep.to_json(serde_json::json!({ "wall_s": wall_s, "threads": pool.current_num_threads() }))?;
    if let Some(dir) = &a.out {
        sweep.write(dir, &json)?;
        println!("wrote {}", dir.display());
    }
    if let Some(path) = &a.json {
        write_json(path, &json)?;
    }
    Ok(())
}
