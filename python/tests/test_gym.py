"""The Gymnasium environment: the checker, and the TLO2M agent through it against the benchmark."""

import json
import os
import pathlib
import subprocess

import pytest

from conftest import skip_or_fail

gymnasium = pytest.importorskip("gymnasium")

import tlo2m  # noqa: E402
from tlo2m.gym import GIVE_UP, STOP, HomingEnv, TLO2MAgent  # noqa: E402


def test_check_env(scene):
    from gymnasium.utils.env_checker import check_env

    env = HomingEnv(scene, method="o2m_dense", use_models=False)
    check_env(env, skip_render_check=True)


def test_registered():
    env = gymnasium.make("tlo2m/Homing-v0", scene="house:test/1", method=None)
    obs, info = env.reset(seed=5)
    assert info["memory"] is None and obs["bumped"] == 0
    obs, reward, terminated, truncated, info = env.step(STOP)
    assert terminated and not truncated and reward in (0.0, 1.0) and "spl" in info


def tlo2m_binary():
    """The `tlo2m` binary of this checkout's release build ($TLO2M_BIN, else the cargo target
    folder's), or None."""
    named = os.environ.get("TLO2M_BIN")
    root = pathlib.Path(__file__).resolve().parents[2]
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", root / "target"))
    for candidate in [named, target / "release" / "tlo2m"]:
        if candidate and pathlib.Path(candidate).is_file():
            return str(candidate)
    return None


@pytest.mark.parametrize("runner", ["library", "cli"])
def test_tlo2m_through_the_environment_matches_the_benchmark(scene, tmp_path, runner):
    episodes = 5
    if runner == "library":
        tlo2m.bench(scenes="house:test/0", episodes=episodes, methods=["tlo2m"], out=str(tmp_path))
    else:
        binary = tlo2m_binary()
        if binary is None:
            skip_or_fail("no tlo2m binary (cargo build --release -p tlo2m-cli, or set TLO2M_BIN)")
        args = ["bench", "--scenes", "house:test/0", "--episodes", str(episodes), "--methods", "tlo2m"]
        subprocess.run([binary, *args, "--out", str(tmp_path)], check=True, capture_output=True)
    expected = {}
    for line in (tmp_path / "episodes.jsonl").read_text().splitlines():
        e = json.loads(line)
        expected[e["seed"]] = (e["success"], e["homing_actions"], e["collisions"])
    env = HomingEnv(scene)
    for k in range(episodes):
        seed = tlo2m.episode_seed(0, 0, k)
        obs, info = env.reset(seed=seed)
        agent = TLO2MAgent(info["memory"])
        steps, done = 0, False
        while not done:
            obs, reward, terminated, truncated, info = env.step(agent.act(obs))
            steps += 1
            done = terminated or truncated
        assert (info["success"], steps, info["collisions"]) == expected[seed], f"episode {k}, seed {seed}"


def test_give_up_is_not_a_success(scene):
    env = HomingEnv(scene, method=None)
    env.reset(seed=tlo2m.episode_seed(0, 0, 0))
    _, reward, terminated, _, info = env.step(GIVE_UP)
    assert terminated and info["gave_up"] and not info["success"] and reward == 0.0


def test_truncated_at_the_budget(scene):
    env = HomingEnv(scene, method=None)
    _, info = env.reset(seed=3)
    truncated = False
    for _ in range(info["budget"]):
        _, _, terminated, truncated, info = env.step(2)  # turn left, forever
        assert not terminated
    assert truncated and info["success"] is False
    with pytest.raises(ValueError, match="over"):
        env.step(2)
