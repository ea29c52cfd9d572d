"""Draws the three example controllers' teams on experiment two (seed 3): each team's global map
at the mission's end with the paths the robots truly drove.

    pip install matplotlib pettingzoo gymnasium      # only for this example
    python examples/python/controllers_figure.py [OUT.png]

Writes docs/python-controllers.png by default (the image in docs/python.md).
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt
import numpy as np

import mdlsim
from mdlsim.env import MappingEnv

sys.path.insert(0, str(Path(__file__).resolve().parent))
import frontier_explorer  # noqa: E402
import random_agents  # noqa: E402
import wall_follower  # noqa: E402

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parents[2] / "docs" / "python-controllers.png"
SEED = 3


def random_team() -> mdlsim.Result:
    """random_agents' loop, to a 1,000 s time limit so that the mission ends with a result."""
    sc = mdlsim.preset("exp2-2robots-full")
    sc.set("time_limit", 1000.0)
    env = MappingEnv(sc)
    env.reset(seed=SEED)
    for a in env.possible_agents:
        env.action_space(a).seed(SEED)
    while env.agents:
        env.step({a: env.action_space(a).sample(mask=random_agents.MASK) for a in env.agents})
    return env.result()


teams = [
    ("wall follower (Scenario.run programs=)", wall_follower.run(SEED)),
    ("frontier explorer (MappingEnv, maps=True)", frontier_explorer.run(SEED)[1]),
    ("random agents, 1,000 s (MappingEnv)", random_team()),
]
fig, axes = plt.subplots(1, 3, figsize=(13, 4.6), constrained_layout=True)
for ax, (title, res) in zip(axes, teams):
    g = res.global_map(robot=0)
    picture = np.where(g.mask, 0.75, 1.0 - g.filled(0) / 255.0)
    ax.imshow(picture, cmap="gray", vmin=0, vmax=1, extent=res.grid.extent)
    for robot, colour in zip(res.robots, ["tab:red", "tab:blue", "tab:green"]):
        p = robot.path
        ax.plot(p["x"], p["y"], color=colour, lw=0.8)
    share = wall_follower.free_known(res)
    ax.set_title(f"{title}\n{res.end} at {res.duration:.0f} s; {share:.0%} of free space known", fontsize=9)
    ax.set_xticks([])
    ax.set_yticks([])
fig.suptitle("Experiment two, full error set, seed 3: team global map (grey unknown) and true paths")
fig.savefig(out, dpi=110)
print(f"wrote {out}")
