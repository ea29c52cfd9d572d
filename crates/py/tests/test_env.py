"""The PettingZoo environment and Python robot programs: the API test, observations inside
their spaces, determinism, Ctrl-C, programs that are mapping agents like the built-in ones, and
the three example controllers mapping experiment two."""

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test

import mdlsim
from mdlsim.env import MappingEnv

from test_conveniences import interrupt_child

EXAMPLES = Path(__file__).resolve().parents[3] / "examples" / "python"
SEEDS = range(10)


def example(name: str):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.path.insert(0, str(EXAMPLES))
    try:
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(EXAMPLES))
    return module


def test_the_environment_passes_pettingzoos_parallel_api_test():
    parallel_api_test(MappingEnv("exp2-3robots-full", slice=0.5), num_cycles=300)
    parallel_api_test(MappingEnv("exp2-2robots-full", driven=[1], maps=True), num_cycles=100)


def test_observations_lie_in_their_spaces_and_match_the_robots_own_maps():
    env = MappingEnv("exp2-2robots-full", maps=True)
    obs, infos = env.reset(seed=2)
    commands = ["sonar", ("move", 3.0), ("rotate", 1.0), "fix", ("move", -1.0), "query"]
    for k in range(120):
        for a, o in obs.items():
            assert env.observation_space(a).contains(o), (a, k, o)
            local = o["local_map"]
            # known_free counts the map the observation carries.
            assert o["known_free"][0] == ((local[1] != 0) & (local[0] < 128)).sum()
            assert infos[a]["observation"]["robot"] == int(a.split("_")[1])
        obs, _, _, _, infos = env.step({a: commands[k % len(commands)] for a in env.agents})
        if not env.agents:
            break
    assert any(np.isfinite(o["ranges"]).any() for o in obs.values())


def _trajectory(seed: int):
    env = MappingEnv("exp2-2robots-full", slice=0.5)
    obs, _ = env.reset(seed=seed)
    space = env.action_space("robot_0")
    space.seed(seed)
    out = []
    for _ in range(200):
        actions = {a: space.sample() for a in env.agents}
        obs, rewards, _, _, infos = env.step(actions)
        out.append(([infos[a]["observation"] for a in sorted(infos)], rewards))
        if not env.agents:
            break
    return out


def test_the_same_seed_and_actions_give_the_same_episode_and_another_seed_does_not():
    a = _trajectory(5)
    assert a == _trajectory(5)
    assert a != _trajectory(6)


def test_rewards_add_up_to_the_free_cells_the_robot_came_to_know():
    env = MappingEnv("exp2-2robots-full")
    env.reset(seed=1)
    totals = {a: 0.0 for a in env.possible_agents}
    for k in range(60):
        obs, rewards, _, _, infos = env.step({a: "sonar" if k % 2 else ("move", 2.0) for a in env.agents})
        for a, r in rewards.items():
            totals[a] += r
    for a in env.possible_agents:
        assert totals[a] == infos[a]["observation"]["known_free_local"] > 0


def test_the_time_limit_truncates_and_finishing_terminates():
    sc = mdlsim.preset("exp2-2robots-full")
    sc.set("time_limit", 6.0)
    env = MappingEnv(sc)
    env.reset()
    _, _, terminations, truncations, infos = env.step({"robot_0": "finish", "robot_1": "sonar"})
    assert terminations == {"robot_0": True, "robot_1": False}
    assert env.agents == ["robot_1"]
    while env.agents:
        _, _, terminations, truncations, infos = env.step({"robot_1": "sonar"})
    assert truncations == {"robot_1": True} and infos["robot_1"]["end"] == "time_limit"
    res = env.result()
    assert res.end == "time_limit" and res.duration == 6.0
    assert res.robots[0].log["kind"].tolist() == []  # robot 0 finished before any command


def test_bad_environment_arguments_and_actions_name_what_is_wrong():
    with pytest.raises(mdlsim.InputError, match="driven"):
        MappingEnv("exp2-2robots-full", driven=[5])
    with pytest.raises(mdlsim.InputError, match="slice"):
        MappingEnv("exp2-2robots-full", slice=0.0)
    env = MappingEnv("exp2-2robots-full")
    env.reset()
    for bad, words in [
        ({"robot_0": "fly"}, "no command `fly`"),
        ({"robot_0": ("move",)}, "needs an amount"),
        ({"robot_0": ("move", math.inf)}, "finite"),
        ({"robot_0": {"command": 99, "amount": 1.0}}, "not in 0..10"),
        ({"robot_0": 3.5}, "an action is None"),
    ]:
        with pytest.raises(mdlsim.InputError, match=words):
            env.step(bad)
    # The environment is still usable after a refused action.
    obs, *_ = env.step({"robot_0": "sonar", "robot_1": "sonar"})
    assert set(obs) == {"robot_0", "robot_1"}


def test_ctrl_c_stops_a_step_at_once_and_the_process_goes_on(tmp_path):
    scenario = Path(__file__).resolve().parents[3] / "scenarios" / "stress-8robots-1000.toml"
    line, answered, rest = interrupt_child(tmp_path, f"""
        import mdlsim
        from mdlsim.env import MappingEnv
        env = MappingEnv(mdlsim.Scenario.from_file({str(scenario)!r}), driven=[0], slice=86400)
        env.reset()
        print("running", flush=True)
        try:
            env.step({{"robot_0": "sonar"}})   # one slice: the whole mission
            print("finished", flush=True)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
        env = MappingEnv("exp2-2robots-full")
        env.reset()
        obs, *_ = env.step({{"robot_0": "sonar", "robot_1": "sonar"}})
        print("then", sorted(obs), flush=True)
    """)
    assert line == "interrupted", line
    assert answered < 2.0, answered
    assert rest.strip() == "then ['robot_0', 'robot_1']"


