//! `tlo2m perf`: the kernels timed on a fixed seeded workload, so that runs and machines
//! compare. Every speed figure of the project is a ratio against a reference timed in the same
//! run (the binary BVH, `house:test/0`'s render, the FFT floor), since the host's speed moves.

use crate::EvalError;
use serde::Serialize;
use std::path::PathBuf;
use tlo2m_core::{Rng, Se2};
use tlo2m_mapping::{FeatureMode, O2m, O2mConfig, PanoramaView};
use tlo2m_matching::{FftFloor, MatchConfig, Matcher};
use tlo2m_sim::{BinaryBvh, Bvh, Frame, NavGrid, NavGridConfig, RenderConfig, Renderer, load_scene};

mod homing;
mod kernel;
mod learned;
mod machine;

use homing::homing_kernels;
pub use kernel::Kernel;
use kernel::{median_min, time};
use learned::learned_kernels;
pub use machine::{Machine, machine};

/// The workload of a timing run.
#[derive(Clone, Debug)]
pub struct PerfConfig {
    /// Scene of the workload.
    pub scene: String,
    /// Panoramas rendered (at seeded navigable poses).
    pub renders: usize,
    /// φ's weights (its inference is timed when the file exists).
    pub phi: PathBuf,
    /// ψ's weights (its inference is timed when the file exists).
    pub psi: PathBuf,
}

impl Default for PerfConfig {
    fn default() -> Self {
        Self {
            scene: HOUSE_SCENE.into(),
            renders: 50,
            phi: tlo2m_learn::DEFAULT_PHI_PATH.into(),
            psi: tlo2m_learn::DEFAULT_PSI_PATH.into(),
        }
    }
}

/// Another crate's error as an [`EvalError`] (each has a variant of its own).
trait OrFail<T> {
    fn or_fail(self) -> Result<T, EvalError>;
}

impl<T, E: Into<EvalError>> OrFail<T> for Result<T, E> {
    fn or_fail(self) -> Result<T, EvalError> {
        self.map_err(Into::into)
    }
}

/// `tlo2m perf`'s report: every kernel's times and the ratios that stay when the host's speed moves.
#[derive(Clone, Debug, Serialize)]
pub struct PerfReport {
    /// The tool that made it.
    pub tool: &'static str,
    /// tlo2m's version.
    pub version: &'static str,
    /// The workload's scene.
    pub scene: String,
    /// Its triangles.
    pub triangles: usize,
    /// The host.
    pub machine: Machine,
    /// Every kernel timed.
    pub kernels: Vec<Kernel>,
    /// Rays per second of one thread in `render_panorama`.
    pub render_rays_per_s_1_thread: f64,
    /// Median render time through the binary traversal over the wide one's, same run and poses.
    pub render_speedup_over_binary_bvh: f64,
    /// Pixels whose range, class, instance or colour differ between the two traversals' renders.
    pub render_pixels_differing_from_binary_bvh: usize,
    /// For another scene: the median render over `house:test/0`'s (`render_panorama_house_test_0`,
    /// timed pose by pose in the same loop), the figure that stays when the host's speed moves.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub render_over_house_test_0: Option<f64>,
    /// Prepared matches per second on one thread.
    pub matches_per_s_1_thread_prepared: f64,
    /// Matches from scratch per second on one thread.
    pub matches_per_s_1_thread_from_scratch: f64,
    /// Real 2-D FFTs of one timed match (`Matcher::transforms`), median over the pairs.
    pub match_transforms_prepared_median: f64,
    /// As `match_transforms_prepared_median`, from scratch.
    pub match_transforms_from_scratch_median: f64,
    /// Median match time over median transforms × `fft2d_floor`'s median (the floor of a dense
    /// transform; sparse forward transforms cost less): a figure that moves less between hosts
    /// than the times do.
    pub match_prepared_over_floor: f64,
    /// As `match_prepared_over_floor`, for matches from scratch.
    pub match_from_scratch_over_floor: f64,
    /// Channels (occupancy included) non-empty in both maps of the timed matches, mean and most:
    /// the matcher correlates only these, so they set a match's cost.
    pub match_shared_channels_mean: f64,
    /// (see `match_shared_channels_mean`)
    pub match_shared_channels_max: usize,
    /// The `.tlo2m` file of the homing episode timed in `homing_agent_step`.
    pub tlo2m_map: MapSize,
}

