"""mdlsim — cooperative multi-robot mapping with after-the-fact map correction.

A simulator of Smailus (2001), "Mapping by Cooperative Mobile Robots": robots map unknown terrain
by dead reckoning, record every reading and motion as a Map Description Statement, and correct
their maps afterwards when a waypoint reveals the accumulated position error, with a Time
Dependent Transform (TDT).

Quick start::

    import mdlsim
    sc = mdlsim.preset("exp1-potato")       # a shipped scenario (mdlsim.presets() lists them)
    sc.seed = 7
    sc.set("errors.movement_error", 0.2)    # any key of docs/scenarios.md, validated
    res = sc.run()                          # the GIL is released while it runs
    res.duration                            # simulated seconds the mission lasted
    res.truth                               # uint8 (H, W): 255 occupied, 0 free
    robot = res.robots[0]
    robot.local_map(corrected=True)         # uint8 (H, W), band b1: 0 free .. 255 occupied
    robot.known(corrected=True)             # bool (H, W), band b2
    res.global_map(robot=0)                 # masked uint8 (H, W): unknown cells masked
    res.metrics["robots"][0]["corrected"]   # coverage, accuracy, IoU, obstacle distance
    robot.log                               # numpy structured array of the statements
    robot.repaint(tdt="stepped")            # -> (occupancy, known) re-corrected
    mdlsim.sweep(grid, seeds=10)            # list of dicts, the rows of `mdlsim sweep`

Orientation: every map is (height, width) with row 0 at the *top* — the highest y, north up —
and column 0 at the left (x = origin), as `mdlsim export` and `mdlsim run --png` draw them, so
``plt.imshow(m)`` shows the world the right way up. ``m[::-1]`` (a view) puts row 0 at y = 0,
the order the Rust crates store cells in. Arrays a result hands out are read-only views of data
made once per result; ``np.array(m)`` gives an editable copy.

Bad input (an unknown preset, key or TDT, a value the scenario format refuses) raises
:class:`InputError`, a ``ValueError`` whose message names the key and the value.

See docs/python.md for the whole API.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, NamedTuple, Optional, Tuple, Union

import numpy as np

from . import _native, _sweep
from ._native import InputError
from ._sweep import SweepInterrupted, SweepTaskError, TaskRetryWarning

#: A robot program written in Python: observation dict in, action out (see :meth:`Scenario.run`).
Program = Callable[[Dict[str, Any]], Any]

#: The commands an action can name, in the order ``mdlsim.env``'s ``Discrete`` space numbers them.
COMMANDS: Tuple[str, ...] = tuple(_native.command_names())

__all__ = [
    "COMMANDS",
    "COVERAGE_AGREE",
    "COVERAGE_DISAGREE",
    "COVERAGE_UNKNOWN",
    "FREE",
    "OCCUPIED",
    "TDT_NAMES",
    "Grid",
    "InputError",
    "Program",
    "Result",
    "RobotResult",
    "Scenario",
    "Statement",
    "SweepInterrupted",
    "SweepTaskError",
    "TaskRetryWarning",
    "preset",
    "presets",
    "sweep",
    "sweep_frame",
]

#: The version of mdlsim (the Rust crates' and the package's).
__version__: str = _native.__version__

#: The TDT engines a log can be (re-)corrected with.
TDT_NAMES: Tuple[str, ...] = tuple(_native.tdt_names())
#: Band b1 (and truth) value of a cell believed free.
FREE = 0
#: Band b1 (and truth) value of a cell believed occupied.
OCCUPIED = 255
#: Coverage map: the robot's global map agrees with the truth (``mdlsim export --map coverage``).
COVERAGE_AGREE = 254
#: Coverage map: the global map disagrees with the truth.
COVERAGE_DISAGREE = 0
#: Coverage map: the global map does not know the cell.
COVERAGE_UNKNOWN = 205


def presets() -> List[str]:
    """The shipped scenarios' names (the dissertation's experiments first)."""
    return list(_native.presets())


def preset(name: str) -> "Scenario":
    """A shipped scenario by name; :class:`InputError` names the valid ones otherwise."""
    return Scenario(_native.Scenario.preset(name))


def _view(storage: np.ndarray) -> np.ndarray:
    """A read-only view of a band with row 0 at the top (north up); no copy."""
    view = storage[::-1]
    view.flags.writeable = False
    return view


class Scenario:
    """Everything a mission needs; the file format is documented key by key in docs/scenarios.md.

    Build one with :func:`preset`, :meth:`from_toml` or :meth:`from_file`; change it with
    :meth:`set` or the :attr:`seed` attribute; :meth:`run` it.
    """

    __slots__ = ("_native",)

    def __init__(self, native: "_native.Scenario") -> None:
        if not isinstance(native, _native.Scenario):
            raise TypeError(
                f"Scenario({native!r}): build a scenario with mdlsim.preset(name), "
                "Scenario.from_toml(text) or Scenario.from_file(path)"
            )
        self._native = native

    @classmethod
    def from_toml(cls, text: str) -> "Scenario":
        """Parses and validates a scenario file's text."""
        return cls(_native.Scenario.from_toml(text))

    @classmethod
    def from_file(cls, path: Union[str, "os.PathLike[str]"]) -> "Scenario":
        """Reads and validates a scenario file."""
        return cls(_native.Scenario.from_file(os.fspath(path)))

    @property
    def name(self) -> str:
        return self._native.name

    @property
    def seed(self) -> int:
        """The mission seed: same scenario and seed, same mission, bit for bit."""
        return self._native.seed

    @seed.setter
    def seed(self, value: int) -> None:
        self._native.seed = value

    @property
    def tdt(self) -> str:
        """The TDT the robots correct with during the mission (set it with ``set("tdt", ...)``)."""
        return self._native.tdt

    @property
    def robot_count(self) -> int:
        return self._native.robot_count

    def set(self, key: str, value: Any) -> "Scenario":
        """Sets one key and validates the whole scenario like a file; returns the scenario.

        ``key`` is a dotted path as in docs/scenarios.md, arrays by index (``robots.0.start.x``);
        ``value`` a bool, int, float, str, list or dict. An int where the scenario holds a float
        becomes that float. On failure :class:`InputError` names the key and value and nothing
        changes.
        """
        self._native.set(key, value)
        return self

    def to_toml(self) -> str:
        """The scenario in the file format (readable by :meth:`from_toml` and the CLI)."""
        return self._native.to_toml()

    def copy(self) -> "Scenario":
        """An independent copy: setting a key or the seed of one leaves the other as it was."""
        return Scenario(self._native.copy())

    def __copy__(self) -> "Scenario":
        return self.copy()

    def __deepcopy__(self, memo: Dict[int, Any]) -> "Scenario":
        return self.copy()

    def __reduce__(self) -> Tuple[Any, Tuple[str]]:
        # Pickled as its scenario file: the format is the scenario's whole state.
        return (Scenario.from_toml, (self.to_toml(),))

    def run(self, programs: Optional[Mapping[int, "Program"]] = None) -> "Result":
        """Runs the mission to its end (the GIL is released meanwhile).

        ``programs`` maps robot indices to Python callables that drive those robots in place of
        the scenario's program (the others run it as usual). Each time its robot is ready for a
        command, a callable is called with the robot's observation (a dict: ``robot``, ``time``,
        ``pose`` ``{x, y, heading}``, ``last`` — what its last command perceived, ``known_free_local``,
        ``known_free_global``, ``statements``, ``fixes``, ``maps_received``, ``maps_sent``,
        ``messages`` — the teammates' notes heard since the last call —, ``sonar_mounts``; see
        docs/python.md) and
        returns an action: ``"sonar"``, ``"contact"``, ``"query"``, ``"fix"`` (query, and take an
        answer as a fix), ``"deploy"``, ``"idle"``, ``"finish"``, ``("move", distance)``,
        ``("rotate", radians)``, ``("wait", seconds)``, ``("send", text)`` (a note to the team,
        out with the next map exchange), or ``None`` (idle). Every command becomes
        a statement of the robot's log and the robot exchanges maps like the others; nothing of
        ground truth reaches the callable. An exception it raises ends the mission and is
        raised here.
        """
        if programs is None:
            return Result(self._native.run())
        return Result(self._native.run(dict(programs)))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Scenario) and self._native == other._native

    def __repr__(self) -> str:
        return repr(self._native)


