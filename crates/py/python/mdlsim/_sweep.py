"""Sweeps on this machine or on a Ray cluster, with the same rows and files either way.

A sweep has jobs ``0..N``: job ``k`` is cell (grid point) ``k // seeds`` at seed ``k % seeds``,
and each job gives one row per TDT. The Rust engine runs any range of jobs
(``_native.sweep_jobs``) and returns its rows as JSON that parses back to the same bits; the rows
of ranges that tile ``0..N``, joined in job order by ``_native.sweep_finish``, are the rows of the
whole sweep whatever order the ranges finished in, and the result files are written by the CLI's
own writers (the ``mdl-report`` crate). The local backend runs one range on the engine's threads;
the Ray backend cuts the sweep into tasks of one cell × a range of seeds, one Ray task each.
"""

from __future__ import annotations

import math
import os
import sys
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple

from . import _native
from ._native import InputError

#: ``(start, end, rows_json)``: the rows of jobs ``start..end``.
Chunk = Tuple[int, int, str]


class TaskRetryWarning(RuntimeWarning):
    """A sweep task failed (its worker died, its node was lost, it raised) and is run again."""


class SweepTaskError(RuntimeError):
    """Some sweep tasks failed on every attempt.

    ``rows`` holds the rows of the jobs that did finish, in job order; ``failed`` lists
    ``(start, end, reason)`` of the job ranges that did not.
    """

    def __init__(self, message: str, rows: List[Dict[str, Any]], failed: List[Tuple[int, int, str]]):
        super().__init__(message)
        self.rows = rows
        self.failed = failed


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C during a Ray sweep: ``rows`` holds the rows of the tasks that had finished, in job
    order, and ``missing`` the ``(start, end)`` job ranges that had not."""

    def __init__(self, rows: List[Dict[str, Any]], missing: List[Tuple[int, int]]):
        done = len(rows)
        super().__init__(f"sweep interrupted: {done} rows finished, {len(missing)} tasks not")
        self.rows = rows
        self.missing = missing


@dataclass(frozen=True)
class SweepSpec:
    """What every step of one sweep is told: the grid's TOML text (None: the dissertation's
    sweep), the name its errors use, the directory a relative ``base`` is tried in, the seeds and
    the ``set`` overrides. Small and picklable: it is what a Ray task receives."""

    grid_text: Optional[str]
    grid_name: str
    grid_dir: Optional[str]
    seeds: Optional[int]
    overrides: Tuple[Tuple[str, Any], ...]

    def args(self) -> tuple:
        return (self.grid_text, self.grid_name, self.grid_dir, self.seeds, list(self.overrides))


def maps_dir(maps: Optional[str], start: int, end: int) -> Optional[str]:
    """The directory of one task's maps under ``maps``: ``jobs-<start>-<end>``."""
    return None if maps is None else os.path.join(maps, f"jobs-{start}-{end}")


def run_chunk(spec: SweepSpec, start: int, end: int, threads: int, maps: Optional[str] = None) -> str:
    """Runs jobs ``start..end`` and returns their rows as JSON: the body of one Ray task. With
    ``maps``, every mission's maps are written under it (see :func:`maps_dir`)."""
    return _native.sweep_jobs(*spec.args(), start, end, threads, None, maps_dir(maps, start, end))


def tasks_of(jobs: int, seeds: int, task_seeds: int) -> List[Tuple[int, int]]:
    """The job ranges of the tasks: each one cell × at most ``task_seeds`` consecutive seeds."""
    out = []
    for first in range(0, jobs, seeds):
        for s in range(0, seeds, task_seeds):
            out.append((first + s, first + min(seeds, s + task_seeds)))
    return out