/// Size of a map file.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct MapSize {
    /// Nodes of the memory.
    pub nodes: usize,
    /// Bytes of the `.tlo2m` file.
    pub file_bytes: usize,
    /// `file_bytes / nodes`.
    pub bytes_per_node: usize,
}

/// The procedural house against which other scenes' renders are timed.
pub const HOUSE_SCENE: &str = "house:test/0";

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

/// Times the kernels on `config`'s workload: BVH build, one 64 × 256 panorama render on one
/// thread (also through the binary BVH traversal it replaced, interleaved pose by pose, and for
/// another scene `house:test/0`'s render in the same loop), the navigability grid, the O2M of one
/// panorama, one full map match (prepared and from scratch) over the floor of its FFTs, φ and ψ
/// per panorama and one eq. 1 pair score, and the homing agent's compute per step.
pub fn run_perf(a: &PerfConfig) -> Result<PerfReport, EvalError> {
    if a.renders < 2 {
        return Err(EvalError::Invalid(format!(
            "{} renders: expected at least 2 (the matches pair consecutive panoramas)",
            a.renders
        )));
    }
    let scene = load_scene(&a.scene).or_fail()?;
    let renders = a.renders;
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
        nav = Some(n.or_fail()?);
    }
    let Some(nav) = nav else { return Err(EvalError::Failed("no navigability grid was built".into())) };
    let config = RenderConfig::default();
    let renderer = Renderer::new(&scene, &bvh, config);
    let poses = seeded_poses(&nav, renders);
    // Another scene's renders are also timed against the procedural house's, pose by pose.
    let house = if a.scene == HOUSE_SCENE {
        None
    } else {
        let scene = load_scene(HOUSE_SCENE).or_fail()?;
        let bvh = Bvh::build(&scene);
        let nav = NavGrid::build(&scene, &bvh, NavGridConfig::default()).or_fail()?;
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
        .collect::<Result<Vec<_>, _>>()
        .or_fail()?;
    // Each map is kept (the matches below use them), so each build also writes its planes into
    // memory the process has not touched before and pays for those pages.
    let mut o2m_times = Vec::new();
    let mut maps = Vec::new();
    for view in &views {
        let (m, ms) = time(|| O2m::from_panorama(o2m_config, view));
        o2m_times.push(ms);
        maps.push(m.or_fail()?);
    }
    // The same builds with the previous map dropped first, as a long-running agent drops its
    // per-step query maps: the allocator hands the freed, already touched memory back.
    let mut recycled_times = Vec::new();
    for view in &views {
        let (m, ms) = time(|| O2m::from_panorama(o2m_config, view));
        recycled_times.push(ms);
        drop(m.or_fail()?);
    }
    // One full match (36 rotations, every translation, refinement) between the maps of
    // consecutive seeded poses.
    let mut matcher = Matcher::new(o2m_config.grid, MatchConfig::default()).or_fail()?;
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
        let prepared = matcher.prepare(&r, &pair[0].weights).or_fail()?;
        let before = matcher.transforms();
        prepared_times.push(time(|| matcher.match_prepared(&q, &prepared)).1);
        prepared_transforms.push((matcher.transforms() - before) as f64);
    }
    // The floor under those: the bare rustfft transforms of one real 2-D FFT of the matcher's
    // size, times the transforms a match did.
    let mut floor = FftFloor::new(o2m_config.grid, &MatchConfig::default());
    floor.run();
    let floor_times: Vec<f64> = (0..FLOOR_RUNS).map(|_| time(|| floor.run()).1).collect();
    let learned = learned_kernels(a, &frames)?;
    let (homing, map_size) = homing_kernels(a)?;
    let (om, omin) = median_min(o2m_times);
    let (rm, rmin) = median_min(recycled_times);
    let (sm, smin) = median_min(scratch_times);
    let (pm, pmin) = median_min(prepared_times);
    let (fm, fmin) = median_min(floor_times);
    let (st, _) = median_min(scratch_transforms);
    let (pt, _) = median_min(prepared_transforms);
    let (bm, bmin) = median_min(builds);
    let (nm, nmin) = median_min(navs);
    let report = PerfReport {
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
    Ok(report)
}
