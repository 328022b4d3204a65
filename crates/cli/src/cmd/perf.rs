//! `tlo2m perf`: times the kernels on a fixed seeded workload, so that runs and machines compare.

use anyhow::Result;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;
use tlo2m_core::{Rng, Se2};
use tlo2m_mapping::{FeatureMode, O2m, O2mConfig, PanoramaView};
use tlo2m_matching::{FftFloor, MatchConfig, Matcher};
use tlo2m_sim::{BinaryBvh, Bvh, Frame, NavGrid, NavGridConfig, RenderConfig, Renderer, load_scene};

/// Time the kernels: BVH build, one 64 × 256 panorama render on one thread and rays per second
/// (also through the binary BVH traversal it replaced, interleaved pose by pose, with the ratio,
/// and for another scene `house:test/0`'s render in the same loop, with the ratio),
/// the navigability grid, the O2M of one panorama (kept, and built into recycled memory), one
/// full map match (prepared and from scratch) with matches per second and over the floor of its
/// FFTs, φ and ψ per panorama and one eq. 1 pair score, and the homing agent's compute per step
/// with the map file's bytes per node (one `tlo2m` episode); medians over repeated runs on
/// `house:test/0`.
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
    /// φ's weights (its inference is timed when the file exists).
    #[arg(long, default_value = tlo2m_learn::DEFAULT_PHI_PATH)]
    phi: PathBuf,
    /// ψ's weights (its inference is timed when the file exists).
    #[arg(long, default_value = tlo2m_learn::DEFAULT_PSI_PATH)]
    psi: PathBuf,
}

/// One timed kernel.
#[derive(Serialize)]
struct Kernel {
    name: &'static str,
    median_ms: f64,
    min_ms: f64,
    runs: usize,
    threads: usize,
    /// Mean and largest time, for kernels whose runs are unlike each other (a homing step
    /// may follow its plan or build, match and plan anew).
    #[serde(skip_serializing_if = "Option::is_none")]
    mean_ms: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    max_ms: Option<f64>,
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
    /// Median render time through the binary traversal over the wide one's, same run and poses.
    render_speedup_over_binary_bvh: f64,
    /// Pixels whose range, class, instance or colour differ between the two traversals' renders.
    render_pixels_differing_from_binary_bvh: usize,
    /// For another scene: the median render over `house:test/0`'s (`render_panorama_house_test_0`,
    /// timed pose by pose in the same loop), the figure that stays when the host's speed moves.
    #[serde(skip_serializing_if = "Option::is_none")]
    render_over_house_test_0: Option<f64>,
    matches_per_s_1_thread_prepared: f64,
    matches_per_s_1_thread_from_scratch: f64,
    /// Real 2-D FFTs of one timed match (`Matcher::transforms`), median over the pairs.
    match_transforms_prepared_median: f64,
    match_transforms_from_scratch_median: f64,
    /// Median match time over median transforms × `fft2d_floor`'s median (the floor of a dense
    /// transform; sparse forward transforms cost less): a figure that moves less between hosts
    /// than the times do.
    match_prepared_over_floor: f64,
    match_from_scratch_over_floor: f64,
    /// Channels (occupancy included) non-empty in both maps of the timed matches, mean and most:
    /// the matcher correlates only these, so they set a match's cost.
    match_shared_channels_mean: f64,
    match_shared_channels_max: usize,
    /// The `.tlo2m` file of the homing episode timed in `homing_agent_step`.
    tlo2m_map: MapSize,
}

/// Size of a map file.
#[derive(Serialize)]
struct MapSize {
    nodes: usize,
    file_bytes: usize,
    bytes_per_node: usize,
}

#[derive(Serialize)]
struct Machine {
    cpu: String,
    /// `cpu family` and `model` of /proc/cpuinfo: one model name ("AMD EPYC" on a cloud host)
    /// covers several generations whose speeds differ by up to 2× on these kernels.
    cpu_family: Option<u32>,
    cpu_model_number: Option<u32>,
    /// The largest cache level's size as sysfs gives it (e.g. "32768K"); the big homes' trees
    /// fit in some and not in others.
    last_level_cache: Option<String>,
    logical_cores: usize,
    rayon_threads: usize,
}

