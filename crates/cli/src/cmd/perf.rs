//! `tlo2m perf`: times the kernels on a fixed seeded workload, so that runs and machines compare.

use anyhow::Result;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;
use tlo2m_core::{Rng, Se2};
use tlo2m_mapping::{FeatureMode, O2m, O2mConfig, PanoramaView};
use tlo2m_matching::{MatchConfig, Matcher};
use tlo2m_sim::{Bvh, NavGrid, NavGridConfig, RenderConfig, Renderer, load_scene};

/// Time the kernels: BVH build, one 64 × 256 panorama render on one thread and rays per second,
/// the navigability grid, the O2M of one panorama, and one full map match (prepared and from
/// scratch) with matches per second; medians over repeated runs on `house:test/0`.
///
/// Example: tlo2m perf --json perf.json
#[derive(clap::Args)]
pub struct Args {
    /// Also write the JSON report (always printed on stdout) to this file.
    #[arg(long, value_name = "FILE", num_args = 0..=1, default_missing_value = "-")]
    json: Option<PathBuf>,
    /// Scene of the workload.
    #[arg(long, default_value = "house:test/0")]
    scene: String,
    /// Panoramas rendered (at seeded navigable poses).
    #[arg(long, default_value_t = 50)]
    renders: usize,
}

/// One timed kernel.
#[derive(Serialize)]
struct Kernel {
    name: &'static str,
    median_ms: f64,
    min_ms: f64,
    runs: usize,
    threads: usize,
    note: String,
}

#[derive(Serialize)]
struct Report {
    tool: &'static str,
    version: &'static str,
    scene: String,
    triangles: usize,
    machine: Machine,
    kernels: Vec<Kernel>,
    render_rays_per_s_1_thread: f64,
    matches_per_s_1_thread_prepared: f64,
    matches_per_s_1_thread_from_scratch: f64,
}

#[derive(Serialize)]
struct Machine {
    cpu: String,
    logical_cores: usize,
    rayon_threads: usize,
}

fn median_min(mut xs: Vec<f64>) -> (f64, f64) {
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    let med = if n % 2 == 1 { xs[n / 2] } else { 0.5 * (xs[n / 2 - 1] + xs[n / 2]) };
    (med, xs[0])
}

fn time<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t = Instant::now();
    let out = f();
    (out, t.elapsed().as_secs_f64() * 1e3)
}

fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into())
}

