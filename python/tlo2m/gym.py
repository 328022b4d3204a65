"""A Gymnasium environment for homing: ``tlo2m/Homing-v0``.

``reset(seed=s)`` runs the outbound walk of episode ``s`` (the expert's noisy walk, rendered as
``tlo2m bench`` renders it), builds the memory of ``method`` from what the robot saw, and returns
the first homing view; ``step(action)`` moves the robot with the protocol's actuation noise.
The episode terminates on ``STOP`` (the agent claims it is home) or ``GIVE_UP`` (it admits it is
lost), and is truncated when the action budget (3 × the outbound walk's actions) is spent.

Observations are dicts of the panorama (``rgb`` (H, W, 3) uint8, ``depth`` (H, W) float32 metres
along each ray, 0 where there is no return; ``semantic`` (H, W) uint8 class ids, 0 none and 1–14
``tlo2m.CLASSES``) and ``bumped`` (1 when the last action hit something). ``info`` after
``reset`` holds the ``memory`` (a ``tlo2m.Memory``) for the agent; the other fields of ``info``
(``distance_to_start_m``, ``success``, ``spl``) are the evaluation's ground truth, for scoring,
never for the agent. The reward is 1 on a successful stop (within 0.36 m of the start), else 0.

With the same episode seeds the TLO2M agent (:class:`TLO2MAgent`) gets the same per-episode
success here as in ``tlo2m bench``: the moves, views and scores are the benchmark's own.
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
except ImportError as e:  # pragma: no cover - the message is the point
    raise ImportError("tlo2m.gym needs gymnasium: pip install 'tlo2m[gym]' (or gymnasium)") from e

from . import CLAIMS_HOME, _native

STOP, MOVE_FORWARD, TURN_LEFT, TURN_RIGHT, GIVE_UP = range(5)
#: The native action each discrete action commands (``GIVE_UP`` stops without claiming home).
ACTION_NAMES = ("stop", "move_forward", "turn_left", "turn_right", "stop")
_ACTION_INDEX = {"stop": STOP, "move_forward": MOVE_FORWARD, "turn_left": TURN_LEFT, "turn_right": TURN_RIGHT}


class HomingEnv(gymnasium.Env):
    """Homing episodes in one scene (see the module docs)."""

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(
        self,
        scene: Any = "house:test/0",
        method: Optional[str] = "tlo2m",
        noise: str = "rpf",
        noise_multiplier: float = 1.0,
        detector: str = "default",
        use_models: bool = True,
        success_m: float = 0.36,
        render_mode: Optional[str] = None,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r}: expected None or 'rgb_array'")
        self.scene = scene if isinstance(scene, _native.Scene) else _native.Scene.load(str(scene))
        self.method = method
        self.success_m = success_m
        self.render_mode = render_mode
        self._sim = _native.HomingEnv(self.scene, method, noise, noise_multiplier, detector, use_models)
        camera = _native.Scene.camera()
        h, w = camera["equirect"]["height"], camera["equirect"]["width"]
        self.observation_space = spaces.Dict(
            {
                "rgb": spaces.Box(0, 255, (h, w, 3), np.uint8),
                "depth": spaces.Box(0.0, camera["max_depth_m"], (h, w), np.float32),
                "semantic": spaces.Box(0, len(_native.CLASSES), (h, w), np.uint8),
                "bumped": spaces.Discrete(2),
            }
        )
        self.action_space = spaces.Discrete(5)
        self._last: Optional[dict] = None

    def _observation(self, view: dict, bumped: bool) -> dict:
        view["bumped"] = int(bumped)
        self._last = view
        return view

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """Starts episode ``seed`` (a benchmark episode seed, ``tlo2m.episode_seed``); without
        one, the next seed of the environment's generator."""
        super().reset(seed=seed)
        episode_seed = int(seed) if seed is not None else int(self.np_random.integers(0, 2**63 - 1))
        view = self._sim.reset(episode_seed)
        info = {
            "episode_seed": episode_seed,
            "memory": self._sim.memory,
            "outbound_actions": self._sim.outbound_actions,
            "budget": self._sim.budget,
        }
        return self._observation(view, False), info

    def step(self, action):
        a = int(action)
        if not 0 <= a < len(ACTION_NAMES):
            raise ValueError(f"action {action!r}: expected 0–4 (stop, move_forward, turn_left, turn_right, give_up)")
        view, bumped = self._sim.step(ACTION_NAMES[a])
        terminated = a in (STOP, GIVE_UP)
        truncated = not terminated and self._sim.done
        info = {
            "steps": self._sim.steps,
            "collisions": self._sim.collisions,
            "distance_to_start_m": self._sim.distance_to_start_m,
        }
        reward = 0.0
        if terminated or truncated:
            success, spl = self._sim.score(a == STOP, self.success_m)
            reward = float(success)
            info.update(
                success=success,
                spl=spl,
                gave_up=a == GIVE_UP,
                path_length_m=self._sim.path_length_m,
                geodesic_m=self._sim.geodesic_m,
            )
        return self._observation(view, bumped), reward, terminated, truncated, info

    def render(self):
        if self.render_mode == "rgb_array" and self._last is not None:
            return self._last["rgb"]
        return None


class TLO2MAgent:
    """The TLO2M homing agent behind the Gymnasium interface: it reads the memory handed over at
    reset and each observation, nothing else."""

    def __init__(self, memory: "_native.Memory", config: Optional[dict] = None):
        self.homer = _native.Homer(memory, config)

    def act(self, observation: dict) -> int:
        name = self.homer.act(observation, bool(observation["bumped"]))
        if name == "stop" and self.homer.stop_reason not in CLAIMS_HOME:
            return GIVE_UP
        return _ACTION_INDEX[name]

    @property
    def localization(self) -> dict:
        """``{"state": "tracking" | "uncertain" | "lost", "sigma_m": …}``."""
        return self.homer.localization


def register() -> None:
    """Registers ``tlo2m/Homing-v0`` (done on import)."""
    if "tlo2m/Homing-v0" not in gymnasium.registry:
        gymnasium.register(id="tlo2m/Homing-v0", entry_point="tlo2m.gym:HomingEnv")


register()
