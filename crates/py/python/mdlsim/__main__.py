"""``python -m mdlsim sweep``: ``mdlsim sweep`` from Python, locally or on a Ray cluster.

The same sweep, tables and files as the CLI's ``mdlsim sweep`` (they are written by the same
code); ``--ray ADDRESS`` runs the missions as tasks on a Ray cluster (``auto`` for the cluster
this machine belongs to, ``local`` for a Ray instance started here for the sweep). See
docs/cluster.md.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from typing import Any, List, Optional

from . import InputError, SweepInterrupted, SweepTaskError, sweep


def _value(text: str) -> Any:
    """A ``--set`` value: a number, boolean or array as JSON reads it (the same literals TOML
    has), anything else the string itself."""
    try:
        return json.loads(text)
    except ValueError:
        return text


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m mdlsim", description=__doc__.split("\n\n")[0])
    commands = parser.add_subparsers(dest="command", required=True)
    p = commands.add_parser("sweep", help="run a sweep: the dissertation's experiments or a grid file")
    p.add_argument("--grid", help="a grid file (as for `mdlsim sweep --grid`); default: the dissertation's sweep")
    p.add_argument("--seeds", type=int, help="seeds 0..N per cell (default: the grid's, else 30)")
    p.add_argument("--out", default="out/sweep", help="directory of runs.csv, runs.json, tables.txt (default: out/sweep)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a scenario key in every mission")
    p.add_argument("--threads", type=int, help="local backend: threads (default: every core)")
    p.add_argument("--ray", metavar="ADDRESS", help="run on Ray: `auto`, `ray://host:10001`, or `local` to start an instance here")
    p.add_argument("--task-seeds", type=int, help="Ray: seeds per task (default: whole cells, cut when there are few)")
    p.add_argument("--cpus-per-task", type=int, default=1, help="Ray: CPUs (and engine threads) per task (default 1)")
    p.add_argument("--retries", type=int, default=3, help="Ray: times a failed task is run again (default 3)")
    p.add_argument("--maps", action="store_true", help="also write every mission's maps under OUT/maps (ROS map_server PGM + YAML)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)

    overrides = {}
    for item in args.set:
        key, eq, value = item.partition("=")
        if not eq or not key.strip():
            print(f"error: --set {item!r}: expected KEY=VALUE", file=sys.stderr)
            return 2
        overrides[key.strip()] = _value(value.strip())
    ray = args.ray is not None
    started = time.monotonic()
    try:
        rows = sweep(
            args.grid,
            seeds=args.seeds,
            threads=args.threads,
            set=overrides,
            backend="ray" if ray else "local",
            out=args.out,
            progress=False if args.quiet else None,
            address=None if args.ray in (None, "local") else args.ray,
            task_seeds=args.task_seeds,
            cpus_per_task=args.cpus_per_task,
            retries=args.retries,
            maps=args.maps,
        )
    except (InputError, ImportError, SweepTaskError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    except SweepInterrupted as e:
        print(f"interrupted: {e}", file=sys.stderr)
        return 130
    with open(os.path.join(args.out, "tables.txt"), encoding="utf-8") as f:
        print(f.read())
    tdts = len({r["tdt"] for r in rows}) or 1
    where = "on Ray" if ray else f"on {args.threads or os.cpu_count() or 1} threads"
    print(
        f"{len(rows) // tdts} missions in {time.monotonic() - started:.1f} s {where}; "
        f"every run in {os.path.join(args.out, 'runs.csv')}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
