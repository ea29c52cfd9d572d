#!/usr/bin/env python3
"""Side by side on this machine: one sweep run locally (1 and 2 engine threads) and on a local
Ray instance (1 and 2 CPUs), and the cost Ray adds per task. The numbers of docs/cluster.md.

Needs mdlsim and Ray installed in the interpreter that runs it; build mdlsim optimised for a
fair measurement (the tests' `maturin develop` is a debug build):

    python3 -m venv /tmp/mdlsim-bench && . /tmp/mdlsim-bench/bin/activate
    pip install maturin==1.16.0 numpy==2.2.6 ray==2.61.0
    (cd crates/py && maturin develop --release)
    python scripts/bench-ray.py            # --seeds N --repeats K

Every configuration is run `--repeats` times, alternating, and reported as the median with the
range; Ray's start-up (ray.init) is timed apart from the sweep. Every run's rows are checked
equal to the first local run's.
"""

import argparse
import os
import statistics
import sys
import time

import mdlsim
import ray


def timed(f):
    t = time.perf_counter()
    out = f()
    return time.perf_counter() - t, out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seeds", type=int, default=4, help="seeds of the dissertation's sweep (default 4: 160 missions)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--tiny-tasks", type=int, default=200, help="tasks of the overhead measurement")
    args = parser.parse_args()

    missions = 40 * args.seeds
    times = {k: [] for k in ("local, 1 thread", "local, 2 threads", "Ray, 1 CPU", "Ray, 2 CPUs")}
    starts = {"Ray, 1 CPU": [], "Ray, 2 CPUs": []}
    reference = None
    for _ in range(args.repeats):
        for threads in (1, 2):
            t, rows = timed(lambda: mdlsim.sweep(seeds=args.seeds, threads=threads, progress=False))
            reference = reference or rows
            assert rows == reference
            times[f"local, {threads} thread{'s' if threads > 1 else ''}"].append(t)
        for cpus in (1, 2):
            name = f"Ray, {cpus} CPU{'s' if cpus > 1 else ''}"
            t0, _ = timed(lambda: ray.init(num_cpus=cpus, include_dashboard=False, log_to_driver=False))
            t, rows = timed(lambda: mdlsim.sweep(seeds=args.seeds, backend="ray", progress=False))
            ray.shutdown()
            assert rows == reference
            times[name].append(t)
            starts[name].append(t0)

    print(f"The dissertation's sweep, {args.seeds} seeds ({missions} missions); {os.cpu_count()} cores; "
          f"median (min–max) of {args.repeats}")
    print(f"{'':<18} {'wall (s)':>20} {'missions/s':>12}")
    for name, ts in times.items():
        med = statistics.median(ts)
        print(f"{name:<18} {med:>8.2f} ({min(ts):.2f}–{max(ts):.2f}) {missions / med:>12.0f}")
    for name, ts in starts.items():
        print(f"start-up of {name}: ray.init {statistics.median(ts):.1f} s (not in the sweep's time)")

    # Ray's cost per task: many tasks of one short mission, on one CPU, against the same
    # missions run locally on one thread.
    grid = {"base": "exp1-potato", "tdts": ["linear"], "axis": []}
    n = args.tiny_tasks
    local = [timed(lambda: mdlsim.sweep(grid, seeds=n, threads=1, progress=False))[0]
             for _ in range(args.repeats)]
    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False)
    on_ray = [timed(lambda: mdlsim.sweep(grid, seeds=n, backend="ray", task_seeds=1, progress=False))[0]
              for _ in range(args.repeats)]
    ray.shutdown()
    per_task = (statistics.median(on_ray) - statistics.median(local)) / n
    print(f"{n} tasks of one mission on 1 CPU: Ray {statistics.median(on_ray):.2f} s, local "
          f"{statistics.median(local):.2f} s: {per_task * 1e3:.1f} ms of overhead per task")
    return 0


if __name__ == "__main__":
    sys.exit(main())
