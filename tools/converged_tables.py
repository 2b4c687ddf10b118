"""Markdown tables of the converged solution for docs/converged.md (issue 13).

Usage:
    PYTHONPATH=src python tools/converged_tables.py dsmc [--hcs DIR ...]
    PYTHONPATH=src python tools/converged_tables.py convergence [--levels 0 1]

``dsmc``: every shipped full-scale DSMC point (src/granmix/figures/dsmc_reference) against the
converged solution (default resolution) and the second Sonine approximation: D*, and for the
tracers T1/T2 and a_2,1 (for self-diffusion a_2 of the one-component HCS), each with the
deviation in units of the DSMC standard error and in per cent, and whether it passes the
criterion of issue 13 (|theory - DSMC| <= error + 0.3 %). ``--hcs DIR``: result.json folders of
`granmix dsmc hcs` runs of full mixtures, compared in T1/T2 and a_2,i.

``convergence``: the converged solution at two resolution levels on points across the paper's
parameter range (the figures' mixtures), with the largest relative change of the transport
coefficients D*, D_p*, D'*, Lambda (D_p*, D'* relative to max(abs(value), 10^-2 D*), Lambda to
max(abs(value), 0.1), as in granmix.theory.converged.cutoff_change), of T1/T2 and zeta*, and
the largest absolute change of a_2,i.
"""

from __future__ import annotations

import argparse
import json
import time
import warnings
from pathlib import Path

import numpy as np

from granmix import Mixture, diffusion_coefficients
from granmix.figures.dsmc_points import SHIPPED_DIR
from granmix.theory.converged import DEFAULT_LEVEL, solve_point

CRITERION = 3e-3  # issue 13: within the statistical error plus 0.3 %


def _mixture(req: dict) -> Mixture:
    d = req["dimension"]
    if req["kind"] == "self":
        a = req["alpha_12"]
        return Mixture(d, 0.0, 1.0, 1.0, a, a, a)
    return Mixture(d, 0.0, req["mass_ratio"], req["diameter_ratio"], req["alpha_11"],
                   req["alpha_22"], req["alpha_12"])


def _label(r: dict) -> str:
    if r["kind"] == "self":
        return f"self d={r['dimension']} α={r['alpha_12']:g}"
    return (f"tracer d={r['dimension']} μ={r['mass_ratio']:g} ω={r['diameter_ratio']:g} "
            f"α22={r['alpha_22']:g} α12={r['alpha_12']:g}")


def _compare(theory: float, value: float, error: float) -> tuple[str, bool]:
    dev = theory - value
    ok = abs(dev) <= error + CRITERION * abs(value)
    sigma = dev / error if error > 0 else np.inf
    return f"{100 * dev / value:+.3f} % ({sigma:+.1f}σ)", ok


