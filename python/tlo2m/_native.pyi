"""Type stubs of tlo2m's native module (crates/py). Poses are ``(x, z, yaw)``: metres along
world X and Z, radians about +Y (yaw 0 faces −Z, positive turns left)."""

from os import PathLike
from typing import Any, Optional, Sequence, Union, final

import numpy as np
import numpy.typing as npt

from .types import Frame, Localization, Observation

_Pose = tuple[float, float, float]
_StrPath = Union[str, PathLike[str]]

__all__ = [
    "CLASSES",
    "CLASS_COLORS",
    "Episode",
    "Homer",
    "HomingEnv",
    "MAP_FORMAT_VERSION",
    "METHODS",
    "Memory",
    "MemoryBuilder",
    "Robot",
    "Scene",
    "bench",
    "compose",
    "episode_seed",
]

METHODS: list[str]
CLASSES: list[str]
CLASS_COLORS: list[list[int]]
MAP_FORMAT_VERSION: int

def compose(a: _Pose, b: _Pose) -> _Pose:
    """``a ∘ b``: pose ``b``, given in the frame of ``a``, in the frame ``a`` is given in."""

def episode_seed(seed: int, scene_index: int, episode: int) -> int:
    """The seed of episode ``episode`` of scene ``scene_index`` in a benchmark with base ``seed``."""

def bench(
    scenes: str = "test",
    episodes: int = 10,
    seed: int = 0,
    methods: Optional[Sequence[str]] = None,
    noise: str = "rpf",
    noise_multiplier: float = 1.0,
    detector: str = "default",
    use_models: bool = True,
    threads: Optional[int] = None,
    out: Optional[_StrPath] = None,
    print_table: bool = False,
    moved: int = 0,
    removed: int = 0,
    added: int = 0,
    dropped: float = 0.0,
    kidnap: Optional[tuple[float, float]] = None,
    bumper: bool = True,
) -> dict[str, Any]:
    """Runs ``tlo2m bench``; returns its results.json as a dict (with ``out``, writes its folder)."""

@final
class Scene:
    """A scene with its BVH and navigability grid."""

    @staticmethod
    def load(name: str) -> Scene: ...
    @staticmethod
    def names(spec: str) -> list[str]: ...
    @staticmethod
    def camera() -> dict[str, Any]: ...
    @property
    def name(self) -> str: ...
    def info(self) -> dict[str, Any]: ...
    def render(self, pose: _Pose, seed: int = 0) -> Frame: ...
    def observe(self, pose: _Pose, seed: int = 0, detector: str = "default") -> Observation: ...
    def observe_pinhole(
        self,
        pose: _Pose,
        seed: int = 0,
        width: int = 160,
        height: int = 120,
        hfov_deg: float = 87.0,
        yaw: float = 0.0,
        pitch: float = 0.0,
        detector: str = "default",
    ) -> Observation: ...
    def plan(self, m_per_px: float = 0.05) -> tuple[npt.NDArray[np.uint8], tuple[float, float]]: ...
    def navigable(self, x: float, z: float) -> bool: ...

@final
class Robot:
    """The noisy discrete motion with its bumper."""

    def __new__(cls, scene: Scene, pose: _Pose, seed: int = 0, noise: str = "rpf", noise_multiplier: float = 1.0) -> Robot: ...
    @property
    def pose(self) -> _Pose: ...
    def step(self, action: str) -> tuple[_Pose, bool]: ...

@final
class Episode:
    """An outbound walk, drawn as the benchmark draws it."""

    @staticmethod
    def sample(scene: Scene, seed: int, noise: str = "rpf", noise_multiplier: float = 1.0) -> Episode: ...
    @property
    def seed(self) -> int: ...
    @property
    def start(self) -> _Pose: ...
    @property
    def geodesic_m(self) -> float: ...
    @property
    def poses(self) -> npt.NDArray[np.float64]: ...
    @property
    def actions(self) -> list[str]: ...
    @property
    def collided(self) -> list[bool]: ...
    def __len__(self) -> int: ...

@final
class MemoryBuilder:
    """Algorithm 1 online: ``observe`` each panorama, then ``moved`` with the action after it."""

    def __new__(cls, method: str = "tlo2m", use_models: bool = True, camera: Optional[dict[str, Any]] = None) -> MemoryBuilder: ...
    def observe(self, obs: Observation) -> tuple[str, Optional[int]]: ...
    def missing_frame(self) -> None: ...
    def moved(self, action_name: str, bumped: bool) -> None: ...
    def finish(self) -> Memory: ...

@final
class Memory:
    """A TLO2M and its ``.tlo2m`` map file."""

    @staticmethod
    def load(path: _StrPath) -> Memory: ...
    @staticmethod
    def from_bytes(data: bytes) -> Memory: ...
    def save(self, path: _StrPath) -> None: ...
    def to_bytes(self) -> bytes: ...
    @property
    def method(self) -> str: ...
    @property
    def outbound_actions(self) -> int: ...
    @property
    def end_pose(self) -> _Pose: ...
    @property
    def nodes(self) -> list[dict[str, Any]]: ...
    @property
    def edges(self) -> list[dict[str, Any]]: ...
    @property
    def cell_m(self) -> float: ...
    def config(self) -> dict[str, Any]: ...
    def node_map(self, i: int, log_odds: bool = False) -> npt.NDArray[np.float32]: ...
    def __len__(self) -> int: ...

@final
class Homer:
    """The homing agent of a memory."""

    def __new__(cls, memory: Memory, config: Optional[dict[str, Any]] = None) -> Homer: ...
    @staticmethod
    def default_config() -> dict[str, Any]: ...
    def act(self, obs: Optional[Observation], bumped: bool) -> str: ...
    @property
    def localization(self) -> Localization: ...
    @property
    def believed_pose(self) -> _Pose: ...
    @property
    def stop_reason(self) -> Optional[str]: ...
    @property
    def events(self) -> list[dict[str, Any]]: ...

@final
class HomingEnv:
    """The simulator side of homing episodes in one scene."""

    def __new__(
        cls,
        scene: Scene,
        method: Optional[str] = "tlo2m",
        noise: str = "rpf",
        noise_multiplier: float = 1.0,
        detector: str = "default",
        use_models: bool = True,
    ) -> HomingEnv: ...
    def reset(self, seed: int) -> Observation: ...
    def step(self, action_name: str) -> tuple[Observation, bool]: ...
    @property
    def memory(self) -> Optional[Memory]: ...
    @property
    def episode(self) -> Episode: ...
    @property
    def outbound_actions(self) -> int: ...
    @property
    def steps(self) -> int: ...
    @property
    def budget(self) -> int: ...
    @property
    def done(self) -> bool: ...
    @property
    def collisions(self) -> int: ...
    @property
    def true_pose(self) -> _Pose: ...
    @property
    def distance_to_start_m(self) -> float: ...
    @property
    def path_length_m(self) -> float: ...
    @property
    def geodesic_m(self) -> float: ...
    def score(self, claims_home: bool, success_m: float = 0.36) -> tuple[bool, float]: ...
    def home_in_rust(self, seed: int, config: Optional[dict[str, Any]] = None) -> dict[str, Any]: ...
