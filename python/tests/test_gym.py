"""The Gymnasium environment: the checker, and the TLO2M agent through it against the benchmark."""

import json

import pytest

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


def test_tlo2m_through_the_environment_matches_the_benchmark(scene, tmp_path):
    episodes = 5
    tlo2m.bench(scenes="house:test/0", episodes=episodes, methods=["tlo2m"], out=str(tmp_path))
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
