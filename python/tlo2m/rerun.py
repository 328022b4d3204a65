"""One homing episode in the Rerun viewer (needs the ``rerun-sdk`` package: ``pip install
'tlo2m[rerun]'``).

:func:`log_episode` runs an episode (the walk out, the memory, the TLO2M agent homing) and logs,
on the ``step`` timeline: the scene's plan with the outbound walk, the true and the believed
homing paths, the nodes and the start; each step's panorama (colour, depth, masks); each node's
map (occupancy and the most likely class); the agent's localisation state and its events
(matches, plans, bumps, its stop) as text. To a file (``path=``, an ``.rrd`` the viewer opens),
to a running viewer (``spawn=True``), or to a recording stream of your own.
"""

from __future__ import annotations

from typing import Optional

import numpy as np

try:
    import rerun as rr
except ImportError as e:  # pragma: no cover - the message is the point
    raise ImportError("tlo2m.rerun needs rerun-sdk: pip install 'tlo2m[rerun]' (or rerun-sdk)") from e

from . import CLAIMS_HOME, _native

def _class_info():
    return rr.AnnotationContext(
        [rr.AnnotationInfo(id=0, label="none", color=(0, 0, 0))]
        + [
            rr.AnnotationInfo(id=i + 1, label=name, color=tuple(color))
            for i, (name, color) in enumerate(zip(_native.CLASSES, _native.CLASS_COLORS))
        ]
    )


def log_episode(
    scene,
    seed: int,
    method: str = "tlo2m",
    path: Optional[str] = None,
    spawn: bool = False,
    recording: Optional["rr.RecordingStream"] = None,
    m_per_px: float = 0.05,
    use_models: bool = True,
) -> dict:
    """Runs episode ``seed`` of ``scene`` (a ``tlo2m.Scene`` or its name) with ``method`` and logs
    it (see the module docs). Returns the episode's outcome: ``success``, ``spl``, ``steps``,
    ``collisions``, ``stop_reason``."""
    if not isinstance(scene, _native.Scene):
        scene = _native.Scene.load(str(scene))
    if recording is None:
        recording = rr.RecordingStream("tlo2m", recording_id=f"{scene.name}-{seed}-{method}")
        if path is not None:
            recording.save(str(path))
        elif spawn:
            recording.spawn()
    rec = recording
    env = _native.HomingEnv(scene, method, use_models=use_models)
    view = env.reset(seed)
    memory = env.memory
    homer = _native.Homer(memory)
    episode = env.episode
    start = episode.start

    # The plan: image pixels are cells of m_per_px from (min_x, min_z); log in pixels.
    plan, (min_x, min_z) = scene.plan(m_per_px)
    to_px = lambda x, z: ((x - min_x) / m_per_px, (z - min_z) / m_per_px)  # noqa: E731
    rr.set_time("step", sequence=0, recording=rec)
    rr.log("camera", _class_info(), static=True, recording=rec)
    rr.log("nodes", _class_info(), static=True, recording=rec)
    rr.log("plan/image", rr.Image(plan), static=True, recording=rec)
    rr.log("plan/outbound", rr.LineStrips2D([[to_px(p[0], p[1]) for p in episode.poses]], colors=(150, 150, 150)),
           static=True, recording=rec)
    rr.log("plan/start", rr.Points2D([to_px(start[0], start[1])], radii=4, colors=(0, 160, 0)), static=True,
           recording=rec)
    nodes_world = [_native.compose(start, n["pose"]) for n in memory.nodes]
    rr.log("plan/nodes", rr.Points2D([to_px(p[0], p[1]) for p in nodes_world], radii=3, colors=(0, 200, 220),
                                     labels=[str(i) for i in range(len(nodes_world))]), static=True, recording=rec)
    for i in range(len(memory)):
        m = memory.node_map(i)
        occupancy = (255 * (1.0 - m[0])).astype(np.uint8)  # free white, occupied black, unknown grey
        known = np.abs(memory.node_map(i, log_odds=True)[0]) > 1e-6
        occupancy[~known] = 128
        rr.log(f"nodes/{i}/occupancy", rr.Image(occupancy), static=True, recording=rec)
        classes = np.where(m[1:].max(axis=0) > 0.5, m[1:].argmax(axis=0) + 1, 0).astype(np.uint8)
        rr.log(f"nodes/{i}/classes", rr.SegmentationImage(classes), static=True, recording=rec)

    true_path, believed_path, seen_events, bumped = [], [], 0, False
    while not env.done:
        k = env.steps
        rr.set_time("step", sequence=k, recording=rec)
        rr.log("camera/rgb", rr.Image(view["rgb"]), recording=rec)
        rr.log("camera/depth", rr.DepthImage(view["depth"], meter=1.0), recording=rec)
        rr.log("camera/semantic", rr.SegmentationImage(view["semantic"]), recording=rec)
        truth = env.true_pose
        action = homer.act(view, bumped)
        believed = _native.compose(start, homer.believed_pose)
        true_path.append(to_px(truth[0], truth[1]))
        believed_path.append(to_px(believed[0], believed[1]))
        rr.log("plan/true", rr.LineStrips2D([true_path], colors=(40, 90, 230)), recording=rec)
        rr.log("plan/believed", rr.LineStrips2D([believed_path], colors=(240, 140, 20)), recording=rec)
        loc = homer.localization
        rr.log("agent/sigma_m", rr.Scalars(loc["sigma_m"]), recording=rec)
        level = {"tracking": "INFO", "uncertain": "WARN", "lost": "ERROR"}[loc["state"]]
        rr.log("agent/state", rr.TextLog(f"{loc['state']} σ {loc['sigma_m']:.2f} m → {action}", level=level),
               recording=rec)
        events = homer.events
        for e in events[seen_events:]:
            detail = ", ".join(f"{key} {value}" for key, value in e.items() if key not in ("event", "step"))
            rr.log("agent/events", rr.TextLog(f"{e['event']}: {detail}"), recording=rec)
        seen_events = len(events)
        view, bumped = env.step(action)
    success, spl = env.score(homer.stop_reason in CLAIMS_HOME)
    outcome = {
        "success": success,
        "spl": spl,
        "steps": env.steps,
        "collisions": env.collisions,
        "stop_reason": homer.stop_reason,
    }
    rr.log("agent/events", rr.TextLog(f"end: {outcome}"), recording=rec)
    rec.flush()
    return outcome
