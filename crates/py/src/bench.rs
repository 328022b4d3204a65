//! The benchmark from Python: `bench()` runs `tlo2m bench` (the same library function, the same
//! settings from the same keywords) and returns its `results.json` as a dict.

use crate::convert::to_object;
use crate::error::{IntoPy, value};
use crate::settings;
use pyo3::prelude::*;
use std::path::PathBuf;
use tlo2m_eval::bench::{BenchConfig, Shard, run_bench, table, write_outputs};
use tlo2m_eval::faults::Faults;
use tlo2m_nav::Method;

/// Runs the homing benchmark: `episodes` seeded episodes in each scene of `scenes` (`test`,
/// `train`, `sh3d`, a folder or a comma-separated list), every method of `methods` (default:
/// `tlo2m bench`'s five) homing on each. Returns `results.json` as a dict (its `digest` is
/// `tlo2m bench`'s for the same arguments); with `out`, writes the folder `tlo2m bench --out`
/// writes (results.json, episodes.jsonl, config.json; no figures). `threads`: worker threads
/// (default: every core); the results do not depend on it. The faults are `tlo2m bench`'s flags
/// of the same names: `moved`, `removed`, `added` objects, `dropped` (a frame's probability of
/// being lost), `kidnap` (metres, degrees) and `bumper` (false: it never fires).
#[pyfunction]
#[pyo3(signature = (
    scenes = "test", episodes = 10, seed = 0, methods = None, noise = "rpf", noise_multiplier = 1.0,
    detector = "default", use_models = true, threads = None, out = None, print_table = false,
    moved = 0, removed = 0, added = 0, dropped = 0.0, kidnap = None, bumper = true,
))]
#[allow(clippy::too_many_arguments)]
pub fn bench<'py>(
    py: Python<'py>,
    scenes: &str,
    episodes: usize,
    seed: u64,
    methods: Option<Vec<String>>,
    noise: &str,
    noise_multiplier: f64,
    detector: &str,
    use_models: bool,
    threads: Option<usize>,
    out: Option<PathBuf>,
    print_table: bool,
    moved: usize,
    removed: usize,
    added: usize,
    dropped: f64,
    kidnap: Option<(f64, f64)>,
    bumper: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let methods: Vec<Method> = match methods {
        Some(names) => names.iter().map(|m| settings::method(m)).collect::<PyResult<_>>()?,
        None => Method::BENCH.to_vec(),
    };
    let mut run = settings::run_config(noise, noise_multiplier, detector, use_models)?;
    run.faults = Faults {
        changes: tlo2m_sim::SceneChanges { moved, removed, added },
        dropped,
        kidnap: kidnap.map(|(d, t)| tlo2m_sim::Kidnap { distance_m: d, turn_rad: t.to_radians() }),
        bumper_off: !bumper,
    };
    let config = BenchConfig {
        scenes: tlo2m_sim::scene_list(scenes).input()?,
        episodes_per_scene: episodes,
        methods,
        seed,
        run,
        shard: Shard::default(),
    };
    config.validate().input()?;
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(t) = threads {
        pool = pool.num_threads(t.max(1));
    }
    let pool = pool.build().map_err(|e| value(format!("cannot start the worker threads: {e}")))?;
    let (report, results) = py.detach(|| {
        let t0 = std::time::Instant::now();
        let report = pool.install(|| run_bench(&config, &|_, _| {}))?;
        let timing = serde_json::json!({ "wall_s": t0.elapsed().as_secs_f64(), "threads": pool.current_num_threads() });
        let results = report.results(timing);
        if let Some(dir) = &out {
            write_outputs(dir, &report, &results)?;
        }
        Ok::<_, tlo2m_eval::EvalError>((report, results))
    })
    .run()?;
    if print_table {
        println!("{}{}", table(&report), report.paired_notes());
    }
    to_object(py, &results)
}

/// The seed of episode `episode` of scene `scene_index` in a benchmark run with base `seed`
/// (the `seed` of each line of episodes.jsonl).
#[pyfunction]
pub fn episode_seed(seed: u64, scene_index: usize, episode: usize) -> u64 {
    tlo2m_eval::bench::episode_seed(seed, scene_index, episode)
}
