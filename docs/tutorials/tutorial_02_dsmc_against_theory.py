"""
A DSMC run compared with the theory
===================================

The self-diffusion coefficient of a granular gas of inelastic hard spheres (α = 0.5, d = 3),
measured by the direct simulation Monte Carlo solution of the Boltzmann equation, against the
first (eq. 3.31) and second (eq. 3.30, corrected) Sonine approximations. The run here is small
(4000 particles, a few seconds); ``granmix dsmc self-diffusion`` runs the same measurement
from the command line, and docs/dsmc.md describes the algorithm, the run-length policy and
the verdict.
"""

# %%
# Plan the run
# ------------
# A measurement starts with a pilot run that measures the relaxation and velocity-correlation
# times; the run length (transient, block length, number of blocks) follows from them
# (:mod:`granmix.dsmc.policy`). The mixture of the ``self-diffusion`` command is a single gas
# of mechanically equivalent particles, half of them tagged as species 1.
import tempfile
import time
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from granmix.dsmc.study import command_mixture, plan_measurement, run_measurement

mix = command_mixture("self-diffusion", dimension=3, alpha=0.5)
t0 = time.perf_counter()
plan = plan_measurement("self-diffusion", mix, particles=4000, replicas=2, seed=1)
print(plan.config.blocks, "blocks of", round(plan.config.block_length, 2), "/nu_0 per replica")

# %%
# Run it
# ------
# Two independent replicas, one after the other (``workers=1``; the command line uses a
# process pool). The run folder holds ``plan.json``, ``result.json`` and ``series.npz``,
# written atomically; ``--resume`` would continue an interrupted run.
out = Path(tempfile.mkdtemp(prefix="granmix-tutorial-dsmc-"))
summary = run_measurement("self-diffusion", plan, replicas=2, out=out, workers=1)
print(f"{summary['collisions']:,} collisions in {time.perf_counter() - t0:.1f} s")
print("status:", summary["status"], summary["reasons"] or "")

D = summary["result"]["D_star"]
theory = summary["theory"]
print(f"DSMC          D* = {D.value:.4f} +- {D.error:.4f}")
print(f"first Sonine  D* = {theory['D_star_first_sonine']:.4f}")
print(f"second Sonine D* = {theory['D_star_second_sonine']:.4f}")

# %%
# The measured D*(s) against the theory
# -------------------------------------
# D*(s) is the slope of the mean-square displacement of eq. (4.1) in the reduced time s,
# averaged over the blocks; the estimate is its mean over the late half of each block
# (the window [L/2, L], shaded), where the velocity correlations have decayed.
series = np.load(out / "series.npz")
s, d_s, err = series["s"], series["D_star_eq_4_1"], series["D_star_eq_4_1_error"]
L = summary["run_length"]["block_length"]

fig, ax = plt.subplots(figsize=(6.5, 4), layout="constrained")
ax.fill_between(s, d_s - err, d_s + err, color="C0", alpha=0.3, lw=0)
ax.plot(s, d_s, color="C0", label="DSMC, eq. (4.1)")
ax.axvspan(L / 2, L, color="0.9", zorder=0, label="estimation window")
ax.axhline(theory["D_star_first_sonine"], ls="--", color="k", label="first Sonine (3.31)")
ax.axhline(theory["D_star_second_sonine"], ls="-", color="k", label="second Sonine (3.30)")
ax.errorbar([0.75 * L], [D.value], yerr=[D.error], fmt="o", color="C3",
            label="DSMC estimate")
ax.set_xlabel(r"reduced time $s$ since the block start")
ax.set_ylabel(r"$D^*$")
ax.set_ylim(0.9, 1.5)
ax.legend(loc="lower right", fontsize=8)
ax.set_title(r"self-diffusion, $d = 3$, $\alpha = 0.5$, 4000 particles")

# %%
# With 4000 particles the statistical error is about 1 %; the paper-scale check in
# docs/dsmc.md (2×10⁶ particles per species) gives D* = 1.2856 ± 0.0002, between the second
# Sonine value and the converged higher orders (tutorial 3).
