"""`mdlsim.sweep(backend="ray")` on a local Ray cluster gives the local sweep's rows and the CLI's
files byte for byte, whatever order its tasks finish in, and runs a task again when its worker is
killed. Ray is installed by scripts/test-python.sh; nothing here is skipped without it."""

import glob
import json
import os
import random
import signal
import subprocess
import sys
import textwrap
import threading
import time
import warnings
from pathlib import Path

import pytest
import ray

import mdlsim
from mdlsim import _native, _sweep

from test_sweep import GRID as THREE_SEEDS

#: test_sweep's grid (2 × 2 points of experiment two, two TDTs) over 4 seeds.
GRID = THREE_SEEDS.replace("seeds = 3", "seeds = 4")
assert "seeds = 4" in GRID

#: Two points whose tasks of 24 missions each last about a second on the dev build: long enough
#: to be caught running.
SLOW = {"base": "exp2-2robots-full", "tdts": ["linear"],
        "axis": [{"key": "errors.movement_error", "values": [0.15, 0.25]}]}
SLOW_SEEDS = 48


@pytest.fixture(scope="module")
def cluster():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def files(out: Path) -> dict:
    return {p.name: p.read_bytes() for p in sorted(out.iterdir()) if not p.name.startswith(".")}


def cli_files(mdlsim_bin, out, *args):
    subprocess.run([mdlsim_bin, "sweep", *args, "--quiet", "--out", str(out)], check=True,
                   capture_output=True)
    return files(out)


def test_grid_on_ray_writes_the_cli_s_files_byte_for_byte(cluster, tmp_path, mdlsim_bin):
    grid = tmp_path / "grid.toml"
    grid.write_text(GRID)
    want = cli_files(mdlsim_bin, tmp_path / "cli", "--grid", str(grid))
    assert set(want) == {"runs.csv", "runs.json", "tables.txt"}
    # One seed a task: 16 tasks on 2 workers, finishing in whatever order they do.
    rows = mdlsim.sweep(grid, backend="ray", task_seeds=1, out=tmp_path / "ray", progress=False)
    assert files(tmp_path / "ray") == want
    local = mdlsim.sweep(grid, out=tmp_path / "local", threads=2)
    assert files(tmp_path / "local") == want
    assert rows == local == json.loads(want["runs.json"])
    assert len(rows) == 4 * 4 * 2


def test_the_paper_sweep_on_ray_writes_the_cli_s_tables_and_figures(cluster, tmp_path, mdlsim_bin):
    want = cli_files(mdlsim_bin, tmp_path / "cli", "--seeds", "2")
    assert len([n for n in want if n.endswith(".svg")]) == 19
    mdlsim.sweep(seeds=2, backend="ray", out=tmp_path / "ray", progress=False)
    got = files(tmp_path / "ray")
    assert got.keys() == want.keys()
    for name in want:
        assert got[name] == want[name], name


def test_chunks_join_in_job_order_whatever_order_they_come_in(tmp_path):
    spec = _sweep.SweepSpec(GRID, "grid.toml", None, 3, ())
    jobs, seeds, per_job = _native.sweep_plan(*spec.args())
    assert (jobs, seeds, per_job) == (4 * 3, 3, 2)
    ranges = _sweep.tasks_of(jobs, seeds, 2)
    # Each task is one point × at most two seeds.
    assert ranges == [(0, 2), (2, 3), (3, 5), (5, 6), (6, 8), (8, 9), (9, 11), (11, 12)]
    chunks = [(a, b, _sweep.run_chunk(spec, a, b, 1)) for a, b in ranges]
    whole, _ = _native.sweep_finish(*spec.args(), chunks, None)
    assert whole == mdlsim.sweep(GRID, seeds=3)
    for trial in range(5):
        shuffled = chunks[:]
        random.Random(trial).shuffle(shuffled)
        assert _native.sweep_finish(*spec.args(), shuffled, None)[0] == whole
    # A missing or doubled chunk is refused, naming the jobs; a partial join keeps what is there.
    with pytest.raises(mdlsim.InputError, match=r"chunks: jobs 3\.\.5 do not follow jobs \.\.2"):
        _native.sweep_finish(*spec.args(), chunks[:1] + chunks[2:], None)
    with pytest.raises(mdlsim.InputError, match=r"chunks: they end at job 11"):
        _native.sweep_finish(*spec.args(), chunks[:-1], None)
    with pytest.raises(mdlsim.InputError, match=r"do not follow"):
        _native.sweep_finish(*spec.args(), chunks + chunks[:1], None)
    partial, tables = _native.sweep_finish(*spec.args(), chunks[:1] + chunks[2:], None, True)
    assert tables is None
    assert partial == whole[:4] + whole[6:]
    # Rows that do not match their range are refused too.
    with pytest.raises(mdlsim.InputError, match=r"rows of jobs 0\.\.3: 4 rows, expected 6"):
        _native.sweep_finish(*spec.args(), [(0, 3, chunks[0][2])] + chunks[2:], None)