def default_task_seeds(jobs: int, seeds: int, cpus: int) -> int:
    """Whole cells per task, unless that makes fewer than two tasks per CPU: then the cells are
    cut by seed, down to one seed a task, so that every CPU has work to the end."""
    cells = max(1, jobs // seeds)
    want_tasks = 2 * max(1, cpus)
    if cells >= want_tasks:
        return seeds
    return max(1, min(seeds, (cells * seeds) // want_tasks))


class Bar:
    """A one-line progress bar on stderr over the sweep's missions (at most five redraws a
    second); does nothing when ``show`` is false."""

    def __init__(self, total: int, show: bool, what: str = "missions"):
        self.total, self.show, self.what = total, show, what
        self.done = 0
        self.started = time.monotonic()
        self.drawn = 0.0

    def advance(self, n: int = 1) -> None:
        self.done += n
        now = time.monotonic()
        if self.show and (now - self.drawn >= 0.2 or self.done >= self.total):
            self.drawn = now
            elapsed = now - self.started
            width = 30
            filled = width * self.done // max(1, self.total)
            left = elapsed / self.done * (self.total - self.done) if self.done else math.nan
            eta = f"~{left:.0f} s left" if not math.isnan(left) else ""
            sys.stderr.write(
                f"\r[{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total} {self.what}, "
                f"{elapsed:.0f} s elapsed {eta}   "
            )
            sys.stderr.flush()

    def close(self) -> None:
        if self.show and self.drawn:
            sys.stderr.write("\n")
            sys.stderr.flush()


def run_local(
    spec: SweepSpec, jobs: int, threads: int, progress: bool, maps: Optional[str]
) -> List[Chunk]:
    """The whole sweep as one range on ``threads`` threads of the Rust engine."""
    bar = Bar(jobs, progress)
    try:
        rows = _native.sweep_jobs(
            *spec.args(), 0, jobs, threads,
            (lambda done, total: bar.advance()) if progress else None, maps_dir(maps, 0, jobs),
        )
    finally:
        bar.close()
    return [(0, jobs, rows)]


def _import_ray() -> Any:
    try:
        import ray
    except ImportError as e:
        raise ImportError(
            "mdlsim.sweep(backend='ray') needs Ray on this machine and on every node: "
            "pip install 'ray>=2.9'"
        ) from e
    return ray


def _reason(e: BaseException) -> str:
    first = str(e).strip().splitlines()
    return f"{type(e).__name__}: {first[0] if first else ''}"[:300]


def run_ray(
    spec: SweepSpec,
    jobs: int,
    seeds: int,
    *,
    address: Optional[str],
    task_seeds: Optional[int],
    cpus_per_task: int,
    retries: int,
    progress: bool,
    maps: Optional[str],
) -> List[Chunk]:
    """Runs the sweep as Ray tasks and returns every task's chunk.

    Tasks run with Ray's own retries off: a task that fails — its worker killed, its node lost,
    an exception — is submitted again up to ``retries`` times, each failure reported as a
    :class:`TaskRetryWarning`; a task that fails every time ends the sweep with
    :class:`SweepTaskError` once every other task is done. An :class:`InputError` raised in a
    task is the sweep's own fault and is raised at once, never retried.
    """
    ray = _import_ray()
    started_here = not ray.is_initialized()
    if started_here:
        ray.init(address=address, include_dashboard=False, log_to_driver=False)
    try:
        cpus = int(ray.cluster_resources().get("CPU", 1))
        per = task_seeds if task_seeds is not None else default_task_seeds(jobs, seeds, cpus // cpus_per_task)
        ranges = tasks_of(jobs, seeds, per)
        remote = ray.remote(run_chunk).options(
            num_cpus=cpus_per_task, max_retries=0, retry_exceptions=False, name="mdlsim-sweep-task"
        )
        spec_ref = ray.put(spec)
        pending: Dict[Any, Tuple[int, int, int]] = {}

        def submit(start: int, end: int, attempt: int) -> None:
            ref = remote.remote(spec_ref, start, end, cpus_per_task, maps)
            pending[ref] = (start, end, attempt)

        for start, end in ranges:
            submit(start, end, 1)
        chunks: List[Chunk] = []
        failed: List[Tuple[int, int, str]] = []
        bar = Bar(jobs, progress)
        try:
            while pending:
                # A short timeout keeps Ctrl-C prompt while tasks run.
                ready, _ = ray.wait(list(pending), num_returns=1, timeout=0.5)
                for ref in ready:
                    start, end, attempt = pending.pop(ref)
                    try:
                        chunks.append((start, end, ray.get(ref)))
                        bar.advance(end - start)
                    except ray.exceptions.RayError as e:
                        # A task's InputError arrives as a RayTaskError that is one too.
                        if isinstance(e, InputError):
                            raise e.as_instanceof_cause() from None
                        if attempt > retries:
                            failed.append((start, end, _reason(e)))
                        else:
                            _warn_retry(start, end, attempt, e)
                            submit(start, end, attempt + 1)
        except KeyboardInterrupt:
            # The pending tasks are not cancelled: Ray 2.61's driver can fail an internal check
            # and abort the process when a task is cancelled as it ends (force or not), losing
            # the finished rows. A Ray instance started here stops below with its tasks; on a
            # cluster the tasks end with their range (ray.shutdown() or the driver's exit
            # stops them).
            missing = sorted((s, e) for s, e, _ in pending.values())
            raise SweepInterrupted(partial_rows(spec, chunks), missing) from None
        finally:
            bar.close()
        if failed:
            failed.sort()
            what = ", ".join(f"jobs {s}..{e} ({why})" for s, e, why in failed)
            raise SweepTaskError(
                f"mdlsim.sweep: {len(failed)} of {len(ranges)} tasks failed on all "
                f"{retries + 1} attempts: {what}",
                partial_rows(spec, chunks),
                failed,
            )
        return chunks
    finally:
        if started_here:
            ray.shutdown()


def partial_rows(spec: SweepSpec, chunks: Sequence[Chunk]) -> List[Dict[str, Any]]:
    """The rows of the chunks there are, in job order (an interrupted or failed sweep's)."""
    return _native.sweep_finish(*spec.args(), list(chunks), None, True)[0]


def _warn_retry(start: int, end: int, attempt: int, e: BaseException) -> None:
    warnings.warn(
        TaskRetryWarning(
            f"mdlsim.sweep: the task of jobs {start}..{end} failed on attempt {attempt} "
            f"({_reason(e)}); running it again"
        ),
        stacklevel=4,
    )


def check_out(out: Path) -> None:
    """Creates ``out`` and proves it writable before any mission runs."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / f".mdlsim-write-probe-{os.getpid()}"
        probe.touch(exist_ok=False)
        probe.unlink()
    except OSError as e:
        raise InputError(f"out = {os.fspath(out)!r}: the directory is not writable: {e}") from None


def run(
    spec: SweepSpec,
    *,
    backend: str,
    threads: Optional[int],
    out: Optional[Path],
    progress: Optional[bool],
    address: Optional[str],
    task_seeds: Optional[int],
    cpus_per_task: int,
    retries: int,
    maps: bool,
) -> Tuple[List[Dict[str, Any]], Optional[str]]:
    """Runs a sweep on ``backend`` and returns its rows (and its tables when ``out`` is given).
    With ``maps``, every mission's maps go under ``out/maps``."""
    jobs, seeds, _ = _native.sweep_plan(*spec.args())
    if progress is None:
        progress = sys.stderr.isatty()
    if maps and out is None:
        raise InputError("maps = True: needs out, the directory the maps are written under")
    if out is not None:
        check_out(out)
    maps_root = os.path.abspath(os.path.join(out, "maps")) if maps and out is not None else None

    if backend == "local":
        chunks = run_local(spec, jobs, threads or os.cpu_count() or 1, progress, maps_root)
    else:
        chunks = run_ray(
            spec,
            jobs,
            seeds,
            address=address,
            task_seeds=task_seeds,
            cpus_per_task=cpus_per_task,
            retries=retries,
            progress=progress,
            maps=maps_root,
        )
    return _native.sweep_finish(*spec.args(), chunks, None if out is None else os.fspath(out))
