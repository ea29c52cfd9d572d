"""`mdlsim.sweep` gives the numbers of the CLI's `mdlsim sweep` for the same grid."""

import csv
import json
import subprocess


import mdlsim

GRID = """\
base = "exp2-2robots-full"
seeds = 3
tdts = ["linear", "scaled-stepped"]

[[axis]]
key = "errors.movement_error"
values = [0.15, 0.25]

[[axis]]
key = "radio.loss"
values = [0.0, 0.2]
"""

NUMBERS = ["seed", "duration", "cov_raw", "cov_corrected", "gain_abs", "gain_pct", "pos_err_raw",
           "pos_err_corrected"]


def cli_sweep(mdlsim_bin, tmp_path, *args):
    out = tmp_path / "out"
    subprocess.run(
        [mdlsim_bin, "sweep", *args, "--quiet", "--out", str(out)], check=True, capture_output=True
    )
    with open(out / "runs.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return rows, json.loads((out / "runs.json").read_text())


def test_grid_sweep_equals_the_cli(tmp_path, mdlsim_bin):
    grid = tmp_path / "grid.toml"
    grid.write_text(GRID)
    csv_rows, json_rows = cli_sweep(mdlsim_bin, tmp_path, "--grid", str(grid), "--threads", "2")
    rows = mdlsim.sweep(grid, threads=1)
    assert len(rows) == len(csv_rows) == len(json_rows) == 2 * 2 * 3 * 2
    for ours, c, j in zip(rows, csv_rows, json_rows):
        assert ours == j  # every key and value of runs.json
        for k in NUMBERS:
            assert float(ours[k]) == float(c[k]), k  # runs.csv prints shortest round-trip floats
        assert (ours["tdt"], ours["end"], str(ours["point"])) == (c["tdt"], c["end"], c["point"])
        assert ours["errors.movement_error"] == float(c["errors.movement_error"])
    # The rows cover the grid: each point × seed × TDT once.
    keys = {(r["point"], r["seed"], r["tdt"]) for r in rows}
    assert len(keys) == len(rows)


def test_grid_as_text_dict_and_path_agree(tmp_path):
    grid = tmp_path / "g.toml"
    text = 'base = "exp1-potato"\ntdts = ["stepped"]\n[[axis]]\nkey = "errors.movement_error"\nvalues = [0.1, 0.2]\n'
    grid.write_text(text)
    as_dict = {"base": "exp1-potato", "tdts": ["stepped"],
               "axis": [{"key": "errors.movement_error", "values": [0.1, 0.2]}]}
    a = mdlsim.sweep(grid, seeds=2)
    assert a == mdlsim.sweep(text, seeds=2) == mdlsim.sweep(as_dict, seeds=2, threads=2)
    assert [r["tdt"] for r in a] == ["stepped"] * 4


def test_paper_sweep_equals_the_cli(tmp_path, mdlsim_bin):
    csv_rows, json_rows = cli_sweep(mdlsim_bin, tmp_path, "--seeds", "1")
    rows = mdlsim.sweep(seeds=1, threads=2)
    # 60 cells × 1 seed × (5 engines + the true-poses reference).
    assert len(rows) == len(json_rows) == len(csv_rows) == 360
    assert rows == json_rows
    for ours, c in zip(rows, csv_rows):
        for k in NUMBERS + ["pos_rot_error", "movement_error"]:
            assert float(ours[k]) == float(c[k]), k


def test_set_overrides_apply_to_every_mission():
    grid = {"base": "exp1-potato", "seeds": 2}
    plain = mdlsim.sweep(grid)
    slower = mdlsim.sweep(grid, set={"errors.movement_error": 0.05})
    assert [r["seed"] for r in plain] == [0, 1]
    assert plain != slower


def test_sweep_frame_is_a_pandas_frame_of_the_rows():
    import pandas as pd  # installed by scripts/test-python.sh: this is never skipped

    frame = mdlsim.sweep_frame({"base": "exp1-potato", "seeds": 2})
    rows = mdlsim.sweep({"base": "exp1-potato", "seeds": 2})
    assert isinstance(frame, pd.DataFrame) and len(frame) == 2
    assert list(frame.columns) == list(rows[0])
    assert frame["seed"].tolist() == [0, 1]
    assert frame["cov_corrected"].tolist() == [r["cov_corrected"] for r in rows]
