"""Maps: shapes, dtypes, values, orientation (against `mdlsim export`), determinism."""

import subprocess
import tomllib
from pathlib import Path

import numpy as np
import pytest

import mdlsim


def read_pgm(path: Path) -> np.ndarray:
    """A binary PGM (P5, maxval 255) as written by `mdlsim export`: rows top first."""
    data = path.read_bytes()
    fields = data.split(maxsplit=4)
    assert fields[0] == b"P5"
    width, height, maxval = int(fields[1]), int(fields[2]), int(fields[3])
    assert maxval == 255
    pixels = np.frombuffer(fields[4], dtype=np.uint8)
    assert pixels.size == width * height
    return pixels.reshape(height, width)


def test_presets_include_the_paper_experiments():
    names = mdlsim.presets()
    for n in ["exp1-rectangle", "exp1-ellipse", "exp1-triangle", "exp1-potato", "exp2-2robots-full"]:
        assert n in names
    assert all(isinstance(mdlsim.preset(n), mdlsim.Scenario) for n in names)


def test_shapes_and_dtypes(team):
    h, w = team.grid.height, team.grid.width
    assert (h, w) == (100, 100)
    assert team.truth.shape == (h, w) and team.truth.dtype == np.uint8
    assert set(np.unique(team.truth)) == {0, 255}
    assert len(team.robots) == 2
    for r in team.robots:
        for corrected in (True, False):
            occ, known = r.local_map(corrected=corrected), r.known(corrected=corrected)
            assert occ.shape == (h, w) and occ.dtype == np.uint8
            assert known.shape == (h, w) and known.dtype == np.bool_
            # Local maps hold only 0 and 255, and unknown cells hold 0.
            assert set(np.unique(occ)) <= {0, 255}
            assert not occ[~known].any()
            assert known.sum() > 0.3 * h * w
        g = r.global_map()
        assert isinstance(g, np.ma.MaskedArray)
        assert g.shape == (h, w) and g.dtype == np.uint8
        assert np.array_equal(g.mask, ~r.global_known())
        cov = r.coverage_map()
        assert cov.shape == (h, w) and cov.dtype == np.uint8
        assert set(np.unique(cov)) <= {0, 205, 254}
    # The global map fuses both robots: it knows at least what either local map knows.
    g0 = team.robots[0].global_known()
    assert (g0 | team.robots[0].known() | team.robots[1].known()).sum() == g0.sum()


def test_coverage_map_is_the_global_map_against_the_truth(team):
    g = team.global_map(robot=1)
    cov = team.coverage_map(robot=1)
    truth_occupied = team.truth == mdlsim.OCCUPIED
    mapped_occupied = g.filled(0) >= 128
    known = ~g.mask
    assert np.array_equal(cov == mdlsim.COVERAGE_UNKNOWN, ~known)
    agree = known & (mapped_occupied == truth_occupied)
    assert np.array_equal(cov == mdlsim.COVERAGE_AGREE, agree)


def test_arrays_are_read_only_views(potato):
    m = potato.robots[0].local_map()
    with pytest.raises(ValueError):
        m[0, 0] = 1
    editable = np.array(m)
    editable[0, 0] = 1


def test_row_zero_is_the_top_of_the_world():
    # A potato moved to the north-east: its cells must be in the upper rows and right columns.
    sc = mdlsim.preset("exp1-potato")
    sc.set("world.obstacles.0.x", 70.0).set("world.obstacles.0.y", 72.0)
    sc.set("waypoints.placed", [[20.0, 40.0]]).set("time_limit", 1)
    truth = sc.run().truth
    inner = truth[5:-5, 5:-5] == 255  # without the bounding wall
    rows, cols = np.nonzero(inner)
    assert rows.mean() + 5 == pytest.approx(100 - 72, abs=2)
    assert cols.mean() + 5 == pytest.approx(70, abs=2)


@pytest.mark.parametrize("kind,corrected", [("local", True), ("local-raw", False)])
def test_maps_match_mdlsim_export(tmp_path, mdlsim_bin, kind, corrected):
    subprocess.run(
        [mdlsim_bin, "export", "exp1-potato", "--map", kind, "--set", "seed=4", "--out", str(tmp_path)],
        check=True,
        capture_output=True,
    )
    pgm = read_pgm(tmp_path / f"{kind}-0.pgm")
    sc = mdlsim.preset("exp1-potato")
    sc.seed = 4
    r = sc.run().robots[0]
    occ, known = r.local_map(corrected=corrected), r.known(corrected=corrected)
    trinary = np.where(~known, 205, np.where(occ >= 128, 0, 254))
    assert np.array_equal(trinary, pgm)


def test_coverage_map_matches_mdlsim_export(tmp_path, mdlsim_bin):
    subprocess.run(
        [mdlsim_bin, "export", "exp2-2robots-full", "--map", "coverage", "--set", "seed=5", "--out", str(tmp_path)],
        check=True,
        capture_output=True,
    )
    sc = mdlsim.preset("exp2-2robots-full")
    sc.seed = 5
    assert np.array_equal(sc.run().coverage_map(robot=0), read_pgm(tmp_path / "coverage-0.pgm"))


def test_same_seed_same_arrays_other_seed_other_arrays():
    def arrays(seed):
        sc = mdlsim.preset("exp2-2robots-full")
        sc.seed = seed
        res = sc.run()
        out = [res.truth]
        for r in res.robots:
            out += [r.local_map(True), r.local_map(False), r.known(), r.global_map().filled(7), r.log]
        return out

    # Bytes, not values: the log holds NaN for absent values, and NaN != NaN.
    a, b, c = arrays(21), arrays(21), arrays(22)
    assert [x.tobytes() for x in a] == [y.tobytes() for y in b]
    assert [x.tobytes() for x in a] != [y.tobytes() for y in c]


def test_metrics_report_the_end_the_counters_and_both_maps(potato):
    m = potato.metrics
    assert m["end"] in {"completed", "time_limit", "all_robots_dead", "coverage_reached", "free_known_reached"}
    assert m["seed"] == 11 and m["tdt"] == "linear"
    # Simulated seconds: more than nothing, at most the preset's time limit.
    limit = tomllib.loads(mdlsim.preset("exp1-potato").to_toml())["time_limit"]
    assert isinstance(m["duration"], float) and 0 < m["duration"] <= limit
    assert potato.duration == m["duration"]
    assert f"duration={m['duration']:g} s" in repr(potato)
    robot = m["robots"][0]
    for band in ("raw", "corrected", "global"):
        assert set(robot[band]) >= {"paper_coverage", "known_cells", "known_accuracy", "occupied_iou"}
    assert robot["counters"]["fixes"] >= 2
    assert robot["coverage_gain"] == pytest.approx(
        robot["raw"]["paper_coverage"] - robot["corrected"]["paper_coverage"]
    )
    # The metrics describe the arrays handed out: known cells counted both ways.
    r = potato.robots[0]
    assert robot["corrected"]["known_cells"] == int(r.known(corrected=True).sum())
    assert robot["raw"]["known_cells"] == int(r.known(corrected=False).sum())
