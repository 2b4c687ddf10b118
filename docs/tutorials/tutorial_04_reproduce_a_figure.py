"""
Reproducing a figure of the paper
=================================

``granmix reproduce`` regenerates every figure of the paper into PNG, PDF, one CSV per curve
and an HTML report. Here: Fig. 1, the self-diffusion coefficient D(α)/D(1) of disks and
spheres in the first and second Sonine approximations, with the paper-scale DSMC points that
granmix computed and ships with the package (read, not simulated: the run takes a second).
"""

# %%
# Regenerate the figure
# ---------------------
# :func:`granmix.figures.reproduce.reproduce` is what the command calls; ``only`` takes
# figure names or numbers (``granmix reproduce --only 1``).
import csv
import tempfile
from pathlib import Path

import matplotlib.image as mpimg
import matplotlib.pyplot as plt

from granmix.figures.reproduce import reproduce

out = Path(tempfile.mkdtemp(prefix="granmix-tutorial-reproduce-"))
result = reproduce(out, only=["1"])
print(f"{len(result.files)} files in {result.wall_s:.1f} s")
for path in sorted(result.files):
    print(" ", Path(path).relative_to(out))

# %%
# The figure as written
# ---------------------
# ``fig01_self_diffusion.png`` (and ``.pdf``), in the style of the whole set: first Sonine
# dashed, second Sonine solid, DSMC open circles with one-standard-error bars.
image = mpimg.imread(out / "fig01_self_diffusion.png")
fig, ax = plt.subplots(figsize=(7, 7 * image.shape[0] / image.shape[1]), layout="constrained")
ax.imshow(image)
ax.set_axis_off()

# %%
# The data behind it
# ------------------
# Every curve is also a CSV file under ``data/fig01_self_diffusion/``, so the figure can be
# redrawn, or compared with other data, without granmix. The DSMC values of d = 3 against the
# second Sonine curve:
def read_curve(name: str) -> dict[str, list[float]]:
    with open(out / "data" / "fig01_self_diffusion" / f"{name}.csv", newline="") as fh:
        rows = [r for r in csv.reader(fh) if r and not r[0].startswith("#")]
    header, values = rows[0], rows[1:]
    return {k: [float(v[i]) for v in values] for i, k in enumerate(header)}


dsmc = read_curve("d=3_DSMC")
second = read_curve("d=3_second_Sonine")
first = read_curve("d=3_first_Sonine")
fig, ax = plt.subplots(figsize=(6, 4), layout="constrained")
ax.plot(first["alpha"], first["D_ratio"], "--", color="k", label="first Sonine")
ax.plot(second["alpha"], second["D_ratio"], "-", color="k", label="second Sonine")
ax.errorbar(dsmc["alpha"], dsmc["D_ratio"], yerr=dsmc["D_ratio_error"], fmt="o", mfc="white",
            color="C3", label="DSMC (shipped, N = 5×10⁵)")
ax.set_xlabel(r"$\alpha$")
ax.set_ylabel(r"$D(\alpha)/D(1)$")
ax.set_title("Fig. 1, d = 3, redrawn from the CSV files")
ax.legend()
for a, v, e in zip(dsmc["alpha"], dsmc["D_ratio"], dsmc["D_ratio_error"]):
    if abs(a - 0.5) < 1e-9:
        print(f"alpha = 0.5: DSMC D/D(1) = {v:.4f} +- {e:.4f}")

# %%
# The report ``index.html`` in the output folder shows the figure with its caption, the
# source of the DSMC points and the headline numbers. The whole set::
#
#     granmix reproduce --quick --out figures_out   # coarse curves, small DSMC runs (minutes)
#     granmix reproduce --out figures_full          # full curves, the shipped DSMC points
