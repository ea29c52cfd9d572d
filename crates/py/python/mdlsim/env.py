"""A mission as a PettingZoo ``ParallelEnv``: each driven robot is an agent.

::

    from mdlsim.env import MappingEnv
    env = MappingEnv("exp2-2robots-full", slice=1.0)
    obs, infos = env.reset(seed=3)
    while env.agents:
        actions = {a: env.action_space(a).sample() for a in env.agents}
        obs, rewards, terminations, truncations, infos = env.step(actions)
    result = env.result()          # the mission's mdlsim.Result, as Scenario.run gives it

**Time.** One step is one *slice* of mission time (``slice`` seconds, 1 by default). At the
start of a step every agent that is ready takes its action; a command that ends before the
slice does is followed by a wait to the slice's end, and one that takes longer (a long move)
goes on into the next slices, during which the agent is *busy* (``obs["busy"] == 1``) and its
actions are ignored. When every agent is busy across a boundary, the step runs on to the next
boundary at which one is ready (``infos[agent]["time"]`` says when). Robots the env does not
drive run the scenario's own program meanwhile, and the map exchange goes on as in any mission.

**Actions** are dicts ``{"command": i, "amount": [value]}`` with ``i`` indexing
:data:`mdlsim.COMMANDS` — idle, wait (seconds), move (world units), rotate (radians), sonar,
contact, query, fix (query and take an answer as a fix), deploy, finish — or any form
:meth:`mdlsim.Scenario.run`'s programs may return (``"sonar"``, ``("move", 4.0)``, ``None``),
including ``("send", "text")``: a note to the team, which goes out with the next map exchange
and arrives in the teammates' ``infos[agent]["observation"]["messages"]``.

**Observations** are what the robot itself knows (never ground truth): its believed ``pose``
``[x, y, heading]``, the ``ranges`` of its latest sonar scan (``inf``: no echo, or none yet),
the kind of its ``last`` outcome (an index into :data:`OUTCOMES`), whether its last move
``bumped``, its latest ``waypoint`` answer ``[answered, range, bearing, fixed]`` (zeros when none answered), ``busy``, and
``known_free`` cells of its corrected local map and its global map; with ``maps=True`` also
``local_map`` and ``global_map`` as ``(2, height, width)`` uint8 (b1 occupancy, b2 known; row 0 at
the top, as every mdlsim map). ``infos[agent]["observation"]`` is the robot's observation as the
Python programs of :meth:`mdlsim.Scenario.run` get it.

**Rewards** are pluggable: ``reward(previous, current)`` gets the two observation dicts of an
agent; the default is the number of free cells newly known in its corrected local map.

**Ends.** An agent terminates when its robot finishes (the ``finish`` command) or dies; when the
mission ends every agent left terminates, except at the time limit or ``max_steps``, where they
are truncated.

Needs ``pettingzoo`` and ``gymnasium`` (``pip install mdlsim[env]``).
"""

from __future__ import annotations

import functools
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from . import COMMANDS, Grid, Result, Scenario, _native, preset, presets

#: The kinds of outcome ``obs["last"]`` indexes.
OUTCOMES: Tuple[str, ...] = (
    "start",
    "waited",
    "moved",
    "rotated",
    "sonar",
    "contact",
    "waypoint",
    "deployed",
    "sent",
)

#: The largest ``amount`` the action space samples (world units, radians or seconds).
MAX_AMOUNT = 10.0

Reward = Callable[[Dict[str, Any], Dict[str, Any]], float]


def newly_known_free(previous: Dict[str, Any], current: Dict[str, Any]) -> float:
    """The default reward: free cells newly known in the robot's corrected local map."""
    return float(current["known_free_local"] - previous["known_free_local"])


def _scenario(scenario: Union[str, Scenario]) -> Scenario:
    if isinstance(scenario, Scenario):
        return scenario.copy()
    if isinstance(scenario, str) and scenario in presets():
        return preset(scenario)
    return Scenario.from_file(scenario)


