#!/usr/bin/env python3
"""Random actions in the parallel env: three episodes, PettingZoo style.

    PYTHONPATH=build/python python3 python/examples/random_rollout.py
"""
import rodcarry

env = rodcarry.parallel_env(starts="any")
for episode in range(3):
    observations, infos = env.reset(seed=episode)
    total = 0.0
    while env.agents:
        actions = {agent: env.action_space(agent).sample() for agent in env.agents}
        observations, rewards, terminations, truncations, infos = env.step(actions)
        total += rewards["robot_1"]
    end = infos["robot_1"]
    where = f" ({end['wall_robot']} touched the {end['wall']})" if end["outcome"] == "wall" else ""
    print(f"episode {episode}: {end['outcome']}{where} after {end['step']} steps, "
          f"team return {total:.1f}, distance to go {end['distance_to_go']:.2f} m")
env.close()
