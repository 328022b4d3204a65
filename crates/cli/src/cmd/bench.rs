//! `tlo2m bench`: the homing benchmark (paper Table I) on held-out scenes, its sweeps, and the
//! merging of shards run apart.

use crate::cmd::home::parse_method;
use crate::plot::{Chart, Series};
use crate::util::{create_dir, parse_detector, parse_noise, parse_scenes, progress, write_json};
use anyhow::{Context, Result, bail};
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use tlo2m_eval::bench::{BenchConfig, BenchReport, MethodSummary, Shard, merge, rerun_episode, run_bench};
use tlo2m_eval::homing::{EpisodeResult, HomingRunConfig};
use tlo2m_nav::Method;
use tlo2m_sequence::write_png_rgb8;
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
    #[arg(long)]
    episodes: Option<usize>,
    /// 100 episodes per scene (the paper's scale).
    #[arg(long, conflicts_with = "episodes")]
    full: bool,
    /// Comma-separated methods (default: the four of Table I).
    #[arg(long)]
    methods: Option<String>,
    /// Actuation noise model: `rpf` or `locobot`.
    #[arg(long, default_value = "rpf")]
    noise: String,
    /// Noise multiplier (0 = noise-free).
    #[arg(long, default_value_t = 1.0)]
    noise_multiplier: f64,
    /// Object masks: `default` (detector model) or `oracle`.
    #[arg(long, default_value = "default")]
    detector: String,
    /// Base seed of the episodes.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Do not use the shipped φ and ψ: methods that ask for them select nodes by distance.
    #[arg(long)]
    no_models: bool,
    /// `th_dist`: least dead-reckoned distance between nodes, metres.
    #[arg(long)]
    th_dist: Option<f64>,
    /// `th_sim`: ψ opens a node where the similarity to the last node falls below this.
    #[arg(long)]
    th_sim: Option<f32>,
    /// Integrate observations at their dead-reckoned poses, as the paper does, instead of
    /// registering each against the node being grown first (see the README).
    #[arg(long)]
    no_registration: bool,
    /// Run only shard I of N (`I/N`, 0-based): jobs (scene, episode) whose index is I mod N.
    #[arg(long)]
    shard: Option<String>,
    /// Sweep beyond the paper: `length` (outbound walks of 20–200 actions) or `noise`
    /// (actuation-noise multiplier 0–2), or chosen points (`length=160,200`); a table, and with
    /// --out sweep.json, episodes.jsonl (each line tagged with its `sweep_value`) and a plot.
    #[arg(long, conflicts_with = "shard")]
    sweep: Option<String>,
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

fn parse_methods(s: Option<&str>) -> Result<Vec<Method>> {
    match s {
        None => Ok(Method::TABLE.to_vec()),
        Some(s) => s.split(',').map(|m| parse_method(m.trim())).collect(),
    }
}

pub fn run(a: Args) -> Result<()> {
    match a.sub {
        Some(Sub::Merge { dirs, out, json }) => run_merge(&dirs, out.as_deref(), json.as_deref()),
        None => {
            let a = a.run;
            match a.sweep.as_deref() {
                None => run_one(&a),
                Some(spec) => run_sweep(&a, spec),
            }
        }
    }
}

