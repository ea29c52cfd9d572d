"""Correction pays off under the full error set: a statistical claim over many seeds.

Claim (the dissertation's experiments, §5.2): with the full error set (Pos/Rot 2/2, movement
error 0.25) the corrected local map scores better than the raw one. Tested over seeds 300–349
(50 seeds, a range no other test uses) on every experiment-one shape and on experiment two:
Cov(corrected) < Cov(raw) in at least 90 % of the seeds, the mean gain more than 3 standard
errors above 0, and the mean distance from mapped obstacle cells to true ones (a metric Cov does
not contain) smaller after correction.
"""

import numpy as np
import pytest

import mdlsim

SEEDS = range(300, 350)


@pytest.mark.parametrize(
    "name", ["exp1-rectangle", "exp1-ellipse", "exp1-triangle", "exp1-potato", "exp2-2robots-full"]
)
def test_corrected_beats_raw_under_full_error(name):
    base = mdlsim.preset(name)
    # The shipped presets are the full error set; say so, so an edited preset fails loudly.
    text = base.to_toml()
    assert "movement_error = 0.25" in text and "position_error = 2.0" in text
    gains, dist_raw, dist_cor = [], [], []
    for seed in SEEDS:
        sc = base.copy()
        sc.seed = seed
        for robot in sc.run().metrics["robots"]:
            raw, cor = robot["raw"], robot["corrected"]
            gains.append(raw["paper_coverage"] - cor["paper_coverage"])
            dist_raw.append(raw["mean_obstacle_distance"])
            dist_cor.append(cor["mean_obstacle_distance"])
    gains = np.array(gains)
    sem = gains.std(ddof=1) / np.sqrt(len(gains))
    assert (gains > 0).mean() >= 0.9, f"{name}: correction helped in {(gains > 0).mean():.0%}"
    assert gains.mean() > 3 * sem, f"{name}: mean gain {gains.mean():.1f} ± {sem:.1f}"
    assert np.mean(dist_cor) < np.mean(dist_raw)
