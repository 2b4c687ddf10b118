"""Speed of the converged solution against the order-4 Sonine solution of the same points.

For each point (the figures' mixtures), in one run:

- ``cold``: ``diffusion_coefficients(mix, order="converged")`` with the table cache emptied
  first (numba's compilation or cache load is done before, on a small point);
- ``kernel``: the CPU time of the collision-table kernel in it (one pass per unordered pair
  of species and speed range, :func:`granmix.quadrature.speed_grid.reduced_pair_tables`;
  summed over the threads that run the passes concurrently, so it can exceed ``cold``);
- ``share``: the share of the cold time (wall) spent building the solves' operators, i.e.
  waiting for the table passes (the one-particle matrices built there take milliseconds);
- ``cached``: the same point solved again, every table now in the cache (no kernel call;
  the best of 10, the machine being shared: on the 2-core VM the best of 3 was once 23 ms
  where the best of 10 of the same run was 16 ms), and ``CPU``: its CPU time (process time,
  best of 10; this part runs on one thread), the measure of "one core" on a shared machine;
- ``solves`` and ``K max``: speed ranges tried and the largest basis;
- ``order 4``: ``diffusion_coefficients(mix, order=4)``, and the ratios cold / order 4 and
  cached / order 4.

Then a line of a phase diagram (x_1 = 0.1 ... 0.5 at mu = 4, alpha = 0.5, the cache kept):
how often its tables are found in the cache.

Issue 13 sets the goal of <= 20 ms per point on one core with cached tables. BLAS is pinned
to one thread here (``OPENBLAS_NUM_THREADS`` etc. = 1 unless set): on a loaded machine its
threads make the small dense solves 10-100 times slower.

Measured on the idle 2-core VM (docs/converged.md, section Speed, has the output): with
cached tables the points take 9-14 ms of CPU, the mu = 5 tracer (three speed ranges, K up
to 74, and an unstable (B, C) family, so three eigenvalue problems) 19 ms, and 20.5-25 ms
when the VM was about 15 % slower. A new point takes 0.6-5 s, 96-100 % of it waiting for
the table kernel. The cache repeats only exactly equal
tables (like-species tables at the same alpha_ii and speed range, self-diffusion), so a
phase diagram of new points is still far from the goal.

    python benchmarks/converged.py
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import threading  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

from granmix import Mixture, diffusion_coefficients  # noqa: E402
from granmix.quadrature import speed_grid  # noqa: E402
from granmix.theory import converged  # noqa: E402
from granmix.theory.converged import solve_point  # noqa: E402

POINTS = [
    ("self d=3 α=0.5", Mixture(3, 0.0, 1.0, 1.0, 0.5, 0.5, 0.5)),
    ("self d=2 α=0.5", Mixture(2, 0.0, 1.0, 1.0, 0.5, 0.5, 0.5)),
    ("tracer μ=1/4 ω=1/2 α12=1 α22=0.5", Mixture(3, 0.0, 0.25, 0.5, 1.0, 0.5, 1.0)),
    ("tracer μ=5 ω=1/2 α=0.5", Mixture(3, 0.0, 5.0, 0.5, 1.0, 0.5, 0.5)),
    ("x1=0.2 μ=4 α=0.5", Mixture(3, 0.2, 4.0, 1.0, 0.5, 0.5, 0.5)),
    ("x1=0.5 ω=2 α=0.7", Mixture(3, 0.5, 1.0, 2.0, 0.7, 0.7, 0.7)),
    ("x1=0.5 μ=8 ω=2 α=0.8", Mixture(3, 0.5, 8.0, 2.0, 0.8, 0.8, 0.8)),
]
LINE = [Mixture(3, x1, 4.0, 1.0, 0.5, 0.5, 0.5) for x1 in (0.1, 0.2, 0.3, 0.4, 0.5)]


def main() -> None:
    argparse.ArgumentParser(description=__doc__.splitlines()[0]).parse_args()
    spent = {"kernel": 0.0, "calls": 0, "sizes": []}
    lock = threading.Lock()
    original = speed_grid._joint_tables

    def timed(kappa_ij, kappa_ji, bi, bj, res):
        t0 = time.thread_time()  # CPU time of this thread: the passes may share the cores
        out = original(kappa_ij, kappa_ji, bi, bj, res)
        with lock:
            spent["kernel"] += time.thread_time() - t0
            spent["calls"] += 1
            spent["sizes"] += [bi.size, bj.size]
        return out

    speed_grid._joint_tables = timed  # count the kernel's share
    solve_on_grid = converged._solve_on_grid

    def counted(*args, **kw):
        spent["solves"] += 1
        return solve_on_grid(*args, **kw)

    converged._solve_on_grid = counted  # count the speed ranges tried
    operators = converged._Operators

    class Timed(operators):  # wall time of building a solve's operators: tables and all
        def __init__(self, *args, **kw):
            t0 = time.perf_counter()
            super().__init__(*args, **kw)
            spent["tables_wall"] += time.perf_counter() - t0

    converged._Operators = Timed

    def run(fn, clock=time.perf_counter):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            t0 = clock()
            out = fn()
            return clock() - t0, out

    # numba: compile or load the kernel (d = 2 and 3) before anything is timed
    for d in (2, 3):
        b = speed_grid.SpeedBasis(d, 1.0, 2.0, 2, 1)
        res = speed_grid.Resolution(2, 1, 1, 1, 1)
        speed_grid._joint_tables(0.8, 0.7, b, b, res)
        speed_grid._joint_tables(0.8, 0.8, b, b, res)
    print(f"cores: {os.cpu_count()}; BLAS threads: {os.environ['OPENBLAS_NUM_THREADS']}; "
          "table passes of a solve in up to 4 threads ('kernel': their CPU time, summed)")
    print(f"{'point':34s} {'cold':>6s} {'kernel':>6s} {'share':>5s} {'cached':>7s} "
          f"{'CPU':>7s} {'solves':>6s} {'K max':>5s} {'order 4':>7s} {'cold/N4':>7s} "
          f"{'cached/N4':>9s}")
    for label, mix in POINTS:
        speed_grid.clear_table_cache()
        spent.update(kernel=0.0, calls=0, sizes=[], solves=0, tables_wall=0.0)
        t_cold, _ = run(lambda m=mix: diffusion_coefficients(m, order="converged"))
        kernel, calls, kmax = spent["kernel"], spent["calls"], max(spent["sizes"])
        share = spent["tables_wall"] / t_cold
        solves = spent["solves"]
        t_cached = min(run(lambda m=mix: diffusion_coefficients(m, order="converged"))[0]
                       for _ in range(10))
        cpu_cached = min(run(lambda m=mix: diffusion_coefficients(m, order="converged"),
                             time.process_time)[0] for _ in range(10))
        assert spent["calls"] == calls  # nothing computed again
        t_n4, _ = run(lambda m=mix: diffusion_coefficients(m, order=4))
        print(f"{label:34s} {t_cold:5.2f}s {kernel:5.2f}s {share:5.0%} {t_cached * 1e3:5.1f}ms "
              f"{cpu_cached * 1e3:5.1f}ms {solves:6d} {kmax:5d} {t_n4 * 1e3:5.1f}ms "
              f"{t_cold / t_n4:6.0f}x {t_cached / t_n4:8.1f}x", flush=True)
    speed_grid.clear_table_cache()
    print("\nalong x1 = 0.1 ... 0.5 at μ = 4, α = 0.5 (the cache kept from point to point):")
    for mix in LINE:
        before = speed_grid.table_cache_info()
        spent.update(kernel=0.0)
        t, p = run(lambda m=mix: solve_point(m))
        after = speed_grid.table_cache_info()
        t_again = min(run(lambda m=mix: solve_point(m))[0] for _ in range(10))
        print(f"  x1={float(mix.x_1):.1f}: {t:5.2f}s (kernel {spent['kernel']:5.2f}s), "
              f"table sets from the cache {after['hits'] - before['hits']}, computed "
              f"{after['misses'] - before['misses']}; again (solve_point) {t_again * 1e3:.1f}ms; "
              f"speed range {p.cutoff[0]:.4g}, {p.cutoff[1]:.4g}", flush=True)


if __name__ == "__main__":
    main()
