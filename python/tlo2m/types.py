"""The dicts that cross the boundary, as types for checkers (the native module returns plain
dicts of these shapes)."""

from typing import TypedDict

import numpy as np
import numpy.typing as npt


class Observation(TypedDict):
    """A panorama as the agent sees it."""

    rgb: npt.NDArray[np.uint8]  # (H, W, 3) sRGB
    depth: npt.NDArray[np.float32]  # (H, W) metres along each ray, 0 = no return
    semantic: npt.NDArray[np.uint8]  # (H, W) class ids, 0 none, 1–14 tlo2m.CLASSES


class Frame(TypedDict):
    """A ground-truth render."""

    rgb: npt.NDArray[np.uint8]
    depth: npt.NDArray[np.float32]
    class_id: npt.NDArray[np.uint8]
    instance: npt.NDArray[np.uint32]


class Localization(TypedDict):
    """How sure the agent is of where it stands."""

    state: str  # "tracking" | "uncertain" | "lost"
    sigma_m: float
