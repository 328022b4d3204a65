//! `tlo2m bench`: the homing benchmark (paper Table I) on held-out scenes, its sweeps, and the
//! merging of shards run apart. The runs, tables and figures are [`tlo2m_eval::bench`]'s.

use crate::args::{CameraArgs, EpisodeArgs, FaultArgs, MemoryArgs, Scenes};
use crate::util::{progress, write_json};
use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use tlo2m_eval::bench::{
    BenchConfig, BenchReport, FaultSpec, Shard, StudySpec, SweepSpec, merge_dirs, run_bench, run_faults,
    run_study, run_sweep, table, write_figures, write_outputs,
};
use tlo2m_nav::Method;

/// Run the homing benchmark: seeded outbound episodes in each scene, every method homing on
/// each, and a Table-I-style table (success at 0.36 m, SPL, path length, sparsity, …).
///
/// Examples:
///   tlo2m bench --out out/bench                      (12 test houses × 10 episodes, 5 methods)
///   tlo2m bench --sweep length --out out/sweep-length
///   tlo2m bench --study classes --out out/class-study   (tlo2m_no_class against tlo2m, 6 conditions)
///   tlo2m bench --faults --out out/faults            (the fault ladder: moved furniture, …)
///   tlo2m bench --moved 3 --kidnap 1,45              (one run with faults)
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
    #[arg(long, default_value = "test", value_parser = crate::args::scenes)]
    scenes: Scenes,
    /// Episodes per scene (default 10; 2 per sweep point with --sweep; 100 with --full).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    episodes: Option<u64>,
    /// 100 episodes per scene (the paper's scale).
    #[arg(long, conflicts_with = "episodes")]
    full: bool,
    /// Comma-separated methods (default: the four of Table I, then `tlo2m_bumper`: `tlo2m` homed
    /// without the safety layer, for the comparison).
    #[arg(long, value_delimiter = ',', value_parser = crate::args::method())]
    methods: Vec<Method>,
    #[command(flatten)]
    episode: EpisodeArgs,
    #[command(flatten)]
    camera: CameraArgs,
    #[command(flatten)]
    faults: FaultArgs,
    /// Base seed of the episodes.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    #[command(flatten)]
    memory: MemoryArgs,
    /// Run only shard I of N (`I/N`, 0-based): jobs (scene, episode) whose index is I mod N.
    #[arg(long)]
    shard: Option<Shard>,
    /// Sweep beyond the paper: `length` (outbound walks of 20–200 actions) or `noise`
    /// (actuation-noise multiplier 0–2), or chosen points (`length=160,200`); a table, and with
    /// --out sweep.json, episodes.jsonl (each line tagged with its `sweep_value`) and a plot.
    #[arg(long, conflicts_with = "shard")]
    sweep: Option<SweepSpec>,
    /// The class study: `classes` runs the benchmark under each condition (default, noise_x2,
    /// oracle_masks, depth_3m, camera_0_4m, no_registration) with `tlo2m_no_class` and `tlo2m`
    /// (or the first two --methods), or chosen ones (`classes=default,noise_x2`); a table of the
    /// paired tests and localisation, and with --out study.json and episodes.jsonl.
    #[arg(long, conflicts_with_all = ["shard", "sweep"])]
    study: Option<StudySpec>,
    /// The fault ladder: the benchmark under each fault (none, moved_3, removed_3, added_5,
    /// dropped_0_3, kidnap_1m_45deg, detector_off, detector_degraded, bumper_off, noise_x2),
    /// or chosen ones (`--faults none,moved_3`), every method on the same walks; a table of
    /// success, success without a bump and false stops, and with --out faults.json,
    /// episodes.jsonl and faults.png.
    #[arg(
        long = "faults",
        num_args = 0..=1,
        default_missing_value = "all",
        conflicts_with_all = ["shard", "sweep", "study"]
    )]
    faults_ladder: Option<FaultSpec>,
    /// Worker threads (default: every core).
    #[arg(long)]
    threads: Option<usize>,
    /// Output folder: results.json, episodes.jsonl, config.json and figures (PNG).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write results.json (or sweep.json, study.json) here as well.
    #[arg(long)]
    json: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    match a.sub {
        Some(Sub::Merge { dirs, out, json }) => run_merge(&dirs, out.as_deref(), json.as_deref()),
        None => {
            let a = a.run;
            match (&a.sweep, &a.study, &a.faults_ladder) {
                (Some(spec), _, _) => run_sweep_cmd(&a, spec),
                (None, Some(spec), _) => run_study_cmd(&a, spec),
                (None, None, Some(spec)) => run_faults_cmd(&a, spec),
                (None, None, None) => run_one(&a),
            }
        }
    }
}

fn config_from(a: &RunArgs, default_episodes: usize) -> BenchConfig {
    let methods = if a.methods.is_empty() { Method::BENCH.to_vec() } else { a.methods.clone() };
    let mut run = a.camera.apply(a.episode.run_config(&a.memory));
    run.faults = a.faults.faults();
    BenchConfig {
        scenes: a.scenes.0.clone(),
        episodes_per_scene: if a.full { 100 } else { a.episodes.map_or(default_episodes, |e| e as usize) },
        methods,
        seed: a.seed,
        run,
        shard: a.shard.unwrap_or_default(),
    }
}

fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        pool = pool.num_threads(t.max(1));
    }
    pool.build().context("cannot start the worker threads")
}