/// The procedural house of issue 2's render target, against which other scenes' renders are timed.
const HOUSE_SCENE: &str = "house:test/0";

/// `n` seeded navigable poses with uniform headings: the render workload of a scene.
fn seeded_poses(nav: &NavGrid, n: usize) -> Vec<Se2> {
    let mut rng = Rng::new(0x9E3F);
    (0..n)
        .map(|_| {
            let (x, z) = nav.random_navigable_point(&mut rng);
            Se2::new(x, z, rng.uniform(-std::f64::consts::PI, std::f64::consts::PI))
        })
        .collect()
}

/// Runs of [`FftFloor::run`] timed by `tlo2m perf`.
const FLOOR_RUNS: usize = 200;

fn median_min(mut xs: Vec<f64>) -> (f64, f64) {
    xs.sort_by(f64::total_cmp);
    let n = xs.len();
    let med = if n % 2 == 1 { xs[n / 2] } else { 0.5 * (xs[n / 2 - 1] + xs[n / 2]) };
    (med, xs[0])
}

/// Pixels of two renders of one pose that differ in range (bit for bit), class, instance or colour.
fn differing_pixels(a: &Frame, b: &Frame) -> usize {
    (0..a.depth_m.len().min(b.depth_m.len()))
        .filter(|&i| {
            a.depth_m[i].to_bits() != b.depth_m[i].to_bits()
                || a.class_id[i] != b.class_id[i]
                || a.instance[i] != b.instance[i]
                || a.rgb[3 * i..3 * i + 3] != b.rgb[3 * i..3 * i + 3]
        })
        .count()
        + a.depth_m.len().abs_diff(b.depth_m.len())
}

fn time<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t = Instant::now();
    let out = f();
    (out, t.elapsed().as_secs_f64() * 1e3)
}

/// φ and ψ inference per panorama and one eq. 1 pair score, each on one thread.
fn learned_kernels(a: &Args, frames: &[tlo2m_sim::Frame]) -> Result<Vec<Kernel>> {
    let observations: Vec<tlo2m_sequence::Observation> = frames
        .iter()
        .map(|f| tlo2m_sequence::Observation {
            width: f.width,
            height: f.height,
            rgb: f.rgb.clone(),
            depth_m: f.depth_m.clone(),
            semantic: f.class_id.clone(),
        })
        .collect();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let mut out = Vec::new();
    if a.phi.exists() {
        let phi = tlo2m_learn::Phi::load(&a.phi)?;
        let times: Result<Vec<f64>> = pool.install(|| {
            let _ = phi.localizability(&observations[0])?;
            observations.iter().map(|o| Ok(time(|| phi.localizability(o)).1)).collect()
        });
        let (m, min) = median_min(times?);
        out.push(Kernel {
            name: "phi_localizability",
            median_ms: m,
            min_ms: min,
            runs: observations.len(),
            threads: 1,
            mean_ms: None,
            max_ms: None,
            note: format!("φ on one 64 × 256 panorama ({})", a.phi.display()),
        });
    }
    if a.psi.exists() {
        let psi = tlo2m_learn::Psi::load(&a.psi)?;
        let times: Result<Vec<f64>> = pool.install(|| {
            let _ = psi.embed(&observations[0])?;
            observations.iter().map(|o| Ok(time(|| psi.embed(o)).1)).collect()
        });
        let (m, min) = median_min(times?);
        out.push(Kernel {
            name: "psi_embed",
            median_ms: m,
            min_ms: min,
            runs: observations.len(),
            threads: 1,
            mean_ms: None,
            max_ms: None,
            note: format!("ψ embedding of one 64 × 256 panorama ({})", a.psi.display()),
        });
    }
    // Eq. 1's pair score: 12 rotations, 64 × 64 cells of 10 cm, 16 cells of padding.
    let scoring = tlo2m_eval::dataset::ScoringConfig::default();
    let grid = tlo2m_core::LocalGrid::new(scoring.cells, scoring.cells, scoring.cell_m);
    let config = RenderConfig::default();
    let mut scorer = tlo2m_matching::BatchScorer::new(grid, &scoring.matcher())?;
    let mut spectra = Vec::new();
    let mut rotated = None;
    for f in frames {
        let view = PanoramaView::new(&f.depth_m, &f.class_id, config.camera, config.camera_height_m)?;
        let feats = O2m::from_panorama(scoring.o2m(), &view)?.matching_channels(FeatureMode::Full);
        spectra.push(scorer.spectrum(&feats.channel_slices(), &feats.weights)?);
        if rotated.is_none() {
            rotated = Some(scorer.rotated(&feats.channel_slices(), &feats.weights)?);
        }
    }
    if let Some(rotated) = rotated {
        let queries: Vec<_> = spectra.iter().collect();
        let mut scores = vec![0.0; queries.len()];
        let mut times = Vec::new();
        for _ in 0..5 {
            let (r, ms) = time(|| scorer.peak_scores(&rotated, &queries, &mut scores));
            r?;
            times.push(ms / queries.len() as f64);
        }
        let (m, min) = median_min(times);
        out.push(Kernel {
            name: "eq1_pair_score",
            median_ms: m,
            min_ms: min,
            runs: 5 * queries.len(),
            threads: 1,
            mean_ms: None,
            max_ms: None,
            note: "peak score of one pair for eq. 1: 12 rotations, 64 × 64 cells of 10 cm, padding 16".into(),
        });
    }
    Ok(out)
}

