"""The bindings' overhead per homing step: the TLO2M agent homed through tlo2m.HomingEnv from
Python, against the same loop in Rust (HomingEnv.home_in_rust: every step's view rendered and
handed to the agent, nothing leaving Rust), on the same episodes in one process, alternating.

    python3 python/benchmarks/overhead.py [episodes] [scene]

Prints one JSON object: the steps, seconds per step of each loop and their ratio (the issue's
target: at most 1.2), and the agent's own share (Homer.act from Python against the agent's time
in the Rust loop)."""

import json
import sys
import time

import tlo2m

episodes = int(sys.argv[1]) if len(sys.argv) > 1 else 10
scene = tlo2m.Scene.load(sys.argv[2] if len(sys.argv) > 2 else "house:test/0")
env = tlo2m.HomingEnv(scene)

py_s = rust_s = py_agent_s = rust_agent_s = 0.0
steps = 0
def python_loop(seed):
    obs = env.reset(seed)
    homer = tlo2m.Homer(env.memory)
    bumped, agent = False, 0.0
    t0 = time.perf_counter()
    while not env.done:
        t = time.perf_counter()
        action = homer.act(obs, bumped)
        agent += time.perf_counter() - t
        obs, bumped = env.step(action)
    return {"seconds": time.perf_counter() - t0, "agent_seconds": agent, "steps": env.steps}


for k in range(episodes):
    seed = tlo2m.episode_seed(0, 0, k)
    # Alternate which loop goes first, so that neither always finds the caches warm.
    if k % 2:
        mine, reference = python_loop(seed), env.home_in_rust(seed)
    else:
        reference, mine = env.home_in_rust(seed), python_loop(seed)
    rust_s += reference["seconds"]
    rust_agent_s += reference["agent_seconds"]
    py_s += mine["seconds"]
    py_agent_s += mine["agent_seconds"]
    if mine["steps"] != reference["steps"]:
        raise SystemExit(f"episode {k}: {mine['steps']} steps from Python, {reference['steps']} in Rust")
    steps += mine["steps"]

print(json.dumps({
    "scene": scene.name,
    "episodes": episodes,
    "steps": steps,
    "python_ms_per_step": 1e3 * py_s / steps,
    "rust_ms_per_step": 1e3 * rust_s / steps,
    "ratio": py_s / rust_s,
    "python_agent_ms_per_step": 1e3 * py_agent_s / steps,
    "rust_agent_ms_per_step": 1e3 * rust_agent_s / steps,
    "agent_ratio": py_agent_s / rust_agent_s,
}, indent=1))
