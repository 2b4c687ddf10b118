"""Markdown table of the shipped paper-scale DSMC points against the Sonine approximations.

Usage: PYTHONPATH=src python tools/dsmc_reference_table.py [DIR]   (default: the shipped points)

For every point: DSMC D* (± one standard error, 2 replicas x 2 blocks) and the theory D* in
the first and second Sonine approximations (closed forms), at order N = 6 (quadrature
engine, Maxwellian reference) and at N = 6 around the HCS with fourth cumulants; the last
columns are the relative deviations of N = 2 and N = 6 from DSMC.
"""

from __future__ import annotations

import json
import sys
import warnings
from pathlib import Path

import numpy as np

from granmix import Mixture
from granmix.figures.dsmc_points import SHIPPED_DIR
from granmix.figures.tracer import tracer_diffusion
from granmix.theory.diffusion import self_diffusion_coefficient
from granmix.theory.sonine_n import sonine_solution


def theory(req: dict) -> tuple[float, float, float, float]:
    d = req["dimension"]
    if req["kind"] == "self":
        a = req["alpha_12"]
        mix = Mixture(d, 0.5, 1.0, 1.0, a, a, a)
        first, second = (float(self_diffusion_coefficient(d, a, k)) for k in (1, 2))
    else:
        mix = Mixture(d, 0.0, req["mass_ratio"], req["diameter_ratio"], req["alpha_11"],
                      req["alpha_22"], req["alpha_12"])
        first, second = (float(tracer_diffusion(mix, k)) for k in (1, 2))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        n6 = float(np.asarray(sonine_solution(mix, 6).D_star))
        n6c = float(np.asarray(sonine_solution(mix, 6, reference="hcs_cumulants").D_star))
    return first, second, n6, n6c


def main() -> None:
    folder = Path(sys.argv[1]) if len(sys.argv) > 1 else SHIPPED_DIR
    rows = []
    for path in sorted(folder.glob("*.json")):
        p = json.loads(path.read_text())
        r = p["request"]
        label = (f"self d={r['dimension']} α={r['alpha_12']:g}" if r["kind"] == "self" else
                 f"tracer d={r['dimension']} μ={r['mass_ratio']:g} ω={r['diameter_ratio']:g} "
                 f"α22={r['alpha_22']:g} α12={r['alpha_12']:g}")
        rows.append((r["kind"], r["dimension"], r["mass_ratio"], r["alpha_12"], label,
                     p["value"], p["error"], p["wall_s"], *theory(r)))
    rows.sort()
    print("| point | DSMC D* | first | second | N = 6 | N = 6, cumulant ref. | (N=2 − DSMC)/DSMC | "
          "(N=6 − DSMC)/DSMC | wall |")
    print("|---|---|---|---|---|---|---|---|---|")
    for *_, label, v, e, wall, f1, f2, f6, f6c in rows:
        print(f"| {label} | {v:.4f} ± {e:.4f} | {f1:.4f} | {f2:.4f} | {f6:.4f} | {f6c:.4f} | "
              f"{100 * (f2 - v) / v:+.2f} % | {100 * (f6 - v) / v:+.2f} % | {wall:.0f} s |")
    print(f"\n{len(rows)} points, {sum(r[7] for r in rows) / 60:.1f} min of wall time in all.")


if __name__ == "__main__":
    main()
