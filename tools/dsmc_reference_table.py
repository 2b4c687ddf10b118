"""Markdown table of the shipped full-scale DSMC points against the Sonine approximations.

Usage: PYTHONPATH=src python tools/dsmc_reference_table.py [DIR] [--previous DIR2]
(default DIR: the shipped points; DIR2: the points of an earlier version, matched by their
physics, to add a column with the change).

For every point: DSMC D* (± one standard error over >= 10 blocks), its velocity-correlation
time tau (this run's VACF) and where the fitting window starts in units of tau, and the
theory D* in the first and second Sonine approximations (closed forms), at order N = 6
(quadrature engine, Maxwellian reference) and at N = 6 around the HCS with fourth cumulants;
the last columns are the relative deviations of N = 2 and N = 6 from DSMC.
"""

from __future__ import annotations

import argparse
import json
import warnings
from pathlib import Path

import numpy as np

from granmix import Mixture
from granmix.figures.dsmc_points import SHIPPED_DIR
from granmix.figures.tracer import tracer_diffusion
from granmix.theory.diffusion import self_diffusion_coefficient
from granmix.theory.sonine_n import sonine_solution

PHYSICS = ("kind", "dimension", "mass_ratio", "diameter_ratio", "alpha_22", "alpha_12")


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


def _physics(req: dict) -> tuple:
    return tuple(req[k] for k in PHYSICS)


def _label(r: dict) -> str:
    if r["kind"] == "self":
        return f"self d={r['dimension']} α={r['alpha_12']:g}"
    return (f"tracer d={r['dimension']} μ={r['mass_ratio']:g} ω={r['diameter_ratio']:g} "
            f"α22={r['alpha_22']:g} α12={r['alpha_12']:g}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("folder", nargs="?", default=str(SHIPPED_DIR))
    ap.add_argument("--previous", default=None,
                    help="folder of an earlier version's points (old record format)")
    args = ap.parse_args()
    previous = {}
    if args.previous:
        for path in Path(args.previous).glob("*.json"):
            p = json.loads(path.read_text())
            previous[_physics(p["request"])] = (p["value"], p["error"])
    rows = []
    for path in sorted(Path(args.folder).glob("*.json")):
        p = json.loads(path.read_text())
        r = p["request"]
        rl = p["run_length"]
        rows.append((r["kind"], r["dimension"], r["mass_ratio"], r["alpha_22"], r["alpha_12"],
                     _label(r), p["value"], p["error"], rl["correlation_time"],
                     rl["window_start_correlation_times"], p["wall_s"],
                     previous.get(_physics(r)), *theory(r)))
    rows.sort(key=lambda x: x[:5])
    head = ("| point | DSMC D* | τ ν₀ | window start / τ | first | second | N = 6 | "
            "N = 6, cumulant ref. | (N=2 − DSMC)/DSMC | (N=6 − DSMC)/DSMC |")
    sep = "|---" * 10 + "|"
    if previous:
        head += " previous version | change |"
        sep += "---|---|"
    print(head)
    print(sep)
    for *_, label, v, e, tau, start, _wall, prev, f1, f2, f6, f6c in rows:
        line = (f"| {label} | {v:.4f} ± {e:.4f} | {tau:.3g} | {start:.1f} | {f1:.4f} | "
                f"{f2:.4f} | {f6:.4f} | {f6c:.4f} | {100 * (f2 - v) / v:+.2f} % | "
                f"{100 * (f6 - v) / v:+.2f} % |")
        if previous:
            line += (f" {prev[0]:.4f} ± {prev[1]:.4f} | {100 * (v - prev[0]) / prev[0]:+.2f} % |"
                     if prev else " — | — |")
        print(line)
    print(f"\n{len(rows)} points, {sum(r[10] for r in rows) / 60:.1f} min of wall time in all.")


if __name__ == "__main__":
    main()