/// One homing episode of `tlo2m` (seed 1 in the workload's scene) on one thread: the agent's
/// compute per homing step (observation in, action out: O2M, matching, planning; not the
/// simulator's rendering), and the map file's bytes per node.
fn homing_kernels(a: &Args) -> Result<(Vec<Kernel>, MapSize)> {
    use tlo2m_eval::homing::{HomingRunConfig, build_memory, judge_for, outbound};
    use tlo2m_nav::{Method, PlaceJudge, homer_for};
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    pool.install(|| -> Result<(Vec<Kernel>, MapSize)> {
        let world = tlo2m_sim::World::load(&a.scene)?;
        let config = HomingRunConfig::default();
        let out = outbound(&world, &config, 1)?;
        let observer = tlo2m_sim::Observer::new(&world, config.render, config.detector.clone());
        let mut judge = judge_for(Method::Tlo2m, &config)?;
        let memory = build_memory(
            &out,
            Method::Tlo2m,
            &config.memory,
            observer.camera_info(),
            judge.as_mut().map(|j| j as &mut dyn PlaceJudge),
        )?;
        let bytes = memory.to_bytes().map_err(anyhow::Error::msg)?.len();
        let end = *out.episode.poses.last().ok_or_else(|| anyhow::anyhow!("empty episode"))?;
        let mut agent = tlo2m_sim::Agent::new(&world.nav, end, config.episode.noise, 7)?;
        let mut homer = homer_for(&memory, &config.homing)?;
        let mut times = Vec::new();
        let mut bumped = false;
        for k in 0..3 * memory.outbound_actions() {
            let (obs, _) = observer.observe(&agent.pose(), k as u64);
            let (action, ms) = time(|| homer.act(&obs, bumped));
            times.push(ms);
            let action = action?;
            if action == tlo2m_core::Action::Stop {
                break;
            }
            bumped = agent.step(action).collided;
        }
        let steps = times.len();
        let (m, min) = median_min(times.clone());
        let max = times.iter().copied().fold(0.0, f64::max);
        let mean = times.iter().sum::<f64>() / steps.max(1) as f64;
        let nodes = memory.nodes.len().max(1);
        let map = MapSize { nodes: memory.nodes.len(), file_bytes: bytes, bytes_per_node: bytes / nodes };
        Ok((
            vec![Kernel {
                name: "homing_agent_step",
                median_ms: m,
                min_ms: min,
                runs: steps,
                threads: 1,
                mean_ms: Some(mean),
                max_ms: Some(max),
                note: "tlo2m agent, one homing episode (seed 1): observation in, action out; most \
                       steps follow the plan, one in a few builds an O2M, matches and re-plans"
                    .into(),
            }],
            map,
        ))
    })
}

