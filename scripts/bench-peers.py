#!/usr/bin/env python3
"""mdlsim beside ir-sim on the same workload, one after the other in one run: robot-steps per
second at 1, 8, 32 and 128 robots, mdlsim with map exchange off and on, and the ratios.

The workload: 100 × 100 tiles, each with a bounding wall's share, three obstacles (a disc of
radius 6, a 14 × 8 rectangle, a pentagon) and 8 robots. ir-sim (PyPI ``ir-sim``) drives round
differential-drive robots with an 8-beam 360° lidar of range 30 at 1 unit/s, 0.1 s a step, with
random turn rates and a turn-away rule near walls and obstacles; one robot-step is one motion
update and one 8-beam scan. mdlsim runs the dissertation's robot (radius 5, 8 sonars of 30° and
range 30, full error set) with the ``wander`` program; one robot-step is one iteration of it, a
sonar-ring scan (8 cones of 5 rays) and the move after it, counted by the robots' ``scans``.
mdlsim's start-up and scoring are taken out by running each scenario twice, for
``--robot-seconds`` / N simulated seconds and for 1, and subtracting; ir-sim's env building is
outside its timer. Each number is the median of ``--repeats`` runs.

    python3 -m venv /tmp/peers && /tmp/peers/bin/pip install ir-sim==2.12.0
    cargo build --release --bin mdlsim
    MPLBACKEND=Agg /tmp/peers/bin/python scripts/bench-peers.py     # --robots 1,8,32,128 --steps 300 --repeats 3

ir-sim's numpy runs on one BLAS thread (as its own timings do) and mdlsim on one core.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")
for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import numpy as np  # noqa: E402

with contextlib.redirect_stdout(io.StringIO()):  # ir-sim prints its GUI-backend probing
    import irsim  # noqa: E402

REPO = Path(__file__).resolve().parent.parent
TILE = 100.0
#: The three obstacles of a tile: (centre x, centre y, bounding radius) for steering.
DISKS = [(25.0, 72.0, 6.0), (72.0, 28.0, 8.1), (72.0, 71.0, 11.5)]
PENTAGON = [[66.0, 64.0], [78.0, 62.0], [82.0, 74.0], [72.0, 82.0], [62.0, 74.0]]
#: Where a tile's 8 robots start, and their headings (degrees).
STARTS = [(15, 15, 45), (45, 15, 90), (15, 45, 0), (45, 45, 135), (85, 50, 180), (50, 85, 270),
          (85, 88, 225), (12, 88, 315)]


def tiling(n: int) -> tuple[int, int]:
    tiles = max(1, math.ceil(n / 8))
    cols = math.ceil(math.sqrt(tiles))
    return cols, math.ceil(tiles / cols)


def starts(n: int, cols: int) -> list[tuple[float, float, float]]:
    out = []
    for i in range(n):
        t, k = divmod(i, 8)
        x, y, h = STARTS[k]
        out.append((TILE * (t % cols) + x, TILE * (t // cols) + y, h))
    return out


def mdlsim_scenario(n: int, seconds: float, exchange: float) -> str:
    cols, rows = tiling(n)
    lines = [f'name = "peers {n}"', "seed = 0", f"time_limit = {seconds}", "",
             "[world]", f"width = {TILE * cols}", f"height = {TILE * rows}", "wall_thickness = 1.0", ""]
    for t in range(math.ceil(n / 8)):
        ox, oy = TILE * (t % cols), TILE * (t // cols)
        lines += ["[[world.obstacles]]", 'shape = "ellipse"', "rx = 6.0", "ry = 6.0",
                  f"x = {ox + 25}", f"y = {oy + 72}", "",
                  "[[world.obstacles]]", 'shape = "rectangle"', "width = 14.0", "height = 8.0",
                  f"x = {ox + 72}", f"y = {oy + 28}", "rotation_deg = 28.65", "",
                  "[[world.obstacles]]", 'shape = "polygon"', f"points = {PENTAGON}",
                  f"x = {ox}", f"y = {oy}", ""]
    for x, y, h in starts(n, cols):
        lines += ["[[robots]]", "speed = 1.0", f"start = {{ x = {x}, y = {y}, heading_deg = {h}.0 }}",
                  "body = { radius = 5.0, sonars = 8, beam_width_deg = 30.0, max_range = 30.0 }", ""]
    lines += ["[program]", 'name = "wander"', "", "[program.wander]", "step = 4.0", "clearance = 3.0", "",
              "[errors]", "position_error = 2.0", "rotation_error_deg = 2.0", "movement_error = 0.25", "",
              "[completion]", 'mode = "program"', "", "[team]", f"exchange_period = {exchange}", ""]
    return "\n".join(lines)


class Refused(Exception):
    """mdlsim refused or failed a run (its message: e.g. the memory estimate over the limit)."""


def mdlsim_rate(binary: str, n: int, seconds: float, exchange: float, tmp: Path) -> tuple[float, int]:
    """(robot-steps per wall second, robot-steps) of `seconds` minus a 1-second run."""

    def run(limit: float) -> tuple[float, int]:
        path = tmp / f"peers-{n}-{exchange}-{limit}.toml"
        path.write_text(mdlsim_scenario(n, limit, exchange))
        started = time.perf_counter()
        done = subprocess.run([binary, "run", str(path), "--json"], capture_output=True, text=True)
        wall = time.perf_counter() - started
        if done.returncode != 0:
            raise Refused(done.stderr.strip().splitlines()[-1] if done.stderr.strip() else "failed")
        out = done.stdout
        steps = sum(r["counters"]["scans"] for r in json.loads(out)["robots"])
        return wall, steps

    long_wall, long_steps = run(seconds)
    short_wall, short_steps = run(1)
    steps = long_steps - short_steps
    return steps / max(1e-9, long_wall - short_wall), steps


def irsim_world(n: int) -> str:
    cols, rows = tiling(n)
    w, h = TILE * cols, TILE * rows
    lines = ["world:", f"  height: {h}", f"  width: {w}", "  step_time: 0.1", "  sample_time: 0.1",
             "  offset: [0, 0]", "  collision_mode: 'stop'", "  control_mode: 'auto'", "", "robot:"]
    for x, y, hd in starts(n, cols):
        lines += ["  - kinematics: {name: 'diff'}", "    shape: {name: 'circle', radius: 0.5}",
                  f"    state: [{x}, {y}, {math.radians(hd):.6f}]", "    goal: [-1000.0, -1000.0, 0]",
                  "    sensors:", "      - name: 'lidar2d'", "        range_min: 0", "        range_max: 30",
                  f"        angle_range: {2 * math.pi:.10f}", "        number: 8", "        noise: False"]
    lines += ["", "obstacle:"]
    for seg in ([[0, 0], [w, 0]], [[w, 0], [w, h]], [[w, h], [0, h]], [[0, h], [0, 0]]):
        lines += [f"  - shape: {{name: 'linestring', vertices: {json.dumps(seg)}}}", "    state: [0, 0, 0]"]
    for t in range(math.ceil(n / 8)):
        ox, oy = TILE * (t % cols), TILE * (t // cols)
        lines += ["  - shape: {name: 'circle', radius: 6.0}", f"    state: [{ox + 25}, {oy + 72}, 0]",
                  "  - shape: {name: 'rectangle', length: 14.0, width: 8.0}",
                  f"    state: [{ox + 72}, {oy + 28}, 0.5]",
                  f"  - shape: {{name: 'polygon', vertices: {json.dumps([[x + ox, y + oy] for x, y in PENTAGON])}}}",
                  "    state: [0, 0, 0]"]
    return "\n".join(lines) + "\n"


def irsim_rate(n: int, steps: int, tmp: Path) -> float:
    """ir-sim's robot-steps per wall second over `steps` timed steps."""
    cols, rows = tiling(n)
    w, h = TILE * cols, TILE * rows
    path = tmp / f"irsim-{n}.yaml"
    path.write_text(irsim_world(n))
    env = irsim.make(str(path), headless=True, display=False, log_level="ERROR", seed=0)
    robots = env.robot_list
    rng = np.random.default_rng(n)
    disks = np.array([(TILE * (t % cols) + x, TILE * (t // cols) + y, r)
                      for t in range(math.ceil(n / 8)) for x, y, r in DISKS])
    turn_rate = rng.uniform(-0.5, 0.5, size=n)
    total = 0.0
    for k in range(steps + 10):
        if k % 20 == 0:
            turn_rate = rng.uniform(-0.5, 0.5, size=n)
        pose = np.array([r.state[:3, 0] for r in robots])
        ahead = pose[:, :2] + 3.0 * np.column_stack([np.cos(pose[:, 2]), np.sin(pose[:, 2])])
        out = (ahead[:, 0] < 2.5) | (ahead[:, 0] > w - 2.5) | (ahead[:, 1] < 2.5) | (ahead[:, 1] > h - 2.5)
        near = (np.hypot(ahead[:, None, 0] - disks[:, 0], ahead[:, None, 1] - disks[:, 1])
                < disks[:, 2] + 1.5).any(axis=1)
        turn = out | near
        v, wr = np.where(turn, 0.1, 1.0), np.where(turn, 1.5, turn_rate)
        actions = [np.array([[v[i]], [wr[i]]]) for i in range(n)]
        started = time.perf_counter()
        env.step(actions, action_id=0)
        if k >= 10:  # the first steps warm caches up
            total += time.perf_counter() - started
    env.end(0) if hasattr(env, "end") else None
    return n * steps / total


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--robots", default="1,8,32,128")
    parser.add_argument("--steps", type=int, default=300, help="ir-sim's timed steps (default 300)")
    parser.add_argument("--robot-seconds", type=float, default=40000.0,
                        help="mdlsim's simulated robot-seconds per run: N robots run this / N seconds (default 40000)")
    parser.add_argument("--repeats", type=int, default=3, help="runs of each, the median kept (default 3)")
    parser.add_argument("--exchange", type=float, default=10.0, help="mdlsim's exchange period with exchange on (default 10 s)")
    parser.add_argument("--mdlsim", default=str(REPO / "target" / "release" / "mdlsim"))
    args = parser.parse_args()
    if not Path(args.mdlsim).is_file():
        print(f"no mdlsim binary at {args.mdlsim}: cargo build --release --bin mdlsim", file=sys.stderr)
        return 2
    print(f"ir-sim {irsim.__version__}, mdlsim {args.mdlsim}; robot-steps per wall second, one core")
    print(f"{'robots':>6} {'ir-sim':>10} {'mdlsim':>10} {'ratio':>7} {'exchange on':>12} {'ratio':>7}")
    notes = []
    with tempfile.TemporaryDirectory(prefix="mdlsim-peers-") as d:
        tmp = Path(d)
        for n in [int(s) for s in args.robots.split(",") if s.strip()]:
            seconds = max(60.0, args.robot_seconds / n)
            median = lambda f: statistics.median(f() for _ in range(args.repeats))  # noqa: E731
            peer = median(lambda: irsim_rate(n, args.steps, tmp))
            cells = []
            for exchange in (0.0, args.exchange):
                try:
                    rate = median(lambda: mdlsim_rate(args.mdlsim, n, seconds, exchange, tmp)[0])
                    cells.append(f"{rate:>10.0f} {rate / peer:>6.1f}×")
                except Refused as e:
                    cells.append(f"{'refused':>10} {'':>7}")
                    notes.append(f"{n} robots, exchange every {exchange:g} s: {e}")
            print(f"{n:>6} {peer:>10.0f} {cells[0]} {cells[1]:>20}", flush=True)
    for note in notes:
        print(f"note: {note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