class Grid(NamedTuple):
    """Geometry of every map of a result: cells, cell size and the lower-left corner."""

    width: int
    height: int
    #: World units per cell side.
    resolution: float
    origin_x: float
    origin_y: float

    @property
    def extent(self) -> Tuple[float, float, float, float]:
        """(left, right, bottom, top) in world units, for ``plt.imshow(m, extent=...)``."""
        return (
            self.origin_x,
            self.origin_x + self.width * self.resolution,
            self.origin_y,
            self.origin_y + self.height * self.resolution,
        )


@dataclass(frozen=True)
class Statement:
    """One Map Description Statement (Eq. 19) as Python objects.

    ``action`` is the action/reaction pair as a dict with a ``kind`` key (``move``, ``rotate``,
    ``sonar_ring``, ``laser``, ``contact``, ``waypoint_fix``, ``system``), or None; ``brush`` and
    ``corfac`` are the statement's brush and its own correction factor (empty when it has none);
    ``correction`` is the pose correction painting applies, (dx, dy, dθ), inherited from the last
    fix when the statement has no own CorFac.
    """

    index: int
    #: Seconds on the robot's clock when the statement was taken (Eq. 20).
    time: float
    x: Optional[float]
    y: Optional[float]
    theta: Optional[float]
    config: Optional[int]
    action: Optional[Dict[str, Any]]
    brush: Dict[str, Any]
    corfac: Dict[str, Any]
    correction: Tuple[float, float, float]

    @property
    def kind(self) -> str:
        return self.action["kind"] if self.action else "none"