def task_processes():
    """Process ids of Ray workers running a sweep task now (Ray titles them by task name)."""
    pids = []
    for path in glob.glob("/proc/[0-9]*/cmdline"):
        try:
            with open(path, "rb") as f:
                title = f.read().split(b"\0")[0]
        except OSError:
            continue
        if title == b"ray::mdlsim-sweep-task":
            pids.append(int(path.split("/")[2]))
    return pids


class Killer(threading.Thread):
    """Kills (SIGKILL) up to `limit` Ray workers while they run a sweep task."""

    def __init__(self, limit):
        super().__init__(daemon=True)
        self.limit, self.killed, self.done = limit, [], threading.Event()

    def run(self):
        while not self.done.is_set() and len(self.killed) < self.limit:
            for pid in task_processes():
                if pid not in self.killed and len(self.killed) < self.limit:
                    try:
                        os.kill(pid, signal.SIGKILL)
                        self.killed.append(pid)
                    except ProcessLookupError:
                        pass
            time.sleep(0.01)


def test_a_worker_killed_mid_task_is_retried_and_the_rows_do_not_change(cluster):
    local = mdlsim.sweep(SLOW, seeds=SLOW_SEEDS)
    killer = Killer(limit=1)
    killer.start()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        rows = mdlsim.sweep(SLOW, seeds=SLOW_SEEDS, backend="ray", task_seeds=SLOW_SEEDS // 2,
                            progress=False)
    killer.done.set()
    killer.join()
    assert len(killer.killed) == 1, "no task was caught running"
    retried = [w for w in caught if issubclass(w.category, mdlsim.TaskRetryWarning)]
    assert len(retried) == 1, [str(w.message) for w in caught]
    assert "failed on attempt 1" in str(retried[0].message)
    assert rows == local


def test_a_task_failing_every_attempt_is_reported_not_dropped(cluster):
    # Two tasks (one a point), each killed on both of its attempts (1 + 1 retry).
    killer = Killer(limit=4)
    killer.start()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with pytest.raises(mdlsim.SweepTaskError) as e:
            mdlsim.sweep(SLOW, seeds=SLOW_SEEDS, backend="ray", task_seeds=SLOW_SEEDS, retries=1,
                         progress=False)
    killer.done.set()
    killer.join()
    assert len(killer.killed) == 4
    assert [(a, b) for a, b, _ in e.value.failed] == [(0, SLOW_SEEDS), (SLOW_SEEDS, 2 * SLOW_SEEDS)]
    assert "2 of 2 tasks failed on all 2 attempts" in str(e.value)
    assert e.value.rows == []
    assert sum(issubclass(w.category, mdlsim.TaskRetryWarning) for w in caught) == 2


def test_python_m_mdlsim_sweep_on_ray_matches_the_cli(tmp_path, mdlsim_bin):
    grid = tmp_path / "grid.toml"
    grid.write_text(GRID.replace("seeds = 4", "seeds = 2"))
    want = cli_files(mdlsim_bin, tmp_path / "cli", "--grid", str(grid), "--set", "radio.latency=0.5")
    out = tmp_path / "py"
    # A process of its own, which starts (and stops) a Ray instance for the sweep.
    done = subprocess.run(
        [sys.executable, "-m", "mdlsim", "sweep", "--grid", str(grid), "--ray", "local",
         "--set", "radio.latency=0.5", "--quiet", "--out", str(out)],
        capture_output=True, text=True, timeout=300,
    )
    assert done.returncode == 0, done.stderr
    assert files(out) == want
    assert want["tables.txt"].decode() in done.stdout
    assert "8 missions in" in done.stdout and "on Ray" in done.stdout


