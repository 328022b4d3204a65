//! `tlo2m bench`: the homing benchmark (paper Table I) on held-out scenes.

use crate::cmd::home::parse_method;
use crate::util::{create_dir, parse_detector, parse_noise, parse_scenes, progress, write_json};
use anyhow::{Context, Result, bail};
use std::io::Write;
use std::path::PathBuf;
use tlo2m_eval::bench::{BenchConfig, BenchReport, run_bench};
use tlo2m_eval::homing::HomingRunConfig;
use tlo2m_nav::Method;
use tlo2m_sim::EpisodeConfig;

/// Run the homing benchmark: seeded outbound episodes in each scene, every method homing on
/// each, and a Table-I-style table (success at 0.36 m, SPL, path length, sparsity, …).
///
/// Example: tlo2m bench --scenes test --episodes 10 --out out/bench
#[derive(clap::Args)]
pub struct Args {
    /// `test`, `train`, or a comma-separated list of scene names or files.
    #[arg(long, default_value = "test")]
    scenes: String,
    /// Episodes per scene.
    #[arg(long, default_value_t = 10)]
    episodes: usize,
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
    /// Worker threads (default: every core).
    #[arg(long)]
    threads: Option<usize>,
    /// Output folder: results.json, episodes.jsonl, config.json.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write results.json here as well.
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
    if a.episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    let mut config = BenchConfig {
        scenes: parse_scenes(&a.scenes)?,
        episodes_per_scene: a.episodes,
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
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = a.threads {
        pool = pool.num_threads(t.max(1));
    }
    let pool = pool.build().context("cannot start the worker threads")?;
    let total = config.scenes.len() * config.episodes_per_scene;
    let pb = progress(total as u64, "episodes");
    let t0 = std::time::Instant::now();
    let report = pool.install(|| run_bench(&config, &|d, _| pb.set_position(d as u64)))?;
    pb.finish_and_clear();
    let wall_s = t0.elapsed().as_secs_f64();
    print_table(&report);
    println!(
        "{} episodes × {} methods in {} scenes, {:.0} s wall",
        total,
        config.methods.len(),
        config.scenes.len(),
        wall_s
    );
    let results = serde_json::json!({
        "config": report.config,
        "methods": report.methods,
        "timing": { "wall_s": wall_s },
    });
    if let Some(dir) = &a.out {
        create_dir(dir)?;
        write_json(&dir.join("results.json"), &results)?;
        write_json(&dir.join("config.json"), &report.config)?;
        let mut lines = Vec::new();
        for e in &report.episodes {
            serde_json::to_writer(&mut lines, e)?;
            lines.write_all(b"\n")?;
        }
        tlo2m_sequence::write_atomically(&dir.join("episodes.jsonl"), &lines)?;
        println!("wrote {}", dir.display());
    }
    if let Some(path) = &a.json {
        write_json(path, &results)?;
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
