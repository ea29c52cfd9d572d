"""The PettingZoo loop with random agents: every robot of experiment two takes a random command
each second of mission time, sampled from its action space — any command but ``finish``.

    pip install pettingzoo gymnasium
    python examples/python/random_agents.py [SEED]
"""

import sys
from typing import Dict, Tuple

import numpy as np

import mdlsim
from mdlsim.env import MappingEnv

#: Every command but finish (which would end the agent at its first draw, on average in ten).
MASK = {"command": np.array([c != "finish" for c in mdlsim.COMMANDS], dtype=np.int8), "amount": None}


def run(seed: int = 0, steps: int = 2000) -> Tuple[MappingEnv, Dict[str, float]]:
    """Up to ``steps`` slices of random actions; returns the env and each agent's total reward."""
    env = MappingEnv("exp2-2robots-full", slice=1.0, max_steps=steps)
    env.reset(seed=seed)
    for agent in env.possible_agents:
        env.action_space(agent).seed(seed)
    totals = dict.fromkeys(env.possible_agents, 0.0)
    while env.agents:
        actions = {a: env.action_space(a).sample(mask=MASK) for a in env.agents}
        _, rewards, _, _, _ = env.step(actions)
        for a, r in rewards.items():
            totals[a] += r
    return env, totals


if __name__ == "__main__":
    env, totals = run(int(sys.argv[1]) if len(sys.argv) > 1 else 0)
    print("newly known free cells per agent:", totals)