def dsmc_table(hcs_dirs: list[Path]) -> None:
    rows = []
    worst = (0.0, "")
    worst_pc = (0.0, "")
    n_ok = n_all = 0
    for f in sorted(SHIPPED_DIR.glob("*.json")):
        rec = json.loads(f.read_text())
        req = rec["request"]
        if req.get("scale") != "full":
            continue
        mix = _mixture(req)
        t0 = time.perf_counter()
        p = solve_point(mix)
        seconds = time.perf_counter() - t0
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            s2 = float(diffusion_coefficients(mix, order=2).D_star)
        cells = [_label(req), f"{rec['value']:.5g} ± {rec['error']:.2g}", f"{p.D_star:.6g}"]
        text, ok = _compare(p.D_star, rec["value"], rec["error"])
        checks = [ok]
        cells += [text, f"{100 * (s2 / rec['value'] - 1):+.2f} %"]
        sigmas = abs(p.D_star - rec["value"]) / rec["error"]
        if sigmas > worst[0] or not worst[1]:
            worst = (sigmas, f"{_label(req)}: D* {text}")
        worst_pc = max(worst_pc, (abs(p.D_star / rec["value"] - 1), _label(req)))
        for key, theory in (("temperature_ratio", p.gamma[0] / p.gamma[1]), ("a2_1", p.a2[0])):
            m = rec.get(key)
            if m is None:
                cells.append("")
                continue
            t, ok = _compare(theory, m["value"], m["error"]) if key != "a2_1" else (
                f"{theory:.4f} vs {m['value']:.4f} ± {m['error']:.1g}",
                abs(theory - m["value"]) <= 3 * m["error"])
            if key == "temperature_ratio":
                t = f"{theory:.5g} vs {m['value']:.5g} ± {m['error']:.1g}: {t}"
            checks.append(ok)
            cells.append(t)
        n_all += 1
        n_ok += all(checks)
        cells += ["yes" if all(checks) else "**no**", f"{seconds:.1f}"]
        rows.append(cells)
        print(".", end="", flush=True)
    print()
    print("| point | DSMC D* | converged D* | converged − DSMC | 2nd Sonine − DSMC | "
          "T1/T2 (converged vs DSMC) | a2,1 (converged vs DSMC) | criterion | s |")
    print("|---|---|---|---|---|---|---|---|---|")
    for c in rows:
        print("| " + " | ".join(c) + " |")
    print(f"\n{n_ok} of {n_all} points pass (D* and T1/T2 within the error + 0.3 %, a2 within 3"
          f" errors). Worst D* in DSMC errors: {worst[0]:.1f} ({worst[1]}); worst in per cent: "
          f"{100 * worst_pc[0]:.3f} % ({worst_pc[1]}).")
    for folder in hcs_dirs:
        res = json.loads((folder / "result.json").read_text())
        req = res.get("request", res.get("mixture", {}))
        print(f"\n{folder}: {json.dumps(req)}")
        print(json.dumps({k: v for k, v in res.items() if k in ("temperature_ratio", "a2_1",
                                                                    "a2_2", "zeta_star")}))


def _points() -> list[tuple[str, Mixture]]:
    return [
        ("self d=3 α=0.5", Mixture(3, 0.0, 1.0, 1.0, 0.5, 0.5, 0.5)),
        ("self d=2 α=0.2", Mixture(2, 0.0, 1.0, 1.0, 0.2, 0.2, 0.2)),
        ("Fig. 2 tracer μ=1/4 ω=1/2 α12=1 α22=0.5", Mixture(3, 0.0, 0.25, 0.5, 1.0, 0.5, 1.0)),
        ("Fig. 3 tracer μ=5 ω=1/2 α=0.5", Mixture(3, 0.0, 5.0, 0.5, 1.0, 0.5, 0.5)),
        ("Figs. 4-6 x1=0.2 μ=4 α=0.5", Mixture(3, 0.2, 4.0, 1.0, 0.5, 0.5, 0.5)),
        ("Figs. 4-6 x1=0.2 μ=0.5 α=0.5", Mixture(3, 0.2, 0.5, 1.0, 0.5, 0.5, 0.5)),
        ("x1=0.5 ω=2 α=0.7", Mixture(3, 0.5, 1.0, 2.0, 0.7, 0.7, 0.7)),
        ("x1=0.1 μ=ω=0.5 α=0.9/0.7/0.8", Mixture(3, 0.1, 0.5, 0.5, 0.9, 0.7, 0.8)),
        ("Fig. 10 elastic x1=0.5 μ=8 ω=2", Mixture(3, 0.5, 8.0, 2.0, 1.0, 1.0, 1.0)),
        ("Fig. 12 x1=0.5 μ=8 ω=2 α=0.8", Mixture(3, 0.5, 8.0, 2.0, 0.8, 0.8, 0.8)),
        ("Fig. 13 x1=0.8 μ=2 ω=2 α=0.8", Mixture(3, 0.8, 2.0, 2.0, 0.8, 0.8, 0.8)),
        ("Fig. 13 x1=0.5 μ=2 ω=5 α=0.5", Mixture(3, 0.5, 2.0, 5.0, 0.5, 0.5, 0.5)),
        ("Fig. 15 x1=0.7 μ=1.5 ω=4 α=0.5", Mixture(3, 0.7, 1.5, 4.0, 0.5, 0.5, 0.5)),
        ("Fig. 10 elastic x1=0.8 μ=125 ω=5", Mixture(3, 0.8, 125.0, 5.0, 1.0, 1.0, 1.0)),
        ("d=2 x1=0.3 μ=3 ω=2 α=0.6/0.8/0.7", Mixture(2, 0.3, 3.0, 2.0, 0.6, 0.8, 0.7)),
    ]


