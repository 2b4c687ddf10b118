"""Throughput of the second-Sonine theory (HCS solve + derivatives + 9x9 solve + Lambda).

Measures, in the same run and on one core:
  * granmix's vectorized evaluation on random parameter arrays of 1e4, 1e5 and 1e6 points;
  * a straightforward per-point implementation (scipy brentq for the HCS, finite-difference
    derivatives, numpy.linalg.solve of the 9x9 system, in a Python loop) on a subset;
and prints points/s for both and their ratio, plus the time of the independent quadrature
evaluation of every collision integral at one parameter point.

    python benchmarks/theory.py [--sizes 10000,100000,1000000] [--loop-points 300]
"""

from __future__ import annotations

import argparse
import os
import time
import warnings

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np
from scipy.optimize import brentq

from granmix import Mixture, diffusion_coefficients
from granmix.quadrature.brackets import reduced_frequencies_by_quadrature
from granmix.theory.collision import collision_frequencies, cooling_rates
from granmix.theory.hcs import HomogeneousCoolingState
from granmix.theory.sonine import second_sonine_system


def random_mixture(n: int, seed: int = 0) -> Mixture:
    rng = np.random.default_rng(seed)
    return Mixture(rng.choice([2, 3], n), rng.uniform(0.0, 1.0, n), 10 ** rng.uniform(-1, 1, n),
                   10 ** rng.uniform(-0.5, 0.5, n), rng.uniform(0.5, 1.0, n),
                   rng.uniform(0.5, 1.0, n), rng.uniform(0.5, 1.0, n))


def vectorized(mix: Mixture) -> np.ndarray:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        r = diffusion_coefficients(mix, order=2)
    return r.thermal_diffusion_factor


def _gamma_of(m: Mixture, x1: float) -> float:
    mm = Mixture(m.dimension, x1, m.mass_ratio, m.diameter_ratio, m.alpha_11, m.alpha_22,
                 m.alpha_12)
    f = lambda lg: float(np.subtract(*cooling_rates(mm, np.exp(lg))))  # noqa: E731
    return float(np.exp(brentq(f, -40.0, 40.0, xtol=1e-14, rtol=1e-14)))


def per_point(m: Mixture) -> float:
    """The straightforward route for one scalar point (reference for the speed-up)."""
    x1 = float(m.x_1)
    h = 1e-5 if 1e-5 < x1 < 1 - 1e-5 else 0.0
    g = _gamma_of(m, x1)

    def state(x, gam):
        g1, g2 = gam / (1 + x * (gam - 1)), 1 / (1 + x * (gam - 1))
        mm = Mixture(m.dimension, x, m.mass_ratio, m.diameter_ratio, m.alpha_11, m.alpha_22,
                     m.alpha_12)
        return g1, g2, float(cooling_rates(mm, gam)[0])

    g1, g2, z = state(x1, g)
    if h:
        gp, gm = _gamma_of(m, x1 + h), _gamma_of(m, x1 - h)
        (a1, a2, az), (b1, b2, bz) = state(x1 + h, gp), state(x1 - h, gm)
        d = lambda fp, fm: (fp - fm) / (2 * h)  # noqa: E731
        derivs = (d((x1 + h) * a1, (x1 - h) * b1), d(a1**2, b1**2), d(a2**2, b2**2), d(az, bz),
                  d(gp, gm))
    else:  # end points: one-sided, enough for a timing reference
        derivs = (g1, 0.0, 0.0, 0.0, 0.0)
    hcs = HomogeneousCoolingState(np.array(g), np.array(g1), np.array(g2), np.array(z),
                                  np.array(derivs[4]), np.array(derivs[0]), np.array(derivs[1]),
                                  np.array(derivs[2]), np.array(derivs[3]))
    f = collision_frequencies(m, g)
    M, y = second_sonine_system(m.mass_ratio, m.x_1, hcs, f)
    U = np.linalg.solve(M, y)
    x2 = 1 - x1
    return -U[2] / (x1 * x2) / -U[0] if 0 < x1 < 1 else np.nan


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="10000,100000,1000000")
    ap.add_argument("--loop-points", type=int, default=300)
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]

    vectorized(random_mixture(1000, 99))  # warm-up
    rates = {}
    for n in sizes:
        mix = random_mixture(n)
        t0 = time.perf_counter()
        vectorized(mix)
        dt = time.perf_counter() - t0
        rates[n] = n / dt
        print(f"vectorized second Sonine: {n:>8d} points in {dt:8.3f} s  -> "
              f"{n / dt:12.0f} points/s")

    loop_mix = random_mixture(args.loop_points, 1)
    t0 = time.perf_counter()
    for i in range(loop_mix.size):
        per_point(loop_mix[i])
    dt = time.perf_counter() - t0
    loop_rate = loop_mix.size / dt
    print(f"per-point loop (brentq + linalg.solve): {loop_mix.size} points in {dt:.3f} s -> "
          f"{loop_rate:.0f} points/s")
    for n, r in rates.items():
        print(f"speed-up at {n:>8d} points: {r / loop_rate:8.1f}x")

    point = Mixture(3, 0.3, 2.0, 1.5, 0.7, 0.8, 0.9)
    reduced_frequencies_by_quadrature(point, 1.2)  # builds and caches the node sets
    t0 = time.perf_counter()
    reduced_frequencies_by_quadrature(point, 1.2)
    print(f"quadrature of all collision integrals at one point: {time.perf_counter() - t0:.3f} s")


if __name__ == "__main__":
    main()