pub fn run(a: Args) -> Result<()> {
    let scene = load_scene(&a.scene)?;
    let renders = a.renders.max(1);
    let mut builds = Vec::new();
    let mut bvh = None;
    for _ in 0..5 {
        let (b, ms) = time(|| Bvh::build(&scene));
        builds.push(ms);
        bvh = Some(b);
    }
    let bvh = bvh.unwrap_or_else(|| Bvh::build(&scene));
    let mut navs = Vec::new();
    let mut nav = None;
    for _ in 0..3 {
        let (n, ms) = time(|| NavGrid::build(&scene, &bvh, NavGridConfig::default()));
        navs.push(ms);
        nav = Some(n?);
    }
    let Some(nav) = nav else { anyhow::bail!("no navigability grid was built") };
    let config = RenderConfig::default();
    let renderer = Renderer::new(&scene, &bvh, config);
    let mut rng = Rng::new(0x9E3F);
    let poses: Vec<Se2> = (0..renders)
        .map(|_| {
            let (x, z) = nav.random_navigable_point(&mut rng);
            Se2::new(x, z, rng.uniform(-std::f64::consts::PI, std::f64::consts::PI))
        })
        .collect();
    // One warm-up render, then the timed ones on this thread.
    let _ = renderer.render_serial(&poses[0], 0);
    let times: Vec<f64> = poses.iter().map(|p| time(|| renderer.render_serial(p, 0)).1).collect();
    let (render_med, render_min) = median_min(times);
    let rays = (config.camera.width * config.camera.height) as f64;
    let threads = rayon::current_num_threads();
    // O2M from one panorama (depth and classes of the rendered frames, oracle masks).
    let frames: Vec<_> = poses.iter().take(20).map(|p| renderer.render_serial(p, 0)).collect();
    let o2m_config = O2mConfig::default();
    let mut o2m_times = Vec::new();
    let mut maps = Vec::new();
    for f in &frames {
        let view = PanoramaView::new(&f.depth_m, &f.class_id, config.camera, config.camera_height_m)?;
        let (m, ms) = time(|| O2m::from_panorama(o2m_config, &view));
        o2m_times.push(ms);
        maps.push(m?);
    }
    // One full match (36 rotations, every translation, refinement) between maps of nearby poses.
    let mut matcher = Matcher::new(o2m_config.grid, MatchConfig::default())?;
    let feats: Vec<_> = maps.iter().map(|m| m.matching_channels(FeatureMode::Full)).collect();
    let mut scratch_times = Vec::new();
    let mut prepared_times = Vec::new();
    for pair in feats.windows(2) {
        let (r, q) = (pair[0].channel_slices(), pair[1].channel_slices());
        scratch_times.push(time(|| matcher.match_maps(&r, &q, &pair[0].weights)).1);
        let prepared = matcher.prepare(&r, &pair[0].weights)?;
        prepared_times.push(time(|| matcher.match_prepared(&q, &prepared)).1);
    }
    let (om, omin) = median_min(o2m_times);
    let (sm, smin) = median_min(scratch_times);
    let (pm, pmin) = median_min(prepared_times);
    let (bm, bmin) = median_min(builds);
    let (nm, nmin) = median_min(navs);
    let report = Report {
        tool: "tlo2m perf",
        version: env!("CARGO_PKG_VERSION"),
        scene: a.scene.clone(),
        triangles: scene.triangles.len(),
        machine: Machine {
            cpu: cpu_model(),
            logical_cores: std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
            rayon_threads: threads,
        },
        kernels: vec![
            Kernel {
                name: "bvh_build",
                median_ms: bm,
                min_ms: bmin,
                runs: 5,
                threads: 1,
                note: "binned SAH over all triangles".into(),
            },
            Kernel {
                name: "render_panorama",
                median_ms: render_med,
                min_ms: render_min,
                runs: renders,
                threads: 1,
                note: format!(
                    "{} × {} RGB-D-semantic, seeded navigable poses",
                    config.camera.height, config.camera.width
                ),
            },
            Kernel {
                name: "o2m_from_panorama",
                median_ms: om,
                min_ms: omin,
                runs: frames.len(),
                threads: 1,
                note: "1 + 14 channels, 128 × 128 cells of 5 cm, from a 64 × 256 panorama".into(),
            },
            Kernel {
                name: "match_prepared",
                median_ms: pm,
                min_ms: pmin,
                runs: feats.len().saturating_sub(1),
                threads: 1,
                note: "query against a reference whose rotation-stack spectra are precomputed (homing)"
                    .into(),
            },
            Kernel {
                name: "match_from_scratch",
                median_ms: sm,
                min_ms: smin,
                runs: feats.len().saturating_sub(1),
                threads: 1,
                note: "36 rotations, all translations, refinement; both maps 15 channels 128 × 128".into(),
            },
            Kernel {
                name: "nav_grid_build",
                median_ms: nm,
                min_ms: nmin,
                runs: 3,
                threads,
                note: format!("{} m cells, floor rays in parallel", nav.spec().cell_m),
            },
        ],
        render_rays_per_s_1_thread: rays / (render_med / 1e3),
        matches_per_s_1_thread_prepared: 1e3 / pm,
        matches_per_s_1_thread_from_scratch: 1e3 / sm,
    };
    let text = serde_json::to_string_pretty(&report)?;
    println!("{text}");
    if let Some(path) = a.json.as_ref().filter(|p| p.as_os_str() != "-") {
        tlo2m_sequence::write_atomically(path, text.as_bytes())?;
    }
    Ok(())
}