def _changes(a, b) -> tuple[float, float, float]:
    """(largest relative change of D*, D_p*, D'*, Lambda; of T1/T2 and zeta*; largest
    absolute change of a_2,i) between two solutions; D_p*, D'* relative to
    max(abs(value), 10^-2 D*), Lambda to max(abs(value), 0.1) as in cutoff_change."""
    D = abs(b.D_star) if np.isfinite(b.D_star) else 1.0
    transport = [(a.D_star, b.D_star, D), (a.D_p_star, b.D_p_star, max(abs(b.D_p_star), 1e-2 * D)),
                 (a.D_prime_star, b.D_prime_star, max(abs(b.D_prime_star), 1e-2 * D)),
                 (a.thermal_diffusion_factor, b.thermal_diffusion_factor,
                  max(abs(b.thermal_diffusion_factor), 0.1))]
    hcs = [(a.gamma[0] / a.gamma[1], b.gamma[0] / b.gamma[1], b.gamma[0] / b.gamma[1]),
           (a.zeta / a.nu0, b.zeta / b.nu0, max(abs(b.zeta / b.nu0), 1e-2))]

    def worst(pairs):
        out = 0.0
        for u, w, scale in pairs:
            if not (np.isnan(u) and np.isnan(w)):
                out = max(out, abs(u - w) / scale)
        return out

    a2 = max(abs(a.a2[0] - b.a2[0]), abs(a.a2[1] - b.a2[1]))
    return worst(transport), worst(hcs), a2


def convergence_table(levels: tuple[int, int]) -> None:
    print(f"| point | D* | D_p* | D'* | Λ | T1/T2 | a2,1 | a2,2 | D*, D_p*, D'*, Λ | T1/T2, ζ* | "
          f"a2 (absolute) | s (level {levels[0]}, {levels[1]}) |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    worst = [0.0, 0.0, 0.0]
    for label, mix in _points():
        t0 = time.perf_counter()
        a = solve_point(mix, levels[0])
        t1 = time.perf_counter()
        b = solve_point(mix, levels[1])
        t2 = time.perf_counter()
        ch = _changes(a, b)
        worst = [max(w, c) for w, c in zip(worst, ch)]
        print(f"| {label} | {b.D_star:.7g} | {b.D_p_star:.6g} | {b.D_prime_star:.6g} | "
              f"{b.thermal_diffusion_factor:.6g} | {b.gamma[0] / b.gamma[1]:.7g} | "
              f"{b.a2[0]:.5f} | {b.a2[1]:.5f} | {ch[0]:.1e} | {ch[1]:.1e} | {ch[2]:.1e} | "
              f"{t1 - t0:.1f}, {t2 - t1:.1f} |", flush=True)
    print(f"\nLargest change from level {levels[0]} to {levels[1]} over the table: "
          f"{worst[0]:.1e} (relative) in D*, D_p*, D'*, Λ; {worst[1]:.1e} (relative) in T1/T2 "
          f"and ζ*; {worst[2]:.1e} (absolute) in a2.")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="what", required=True)
    d = sub.add_parser("dsmc")
    d.add_argument("--hcs", type=Path, nargs="*", default=[])
    c = sub.add_parser("convergence")
    c.add_argument("--levels", type=int, nargs=2, default=(DEFAULT_LEVEL, DEFAULT_LEVEL + 1))
    args = parser.parse_args()
    if args.what == "dsmc":
        dsmc_table(args.hcs)
    else:
        convergence_table(tuple(args.levels))


if __name__ == "__main__":
    main()
