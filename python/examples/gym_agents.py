"""A random agent and the TLO2M agent through the Gymnasium environment, on the same episodes."""

import sys

import gymnasium

import tlo2m
import tlo2m.gym  # registers tlo2m/Homing-v0

episodes = int(sys.argv[1]) if len(sys.argv) > 1 else 3
env = gymnasium.make("tlo2m/Homing-v0", scene="house:test/0")
for name in ("random", "tlo2m"):
    successes = []
    for k in range(episodes):
        obs, info = env.reset(seed=tlo2m.episode_seed(0, 0, k))
        if name == "random":
            env.action_space.seed(k)
            act = lambda obs: env.action_space.sample()  # noqa: E731
        else:
            act = tlo2m.gym.TLO2MAgent(info["memory"]).act
        done = False
        while not done:
            obs, reward, terminated, truncated, info = env.step(act(obs))
            done = terminated or truncated
        successes.append(info["success"])
    print(f"{name}: success {sum(successes)}/{episodes}, last SPL {info['spl']:.3f}")
