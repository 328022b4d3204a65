"""Walk out in a test house, build the TLO2M memory on the way, and come home once."""

import tlo2m

scene = tlo2m.Scene.load("house:test/0")
env = tlo2m.HomingEnv(scene, method="tlo2m")  # the simulator side: the walk, then the homing run
obs = env.reset(seed=tlo2m.episode_seed(0, 0, 0))  # the benchmark's first episode here
memory = env.memory  # what the robot kept of its walk
agent = tlo2m.Homer(memory)  # the TLO2M agent: it reads the memory and its views only
bumped = False
while not env.done:
    action = agent.act(obs, bumped)
    obs, bumped = env.step(action)
success, spl = env.score(agent.stop_reason in tlo2m.CLAIMS_HOME)
print(f"{len(memory)} nodes for {memory.outbound_actions} actions out; home in {env.steps} actions, "
      f"{env.collisions} bumps, stopped: {agent.stop_reason}; success {success}, SPL {spl:.3f}")