# -- Python robot programs --------------------------------------------------------------------


def test_a_python_program_is_a_mapping_agent_like_the_others():
    seen = []

    def program(obs):
        seen.append(obs)
        k = len(seen)
        return ["sonar", ("move", 2.5), "fix", ("rotate", 0.5)][k % 4] if k < 200 else "finish"

    sc = mdlsim.preset("exp2-2robots-full")
    sc.seed = 3
    res = sc.run(programs={1: program})
    robot = res.robots[1]
    kinds = robot.log["kind"].tolist()
    # 199 commands, each a statement: calls 1, 5, 9, … moved, 2, 6, … fixed, 3, 7, … turned and
    # 4, 8, … scanned; the 200th finished.
    assert len(seen) == 200 and robot.metrics["counters"]["commands"] == 199
    assert [kinds.count(k) for k in ("move", "waypoint_fix", "rotate", "sonar_ring")] == [50, 50, 50, 49]
    assert kinds[:4] == ["move", "waypoint_fix", "rotate", "sonar_ring"]
    assert robot.fixes(), "a fix corrected the log"
    assert seen[0]["last"] == {"outcome": "start"} and seen[0]["robot"] == 1
    assert [o["last"]["outcome"] for o in seen[1:5]] == ["moved", "waypoint", "rotated", "sonar"]
    # Nothing of ground truth: the observation is the robot's own belief and counts.
    assert set(seen[0]) == {
        "robot", "status", "time", "pose", "last", "sonar_mounts", "known_free_local",
        "known_free_global", "statements", "fixes", "maps_received", "maps_sent", "messages",
        "maps",
    }
    # Robot 0 ran the scenario's program as usual and the two exchanged maps, which the
    # program saw arrive.
    assert res.robots[0].metrics["counters"]["maps_received"] > 0
    assert robot.metrics["counters"]["maps_received"] > 0
    assert seen[-1]["maps_received"] > seen[0]["maps_received"] == 0


def test_a_python_programs_exception_ends_the_mission_and_is_raised():
    def program(obs):
        if obs["time"] > 5:
            raise ZeroDivisionError("the student's bug")
        return "sonar"

    with pytest.raises(ZeroDivisionError, match="the student's bug"):
        mdlsim.preset("exp2-2robots-full").run(programs={0: program})
    with pytest.raises(mdlsim.InputError, match="program of robot 0.*no command `jump`"):
        mdlsim.preset("exp2-2robots-full").run(programs={0: lambda obs: "jump"})
    with pytest.raises(mdlsim.InputError, match="programs: robot 4"):
        mdlsim.preset("exp2-2robots-full").run(programs={4: lambda obs: None})
    with pytest.raises(mdlsim.InputError, match="not callable"):
        mdlsim.preset("exp2-2robots-full").run(programs={0: "sonar"})


# -- the examples -----------------------------------------------------------------------------


def test_the_wall_follower_maps_experiment_two():
    wall_follower = example("wall_follower")
    shares = [wall_follower.free_known(wall_follower.run(seed)) for seed in SEEDS]
    # Measured 0.942-1.0 (most runs go on to the time limit: their maps are too noisy for the
    # coverage cut-off).
    assert min(shares) > 0.90, shares


def test_the_frontier_explorer_maps_experiment_two():
    frontier_explorer = example("frontier_explorer")
    free_known = example("wall_follower").free_known
    shares = [free_known(frontier_explorer.run(seed)[1]) for seed in SEEDS]
    # Measured 0.82-0.97, mean 0.90.
    assert min(shares) > 0.75 and np.mean(shares) > 0.85, shares


def test_random_agents_map_some_of_experiment_two():
    random_agents = example("random_agents")
    free = (mdlsim.preset("exp2-2robots-full").run().truth == mdlsim.FREE).sum()
    for seed in SEEDS:
        env, totals = random_agents.run(seed, steps=1000)
        # Measured 0.25-0.49 of the free cells in each agent's own map after 1,000 s.
        assert min(totals.values()) / free > 0.15, (seed, totals)


def test_a_note_one_python_program_sends_reaches_the_other():
    heard = []

    def talker(obs):
        return ("send", "meet at the triangle") if obs["statements"] == 0 and obs["last"]["outcome"] == "start" else "finish"

    def listener(obs):
        heard.extend(obs["messages"])
        return ("wait", 5.0) if obs["time"] < 60 else "finish"

    res = mdlsim.preset("exp2-2robots-full").run(programs={0: talker, 1: listener})
    assert [(m["from"], m["text"]) for m in heard] == [(0, "meet at the triangle")]
    assert res.robots[0].metrics["counters"]["notes_sent"] == 1
    assert res.robots[1].metrics["counters"]["notes_received"] == 1


def test_the_environment_carries_notes_between_agents():
    env = MappingEnv("exp2-2robots-full")
    env.reset(seed=2)
    _, _, _, _, infos = env.step({"robot_0": ("send", "hello"), "robot_1": None})
    assert infos["robot_0"]["observation"]["last"] == {"outcome": "sent", "queued": True}
    got = []
    for _ in range(25):
        _, _, _, _, infos = env.step({a: None for a in env.agents})
        got += infos["robot_1"]["observation"]["messages"]
    assert [m["text"] for m in got] == ["hello"]
    with pytest.raises(mdlsim.InputError, match="send"):
        env.step({"robot_0": "send"})