/// The value of the first `key : value` line of /proc/cpuinfo whose key is `key`.
fn cpuinfo_field(key: &str) -> Option<String> {
    let info = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    info.lines().find_map(|l| {
        let (k, v) = l.split_once(':')?;
        (k.trim() == key).then(|| v.trim().to_string())
    })
}

/// Size of CPU 0's highest-level cache, from sysfs.
fn last_level_cache() -> Option<String> {
    let dir = std::path::Path::new("/sys/devices/system/cpu/cpu0/cache");
    let mut best: Option<(u32, String)> = None;
    for entry in std::fs::read_dir(dir).ok()?.flatten() {
        let read = |f: &str| std::fs::read_to_string(entry.path().join(f)).ok().map(|s| s.trim().to_string());
        if let (Some(level), Some(size)) = (read("level").and_then(|l| l.parse().ok()), read("size"))
            && best.as_ref().is_none_or(|(b, _)| level > *b)
        {
            best = Some((level, size));
        }
    }
    best.map(|(_, size)| size)
}

fn machine(threads: usize) -> Machine {
    Machine {
        cpu: cpuinfo_field("model name").unwrap_or_else(|| "unknown".into()),
        cpu_family: cpuinfo_field("cpu family").and_then(|v| v.parse().ok()),
        cpu_model_number: cpuinfo_field("model").and_then(|v| v.parse().ok()),
        last_level_cache: last_level_cache(),
        logical_cores: std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
        rayon_threads: threads,
    }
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
    let poses = seeded_poses(&nav, renders);
    // Another scene's renders are also timed against the procedural house's, pose by pose.
    let house = if a.scene == HOUSE_SCENE {
        None
    } else {
        let scene = load_scene(HOUSE_SCENE)?;
        let bvh = Bvh::build(&scene);
        let nav = NavGrid::build(&scene, &bvh, NavGridConfig::default())?;
        let poses = seeded_poses(&nav, renders);
        Some((scene, bvh, poses))
    };
    let house_renderer = house.as_ref().map(|(scene, bvh, poses)| (Renderer::new(scene, bvh, config), poses));
    // The binary traversal that the wide BVH replaced, timed on the same poses, alternating with
    // the wide one so that both see the same load on shared cores.
    let binary = BinaryBvh::build(&scene);
    let reference = Renderer::new(&scene, &binary, config);
    // One warm-up render each, then the timed ones on this thread.
    let _ = renderer.render_serial(&poses[0], 0);
    let _ = reference.render_serial(&poses[0], 0);
    if let Some((r, p)) = &house_renderer {
        let _ = r.render_serial(&p[0], 0);
    }
    let mut times = Vec::with_capacity(renders);
    let mut reference_times = Vec::with_capacity(renders);
    let mut house_times = Vec::with_capacity(renders);
    let mut differing = 0;
    for (i, p) in poses.iter().enumerate() {
        let (frame, ms) = time(|| renderer.render_serial(p, 0));
        times.push(ms);
        let (expected, ms) = time(|| reference.render_serial(p, 0));
        reference_times.push(ms);
        differing += differing_pixels(&frame, &expected);
        if let Some((r, house_poses)) = &house_renderer {
            house_times.push(time(|| r.render_serial(&house_poses[i], 0)).1);
        }
    }
    let (render_med, render_min) = median_min(times);
    let (reference_med, reference_min) = median_min(reference_times);
    let house_render = (!house_times.is_empty()).then(|| median_min(house_times));
    let rays = (config.camera.width * config.camera.height) as f64;
    let threads = rayon::current_num_threads();
    // O2M from one panorama (depth and classes of the rendered frames, oracle masks).
    let frames: Vec<_> = poses.iter().take(20).map(|p| renderer.render_serial(p, 0)).collect();
    let o2m_config = O2mConfig::default();
    let views = frames
        .iter()
        .map(|f| PanoramaView::new(&f.depth_m, &f.class_id, config.camera, config.camera_height_m))
        .collect::<Result<Vec<_>, _>>()?;
    // Each map is kept (the matches below use them), so each build also writes its planes into
    // memory the process has not touched before and pays for those pages.
    let mut o2m_times = Vec::new();
    let mut maps = Vec::new();
    for view in &views {
        let (m, ms) = time(|| O2m::from_panorama(o2m_config, view));
        o2m_times.push(ms);
        maps.push(m?);
    }
    // The same builds with the previous map dropped first, as a long-running agent drops its
    // per-step query maps: the allocator hands the freed, already touched memory back.
    let mut recycled_times = Vec::new();
    for view in &views {
        let (m, ms) = time(|| O2m::from_panorama(o2m_config, view));
        recycled_times.push(ms);
        drop(m?);
    }
    // One full match (36 rotations, every translation, refinement) between the maps of
    // consecutive seeded poses.
    let mut matcher = Matcher::new(o2m_config.grid, MatchConfig::default())?;
    let feats: Vec<_> = maps.iter().map(|m| m.matching_channels(FeatureMode::Full)).collect();
    let mut scratch_times = Vec::new();
    let mut prepared_times = Vec::new();
    let (mut scratch_transforms, mut prepared_transforms) = (Vec::new(), Vec::new());
    let mut shared_channels = Vec::new();
    for pair in feats.windows(2) {
        let (r, q) = (pair[0].channel_slices(), pair[1].channel_slices());
        let non_empty = |plane: &[f32]| plane.iter().any(|&v| v != 0.0);
        shared_channels.push(
            r.iter()
                .zip(&q)
                .zip(&pair[0].weights)
                .filter(|((a, b), w)| **w != 0.0 && non_empty(a) && non_empty(b))
                .count(),
        );
        let before = matcher.transforms();
        scratch_times.push(time(|| matcher.match_maps(&r, &q, &pair[0].weights)).1);
        scratch_transforms.push((matcher.transforms() - before) as f64);
        let prepared = matcher.prepare(&r, &pair[0].weights)?;
        let before = matcher.transforms();
        prepared_times.push(time(|| matcher.match_prepared(&q, &prepared)).1);
        prepared_transforms.push((matcher.transforms() - before) as f64);
    }
    // The floor under those: the bare rustfft transforms of one real 2-D FFT of the matcher's
    // size, times the transforms a match did.
    let mut floor = FftFloor::new(o2m_config.grid, &MatchConfig::default());
    floor.run();
    let floor_times: Vec<f64> = (0..FLOOR_RUNS).map(|_| time(|| floor.run()).1).collect();
    let learned = learned_kernels(&a, &frames)?;
    let (homing, map_size) = homing_kernels(&a)?;
    let (om, omin) = median_min(o2m_times);
    let (rm, rmin) = median_min(recycled_times);
    let (sm, smin) = median_min(scratch_times);
    let (pm, pmin) = median_min(prepared_times);
    let (fm, fmin) = median_min(floor_times);
    let (st, _) = median_min(scratch_transforms);
    let (pt, _) = median_min(prepared_transforms);
    let (bm, bmin) = median_min(builds);
    let (nm, nmin) = median_min(navs);
    let report = Report {
        tool: "tlo2m perf",
        version: env!("CARGO_PKG_VERSION"),
        scene: a.scene.clone(),
        triangles: scene.triangles.len(),
        machine: machine(threads),
        kernels: vec![
            Kernel {
                name: "bvh_build",
                median_ms: bm,
                min_ms: bmin,
                runs: 5,
                threads: 1,
                mean_ms: None,
                max_ms: None,
                note: "binned SAH over all triangles".into(),
            },
            Kernel {
                name: "render_panorama",
                median_ms: render_med,
                min_ms: render_min,
                runs: renders,
                threads: 1,
                mean_ms: None,
                max_ms: None,
                note: format!(
                    "{} × {} RGB-D-semantic, seeded navigable poses",
                    config.camera.height, config.camera.width
                ),
            },
            Kernel {
                name: "render_panorama_binary_bvh",
                median_ms: reference_med,
                min_ms: reference_min,
                runs: renders,
                threads: 1,
                mean_ms: None,
                max_ms: None,
                note: "render_panorama through the binary BVH traversal (the reference), same poses".into(),
            },
        ]
        .into_iter()
        .chain(house_render.map(|(median_ms, min_ms)| {
            Kernel {
                name: "render_panorama_house_test_0",
                median_ms,
                min_ms,
                runs: renders,
                threads: 1,
                mean_ms: None,
                max_ms: None,
                note:
                    "render_panorama of house:test/0 at its own seeded poses, alternating with this scene's"
                        .into(),
            }
        }))
        .chain([
            Kernel {
                name: "o2m_from_panorama",
                median_ms: om,
                min_ms: omin,
                runs: frames.len(),
                threads: 1,
                mean_ms: None,
                max_ms: None,
                note: "1 + 14 channels, 128 × 128 cells of 5 cm, from a 64 × 256 panorama; each map \
                       kept, so each build also pays for fresh memory pages"
                    .into(),
            },
            Kernel {
                name: "o2m_from_panorama_recycled",
                median_ms: rm,
                min_ms: rmin,
                runs: views.len(),
                threads: 1,
                mean_ms: None,
                max_ms: None,
                note: "o2m_from_panorama with the previous map dropped first (memory the allocator \
                       hands back)"
                    .into(),
            },
            Kernel {
                name: "match_prepared",
                median_ms: pm,
                min_ms: pmin,
                runs: feats.len().saturating_sub(1),
                threads: 1,
                mean_ms: None,
                max_ms: None,
                note: "query against a reference whose rotation-stack spectra are precomputed (homing)"
                    .into(),
            },
            Kernel {
                name: "match_from_scratch",
                median_ms: sm,
                min_ms: smin,
                runs: feats.len().saturating_sub(1),
                threads: 1,
                mean_ms: None,
                max_ms: None,
                note: "36 rotations, all translations, refinement; both maps 15 channels 128 × 128".into(),
            },
            Kernel {
                name: "fft2d_floor",
                median_ms: fm,
                min_ms: fmin,
                runs: FLOOR_RUNS,
                threads: 1,
                mean_ms: None,
                max_ms: None,
                note: "the bare rustfft transforms of one dense real 2-D FFT of the matcher's size \
                       (FftFloor), the yardstick of match_*_over_floor"
                    .into(),
            },
            Kernel {
                name: "nav_grid_build",
                median_ms: nm,
                min_ms: nmin,
                runs: 3,
                threads,
                mean_ms: None,
                max_ms: None,
                note: format!("{} m cells, floor rays in parallel", nav.spec().cell_m),
            },
        ])
        .chain(learned)
        .chain(homing)
        .collect(),
        tlo2m_map: map_size,
        render_rays_per_s_1_thread: rays / (render_med / 1e3),
        render_speedup_over_binary_bvh: reference_med / render_med,
        render_pixels_differing_from_binary_bvh: differing,
        render_over_house_test_0: house_render.map(|(med, _)| render_med / med),
        match_shared_channels_mean: shared_channels.iter().sum::<usize>() as f64
            / shared_channels.len().max(1) as f64,
        match_shared_channels_max: shared_channels.iter().copied().max().unwrap_or(0),
        matches_per_s_1_thread_prepared: 1e3 / pm,
        matches_per_s_1_thread_from_scratch: 1e3 / sm,
        match_transforms_prepared_median: pt,
        match_transforms_from_scratch_median: st,
        match_prepared_over_floor: pm / (pt * fm),
        match_from_scratch_over_floor: sm / (st * fm),
    };
    let text = serde_json::to_string_pretty(&report)?;
    println!("{text}");
    if let Some(path) = a.json.as_ref().filter(|p| p.as_os_str() != "-") {
        tlo2m_sequence::write_atomically(path, text.as_bytes())?;
    }
    Ok(())
}
