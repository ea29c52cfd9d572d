"""A right-hand wall follower as a Python robot program: every robot of experiment two follows
walls with it instead of running space-fill, and the team maps the world as usual (each command
a statement, fixes correcting the logs, maps exchanged).

    python examples/python/wall_follower.py [SEED]
"""

import math
import sys
from typing import Any, Dict, List

import mdlsim


class WallFollower:
    """Scan; turn left when something is close ahead or the body bumped; when the wall on the
    right falls away, turn right and step round the corner; else step ahead."""

    def __init__(self, near: float = 8.0, far: float = 14.0, step: float = 3.0) -> None:
        self.near, self.far, self.step = near, far, step
        self.plan: List[Any] = []

    def __call__(self, obs: Dict[str, Any]) -> Any:
        if self.plan:
            return self.plan.pop(0)
        last = obs["last"]
        if last["outcome"] == "moved" and last["bumped"]:
            return ("rotate", math.pi / 2)
        if last["outcome"] != "sonar":
            return "sonar"
        # Mount 0 points ahead and the ring runs counter-clockwise: 3/4 round is the right.
        ranges = [math.inf if r is None else r for r in last["ranges"]]
        front, right = ranges[0], ranges[(3 * len(ranges)) // 4]
        if front < self.near:
            return ("rotate", math.pi / 2)
        if right > self.far:
            self.plan = [("move", self.step)]
            return ("rotate", -math.pi / 4)
        return ("move", self.step)


def run(seed: int = 0) -> mdlsim.Result:
    """Experiment two under the full error set, every robot a wall follower."""
    sc = mdlsim.preset("exp2-2robots-full")
    sc.seed = seed
    return sc.run(programs={i: WallFollower() for i in range(sc.robot_count)})


def free_known(res: mdlsim.Result, robot: int = 0) -> float:
    """The share of the truly free cells robot ``robot``'s global map knows."""
    free = res.truth == mdlsim.FREE
    return float((res.robots[robot].global_known() & free).sum() / free.sum())


if __name__ == "__main__":
    res = run(int(sys.argv[1]) if len(sys.argv) > 1 else 0)
    print(f"{res.end} after {res.duration:.0f} s; the team knows {free_known(res):.1%} of the free space")
