"""Speed of the order-N Sonine solution (quadrature-assembled), N = 1 ... 6.

Prints, for each N, the time to assemble the collision-bracket matrices of one parameter point
(the four pairs (1,1), (1,2), (2,2), (2,1); best of several runs after a warm-up) by the current
:func:`granmix.quadrature.laguerre.pair_brackets` and, measured in the same run, by the original
vector-valued evaluation :func:`granmix.quadrature.laguerre.pair_brackets_reference` ("before"),
and the points/s of the whole order-N evaluation (HCS + brackets + solve) with the Maxwellian
and with the cumulant reference (``reference="hcs_cumulants"``, after its HCS tables are built),
plus, for comparison, the closed-form rate at N = 1, 2.

    python benchmarks/orders.py [--max-order 6] [--points 4]
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

from granmix import Mixture, diffusion_coefficients
from granmix.quadrature.brackets import pair_geometry
from granmix.quadrature.laguerre import pair_brackets, pair_brackets_reference
from granmix.theory.hcs import temperature_ratio
from granmix.theory.hcs_cumulants import hcs_with_cumulants
from granmix.theory.sonine_n import sonine_solution


def bracket_time(mix: Mixture, order: int, fn=pair_brackets, repeat: int = 5) -> float:
    """Best-of-``repeat`` time of the four pair-bracket matrices of one point (after warm-up)."""
    geom = pair_geometry(mix, float(temperature_ratio(mix)))

    def once():
        for i in (0, 1):
            for j in (i, 1 - i):
                fn(dimension=geom.dimension, mass_i=geom.mass[i], mass_j=geom.mass[j],
                   temperature_i=geom.temperature[i], temperature_j=geom.temperature[j],
                   alpha=geom.alpha[(i, j)], sigma=geom.sigma[(i, j)], order=order)

    once()  # node sets and node arrays are built once per (d, degree) and cached
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        once()
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-order", type=int, default=6)
    ap.add_argument("--points", type=int, default=4)
    ap.add_argument("--reference-max-order", type=int, default=5,
                    help="time the original bracket evaluation up to this N (it is slow)")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    n = args.points
    mix = Mixture(3, rng.uniform(0.1, 0.9, n), 10 ** rng.uniform(-0.5, 0.5, n),
                  10 ** rng.uniform(-0.3, 0.3, n), rng.uniform(0.6, 1, n), rng.uniform(0.6, 1, n),
                  rng.uniform(0.6, 1, n))
    warnings.simplefilter("ignore", RuntimeWarning)
    hcs_with_cumulants(mix)  # exact HCS tables, built once per mass ratio and cached (~2 s each)
    for order in range(1, args.max_order + 1):
        sonine_solution(mix[:1], order)  # node sets are built once per degree and cached
        tb = bracket_time(mix[0], order)
        if order <= args.reference_max_order:
            told = bracket_time(mix[0], order, pair_brackets_reference,
                                repeat=3 if order < 5 else 1)
            before = f"(before: {told * 1e3:7.1f} ms, {told / tb:5.1f}x)"
        else:
            before = " " * 25
        t0 = time.perf_counter()
        sonine_solution(mix, order)
        dt = time.perf_counter() - t0
        sonine_solution(mix[:1], order, reference="hcs_cumulants")
        t0 = time.perf_counter()
        sonine_solution(mix, order, reference="hcs_cumulants")
        dc = time.perf_counter() - t0
        line = (f"N={order}: brackets of one point {tb * 1e3:7.2f} ms {before}, "
                f"order-N evaluation {n / dt:8.2f} points/s (cumulant reference {n / dc:7.2f})")
        if order <= 2:
            big = Mixture(*(np.repeat(np.reshape(v, -1), 2500) for v in mix.as_dict().values()))
            t0 = time.perf_counter()
            diffusion_coefficients(big, order)
            line += f"   (closed form: {big.size / (time.perf_counter() - t0):,.0f} points/s)"
        print(line)


if __name__ == "__main__":
    main()
