"""Bad input is a Python exception naming the key and the value, never a crash."""

import pytest

import mdlsim


def raises(fn, *needles):
    with pytest.raises(ValueError) as info:
        fn()
    assert isinstance(info.value, mdlsim.InputError)
    message = str(info.value)
    assert "\n" not in message, message
    for n in needles:
        assert n in message, f"{n!r} not in {message!r}"
    return message


def test_unknown_preset_names_it_and_the_valid_ones():
    raises(lambda: mdlsim.preset("exp9-nothing"), "exp9-nothing", "exp1-potato")


def test_unknown_key_names_the_key_and_suggests():
    sc = mdlsim.preset("exp1-potato")
    raises(lambda: sc.set("errors.movment_error", 0.2), "errors.movment_error", "0.2", "movement_error")
    raises(lambda: sc.set("radio.nope", 1), "radio.nope", "nope")
    # The radio's delay is seconds now; the tick key is gone.
    raises(lambda: sc.set("radio.latency_ticks", 1), "radio.latency_ticks", "`latency`")
    raises(lambda: sc.set("a..b", 1), "a..b", "empty part")
    raises(lambda: sc.set("robots.7.start.x", 5), "robots.7.start.x", "index 7")


def test_bad_values_name_the_key_and_value():
    sc = mdlsim.preset("exp1-potato")
    before = sc.to_toml()
    raises(lambda: sc.set("errors.movement_error", -0.5), "errors.movement_error", "-0.5")
    raises(lambda: sc.set("robots.0.start.x", 500), "robots.0.start.x", "500")
    raises(lambda: sc.set("time_limit", "soon"), "time_limit", "soon")
    raises(lambda: sc.set("time_limit", 0), "time_limit", "0", "seconds")
    raises(lambda: sc.set("radio.latency", -0.1), "radio.latency", "-0.1", "seconds")
    raises(lambda: sc.set("seed", 1.5), "seed", "1.5")
    raises(lambda: sc.set("errors.movement_error", None), "errors.movement_error", "None")
    raises(lambda: sc.set("errors.movement_error", object()), "errors.movement_error")
    raises(lambda: setattr(sc, "seed", -1), "seed", "-1")
    raises(lambda: setattr(sc, "seed", "7"), "seed", "'7'")
    # A refused change changes nothing.
    assert sc.to_toml() == before


def test_accepted_values_take_effect():
    sc = mdlsim.preset("exp1-potato")
    sc.seed = 7
    sc.set("errors.movement_error", 0.2).set("tdt", "stepped").set("time_limit", 100)
    sc.set("radio.latency", 0.05).set("team.exchange_period", 2.5)
    assert (sc.seed, sc.tdt) == (7, "stepped")
    text = sc.to_toml()
    # An int where the scenario holds a float (time_limit is seconds) becomes that float.
    assert "movement_error = 0.2" in text and "time_limit = 100.0" in text
    assert "latency = 0.05" in text and "exchange_period = 2.5" in text
    sc.set("robots.0.start.x", 40)
    assert mdlsim.Scenario.from_toml(sc.to_toml()) == sc
    res = sc.run()
    assert res.metrics["tdt"] == "stepped"
    # 100 simulated seconds cut the potato's trace short: at 1 unit/s the robot drives some 230
    # units round it, and scans and queries on the way.
    assert (res.end, res.duration) == ("time_limit", 100.0)
    assert res.robots[0].log["time"][-1] <= 100.0


def test_bad_tdt_in_scenario_and_repaint(potato):
    sc = mdlsim.preset("exp1-potato")
    raises(lambda: sc.set("tdt", "cubic"), "tdt", "cubic", "scaled-stepped")
    raises(lambda: potato.robots[0].repaint(tdt="cubic"), "tdt", "cubic", "linear")
    raises(lambda: potato.robots[0].rescore("Linear"), "Linear")


def test_bad_scenario_text_and_files(tmp_path):
    raises(lambda: mdlsim.Scenario.from_toml("seed = [1"), "scenario")
    raises(lambda: mdlsim.Scenario.from_toml("seed = 1\nbogus = 2\n"), "bogus")
    raises(lambda: mdlsim.Scenario.from_file(tmp_path / "missing.toml"), "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text(mdlsim.preset("exp1-potato").to_toml().replace("sonars = 8", "sonars = 8\nsonar = 1"))
    raises(lambda: mdlsim.Scenario.from_file(bad), "sonar")


def test_bad_robot_index(potato):
    raises(lambda: potato.global_map(robot=3), "robot", "3")
    raises(lambda: potato.coverage_map(robot=-1), "robot", "-1")


def test_bad_sweep_arguments(tmp_path):
    grid = {"base": "exp1-potato", "seeds": 1, "axis": [{"key": "errors.movement_error", "values": [0.1]}]}
    raises(lambda: mdlsim.sweep(grid, threads=0), "threads", "0")
    raises(lambda: mdlsim.sweep(grid, seeds=0), "seeds", "0")
    raises(lambda: mdlsim.sweep(grid, seeds=-2), "seeds", "-2")
    raises(lambda: mdlsim.sweep({**grid, "axes": []}), "axes")
    raises(lambda: mdlsim.sweep({**grid, "tdts": ["cubic"]}), "cubic")
    raises(lambda: mdlsim.sweep({**grid, "base": "nowhere"}), "nowhere")
    raises(
        lambda: mdlsim.sweep({**grid, "axis": [{"key": "errors.movment_error", "values": [0.1]}]}),
        "movment_error",
        "movement_error",
    )
    raises(lambda: mdlsim.sweep(grid, set={"radio.nope": 1}), "radio.nope")
    raises(lambda: mdlsim.sweep(str(tmp_path / "no-grid.toml")), "no-grid.toml")
    raises(lambda: mdlsim.sweep('base = "exp1-potato"\nseeds = 1\naxes = 3\n'), "line 3", "axes")
