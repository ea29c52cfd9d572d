"""Run a shipped scenario and draw robot 0's raw and corrected local maps beside the truth, with
the path it truly drove and where its statements put it, raw and corrected.

    pip install matplotlib            # only for this example
    python examples/python/quickstart.py [OUT.png]

Writes docs/python-quickstart.png by default (the image in docs/python.md).
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt
import numpy as np

import mdlsim

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parents[2] / "docs" / "python-quickstart.png"

sc = mdlsim.preset("exp1-potato")  # one robot traces a potato; full error set (Pos/Rot 2/2, MovE 0.25)
sc.seed = 3
res = sc.run()
robot = res.robots[0]
m = robot.metrics


def picture(occupancy: np.ndarray, known: np.ndarray) -> np.ndarray:
    """Grey unknown, white free, black occupied — the CLI's picture colours."""
    return np.where(known, 255 - occupancy, 150).astype(np.uint8)


panels = [
    ("raw", picture(robot.local_map(corrected=False), robot.known(corrected=False)),
     f"raw local map\nCov {m['raw']['paper_coverage']:.0f}, obstacle error {m['raw']['mean_obstacle_distance']:.2f}"),
    ("corrected", picture(robot.local_map(corrected=True), robot.known(corrected=True)),
     f"corrected (linear TDT)\nCov {m['corrected']['paper_coverage']:.0f}, obstacle error {m['corrected']['mean_obstacle_distance']:.2f}"),
    ("truth", 255 - res.truth,
     f"truth, the true path and the statements' locations\nposition error raw {m['position_error_raw']:.2f}, "
     f"corrected {m['position_error_corrected']:.2f}"),
]
fig, axes = plt.subplots(1, 3, figsize=(12, 4.4), constrained_layout=True)
for ax, (_, image, title) in zip(axes, panels):
    # Row 0 is the top of the world, so imshow's default origin="upper" draws it north up.
    ax.imshow(image, cmap="gray", vmin=0, vmax=255, extent=res.grid.extent, interpolation="nearest")
    ax.set_title(title, fontsize=10)
    ax.set_xlabel("x")
axes[0].set_ylabel("y")
# Where the robot truly was at each statement, and where its log puts it before and after correction.
log, true = robot.log, robot.true_locations
ax = axes[2]
ax.plot(true[:, 0], true[:, 1], color="tab:blue", lw=1.5, label="true path")
ax.plot(log["x"], log["y"], color="tab:red", lw=1, ls="--", label="statements, raw")
ax.plot(log["x"] + log["dx"], log["y"] + log["dy"], color="tab:green", lw=1, ls="--",
        label="statements, corrected")
ax.legend(loc="lower right", fontsize=8)
fig.suptitle(
    f"{sc.name}, seed {sc.seed}: robot 0 (lower Cov is better; obstacle and position errors in world units)",
    fontsize=11,
)
out.parent.mkdir(parents=True, exist_ok=True)
fig.savefig(out, dpi=90)
print(
    f"Cov raw {m['raw']['paper_coverage']:.0f} -> corrected {m['corrected']['paper_coverage']:.0f}; "
    f"position error {m['position_error_raw']:.2f} -> {m['position_error_corrected']:.2f}; wrote {out}"
)
