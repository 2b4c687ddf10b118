"""Speed of the converged solution against the order-4 Sonine solution of the same points.

For each point (the figures' mixtures): the time of ``diffusion_coefficients(mix,
order="converged")`` (the first call of the run includes numba's compilation or cache load:
"cold"), how much of it is the collision tables (the numba kernel: every solve on every speed
range tried, :func:`granmix.quadrature.speed_grid.collision_tables`), the number of solves
(speed ranges) and the basis sizes, and, measured in the same run, the order-4 Sonine
solution (``order=4``) of the same point, with the ratio.

Issue 13 sets the goal of <= 20 ms per point "with cached tables". There is no table cache:
the tables depend on the pair's mass ratio and restitution (kappa = mu_ji (1 + alpha_ij)) and
on the ratio of the two species' thermal speeds, which change from point to point. This
benchmark shows where the time goes.

    python benchmarks/converged.py
"""

from __future__ import annotations

import argparse
import os
import time
import warnings

from granmix import Mixture, diffusion_coefficients
from granmix.quadrature import speed_grid

POINTS = [
    ("self d=3 α=0.5", Mixture(3, 0.0, 1.0, 1.0, 0.5, 0.5, 0.5)),
    ("self d=2 α=0.5", Mixture(2, 0.0, 1.0, 1.0, 0.5, 0.5, 0.5)),
    ("tracer μ=1/4 ω=1/2 α12=1 α22=0.5", Mixture(3, 0.0, 0.25, 0.5, 1.0, 0.5, 1.0)),
    ("tracer μ=5 ω=1/2 α=0.5", Mixture(3, 0.0, 5.0, 0.5, 1.0, 0.5, 0.5)),
    ("x1=0.2 μ=4 α=0.5", Mixture(3, 0.2, 4.0, 1.0, 0.5, 0.5, 0.5)),
    ("x1=0.5 ω=2 α=0.7", Mixture(3, 0.5, 1.0, 2.0, 0.7, 0.7, 0.7)),
    ("x1=0.5 μ=8 ω=2 α=0.8", Mixture(3, 0.5, 8.0, 2.0, 0.8, 0.8, 0.8)),
]


def main() -> None:
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args()
    spent = {"tables": 0.0, "calls": 0, "sizes": []}
    original = speed_grid.collision_tables

    def timed(kappa, bi, bj, res):
        t0 = time.perf_counter()
        out = original(kappa, bi, bj, res)
        spent["tables"] += time.perf_counter() - t0
        spent["calls"] += 1
        spent["sizes"].append(bi.size)
        return out

    from granmix.theory import converged

    converged.collision_tables = timed  # count the kernel's share
    print(f"cores: {os.cpu_count()} (the four pair tables of a solve run in up to 4 threads; "
          "'tables' is their time summed over the threads)")
    print(f"{'point':36s} {'converged':>10s} {'tables':>8s} {'solves':>6s} {'K max':>5s} "
          f"{'order 4':>9s} {'ratio':>7s}")
    for k, (label, mix) in enumerate(POINTS):
        spent.update(tables=0.0, calls=0, sizes=[])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            t0 = time.perf_counter()
            diffusion_coefficients(mix, order="converged")
            t_conv = time.perf_counter() - t0
            t0 = time.perf_counter()
            diffusion_coefficients(mix, order=4)
            t_n4 = time.perf_counter() - t0
        cold = " (cold)" if k == 0 else ""
        # four ordered pairs per solve, computed concurrently: wall time of the tables is
        # about their summed time over the threads
        print(f"{label + cold:36s} {t_conv:9.2f}s {spent['tables']:7.2f}s "
              f"{spent['calls'] // 4:6d} {max(spent['sizes']):5d} {t_n4 * 1e3:7.1f}ms "
              f"{t_conv / t_n4:7.0f}x", flush=True)


if __name__ == "__main__":
    main()