class MappingEnv(ParallelEnv):
    """A mission of mdlsim stepped by PettingZoo's parallel API (see the module's docs)."""

    metadata = {"name": "mdlsim_mapping_v0", "render_modes": []}

    def __init__(
        self,
        scenario: Union[str, Scenario] = "exp2-2robots-full",
        *,
        driven: Optional[Sequence[int]] = None,
        slice: float = 1.0,
        maps: bool = False,
        reward: Optional[Reward] = None,
        max_steps: Optional[int] = None,
    ) -> None:
        self._scenario = _scenario(scenario)
        n = self._scenario.robot_count
        self._driven: List[int] = list(range(n)) if driven is None else [int(r) for r in driven]
        self._slice = float(slice)
        self._maps = bool(maps)
        self._reward: Reward = reward or newly_known_free
        self._max_steps = max_steps
        self.possible_agents: List[str] = [f"robot_{r}" for r in self._driven]
        self.agents: List[str] = []
        self._stepper: Optional[_native.Stepper] = None
        self._result: Optional[Result] = None
        self._grid_shape: Optional[Tuple[int, int]] = None
        # Checked now, so a bad argument fails here rather than at reset.
        probe = _native.Stepper(self._scenario._native, self._driven, self._slice, self._maps)
        ended, first, maps_now = probe.first()
        #: The geometry of every map the observations carry.
        self.grid = Grid(*probe.grid)
        self._mounts = {o["robot"]: int(o["sonar_mounts"]) for o in first}
        if maps_now:
            self._grid_shape = tuple(maps_now[0][0].shape)  # type: ignore[assignment]
        del probe

    # -- spaces ----------------------------------------------------------------------------

    @functools.lru_cache(maxsize=None)
    def observation_space(self, agent: str) -> spaces.Space:
        robot = self._robot(agent)
        inf = np.inf
        parts: Dict[str, spaces.Space] = {
            "pose": spaces.Box(-inf, inf, (3,), np.float64),
            "ranges": spaces.Box(0.0, inf, (self._mounts[robot],), np.float64),
            "last": spaces.Discrete(len(OUTCOMES)),
            "bumped": spaces.Discrete(2),
            "waypoint": spaces.Box(-inf, inf, (4,), np.float64),
            "busy": spaces.Discrete(2),
            "known_free": spaces.Box(0.0, inf, (2,), np.float64),
        }
        if self._maps and self._grid_shape is not None:
            shape = (2, *self._grid_shape)
            parts["local_map"] = spaces.Box(0, 255, shape, np.uint8)
            parts["global_map"] = spaces.Box(0, 255, shape, np.uint8)
        return spaces.Dict(parts)

    @functools.lru_cache(maxsize=None)
    def action_space(self, agent: str) -> spaces.Space:
        self._robot(agent)
        return spaces.Dict(
            {
                "command": spaces.Discrete(len(COMMANDS)),
                "amount": spaces.Box(-MAX_AMOUNT, MAX_AMOUNT, (1,), np.float64),
            }
        )

    def _robot(self, agent: str) -> int:
        if agent not in self.possible_agents:
            raise KeyError(f"{agent!r} is not an agent; the agents are {self.possible_agents}")
        return self._driven[self.possible_agents.index(agent)]

    # -- the parallel API ------------------------------------------------------------------

    def reset(
        self, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[Dict[str, Any], Dict[str, Dict[str, Any]]]:
        """Starts the mission afresh, with mission seed ``seed`` if given (else the scenario's)."""
        if seed is not None:
            self._scenario.seed = int(seed)
        self._stepper = None  # stops a mission still under way
        self._result = None
        self._steps = 0
        self._stepper = _native.Stepper(
            self._scenario._native, self._driven, self._slice, self._maps
        )
        self.agents = list(self.possible_agents)
        self._memory = {a: _Memory(self._mounts[self._robot(a)]) for a in self.agents}
        ended, observed, maps = self._stepper.first()
        self._last_raw: Dict[str, Dict[str, Any]] = {}
        obs, infos = self._take(observed, maps)
        return obs, infos

    def step(
        self, actions: Dict[str, Any]
    ) -> Tuple[
        Dict[str, Any],
        Dict[str, float],
        Dict[str, bool],
        Dict[str, bool],
        Dict[str, Dict[str, Any]],
    ]:
        if self._stepper is None:
            raise RuntimeError("step() before reset()")
        live = list(self.agents)
        if not live:
            return {}, {}, {}, {}, {}
        ordered = [
            _action(actions.get(agent)) if agent in live else None
            for agent in self.possible_agents
        ]
        ended, observed, maps = self._stepper.step(ordered)
        self._steps += 1
        previous = dict(self._last_raw)
        if ended:
            native = self._stepper.result()
            self._result = Result(native) if native is not None else None
            obs = {a: self._encode(a, self._last_raw[a], None) for a in live}
            infos = {a: self._info(self._last_raw[a]) for a in live}
            truncated = self._result is None or self._result.end == "time_limit"
            rewards = dict.fromkeys(live, 0.0)
            terminations = dict.fromkeys(live, not truncated)
            truncations = dict.fromkeys(live, truncated)
            for a in live:
                infos[a]["end"] = self._result.end if self._result else "stopped"
            self.agents = []
            self._stepper = None
            return obs, rewards, terminations, truncations, infos
        obs, infos = self._take(observed, maps)
        rewards = {a: float(self._reward(previous[a], self._last_raw[a])) for a in live}
        terminations = {
            a: self._last_raw[a]["status"] in ("finished", "dead") for a in live
        }
        out_of_steps = self._max_steps is not None and self._steps >= self._max_steps
        truncations = {a: out_of_steps and not terminations[a] for a in live}
        obs = {a: obs[a] for a in live}
        infos = {a: infos[a] for a in live}
        self.agents = [a for a in live if not (terminations[a] or truncations[a])]
        if not self.agents:
            self._stepper = None
        return obs, rewards, terminations, truncations, infos

    def result(self) -> Optional[Result]:
        """The mission's result once it has ended (``None`` before, or when it was cut short)."""
        return self._result

    def close(self) -> None:
        self._stepper = None

    # -- observations ----------------------------------------------------------------------

    def _take(
        self, observed: List[Dict[str, Any]], maps: List[Tuple[Any, ...]]
    ) -> Tuple[Dict[str, Any], Dict[str, Dict[str, Any]]]:
        obs: Dict[str, Any] = {}
        infos: Dict[str, Dict[str, Any]] = {}
        for k, raw in enumerate(observed):
            agent = f"robot_{raw['robot']}"
            self._last_raw[agent] = raw
            self._memory[agent].note(raw["last"])
            obs[agent] = self._encode(agent, raw, maps[k] if maps else None)
            infos[agent] = self._info(raw)
        return obs, infos

    def _info(self, raw: Dict[str, Any]) -> Dict[str, Any]:
        return {"time": raw["time"], "status": raw["status"], "observation": raw}

    def _encode(self, agent: str, raw: Dict[str, Any], maps: Optional[Tuple[Any, ...]]) -> Dict[str, Any]:
        memory = self._memory[agent]
        pose = raw["pose"]
        o: Dict[str, Any] = {
            "pose": np.array([pose["x"], pose["y"], pose["heading"]], dtype=np.float64),
            "ranges": memory.ranges.copy(),
            "last": np.int64(OUTCOMES.index(raw["last"]["outcome"])),
            "bumped": np.int64(memory.bumped),
            "waypoint": memory.waypoint.copy(),
            "busy": np.int64(raw["status"] == "busy"),
            "known_free": np.array(
                [raw["known_free_local"], raw["known_free_global"]], dtype=np.float64
            ),
        }
        if self._maps:
            if maps is None:
                maps = self._memory[agent].maps
            self._memory[agent].maps = maps
            if maps is not None:
                # Row 0 at the top, as every map mdlsim hands out.
                o["local_map"] = np.stack([maps[0][::-1], maps[1][::-1]])
                o["global_map"] = np.stack([maps[2][::-1], maps[3][::-1]])
        return o


class _Memory:
    """What an agent's observation carries over from earlier outcomes."""

    def __init__(self, mounts: int) -> None:
        self.ranges = np.full(mounts, np.inf)
        self.bumped = False
        self.waypoint = np.zeros(4)
        self.maps: Optional[Tuple[Any, ...]] = None

    def note(self, last: Dict[str, Any]) -> None:
        kind = last["outcome"]
        if kind == "sonar":
            # A configuration with fewer mounts than the most leaves the rest without echo.
            self.ranges = np.full(len(self.ranges), np.inf)
            for k, r in enumerate(last["ranges"][: len(self.ranges)]):
                if r is not None:
                    self.ranges[k] = r
        elif kind == "moved":
            self.bumped = bool(last["bumped"])
        elif kind == "waypoint":
            a = last["answer"]
            if a is None:
                self.waypoint = np.zeros(4)
            else:
                self.waypoint = np.array([1.0, a["range"], a["bearing"], float(last["fixed"])])


def _action(action: Any) -> Any:
    """A sampled action's numpy parts as plain Python values for the native parser."""
    if isinstance(action, dict):
        command = action.get("command")
        amount = action.get("amount")
        if isinstance(command, np.generic):
            command = command.item()
        if isinstance(amount, np.ndarray):
            amount = amount.reshape(-1).tolist()
        elif isinstance(amount, np.generic):
            amount = amount.item()
        return {"command": command, "amount": amount}
    return action