def test_ctrl_c_during_a_ray_sweep_raises_with_the_finished_rows(tmp_path):
    script = tmp_path / "interrupt.py"
    script.write_text(textwrap.dedent(f"""
        import json, mdlsim
        try:
            mdlsim.sweep({SLOW!r}, seeds=200, backend="ray", task_seeds=4, progress=False)
        except mdlsim.SweepInterrupted as e:
            print(json.dumps({{"rows": len(e.rows), "missing": e.missing}}))
    """))
    # The child takes Ctrl-C as a terminal would give it, even when this test runs where SIGINT
    # is ignored (a background job of a shell without job control): Python installs its
    # KeyboardInterrupt handler only if SIGINT is not ignored when it starts.
    child = subprocess.Popen(
        [sys.executable, str(script)],
        stdout=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    # Interrupt once the tasks run (the child's Ray instance is up).
    deadline = time.monotonic() + 120
    while not task_processes() and time.monotonic() < deadline:
        time.sleep(0.02)
    time.sleep(0.5)
    child.send_signal(signal.SIGINT)
    out, _ = child.communicate(timeout=120)
    report = json.loads(out.strip().splitlines()[-1])
    jobs = 2 * 200
    assert report["missing"], "the sweep ended before the interrupt"
    # The finished rows and the missing ranges account for every job, one row per job.
    assert report["rows"] + sum(b - a for a, b in report["missing"]) == jobs


def test_maps_on_request_are_written_a_directory_per_task_and_match_the_cli(cluster, tmp_path,
                                                                              mdlsim_bin):
    grid = {"base": "exp2-2robots-full", "tdts": ["linear"],
            "axis": [{"key": "errors.movement_error", "values": [0.15, 0.25]}]}
    rows = mdlsim.sweep(grid, seeds=3, backend="ray", task_seeds=2, out=tmp_path / "ray",
                        maps=True, progress=False)
    maps = tmp_path / "ray" / "maps"
    # Tasks: point 0 seeds 0–1 and 2, point 1 seeds 0–1 and 2.
    assert sorted(p.name for p in maps.iterdir()) == ["jobs-0-2", "jobs-2-3", "jobs-3-5", "jobs-5-6"]
    missions = sorted(maps.glob("jobs-*/point-*"))
    assert [m.name for m in missions] == ["point-0-seed-0", "point-0-seed-1", "point-0-seed-2",
                                          "point-1-seed-0", "point-1-seed-1", "point-1-seed-2"]
    names = {"truth"} | {f"robot-{r}-{m}" for r in range(2)
                         for m in ("local", "local-raw", "global", "coverage")}
    for m in missions:
        assert {p.name for p in m.iterdir()} == {f"{n}.{e}" for n in names for e in ("pgm", "yaml")}
    assert len(rows) == 6
    # Point 1 (movement error 0.25), seed 2, robot 1: the maps `mdlsim export` writes.
    mission = maps / "jobs-5-6" / "point-1-seed-2"
    for kind in ("local", "local-raw", "global", "coverage"):
        out = tmp_path / f"cli-{kind}"
        subprocess.run([mdlsim_bin, "export", "exp2-2robots-full", "--map", kind, "--robot", "1",
                        "--set", "errors.movement_error=0.25", "--set", "seed=2", "--out", str(out)],
                       check=True, capture_output=True)
        assert (out / f"{kind}-1.pgm").read_bytes() == (mission / f"robot-1-{kind}.pgm").read_bytes(), kind
        assert (out / f"{kind}-1.yaml").read_text().replace(f"{kind}-1.pgm", "X") == \
            (mission / f"robot-1-{kind}.yaml").read_text().replace(f"robot-1-{kind}.pgm", "X")
    # The local backend writes the same maps, in one directory for its one task.
    mdlsim.sweep(grid, seeds=3, out=tmp_path / "local", maps=True, threads=2)
    local = tmp_path / "local" / "maps" / "jobs-0-6"
    for m in missions:
        for p in m.iterdir():
            assert (local / m.name / p.name).read_bytes() == p.read_bytes(), p
    with pytest.raises(mdlsim.InputError, match="maps = True: needs out"):
        mdlsim.sweep(grid, seeds=1, maps=True)