def _log_array(columns: Dict[str, Any]) -> np.ndarray:
    """The log columns as one structured array (fields in docs/python.md)."""
    ranges = columns["ranges"]
    n, ring = ranges.shape
    kinds = columns["kind"]
    brushes = columns["brush"]
    dtype = np.dtype(
        [
            ("time", np.float64),
            ("x", np.float64),
            ("y", np.float64),
            ("theta", np.float64),
            ("config", np.int32),
            ("kind", f"U{max([12] + [len(k) for k in kinds])}"),
            ("commanded", np.float64),
            ("reported", np.float64),
            ("ranges", np.float64, (ring,)),
            ("waypoint", np.int64),
            ("brush", f"U{max([10] + [len(b) for b in brushes])}"),
            ("dx", np.float64),
            ("dy", np.float64),
            ("dtheta", np.float64),
            ("own_correction", np.bool_),
        ]
    )
    out = np.empty(n, dtype=dtype)
    for name in dtype.names:
        out[name] = columns[name]
    out.flags.writeable = False
    return out


class RobotResult:
    """One robot's share of a mission: its local maps, global map, log and metrics."""

    __slots__ = ("_native", "_summary", "_log", "index", "_mission")

    def __init__(self, native: "_native.RobotResult", index: int, mission: "Result") -> None:
        self._native = native
        self._mission = mission
        self._summary: Dict[str, Any] = json.loads(native.summary_json)
        self._log: Optional[np.ndarray] = None
        self.index = index

    def __reduce__(self) -> Tuple[Any, Tuple[Any, int]]:
        # A robot's result holds its mission's truth and grid: it pickles with its mission.
        return (_robot_of, (self._mission, self.index))

    def local_map(self, corrected: bool = True) -> np.ndarray:
        """Band b1 of the local map, uint8 (H, W), row 0 at the top: 0 free .. 255 occupied.

        Local maps hold only 0 and 255; unknown cells hold 0, so read :meth:`known` too.
        """
        n = self._native
        return _view(n.corrected_occupancy if corrected else n.raw_occupancy)

    def known(self, corrected: bool = True) -> np.ndarray:
        """Band b2 of the local map, bool (H, W), row 0 at the top: True where the robot knows."""
        n = self._native
        return _view(n.corrected_known if corrected else n.raw_known).view(np.bool_)

    def global_map(self) -> np.ma.MaskedArray:
        """The fused global map (Eq. 16): a masked uint8 (H, W) array, row 0 at the top.

        Values are the known-weighted mean of the team's b1 (0 free .. 255 occupied); cells no
        robot knows are masked (``.mask`` True; ``.filled(COVERAGE_UNKNOWN)`` marks them 205 as
        map_server does).
        """
        n = self._native
        known = _view(n.global_known).view(np.bool_)
        return np.ma.MaskedArray(
            _view(n.global_occupancy), mask=~known, fill_value=COVERAGE_UNKNOWN
        )

    def global_known(self) -> np.ndarray:
        """Band b2 of the global map, bool (H, W), row 0 at the top."""
        return _view(self._native.global_known).view(np.bool_)

    def coverage_map(self) -> np.ndarray:
        """The global map against the truth (Fig. 46), uint8 (H, W), row 0 at the top.

        254 agreement (known, and occupied exactly where the truth is), 0 disagreement, 205
        unknown — the values of ``mdlsim export --map coverage``'s PGM.
        """
        return _view(self._native.coverage)

    @property
    def metrics(self) -> Dict[str, Any]:
        """Raw, corrected and global metrics, the statements' position error raw and corrected
        (``position_error_raw``/``position_error_corrected``, world units), counters, poses and
        whether the program finished."""
        return self._summary

    @property
    def true_locations(self) -> np.ndarray:
        """Where the robot truly was at each statement: float64 (statements, 2), x and y.

        Row ``i`` pairs with ``log[i]``: ``hypot(log["x"] - true_locations[:, 0], ...)`` is the
        raw position error of each statement, and with ``log["dx"]``/``log["dy"]`` added the
        corrected one (their means are ``metrics["position_error_raw"]``/``["..._corrected"]``).
        """
        array = self._native.true_locations()
        array.flags.writeable = False
        return array

    @property
    def log(self) -> np.ndarray:
        """The statements as a read-only numpy structured array (fields in docs/python.md)."""
        if self._log is None:
            self._log = _log_array(self._native.log_columns())
        return self._log

    def log_columns(self) -> Dict[str, np.ndarray]:
        """:attr:`log` as flat 1-D columns, the sonar ring split into ``range_0`` ..
        ``range_{n-1}``: what ``pandas.DataFrame`` takes as it is."""
        log = self.log
        out: Dict[str, np.ndarray] = {}
        for name in log.dtype.names:
            column = log[name]
            if column.ndim == 1:
                out[name] = column
            else:
                for k in range(column.shape[1]):
                    out[f"range_{k}"] = column[:, k]
        return out

    def log_frame(self) -> "Any":
        """:meth:`log_columns` as a pandas DataFrame, one row a statement (needs pandas)."""
        return _pandas().DataFrame(self.log_columns())

    @property
    def path(self) -> np.ndarray:
        """The robot's poses over time, a read-only structured array with one row whenever its
        true or believed pose had changed when a command ended (so a move the mission's end cut
        short is not in it): ``time`` (s), the true ``x``, ``y``, ``heading``
        (radians, unwrapped) and the believed ``believed_x``, ``believed_y``,
        ``believed_heading`` (corrected by every fix so far)."""
        columns = self._native.path_columns()
        dtype = np.dtype([(name, np.float64) for name in columns])
        out = np.empty(len(columns["time"]), dtype=dtype)
        for name in columns:
            out[name] = columns[name]
        out.flags.writeable = False
        return out

    def statements(self) -> List[Statement]:
        """The statements as Python objects, in time order."""
        raw = json.loads(self._native.statements_json())
        log = self.log
        out = []
        for i, s in enumerate(raw):
            pos = s.get("position") or {}
            loc = pos.get("location")
            out.append(
                Statement(
                    index=i,
                    time=s["time"],
                    x=loc["x"] if loc else None,
                    y=loc["y"] if loc else None,
                    theta=pos.get("rotation"),
                    config=pos.get("config"),
                    action=s.get("action_reaction"),
                    brush=s.get("brush", {}),
                    corfac=s.get("corfac", {}),
                    correction=(
                        float(log["dx"][i]),
                        float(log["dy"][i]),
                        float(log["dtheta"][i]),
                    ),
                )
            )
        return out

    def fixes(self) -> List[Dict[str, Any]]:
        """The fixes applied to the log: where, the detected error Δ and the resulting correction."""
        return json.loads(self._native.fixes_json())

    def repaint(self, tdt: str = "linear") -> Tuple[np.ndarray, np.ndarray]:
        """Re-corrects a copy of the log with TDT ``tdt`` and repaints it.

        Returns (occupancy uint8, known bool), (H, W), row 0 at the top. The raw record and this
        robot's maps do not change. ``tdt`` is one of :data:`TDT_NAMES`.
        """
        occupancy, known, _ = self._native.repaint(tdt)
        return _view(occupancy), _view(known).view(np.bool_)

    def rescore(self, tdt: str = "linear") -> Dict[str, Any]:
        """The metrics of the local map re-corrected with ``tdt`` (as ``metrics["corrected"]``),
        and ``position_error``: the statements' mean position error under that correction."""
        _, _, metrics = self._native.repaint(tdt)
        return json.loads(metrics)

    def __repr__(self) -> str:
        return f"RobotResult(index={self.index}, statements={self._summary['statements']})"


