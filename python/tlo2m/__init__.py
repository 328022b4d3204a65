"""tlo2m from Python: the simulator, the memory, the homing agent and the benchmark.

A robot walks out, keeps a sparse topological memory of object occupancy maps (the TLO2M of
Yoo & Oh, "Localizability-based Topological Local Object Occupancy Map for Homing Navigation"),
and comes home along it::

    import tlo2m
    scene = tlo2m.Scene.load("house:test/0")
    env = tlo2m.HomingEnv(scene)                 # the simulator side of one homing episode
    obs = env.reset(seed=tlo2m.episode_seed(0, 0, 0))
    agent = tlo2m.Homer(env.memory)              # the TLO2M agent: it reads the memory only
    bumped = False
    while not env.done:
        action = agent.act(obs, bumped)
        obs, bumped = env.step(action)
    success, spl = env.score(agent.stop_reason in tlo2m.CLAIMS_HOME)

Everything here is the Rust library's (``tlo2m._native``); ``tlo2m.gym`` wraps the episode as a
Gymnasium environment and ``tlo2m.rerun`` logs one to the Rerun viewer.
"""

from ._native import (
    CLASS_COLORS,
    CLASSES,
    MAP_FORMAT_VERSION,
    METHODS,
    Episode,
    Homer,
    HomingEnv,
    Memory,
    MemoryBuilder,
    Robot,
    Scene,
    bench,
    compose,
    episode_seed,
)

#: Actions by name, in the order of ``tlo2m.gym``'s discrete action space.
ACTIONS = ("stop", "move_forward", "turn_left", "turn_right")

#: The stop reasons that claim "I am home" (the others, ``lost`` and ``budget``, give up).
CLAIMS_HOME = frozenset({"home", "home_by_dead_reckoning", "replayed"})

__all__ = [
    "ACTIONS",
    "CLAIMS_HOME",
    "CLASS_COLORS",
    "CLASSES",
    "MAP_FORMAT_VERSION",
    "METHODS",
    "Episode",
    "Homer",
    "HomingEnv",
    "Memory",
    "MemoryBuilder",
    "Robot",
    "Scene",
    "bench",
    "compose",
    "episode_seed",
]
