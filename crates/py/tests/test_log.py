"""The statement log as a structured array and as objects; re-correction with every TDT."""

import tomllib

import numpy as np
import pytest

import mdlsim

# The TDT names of mdl_core::tdt::TdtKind::NAMES, written out here so a renamed or dropped engine
# fails this suite.
TDTS = [
    "linear",
    "linear-positions",
    "stepped",
    "scaled-stepped",
    "log",
    "traction",
    "heading",
    "smoothing",
]


def paper_coverage(occupancy, known, truth):
    """Eq. 36 with R = 2 in the paper's convention (255 free; unknown cells count as 0)."""
    paper_map = np.where(known, 255 - occupancy.astype(np.int64), 0)
    return float(np.abs(255 - truth.astype(np.int64) - paper_map).sum() / 255 * 2)


def test_tdt_names_are_the_engines():
    assert list(mdlsim.TDT_NAMES) == TDTS


def test_log_is_a_structured_array_of_every_statement(potato):
    r = potato.robots[0]
    log = r.log
    assert isinstance(log, np.ndarray) and log.dtype.names is not None
    for field in ["time", "x", "y", "theta", "config", "kind", "commanded", "reported", "ranges",
                  "waypoint", "brush", "dx", "dy", "dtheta", "own_correction"]:
        assert field in log.dtype.names
    assert log.dtype["time"] == np.float64 and log.dtype["x"] == np.float64
    assert len(log) == r.metrics["statements"] > 50
    # Seconds on the robot's clock, in time order (Eq. 20), within the mission.
    assert np.all(np.isfinite(log["time"])) and log["time"][0] >= 0
    assert np.all(np.diff(log["time"]) >= 0)
    assert log["time"][-1] <= potato.duration
    kinds = set(log["kind"])
    assert {"move", "rotate", "sonar_ring", "waypoint_fix"} <= kinds
    counters = r.metrics["counters"]
    assert (log["kind"] == "move").sum() == counters["moves"]
    assert (log["kind"] == "sonar_ring").sum() == counters["scans"]
    # Sonar rings have one range per sonar (8), +inf for "no echo"; other statements NaN.
    rings = log[log["kind"] == "sonar_ring"]["ranges"]
    assert rings.shape[1] == 8 and not np.isnan(rings).any()
    assert np.isnan(log[log["kind"] == "move"]["ranges"]).all()
    moves = log[log["kind"] == "move"]
    assert np.all(moves["commanded"] > 0) and np.all(moves["brush"] == "footprint")


def test_the_clock_runs_in_seconds_of_the_commands(potato):
    # One robot tracing a shape, no team to wait for: the mission lasts exactly as long as its
    # commands take at the scenario's rates — moves at `speed` units/s, turns at `turn_rate_deg`
    # degrees/s, each sonar ring and waypoint query the seconds of the robot's `times` table —
    # to the microsecond each command's duration is rounded to.
    robot = tomllib.loads(mdlsim.preset("exp1-potato").to_toml())["robots"][0]
    log = potato.robots[0].log
    kind = log["kind"]
    assert set(kind) == {"move", "rotate", "sonar_ring", "waypoint_fix"}
    expected = (
        np.abs(log["commanded"][kind == "move"]).sum() / robot["speed"]
        + np.degrees(np.abs(log["commanded"][kind == "rotate"]).sum()) / robot["turn_rate_deg"]
        + (kind == "sonar_ring").sum() * robot["times"]["sonar"]
        + (kind == "waypoint_fix").sum() * robot["times"]["query"]
    )
    assert potato.end == "completed"
    assert potato.duration == pytest.approx(expected, abs=1e-6 * len(log))