def _result_from_json(name: str, text: str, scenario: Optional[str] = None) -> "Result":
    """A :class:`Result` from its pickle (``Result.__reduce__``): the result's JSON and the
    scenario's TOML, which the ``heading`` and ``smoothing`` re-corrections read the robots'
    error models from."""
    return Result(_native.MissionResult.from_json(name, text, scenario))


def _robot_of(result: "Result", index: int) -> "RobotResult":
    """A :class:`RobotResult` from its pickle: its mission's, and its number."""
    return result.robots[index]


class Result:
    """What a mission gave: the truth, every robot's maps and log, and the metrics. Pickles
    (and so crosses to process pools) with everything in it."""

    __slots__ = ("_native", "robots", "metrics", "grid")

    def __init__(self, native: "_native.MissionResult") -> None:
        self._native = native
        self.robots: List[RobotResult] = [
            RobotResult(r, i, self) for i, r in enumerate(native.robots)
        ]
        summary = json.loads(native.summary_json)
        summary["robots"] = [r.metrics for r in self.robots]
        #: What ended the mission (``end``), its simulated ``duration`` in seconds, ``seed``,
        #: ``tdt``, the radio counters, the mean Cov raw and corrected over the robots with their
        #: gains, and per robot the raw, corrected and global metrics and the counters.
        self.metrics: Dict[str, Any] = summary
        self.grid = Grid(*native.grid)

    def __reduce__(self) -> Tuple[Any, Tuple[str, str, Optional[str]]]:
        # Pickled as the whole Rust result in JSON, every float to the same bits, with the
        # scenario it ran.
        return (
            _result_from_json,
            (self._native.name, self._native.to_json(), self._native.scenario_toml()),
        )

    @property
    def truth(self) -> np.ndarray:
        """Ground truth at mission end, uint8 (H, W), row 0 at the top: 255 occupied, 0 free."""
        return _view(self._native.truth)

    @property
    def end(self) -> str:
        """What ended the mission: completed, time_limit, all_robots_dead, coverage_reached,
        free_known_reached."""
        return self.metrics["end"]

    @property
    def duration(self) -> float:
        """The mission's simulated duration in seconds: the clock when it ended (at most the
        scenario's ``time_limit``)."""
        return self.metrics["duration"]

    def global_map(self, robot: int = 0) -> np.ma.MaskedArray:
        """Robot ``robot``'s fused global map; unknown cells masked (:meth:`RobotResult.global_map`)."""
        return self._robot(robot).global_map()

    def coverage_map(self, robot: int = 0) -> np.ndarray:
        """Robot ``robot``'s global map against the truth: 254 agree, 0 disagree, 205 unknown."""
        return self._robot(robot).coverage_map()

    def _robot(self, robot: int) -> RobotResult:
        if not isinstance(robot, (int, np.integer)) or not 0 <= robot < len(self.robots):
            raise InputError(
                f"robot = {robot!r}: the mission has {len(self.robots)} robot(s), numbered from 0"
            )
        return self.robots[int(robot)]

    def __repr__(self) -> str:
        m = self.metrics
        return (
            f"Result(end={m['end']!r}, duration={m['duration']:g} s, seed={m['seed']}, "
            f"robots={len(self.robots)})"
        )


