"""What Python users expect of a scenario: a version, a constructor that refuses the wrong
argument, copies that do not share state, pickling (so process pools work), and Ctrl-C that
stops a run promptly and leaves the process usable."""

import copy
import importlib.metadata
import pickle
import signal
import subprocess
import sys
import textwrap
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

import pytest

import mdlsim


def test_version_is_the_package_s():
    assert mdlsim.__version__ == importlib.metadata.version("mdlsim")
    assert mdlsim.__version__.count(".") == 2


def test_the_constructor_refuses_anything_but_a_native_scenario():
    with pytest.raises(TypeError, match=r"Scenario\('x'\): build a scenario with mdlsim.preset"):
        mdlsim.Scenario("x")


@pytest.mark.parametrize("copier", [copy.copy, copy.deepcopy, mdlsim.Scenario.copy])
def test_copies_do_not_share_state(copier):
    sc = mdlsim.preset("exp1-potato")
    sc.seed = 3
    c = copier(sc)
    assert c == sc and c is not sc
    c.seed = 9
    c.set("errors.movement_error", 0.1)
    assert sc.seed == 3
    assert "movement_error = 0.1\n" not in sc.to_toml()
    assert c != sc


def test_a_pickled_scenario_is_the_same_scenario():
    sc = mdlsim.preset("exp2-2robots-full")
    sc.seed = 4
    sc.set("radio.loss", 0.125)
    back = pickle.loads(pickle.dumps(sc))
    assert back == sc and back.seed == 4
    assert back.run().metrics == sc.run().metrics


def _coverage(sc: mdlsim.Scenario) -> float:
    return sc.run().robots[0].metrics["corrected"]["paper_coverage"]


def test_scenarios_run_in_a_process_pool():
    scenarios = []
    for seed in range(3):
        sc = mdlsim.preset("exp1-potato")
        sc.seed = seed
        scenarios.append(sc)
    # Spawned workers import mdlsim afresh: the scenarios cross as pickles.
    with ProcessPoolExecutor(max_workers=2, mp_context=get_context("spawn")) as pool:
        pooled = list(pool.map(_coverage, scenarios))
    assert pooled == [_coverage(sc) for sc in scenarios]


def interrupt_child(tmp_path, body: str):
    """Runs `body` in a child (it prints "running" first), sends SIGINT a second later and
    returns (the next line, seconds until it came, the rest of the output)."""
    script = tmp_path / "interrupt.py"
    script.write_text(textwrap.dedent(body))
    # The child takes Ctrl-C as a terminal would give it, even when this test runs where SIGINT
    # is ignored (a background job of a shell without job control): Python installs its
    # KeyboardInterrupt handler only if SIGINT is not ignored when it starts.
    child = subprocess.Popen(
        [sys.executable, str(script)],
        stdout=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    assert child.stdout.readline().strip() == "running"
    time.sleep(1.0)
    sent = time.monotonic()
    child.send_signal(signal.SIGINT)
    line = child.stdout.readline().strip()
    answered = time.monotonic() - sent
    rest, _ = child.communicate(timeout=120)
    assert child.returncode == 0
    return line, answered, rest


def test_ctrl_c_stops_a_local_sweep_at_once_and_the_process_goes_on(tmp_path):
    line, answered, rest = interrupt_child(tmp_path, """
        import mdlsim
        print("running", flush=True)
        try:
            mdlsim.sweep(seeds=200, threads=2, progress=False)   # 8,000 missions
            print("finished", flush=True)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
        print("then", len(mdlsim.sweep({"base": "exp1-potato", "seeds": 2})), flush=True)
    """)
    assert line == "interrupted", line
    assert answered < 2.0, answered
    assert rest.strip() == "then 2"


def test_ctrl_c_stops_a_run_at_once_and_the_process_goes_on(tmp_path):
    # The stress scenario runs for many seconds on the test build.
    scenario = Path(__file__).resolve().parents[3] / "scenarios" / "stress-8robots-1000.toml"
    line, answered, rest = interrupt_child(tmp_path, f"""
        import mdlsim
        sc = mdlsim.Scenario.from_file({str(scenario)!r})
        print("running", flush=True)
        try:
            sc.run()
            print("finished", flush=True)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
        # The process is usable: a short mission runs to its end.
        print("then", mdlsim.preset("exp1-potato").run().end, flush=True)
    """)
    assert line == "interrupted", line
    # Checked every 20 ms; the bound leaves room for a loaded machine.
    assert answered < 2.0, answered
    assert rest.strip() == "then completed"


def test_a_pickled_result_holds_everything_of_the_result(team):
    back = pickle.loads(pickle.dumps(team))
    assert back.metrics == team.metrics
    assert (back.end, back.duration, back.grid) == (team.end, team.duration, team.grid)
    assert (back.truth == team.truth).all()
    for a, b in zip(team.robots, back.robots):
        for corrected in (False, True):
            assert (a.local_map(corrected) == b.local_map(corrected)).all()
            assert (a.known(corrected) == b.known(corrected)).all()
        assert (a.global_map().filled(7) == b.global_map().filled(7)).all()
        assert a.log.tobytes() == b.log.tobytes()
        assert a.fixes() == b.fixes()
        # The raw record came along: re-correcting it gives the same maps.
        for x, y in zip(a.repaint("stepped"), b.repaint("stepped")):
            assert (x == y).all()
        # The scenario came along too: smoothing re-corrects with the robots' own error models
        # (here the full set's, not the defaults'), before and after the pickle alike.
        for x, y in zip(a.repaint("smoothing"), b.repaint("smoothing")):
            assert (x == y).all()
    # A robot's result pickles with its mission.
    robot = pickle.loads(pickle.dumps(team.robots[1]))
    assert robot.index == 1 and robot.metrics == team.robots[1].metrics


def test_result_metrics_are_the_cli_s_run_json(mdlsim_bin):
    sc = mdlsim.preset("exp2-2robots-full")
    sc.seed = 6
    out = subprocess.run([mdlsim_bin, "run", "exp2-2robots-full", "--set", "seed=6", "--json"],
                         check=True, capture_output=True, text=True).stdout
    cli = __import__("json").loads(out)
    assert cli.pop("wall_s") > 0 and cli.pop("real_time_factor") > 0
    assert sc.run().metrics == cli


def test_smoothing_re_corrects_with_the_robots_own_error_model():
    # A rotation error range five times the defaults' changes the smoothing engine's weights: a
    # result that knows its scenario re-corrects with them, one read back without it with the
    # defaults, and a pickle keeps the scenario.
    sc = mdlsim.preset("exp1-potato").set("errors.rotation_error_deg", 10.0)
    res = sc.run()
    bare = mdlsim.Result(
        mdlsim._native.MissionResult.from_json(res._native.name, res._native.to_json())
    )
    own = res.robots[0].rescore("smoothing")
    assert own != bare.robots[0].rescore("smoothing")
    assert pickle.loads(pickle.dumps(res)).robots[0].rescore("smoothing") == own
