"""The time-step study of the slab's Lambda for docs/segregation_dsmc.md ("Convergence in
Delta t and Delta z", the part on Lambda): one markdown row per map folder, and a fit.

Usage:
    .venv/bin/python tools/slab_dt_study.py MAP_DIR [MAP_DIR ...]

Each MAP_DIR is the --out folder of one ``granmix dsmc segregation-map`` of repeats of one
configuration at one ``--time-step`` (the points differ only by their seed), for example

    granmix dsmc segregation-map --dimension 3 --mole-fraction 0.5 \\
        --mass-ratio 2,2,...,2 --diameter-ratio 1 --alpha 0.9 --wall-temperatures 3,1 \\
        --thermostat-temperature 2 --height 20 --time-step 0.2754 --particles 40000 \\
        --blocks 20 --seed 5000 --workers 2 --out runs/dt_0.2754

A row: Delta t, Delta t over the cold-wall mean free time, the runs, the plain mean of
Lambda with the standard error from the runs' scatter (sd/sqrt(n): it does not rely on the
runs' own error bars), the weighted mean (1/err^2) with its error and the chi^2 of the runs
about it, and the collisions per particle per step; after the table, the pulls (Lambda -
weighted mean)/error of all runs together, against the Gaussian shares beyond 2 and 3. Then
the weighted least-squares fit of the plain means to Lambda_0 + a (Delta t/tau)^2 (the
Strang step's second-order error), with the bias a (Delta t/tau)^2 it implies at each Delta
t, relative to Lambda_0.
"""

from __future__ import annotations

import argparse
import json
import math
import os

import numpy as np

from granmix.dsmc.measure import weighted_mean


def summarize(folder: str) -> dict:
    """Lambda statistics of the runs of one map folder."""
    values, errors, dts, taus, coll = [], [], set(), set(), []
    for name in sorted(os.listdir(folder)):
        path = os.path.join(folder, name, "result.json")
        if not os.path.isfile(path):
            continue
        with open(path) as fh:
            r = json.load(fh)
        lam = r["thermal_diffusion_factor"]
        if lam["value"] is None or r["status"] != "steady":
            continue
        values.append(float(lam["value"]))
        errors.append(float(lam["error"]))
        res = r["config"]["resolved"]
        dts.add(round(float(res["time_step"]), 12))
        taus.add(round(float(res["mean_free_time_min"]), 12))
        steps = r["run_length"]["steps"] if "steps" in r["run_length"] else None
        if steps:
            coll.append(r["collisions"] / (steps * sum(r["species_counts"])))
    if len(values) < 2 or len(dts) != 1 or len(taus) != 1:
        raise SystemExit(f"{folder}: needs at least 2 steady runs of one time step, got "
                         f"{len(values)} runs, time steps {sorted(dts)}")
    v, e = np.array(values), np.array(errors)
    wmean, werr, chi2 = weighted_mean(v, e)
    return {"folder": folder, "dt": dts.pop(), "tau": taus.pop(), "n": len(v),
            "mean": float(v.mean()), "sem": float(v.std(ddof=1) / math.sqrt(len(v))),
            "wmean": wmean, "werr": werr, "chi2": chi2,
            "pulls": (v - wmean) / e,
            "collisions_per_step": float(np.mean(coll)) if coll else float("nan")}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+")
    args = ap.parse_args()
    rows = sorted((summarize(f) for f in args.folders), key=lambda s: s["dt"])
    print("| Δt | Δt/τ_cold | runs | Λ (mean ± sd/√n) | Λ (weighted) | χ²/dof "
          "| collisions per particle and step |")
    print("|---|---|---|---|---|---|---|")
    for s in rows:
        print(f"| {s['dt']:.4g} | {s['dt'] / s['tau']:.2f} | {s['n']} | "
              f"{s['mean']:.4f} ± {s['sem']:.4f} | {s['wmean']:.4f} ± {s['werr']:.4f} | "
              f"{s['chi2']:.1f}/{s['n'] - 1} | {s['collisions_per_step']:.3f} |")
    pulls = np.concatenate([s["pulls"] for s in rows])
    print(f"\npulls of all {pulls.size} runs: rms {math.sqrt(np.mean(pulls ** 2)):.2f}, "
          f"largest |pull| {np.max(np.abs(pulls)):.2f}; beyond 2: {np.sum(np.abs(pulls) > 2)} "
          f"(Gaussian {pulls.size * 0.0455:.1f}), beyond 3: {np.sum(np.abs(pulls) > 3)} "
          f"(Gaussian {pulls.size * 0.0027:.2f})")
    if len(rows) >= 2:
        x = np.array([(s["dt"] / s["tau"]) ** 2 for s in rows])
        y = np.array([s["mean"] for s in rows])
        wt = np.array([1.0 / s["sem"] ** 2 for s in rows])
        A = np.stack([np.ones_like(x), x], axis=1)
        cov = np.linalg.inv(A.T @ (wt[:, None] * A))
        lam0, a = cov @ (A.T @ (wt * y))
        chi2 = float(np.sum(wt * (y - lam0 - a * x) ** 2))
        print(f"fit Lambda = Lambda_0 + a (dt/tau)^2: Lambda_0 = {lam0:.4f} ± "
              f"{math.sqrt(cov[0, 0]):.4f}, a = {a:.4f} ± {math.sqrt(cov[1, 1]):.4f} "
              f"(chi^2 = {chi2:.2f} for {len(rows) - 2})")
        for xi in x:
            print(f"  dt/tau = {math.sqrt(xi):.2f}: bias a (dt/tau)^2 / Lambda_0 = "
                  f"{100 * a * xi / lam0:+.2f} ± {100 * math.sqrt(cov[1, 1]) * xi / lam0:.2f} %")


if __name__ == "__main__":
    main()
