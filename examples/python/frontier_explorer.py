"""A frontier explorer on the PettingZoo environment: each robot of experiment two heads for the
nearest edge between known free space and the unknown in its global map, in a few dozen lines,
and finishes when no edge is left that it has not given up on.

    pip install pettingzoo gymnasium
    python examples/python/frontier_explorer.py [SEED]
"""

import math
import sys
from typing import Any, Dict, List, Tuple

import numpy as np

import mdlsim
from mdlsim.env import MappingEnv


class FrontierExplorer:
    """Scan; turn towards the nearest frontier cell at least ``reach`` away and scan again; drive
    towards it if the way ahead is clear, else give that frontier up and turn away."""

    def __init__(self, grid: mdlsim.Grid, reach: float = 8.0, step: float = 5.0) -> None:
        self.grid, self.reach, self.step = grid, reach, step
        self.aimed = False
        self.target = np.zeros(2)
        self.given_up: List[np.ndarray] = []

    def frontier(self, local_map: np.ndarray, global_map: np.ndarray) -> np.ndarray:
        """World (x, y) of every cell known free (to the robot itself, else to the team) with a
        neighbour nobody knows."""
        mine = local_map[1] != 0
        known = mine | (global_map[1] != 0)
        free = known & (np.where(mine, local_map[0], global_map[0]) < 128)
        unknown = np.pad(~known, 1, constant_values=False)
        edge = unknown[:-2, 1:-1] | unknown[2:, 1:-1] | unknown[1:-1, :-2] | unknown[1:-1, 2:]
        rows, cols = np.nonzero(free & edge)
        g = self.grid
        return np.stack([g.origin_x + (cols + 0.5) * g.resolution,
                         g.origin_y + (g.height - rows - 0.5) * g.resolution], axis=1)

    def __call__(self, obs: Dict[str, Any]) -> Any:
        if obs["busy"]:
            return None
        if obs["last"] != 4:  # scan after every other command
            return "sonar"
        x, y, heading = obs["pose"]
        if self.aimed:
            self.aimed = False
            if obs["ranges"][0] > self.step + self.reach:
                return ("move", self.step)
            self.given_up.append(self.target)
            return ("rotate", math.pi / 2)
        cells = self.frontier(obs["local_map"], obs["global_map"])
        for p in self.given_up:
            cells = cells[np.hypot(cells[:, 0] - p[0], cells[:, 1] - p[1]) > self.reach]
        d = np.hypot(cells[:, 0] - x, cells[:, 1] - y)
        if not (d >= self.reach).any():
            return "finish"
        k = np.argmin(np.where(d >= self.reach, d, np.inf))
        self.target, self.aimed = cells[k], True
        bearing = math.atan2(cells[k, 1] - y, cells[k, 0] - x) - heading
        return ("rotate", (bearing + math.pi) % (2 * math.pi) - math.pi)


def run(seed: int = 0) -> Tuple[MappingEnv, mdlsim.Result]:
    """Experiment two under the full error set, every robot a frontier explorer."""
    env = MappingEnv("exp2-2robots-full", slice=1.0, maps=True)
    obs, _ = env.reset(seed=seed)
    explorers = {a: FrontierExplorer(env.grid) for a in env.agents}
    while env.agents:
        obs, _, _, _, _ = env.step({a: explorers[a](obs[a]) for a in env.agents})
    return env, env.result()


if __name__ == "__main__":
    from wall_follower import free_known

    _, res = run(int(sys.argv[1]) if len(sys.argv) > 1 else 0)
    print(f"{res.end} after {res.duration:.0f} s; the team knows {free_known(res):.1%} of the free space")
