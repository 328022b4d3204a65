//! The homing agent's compute per step, and the bytes per node of its map file.

use super::kernel::{Kernel, median_min, time};
use super::{MapSize, OrFail, PerfConfig};
use crate::EvalError;
use crate::homing::{HomingRunConfig, build_memory, judge_for, outbound};
use tlo2m_nav::{Method, PlaceJudge, homer_for};

/// One homing episode of `tlo2m` (seed 1 in the workload's scene) on one thread: the agent's
/// compute per homing step (observation in, action out: O2M, matching, planning; not the
/// simulator's rendering), and the map file's bytes per node.
pub(super) fn homing_kernels(a: &PerfConfig) -> Result<(Vec<Kernel>, MapSize), EvalError> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().or_fail()?;
    pool.install(|| -> Result<(Vec<Kernel>, MapSize), EvalError> {
        let world = tlo2m_sim::World::load(&a.scene).or_fail()?;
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
        let bytes = memory.to_bytes().or_fail()?.len();
        let end = *out.episode.poses.last().ok_or_else(|| EvalError::Failed("empty episode".into()))?;
        let mut agent = tlo2m_sim::Agent::new(&world.nav, end, config.episode.noise, 7).or_fail()?;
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