/// Runs `work` on `pool` with a progress count of `total` episodes; returns its value, the
/// timing fields of the results (`wall_s`, `threads`) and the same as words.
fn timed<T: Send, E: std::error::Error + Send + Sync + 'static>(
    pool: &rayon::ThreadPool,
    total: usize,
    work: impl FnOnce(&(dyn Fn(usize, usize) + Sync)) -> std::result::Result<T, E> + Send,
) -> Result<(T, serde_json::Value, String)> {
    let pb = progress(total as u64, "episodes");
    let t0 = std::time::Instant::now();
    let value = pool.install(|| work(&|d, _| pb.set_position(d as u64)))?;
    pb.finish_and_clear();
    let (wall_s, threads) = (t0.elapsed().as_secs_f64(), pool.current_num_threads());
    let words = format!("{wall_s:.0} s wall on {threads} threads");
    Ok((value, serde_json::json!({ "wall_s": wall_s, "threads": threads }), words))
}

fn run_one(a: &RunArgs) -> Result<()> {
    let config = config_from(a, 10);
    config.validate()?;
    let pool = pool(a.threads)?;
    let total = tlo2m_eval::bench::jobs(&config).len();
    if total == 0 {
        bail!(
            "shard {} of {} jobs holds none",
            config.shard,
            config.scenes.len() * config.episodes_per_scene
        );
    }
    let (report, timing, words) = timed(&pool, total, |progress| run_bench(&config, progress))?;
    print!("{}{}", table(&report), report.paired_notes());
    let shard = if config.shard.is_whole() { String::new() } else { format!(" (shard {})", config.shard) };
    let (methods, scenes) = (config.methods.len(), config.scenes.len());
    let sensor = config.run.sensor_name();
    println!("{total} episodes × {methods} methods in {scenes} scenes{shard}, {sensor} camera, {words}");
    write_run(&report, &report.results(timing), a.out.as_deref(), a.json.as_deref(), &pool)
}

/// Prints the digest, writes a run's folder and figures, and its results.json where `--json` says.
fn write_run(
    report: &BenchReport,
    results: &serde_json::Value,
    out: Option<&Path>,
    json: Option<&Path>,
    pool: &rayon::ThreadPool,
) -> Result<()> {
    println!("digest {}", results["digest"].as_str().unwrap_or("?"));
    if let Some(dir) = out {
        write_outputs(dir, report, results)?;
        pool.install(|| write_figures(dir, report))?;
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
    print!("{}{}", table(report), report.paired_notes());
    let results = report
        .results(serde_json::json!({ "wall_s_sum_of_shards": merged.wall_s_sum, "shards": dirs.len() }));
    let episodes = report.config.scenes.len() * report.config.episodes_per_scene;
    println!("{} shards merged: {episodes} episodes × {} methods", dirs.len(), report.config.methods.len());
    write_run(report, &results, out, json, &pool(None)?)
}

fn run_sweep_cmd(a: &RunArgs, spec: &SweepSpec) -> Result<()> {
    let base = config_from(a, 2);
    base.validate()?;
    let total = base.scenes.len() * base.episodes_per_scene * spec.points.len();
    let (sweep, timing, words) =
        timed(&pool(a.threads)?, total, |progress| run_sweep(&base, spec, progress))?;
    print!("{}", sweep.table());
    println!("{words}");
    let json = sweep.to_json(timing)?;
    write_folder_and_json(a, &json, |dir| sweep.write(dir, &json))
}

/// Writes a sweep's or a study's folder (by `write`) where --out says, and its JSON where
/// --json says.
fn write_folder_and_json(
    a: &RunArgs,
    json: &serde_json::Value,
    write: impl FnOnce(&Path) -> std::result::Result<(), tlo2m_eval::EvalError>,
) -> Result<()> {
    if let Some(dir) = &a.out {
        write(dir)?;
        println!("wrote {}", dir.display());
    }
    if let Some(path) = &a.json {
        write_json(path, json)?;
    }
    Ok(())
}

fn run_faults_cmd(a: &RunArgs, spec: &FaultSpec) -> Result<()> {
    let base = config_from(a, 10);
    base.validate()?;
    let total = base.scenes.len() * base.episodes_per_scene * spec.faults.len();
    let (ladder, timing, words) =
        timed(&pool(a.threads)?, total, |progress| run_faults(&base, spec, progress))?;
    print!("{}", ladder.table());
    println!("{words}");
    let json = ladder.to_json(timing)?;
    write_folder_and_json(a, &json, |dir| ladder.write(dir, &json))
}

fn run_study_cmd(a: &RunArgs, spec: &StudySpec) -> Result<()> {
    let mut base = config_from(a, 10);
    if a.methods.is_empty() {
        base.methods = vec![Method::Tlo2mNoClass, Method::Tlo2m];
    }
    base.validate()?;
    if base.methods.len() < 2 {
        bail!("a study compares two methods: give at least two (--methods a,b)");
    }
    let total = base.scenes.len() * base.episodes_per_scene * spec.conditions.len();
    let (study, timing, words) =
        timed(&pool(a.threads)?, total, |progress| run_study(&base, spec, progress))?;
    print!("{}", study.table());
    println!("{words}");
    let json = study.to_json(timing)?;
    write_folder_and_json(a, &json, |dir| study.write(dir, &json))
}