GridLike = Union[None, str, "os.PathLike[str]", Mapping[str, Any]]


def _grid_source(grid: GridLike) -> Tuple[Optional[str], str, Optional[str]]:
    """(TOML text or None, the name errors use, the directory relative bases are tried in)."""
    if grid is None:
        return None, "", None
    if isinstance(grid, Mapping):
        return _native.toml_text(dict(grid)), "<dict>", None
    if isinstance(grid, os.PathLike) or (
        isinstance(grid, str) and "\n" not in grid and "=" not in grid
    ):
        path = Path(os.fspath(grid))
        if not path.is_file():
            raise InputError(f"grid = {os.fspath(grid)!r}: no such grid file")
        return path.read_text(encoding="utf-8"), str(path), str(path.parent)
    if isinstance(grid, str):
        return grid, "<string>", None
    raise InputError(
        f"grid = {grid!r}: expected None (the paper's sweep), a grid file path, TOML text or a dict"
    )


def sweep(
    grid: GridLike = None,
    *,
    seeds: Optional[int] = None,
    threads: Optional[int] = None,
    set: Optional[Mapping[str, Any]] = None,
    backend: str = "local",
    out: Union[None, str, "os.PathLike[str]"] = None,
    progress: Optional[bool] = None,
    address: Optional[str] = None,
    task_seeds: Optional[int] = None,
    cpus_per_task: int = 1,
    retries: int = 3,
    maps: bool = False,
) -> List[Dict[str, Any]]:
    """Runs a sweep and returns one dict per mission and TDT: the rows of ``mdlsim sweep``.

    ``grid`` is None for the dissertation's experiments (60 cells, each mission corrected with
    linear, stepped and scaled-stepped), or a grid as ``mdlsim sweep --grid`` reads it: a path
    to the file, its TOML text, or the same tables as a dict, e.g.
    ``{"base": "exp2-2robots-full", "tdts": ["linear"], "axis": [{"key":
    "errors.movement_error", "values": [0.15, 0.25]}]}``. A relative ``base`` path is tried as
    given, then beside the grid file.

    ``seeds`` runs seeds 0..N (default: the grid's ``seeds``, else 30); ``set`` overrides
    scenario keys in every mission (like ``--set``). ``out``, if given, receives the CLI's files:
    ``runs.csv``, ``runs.json``, ``tables.txt`` and, for the dissertation's sweep, the figures —
    byte for byte those of ``mdlsim sweep --out`` for the same sweep. ``maps=True`` also writes
    every mission's maps (the truth; each robot's corrected and raw local map, global map and
    coverage map, as ROS map_server PGM + YAML, as the mission ran, before any re-correction)
    under ``out/maps/jobs-<start>-<end>/`` (one directory a task) ``/point-<p>-seed-<s>/``
    (``cell-`` for the dissertation's sweep); they are never sent to the driver. ``progress``
    draws a bar on stderr (default: when stderr is a terminal).

    ``backend="local"`` runs the missions on ``threads`` threads (default: every core; the count
    does not change the numbers) with the GIL released. ``backend="ray"`` runs them as tasks on a
    Ray cluster — ``address`` as :func:`ray.init` takes it (``"auto"``, ``"ray://host:10001"``;
    None with Ray not yet initialised starts a local instance for this sweep) — each task one
    cell (grid point) × up to ``task_seeds`` seeds (default: whole cells, cut smaller when there
    are fewer than two tasks per CPU) on ``cpus_per_task`` CPUs. A failed task is run again up to
    ``retries`` times, each failure reported as a :class:`TaskRetryWarning`; the rows and files
    are identical to the local backend's whatever the number of workers and the order tasks
    finish in. See docs/cluster.md.
    """
    text, name, directory = _grid_source(grid)
    for arg, value, least in (
        ("seeds", seeds, 1),
        ("threads", threads, 1),
        ("task_seeds", task_seeds, 1),
        ("cpus_per_task", cpus_per_task, 1),
        ("retries", retries, 0),
    ):
        if value is not None and (
            isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < least
        ):
            raise InputError(f"{arg} = {value!r}: must be an integer >= {least}")
    if backend not in ("local", "ray"):
        raise InputError(f"backend = {backend!r}: must be 'local' or 'ray'")
    if backend == "local" and (address is not None or task_seeds is not None):
        raise InputError("address and task_seeds are for backend='ray'")
    spec = _sweep.SweepSpec(
        text, name, directory, None if seeds is None else int(seeds), tuple((set or {}).items())
    )
    rows, _ = _sweep.run(
        spec,
        backend=backend,
        threads=None if threads is None else int(threads),
        out=None if out is None else Path(os.fspath(out)),
        progress=progress,
        address=address,
        task_seeds=None if task_seeds is None else int(task_seeds),
        cpus_per_task=int(cpus_per_task),
        retries=int(retries),
        maps=bool(maps),
    )
    return list(rows)


def _pandas() -> Any:
    try:
        import pandas as pd
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("this needs pandas: pip install pandas") from e
    return pd


def sweep_frame(
    grid: GridLike = None,
    *,
    seeds: Optional[int] = None,
    threads: Optional[int] = None,
    set: Optional[Mapping[str, Any]] = None,
) -> "Any":
    """:func:`sweep` as a pandas DataFrame (needs pandas installed)."""
    try:
        import pandas as pd
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("mdlsim.sweep_frame needs pandas: pip install pandas") from e
    return pd.DataFrame(sweep(grid, seeds=seeds, threads=threads, set=set))