def test_statements_as_objects_agree_with_the_array(potato):
    r = potato.robots[0]
    log, statements = r.log, r.statements()
    assert len(statements) == len(log)
    for s in statements[:: max(1, len(statements) // 40)]:
        row = log[s.index]
        assert isinstance(s.time, float)
        assert s.time == row["time"] and s.kind == row["kind"]
        assert s.x == pytest.approx(row["x"]) and s.theta == pytest.approx(row["theta"])
        assert s.correction == pytest.approx((row["dx"], row["dy"], row["dtheta"]))
        if s.kind == "move":
            assert s.action["commanded"] == pytest.approx(row["commanded"])
    fixes = r.fixes()
    assert len(fixes) == r.metrics["counters"]["fixes"]
    # A fix lands the corrected pose on the fixed one exactly.
    for f in fixes:
        at = f["point"]["at"]
        assert log["x"][at] + log["dx"][at] == pytest.approx(f["point"]["fixed"]["x"])
        assert log["y"][at] + log["dy"][at] == pytest.approx(f["point"]["fixed"]["y"])


@pytest.mark.parametrize("tdt", TDTS)
def test_repaint_with_every_tdt(potato, tdt):
    r = potato.robots[0]
    raw_before = np.array(r.local_map(corrected=False))
    occ, known = r.repaint(tdt=tdt)
    assert occ.shape == known.shape == potato.truth.shape
    assert occ.dtype == np.uint8 and known.dtype == np.bool_
    assert set(np.unique(occ)) <= {0, 255} and not occ[~known].any()
    # Scores of the repainted map, computed here from the arrays.
    metrics = r.rescore(tdt)
    assert metrics["paper_coverage"] == pytest.approx(paper_coverage(occ, known, potato.truth))
    assert metrics["known_cells"] == int(known.sum())
    # The raw record is untouched.
    assert np.array_equal(r.local_map(corrected=False), raw_before)


def test_engines_differ_and_linear_reproduces_the_mission(potato):
    r = potato.robots[0]
    maps = {t: r.repaint(t)[0] for t in TDTS}
    assert np.array_equal(maps["linear"], r.local_map(corrected=True))
    assert np.array_equal(r.repaint("linear")[1], r.known(corrected=True))
    assert len({m.tobytes() for m in maps.values()}) >= 5
    assert not np.array_equal(maps["stepped"], r.local_map(corrected=False))


@pytest.mark.parametrize("tdt", ["stepped", "scaled-stepped", "log"])
def test_recorrecting_afterwards_equals_correcting_during_the_mission(tdt):
    # The trace's moves do not depend on the corrections, so the raw record is the same under any
    # TDT; correcting it afterwards must then give the map the mission painted with that TDT.
    for seed in range(3):
        sc = mdlsim.preset("exp1-triangle")
        sc.seed = seed
        linear = sc.run().robots[0]
        other = sc.copy().set("tdt", tdt).run().robots[0]
        assert np.array_equal(linear.local_map(corrected=False), other.local_map(corrected=False))
        occ, known = linear.repaint(tdt)
        assert np.array_equal(occ, other.local_map(corrected=True))
        assert np.array_equal(known, other.known(corrected=True))


def test_reported_cov_is_eq_36_of_the_arrays(team):
    for r in team.robots:
        for corrected, band in ((False, "raw"), (True, "corrected")):
            cov = paper_coverage(r.local_map(corrected), r.known(corrected), team.truth)
            assert r.metrics[band]["paper_coverage"] == pytest.approx(cov)


def test_position_error_is_the_distance_from_the_log_to_the_true_locations(potato, team):
    for result in (potato, team):
        for r in result.robots:
            log, truth = r.log, r.true_locations
            assert truth.shape == (len(log), 2) and truth.dtype == np.float64
            assert not truth.flags.writeable
            raw = np.hypot(log["x"] - truth[:, 0], log["y"] - truth[:, 1]).mean()
            x, y = log["x"] + log["dx"], log["y"] + log["dy"]
            corrected = np.hypot(x - truth[:, 0], y - truth[:, 1]).mean()
            assert r.metrics["position_error_raw"] == pytest.approx(raw)
            assert r.metrics["position_error_corrected"] == pytest.approx(corrected)
            # Re-scoring with the mission's own engine gives the mission's number.
            own = r.rescore(result.metrics["tdt"])["position_error"]
            assert own == pytest.approx(corrected)
        # Correction brings the statements nearer the true path (under the full error set).
        errors = [(r.metrics["position_error_raw"], r.metrics["position_error_corrected"])
                  for r in result.robots]
        assert all(c < raw for raw, c in errors), errors
        means = [sum(e) / len(errors) for e in zip(*errors)]
        assert result.metrics["pos_err_raw"] == pytest.approx(means[0])
        assert result.metrics["pos_err_corrected"] == pytest.approx(means[1])


def test_the_log_as_flat_columns_and_a_pandas_frame(team):
    robot = team.robots[1]
    log = robot.log
    columns = robot.log_columns()
    ring = log["ranges"].shape[1]
    assert ring == 8
    assert [f"range_{k}" for k in range(ring)] == [c for c in columns if c.startswith("range_")]
    assert all(v.ndim == 1 and len(v) == len(log) for v in columns.values())
    frame = robot.log_frame()
    assert frame.shape == (len(log), len(log.dtype.names) - 1 + ring)
    # A sonar that heard nothing is NaN in both.
    assert np.array_equal(frame["range_3"].to_numpy(), log["ranges"][:, 3], equal_nan=True)
    assert frame["kind"].tolist() == log["kind"].tolist()


def test_the_path_holds_the_poses_over_time(team):
    # The team fixture is exp2-2robots-full at seed 5.
    starts = tomllib.loads(mdlsim.preset("exp2-2robots-full").to_toml())["robots"]
    for robot, start in zip(team.robots, starts):
        path = robot.path
        assert path.dtype.names == ("time", "x", "y", "heading", "believed_x", "believed_y",
                                    "believed_heading")
        assert path["time"][0] == 0.0 and (np.diff(path["time"]) >= 0).all()
        assert len(path) > 10
        # It starts where the scenario puts the robot, believed and true alike.
        first = path[0]
        assert (first["x"], first["y"]) == (start["start"]["x"], start["start"]["y"])
        assert (first["believed_x"], first["believed_y"]) == (first["x"], first["y"])
        # It ends where the robot last believed itself.
        last = path[-1]
        believed = robot._summary["believed_pose"]
        assert (last["believed_x"], last["believed_y"]) == (believed["x"], believed["y"])
        with pytest.raises(ValueError):
            path["x"][0] = 1.0