fn config_from(a: &RunArgs, default_episodes: usize) -> Result<BenchConfig> {
    let episodes = if a.full { 100 } else { a.episodes.unwrap_or(default_episodes) };
    if episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    let mut config = BenchConfig {
        scenes: parse_scenes(&a.scenes)?,
        episodes_per_scene: episodes,
        methods: parse_methods(a.methods.as_deref())?,
        seed: a.seed,
        run: HomingRunConfig {
            episode: EpisodeConfig {
                noise: parse_noise(&a.noise, a.noise_multiplier)?,
                ..Default::default()
            },
            detector: parse_detector(&a.detector)?,
            use_models: !a.no_models,
            ..Default::default()
        },
        shard: match &a.shard {
            Some(s) => Shard::parse(s).map_err(|e| anyhow::anyhow!("--{e}"))?,
            None => Shard::default(),
        },
    };
    let sel = &mut config.run.memory.selection;
    if let Some(t) = a.th_dist {
        if !(t.is_finite() && t >= 0.0) {
            bail!("--th-dist {t}: expected a distance ≥ 0");
        }
        sel.th_dist_m = t;
    }
    if let Some(t) = a.th_sim {
        if !(0.0..=1.0).contains(&t) {
            bail!("--th-sim {t}: expected a similarity in [0, 1]");
        }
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
    print_table(&report);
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
    if let Some(dir) = &a.out {
        write_outputs(dir, &report, &results)?;
        pool.install(|| write_figures(dir, &report))?;
        println!("wrote {}", dir.display());
    }
    if let Some(path) = &a.json {
        write_json(path, &results)?;
    }
    Ok(())
}

fn write_outputs(dir: &Path, report: &BenchReport, results: &serde_json::Value) -> Result<()> {
    create_dir(dir)?;
    write_json(&dir.join("results.json"), results)?;
    write_json(&dir.join("config.json"), &report.config)?;
    let mut lines = Vec::new();
    for e in &report.episodes {
        serde_json::to_writer(&mut lines, e)?;
        lines.write_all(b"\n")?;
    }
    tlo2m_sequence::write_atomically(&dir.join("episodes.jsonl"), &lines)?;
    Ok(())
}

fn write_png(path: &Path, img: &tlo2m_mapping::MapImage) -> Result<()> {
    write_png_rgb8(path, img.width, img.height, &img.rgb)?;
    Ok(())
}

/// The figures: success against outbound length, the final-distance distribution per method,
/// and the Fig. 1-style map of the first episode of the map-making method last in the table.
fn write_figures(dir: &Path, report: &BenchReport) -> Result<()> {
    let methods: Vec<&Method> = report.config.methods.iter().collect();
    let of = |m: &Method| -> Vec<&EpisodeResult> {
        report.episodes.iter().filter(|e| e.method == m.name()).collect()
    };
    // Success against outbound length, in bins of 10 actions.
    let lo = report.episodes.iter().map(|e| e.outbound_actions).min().unwrap_or(0) / 10 * 10;
    let hi = report.episodes.iter().map(|e| e.outbound_actions).max().unwrap_or(0) / 10 * 10 + 10;
    let series = methods
        .iter()
        .map(|m| {
            let eps = of(m);
            let points = (lo..hi)
                .step_by(10)
                .filter_map(|b| {
                    let bin: Vec<_> =
                        eps.iter().filter(|e| (b..b + 10).contains(&e.outbound_actions)).collect();
                    let s = bin.iter().filter(|e| e.success).count() as f64;
                    (!bin.is_empty()).then(|| (b as f64 + 5.0, s / bin.len() as f64))
                })
                .collect();
            Series { name: m.name().to_string(), points, markers: true }
        })
        .collect();
    let chart = Chart {
        title: "success against outbound length".into(),
        x_label: "outbound actions (bins of 10)".into(),
        y_label: "success (stop within 0.36 m)".into(),
        x: (lo as f64, hi as f64),
        y: (0.0, 1.0),
        series,
        x_marks: vec![],
    };
    write_png(&dir.join("success_vs_length.png"), &chart.draw())?;
    // Final distance: the fraction of episodes ending within d, for d up to 3 m.
    let series = methods
        .iter()
        .map(|m| {
            let mut d: Vec<f64> =
                of(m).iter().map(|e| if e.stopped { e.final_distance_m } else { f64::INFINITY }).collect();
            d.sort_by(f64::total_cmp);
            let n = d.len().max(1) as f64;
            let points = (0..=300)
                .map(|k| {
                    let x = k as f64 * 0.01;
                    (x, d.iter().filter(|&&v| v <= x).count() as f64 / n)
                })
                .collect();
            Series { name: m.name().to_string(), points, markers: false }
        })
        .collect();
    let chart = Chart {
        title: "final distance to the start".into(),
        x_label: "distance d, m (episodes without stop count as never)".into(),
        y_label: "fraction stopped within d".into(),
        x: (0.0, 3.0),
        y: (0.0, 1.0),
        series,
        x_marks: vec![(0.36, "0.36 m".into())],
    };
    write_png(&dir.join("final_distance.png"), &chart.draw())?;
    // One episode's map.
    let Some(&m) = methods.iter().rev().find(|m| **m != &Method::ReverseReplay) else {
        return Ok(());
    };
    let Some(&(s, e)) = tlo2m_eval::bench::jobs(&report.config).first() else {
        return Ok(());
    };
    let (_, memory) = rerun_episode(&report.config, s, e, *m)?;
    if let Some(img) = crate::cmd::map::memory_image(&memory, 2)? {
        write_png(&dir.join("map_episode.png"), &img)?;
    }
    Ok(())
}

/// Reads one shard's output folder.
fn read_shard(dir: &Path) -> Result<BenchReport> {
    let path = dir.join("config.json");
    let bytes = std::fs::read(&path).with_context(|| format!("cannot read {}", path.display()))?;
    let config: BenchConfig = serde_json::from_slice(&bytes)
        .with_context(|| format!("{}: not a bench configuration", path.display()))?;
    let path = dir.join("episodes.jsonl");
    let file = std::fs::File::open(&path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut episodes = Vec::new();
    for (k, line) in std::io::BufReader::new(file).lines().enumerate() {
        let line = line.with_context(|| format!("cannot read {}", path.display()))?;
        if line.trim().is_empty() {
            continue;
        }
        let e: EpisodeResult = serde_json::from_str(&line)
            .with_context(|| format!("{}: line {}: not an episode result", path.display(), k + 1))?;
        episodes.push(e);
    }
    let methods = tlo2m_eval::bench::summarize(&config.methods, &episodes);
    Ok(BenchReport { config, methods, episodes })
}

fn run_merge(dirs: &[PathBuf], out: Option<&Path>, json: Option<&Path>) -> Result<()> {
    let mut parts = Vec::with_capacity(dirs.len());
    let mut wall_s = 0.0;
    for d in dirs {
        parts.push(read_shard(d)?);
        let timing = std::fs::read(d.join("results.json"))
            .ok()
            .and_then(|b| serde_json::from_slice::<serde_json::Value>(&b).ok())
            .and_then(|v| v["timing"]["wall_s"].as_f64());
        wall_s += timing.unwrap_or(0.0);
    }
    let report = merge(parts).context("cannot merge the shards")?;
    print_table(&report);
    let results = report.results(serde_json::json!({ "wall_s_sum_of_shards": wall_s, "shards": dirs.len() }));
    println!(
        "{} shards merged: {} episodes × {} methods; digest {}",
        dirs.len(),
        report.config.scenes.len() * report.config.episodes_per_scene,
        report.config.methods.len(),
        results["digest"].as_str().unwrap_or("?")
    );
    if let Some(dir) = out {
        write_outputs(dir, &report, &results)?;
        write_figures(dir, &report)?;
        println!("wrote {}", dir.display());
    }
    if let Some(path) = json {
        write_json(path, &results)?;
    }
    Ok(())
}

/// A sweep's kind and points: `length` (outbound actions 20–200), `noise` (multipliers 0–2), or
/// either with its own points (`length=120,200`, `noise=0.5`).
fn sweep_points(spec: &str) -> Result<(&str, Vec<f64>)> {
    let (kind, values) = match spec.split_once('=') {
        Some((k, v)) => (k, Some(v)),
        None => (spec, None),
    };
    let default = match kind {
        "length" => vec![20.0, 40.0, 80.0, 120.0, 160.0, 200.0],
        "noise" => vec![0.0, 0.5, 1.0, 1.5, 2.0],
        _ => {
            bail!("--sweep {spec:?}: expected `length` or `noise`, optionally with points (`length=120,200`)")
        }
    };
    let Some(values) = values else { return Ok((kind, default)) };
    let mut points = Vec::new();
    for v in values.split(',') {
        let x: f64 =
            v.trim().parse().map_err(|_| anyhow::anyhow!("--sweep {spec:?}: {v:?} is not a number"))?;
        let ok = match kind {
            "length" => x.fract() == 0.0 && (10.0..=2000.0).contains(&x),
            _ => (0.0..=10.0).contains(&x),
        };
        if !ok {
            bail!(
                "--sweep {spec:?}: {v} is out of range ({})",
                if kind == "length" { "whole actions, 10–2000" } else { "multipliers 0–10" }
            );
        }
        points.push(x);
    }
    Ok((kind, points))
}

/// The configuration of one sweep point.
fn at_point(base: &BenchConfig, kind: &str, value: f64) -> BenchConfig {
    let mut c = base.clone();
    let ep = &mut c.run.episode;
    if kind == "length" {
        // Walks of `value` ± 10 % actions, chained over several goals when one is not far enough.
        let n = value as usize;
        let tol = (n / 10).max(3);
        ep.min_actions = n - tol;
        ep.max_actions = n + tol;
        ep.mean_actions = n;
        ep.length_tolerance = tol;
        ep.multi_leg = true;
    } else {
        ep.noise.multiplier = value;
    }
    c
}

fn run_sweep(a: &RunArgs, spec: &str) -> Result<()> {
    let (kind, points) = sweep_points(spec)?;
    let base = config_from(a, 2)?;
    let pool = pool(a.threads)?;
    let per_point = base.scenes.len() * base.episodes_per_scene;
    let pb = progress((per_point * points.len()) as u64, "episodes");
    let t0 = std::time::Instant::now();
    let mut rows: Vec<(f64, BenchReport)> = Vec::new();
    for (k, &v) in points.iter().enumerate() {
        let config = at_point(&base, kind, v);
        let offset = k * per_point;
        let report = pool.install(|| run_bench(&config, &|d, _| pb.set_position((offset + d) as u64)))?;
        rows.push((v, report));
    }
    pb.finish_and_clear();
    let wall_s = t0.elapsed().as_secs_f64();
    let what = if kind == "length" { "actions" } else { "noise x" };
    println!("sweep {kind}: success (SPL, sparsity) per method, {per_point} episodes per point");
    print!("{what:>8}");
    for m in &base.methods {
        print!(" {:>24}", m.name());
    }
    println!();
    for (v, r) in &rows {
        print!("{v:>8}");
        for m in &base.methods {
            match r.methods.get(m.name()) {
                Some(s) => print!(" {:>24}", format!("{:.3} ({:.3}, {:.3})", s.success, s.spl, s.sparsity)),
                None => print!(" {:>24}", "-"),
            }
        }
        println!();
    }
    println!("{:.0} s wall on {} threads", wall_s, pool.current_num_threads());
    let json_points: Vec<serde_json::Value> = rows
        .iter()
        .map(|(v, r)| {
            let methods: std::collections::BTreeMap<&String, &MethodSummary> = r.methods.iter().collect();
            serde_json::json!({ "value": v, "episode": r.config.run.episode, "methods": methods })
        })
        .collect();
    let mut base_json = serde_json::to_value(&base)?;
    base_json["sweep"] = serde_json::json!({ "kind": kind, "values": points });
    let sweep = serde_json::json!({
        "config": base_json,
        "points": json_points,
        "timing": { "wall_s": wall_s, "threads": pool.current_num_threads() },
    });
    if let Some(dir) = &a.out {
        create_dir(dir)?;
        write_json(&dir.join("sweep.json"), &sweep)?;
        // Every episode of every point, tagged with its point, for looking into the failures.
        let mut lines = Vec::new();
        for (v, r) in &rows {
            for e in &r.episodes {
                let mut line = serde_json::to_value(e)?;
                line["sweep_value"] = serde_json::json!(v);
                serde_json::to_writer(&mut lines, &line)?;
                lines.write_all(b"\n")?;
            }
        }
        tlo2m_sequence::write_atomically(&dir.join("episodes.jsonl"), &lines)?;
        let series = base
            .methods
            .iter()
            .map(|m| Series {
                name: m.name().to_string(),
                points: rows
                    .iter()
                    .filter_map(|(v, r)| r.methods.get(m.name()).map(|s| (*v, s.success)))
                    .collect(),
                markers: true,
            })
            .collect();
        let (lo, hi) = (points[0], points[points.len() - 1]);
        let chart = Chart {
            title: format!(
                "success against {}",
                if kind == "length" { "outbound length" } else { "actuation noise" }
            ),
            x_label: if kind == "length" { "outbound actions".into() } else { "noise multiplier".into() },
            y_label: "success (stop within 0.36 m)".into(),
            x: (lo, hi),
            y: (0.0, 1.0),
            series,
            x_marks: vec![],
        };
        write_png(&dir.join(format!("sweep_{kind}.png")), &chart.draw())?;
        println!("wrote {}", dir.display());
    }
    if let Some(path) = &a.json {
        write_json(path, &sweep)?;
    }
    Ok(())
}

fn print_table(r: &BenchReport) {
    println!(
        "{:<16} {:>5} {:>8} {:>6} {:>6} {:>8} {:>7} {:>7} {:>8} {:>8} {:>7} {:>6} {:>9} {:>7}",
        "method",
        "eps",
        "success",
        "SPL",
        "len",
        "sparsity",
        "s@0.2m",
        "s@1.0m",
        "dist_avg",
        "dist_med",
        "actions",
        "bumps",
        "map_bytes",
        "ms/step"
    );
    for m in &r.config.methods {
        let Some(s) = r.methods.get(m.name()) else { continue };
        println!(
            "{:<16} {:>5} {:>8.3} {:>6.3} {:>6.1} {:>8.3} {:>7.3} {:>7.3} {:>8.2} {:>8.2} {:>7.1} {:>6.1} {:>9.0} {:>7.1}",
            m.name(),
            s.episodes,
            s.success,
            s.spl,
            s.avg_path_length,
            s.sparsity,
            s.success_0_2m,
            s.success_1_0m,
            s.final_distance_m_mean,
            s.final_distance_m_median,
            s.homing_actions_mean,
            s.collisions_mean,
            s.map_bytes_mean,
            s.ms_per_step
        );
    }
}
