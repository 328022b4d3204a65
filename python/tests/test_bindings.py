"""The bindings: scenes and renders, motion, episodes, the memory and its map file, the agent,
the benchmark, and the errors that cross the boundary as exceptions."""

import json
import math

import numpy as np
import pytest

import tlo2m


def test_scene_render_and_observe(scene):
    cam = tlo2m.Scene.camera()["equirect"]
    h, w = cam["height"], cam["width"]
    start = tlo2m.Episode.sample(scene, 3).start
    frame = scene.render(start)
    assert frame["rgb"].shape == (h, w, 3) and frame["rgb"].dtype == np.uint8
    assert frame["depth"].shape == (h, w) and frame["depth"].dtype == np.float32
    assert frame["class_id"].dtype == np.uint8 and frame["instance"].dtype == np.uint32
    # A house around the robot: most rays return within the depth range.
    assert (frame["depth"] > 0).mean() > 0.5 and frame["depth"].max() <= 10.0
    obs = scene.observe(start, seed=1)
    assert set(obs) == {"rgb", "depth", "semantic"}
    np.testing.assert_array_equal(obs["depth"], frame["depth"])
    assert obs["semantic"].max() <= len(tlo2m.CLASSES)
    # The same seed, the same view.
    np.testing.assert_array_equal(scene.observe(start, seed=1)["semantic"], obs["semantic"])
    assert scene.navigable(start[0], start[1])
    assert scene.info()["objects"] > 0


def test_robot_moves_with_noise_and_bumps(scene):
    start = tlo2m.Episode.sample(scene, 3).start
    robot = tlo2m.Robot(scene, start, seed=7)
    pose, bumped = robot.step("move_forward")
    moved = math.hypot(pose[0] - start[0], pose[1] - start[1])
    assert bumped or 0.15 < moved < 0.35
    x, z, _ = robot.pose
    pose, _ = robot.step("turn_left")
    assert math.hypot(pose[0] - x, pose[1] - z) < 0.05
    # Forward until something stops it: the bumper fires, the robot stays navigable.
    hits = 0
    for _ in range(200):
        pose, bumped = robot.step("move_forward")
        hits += bumped
        if hits:
            break
    assert hits and scene.navigable(pose[0], pose[1])
    with pytest.raises(ValueError, match="no action"):
        robot.step("jump")


def test_episode_is_seeded(scene):
    a, b = tlo2m.Episode.sample(scene, 11), tlo2m.Episode.sample(scene, 11)
    np.testing.assert_array_equal(a.poses, b.poses)
    assert a.actions == b.actions and a.actions[-1] == "stop"
    assert len(a) == a.poses.shape[0] == len(a.actions)
    assert not np.array_equal(tlo2m.Episode.sample(scene, 12).poses, a.poses)


def test_memory_of_a_walk(walk, tmp_path):
    episode, _, memory = walk
    assert memory.method == "tlo2m"
    assert memory.outbound_actions == len(episode) - 1
    assert 2 <= len(memory) < memory.outbound_actions
    nodes = memory.nodes
    assert nodes[0]["frame"] == 0 and nodes[0]["pose"] == (0.0, 0.0, 0.0)
    assert [e["to"] for e in memory.edges] == list(range(1, len(nodes)))
    m = memory.node_map(0)
    assert m.shape[0] == 15 and m.dtype == np.float32
    assert 0.0 <= m.min() and m.max() <= 1.0
    # The node sees something: occupied and free cells around its centre.
    assert (m[0] > 0.6).sum() > 50 and (m[0] < 0.4).sum() > 50
    assert np.count_nonzero(memory.node_map(0, log_odds=True)) > 0
    with pytest.raises(ValueError, match="node 999"):
        memory.node_map(999)
    # The map file round-trips, bytes for bytes.
    path = tmp_path / "walk.tlo2m"
    memory.save(str(path))
    again = tlo2m.Memory.load(str(path))
    assert again.to_bytes() == memory.to_bytes() == path.read_bytes()
    assert tlo2m.Memory.from_bytes(memory.to_bytes()).nodes == nodes


def test_map_file_errors_name_the_file(walk, tmp_path):
    _, _, memory = walk
    missing = tmp_path / "nowhere.tlo2m"
    with pytest.raises(FileNotFoundError, match="nowhere.tlo2m"):
        tlo2m.Memory.load(str(missing))
    data = memory.to_bytes()
    corrupt = tmp_path / "corrupt.tlo2m"
    corrupt.write_bytes(data[:100] + bytes(b ^ 0x5A for b in data[100:200]) + data[200:])
    with pytest.raises(ValueError, match="corrupt.tlo2m"):
        tlo2m.Memory.load(str(corrupt))
    short = tmp_path / "short.tlo2m"
    short.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match="short.tlo2m"):
        tlo2m.Memory.load(str(short))
    with pytest.raises(ValueError):
        tlo2m.Memory.from_bytes(b"not a map")


def test_builder_refuses_bad_observations():
    builder = tlo2m.MemoryBuilder("o2m_dense", use_models=False)
    good = {
        "rgb": np.zeros((64, 256, 3), np.uint8),
        "depth": np.full((64, 256), 2.0, np.float32),
        "semantic": np.zeros((64, 256), np.uint8),
    }
    nan = dict(good, depth=np.full((64, 256), np.nan, np.float32))
    with pytest.raises(ValueError, match="depth"):
        builder.observe(nan)
    with pytest.raises(ValueError, match="shape"):
        builder.observe(dict(good, rgb=np.zeros((64, 256), np.uint8)))
    with pytest.raises(ValueError, match="float32"):
        builder.observe(dict(good, depth=good["depth"].astype(np.float64)))
    with pytest.raises(ValueError, match="semantic"):
        builder.observe({"rgb": good["rgb"], "depth": good["depth"]})
    assert builder.observe(good)[0] == "opened"
    builder.moved("move_forward", False)
    builder.finish()
    with pytest.raises(RuntimeError, match="finished"):
        builder.finish()
    with pytest.raises(ValueError, match="no method"):
        tlo2m.MemoryBuilder("dense")


def test_homer_reports_its_state(walk):
    _, views, memory = walk
    homer = tlo2m.Homer(memory)
    assert homer.localization["state"] in {"tracking", "uncertain", "lost"}
    action = homer.act(views[-1], False)
    assert action in tlo2m.ACTIONS
    assert homer.stop_reason is None
    assert any(e["event"] in {"match", "plan"} for e in homer.events)
    assert homer.localization["sigma_m"] >= 0
    with pytest.raises(ValueError, match="no such setting"):
        tlo2m.Homer(memory, {"reach": 1.0})
    config = tlo2m.Homer.default_config()
    assert tlo2m.Homer(memory, {"reach_m": config["reach_m"], "safety": {}}).stop_reason is None


def test_lost_frames_go_on_by_dead_reckoning(walk):
    episode, views, _ = walk
    builder = tlo2m.MemoryBuilder("tlo2m", use_models=False)
    lost = set(range(3, len(views), 4))
    for k, view in enumerate(views):
        if k in lost:
            builder.missing_frame()
        else:
            builder.observe(view)
        bumped = episode.collided[k + 1] if k + 1 < len(episode.collided) else False
        builder.moved(episode.actions[k], bumped)
    memory = builder.finish()
    assert all(n["frame"] not in lost for n in memory.nodes)
    homer = tlo2m.Homer(memory)
    # No frame on the first step: the agent plans on its maps without matching.
    assert homer.act(None, False) in tlo2m.ACTIONS
    assert not any(e["event"] == "match" for e in homer.events)
    assert homer.act(views[-1], False) in tlo2m.ACTIONS


def test_scene_errors():
    with pytest.raises(FileNotFoundError, match="missing.obj"):
        tlo2m.Scene.load("/nonexistent/missing.obj")
    with pytest.raises(ValueError):
        tlo2m.Scene.load("house:test/99")
    with pytest.raises(ValueError):
        tlo2m.Scene.names("")


def test_bench_is_the_cli_s_and_deterministic(tmp_path):
    a = tlo2m.bench(scenes="house:test/0", episodes=2, methods=["tlo2m"], threads=1)
    b = tlo2m.bench(scenes="house:test/0", episodes=2, methods=["tlo2m"], threads=2, out=str(tmp_path))
    assert a["digest"] == b["digest"]
    assert set(a["methods"]) == {"tlo2m"}
    m = a["methods"]["tlo2m"]
    assert 0.0 <= m["success"] <= 1.0 and "collision_free_success" in m
    assert (tmp_path / "results.json").exists() and (tmp_path / "episodes.jsonl").exists()
    with pytest.raises(ValueError, match="no method"):
        tlo2m.bench(methods=["nope"])


def test_bench_takes_the_cli_s_faults(tmp_path):
    r = tlo2m.bench(
        scenes="house:test/0", episodes=1, methods=["tlo2m"], moved=2, kidnap=(1.0, 45.0), bumper=False,
        out=str(tmp_path),
    )
    faults = r["config"]["run"]["faults"]
    assert faults["changes"]["moved"] == 2 and faults["bumper_off"] is True
    assert faults["kidnap"]["distance_m"] == 1.0
    episode = json.loads((tmp_path / "episodes.jsonl").read_text().splitlines()[0])
    assert len(episode["changes"]) == 2 and episode["kidnapped_to"] is not None
    plain = tlo2m.bench(scenes="house:test/0", episodes=1, methods=["tlo2m"])
    assert "faults" not in plain["config"]["run"] and plain["digest"] != r["digest"]
    with pytest.raises(ValueError, match="at most 50"):
        tlo2m.bench(scenes="house:test/0", episodes=1, removed=51)
    with pytest.raises(ValueError, match="probability"):
        tlo2m.bench(scenes="house:test/0", episodes=1, dropped=1.5)


def test_pinhole_views_are_rendered_not_cut_out(scene):
    start = tlo2m.Episode.sample(scene, 3).start
    view = scene.observe_pinhole(start, seed=2)
    assert view["rgb"].shape == (120, 160, 3) and view["depth"].shape == (120, 160)
    assert view["depth"].dtype == np.float32 and (view["depth"] > 0).mean() > 0.5
    # The front camera's centre column looks where the panorama's front column does: z-depth
    # there is the range (the ray is the optical axis) at the horizon.
    pano = scene.render(start)["depth"]
    centre = view["depth"][59:61, 79:81].mean()
    front = pano[31:33, 0].mean()
    assert centre == pytest.approx(front, rel=0.05, abs=0.05)
    wide = scene.observe_pinhole(start, width=64, height=48, hfov_deg=120.0, yaw=3.14159, pitch=-0.2)
    assert wide["rgb"].shape == (48, 64, 3)
    with pytest.raises(ValueError, match="field of view"):
        scene.observe_pinhole(start, hfov_deg=200.0)
