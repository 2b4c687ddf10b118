"""Speed of the slab DSMC (issue 12, item 8; prints figures and ratios, never fails).

1. Collisions per second of the slab (the whole step: free flight with the walls, cell sort,
   collisions, thermostat, sampling; `granmix.dsmc.slab.run_slab`) and of the homogeneous
   kernel (`granmix.dsmc.run.advance`) at the same N, mixture and alpha, in the same run, one
   core each (NUMBA_NUM_THREADS = 1), and their ratio (the median of three, the two rates
   measured in turn: the VM's speed drifts), at the default time step and at the
   other ones of the Delta t study of Lambda (0.2, 0.5, 0.8 of the cold-wall mean free time:
   the per-particle passes of a step are a fixed cost, so the rate grows with the step).
   Issue 12's goal: the slab >= 50 % of the homogeneous rate. Then where a slab step's time
   goes: each kernel of the step timed alone (private names of granmix.dsmc.slab and
   _slab_kernels, allowed for this file by tests/test_architecture.py), per step and per
   particle, and the rate of the collision kernel by itself.
2. Wall time for Lambda to 2 % standard error at x_1 = 0.5, m_1/m_2 = 2, alpha = 0.9 on
   2 cores: two independent slab runs (seeds 1, 2; walls 3/1, thermostat T_TH = 2, H = 20,
   N = 40000, the set-up of the granular tables of docs/segregation_dsmc.md) in parallel,
   their weighted mean and its error, and the time the same two runs would need for 2 %: the
   transient is a fixed cost, the measuring time scales as (error / (0.02 Lambda))^2.
   Issue 12's goal: under 10 minutes.

Usage: python benchmarks/dsmc_slab.py [--particles 40000] [--blocks 20] [--quick]
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import argparse
import dataclasses
import time

import numpy as np

from granmix import Mixture
from granmix.dsmc import _slab_kernels as SK
from granmix.dsmc.measure import weighted_mean
from granmix.dsmc.parallel import run_tasks
from granmix.dsmc.run import RunConfig, advance, build_system, start_block
from granmix.dsmc.segregation import summarize
from granmix.dsmc.slab import (
    TIME_STEP_FRACTION,
    SlabConfig,
    _Stepper,
    initial_state,
    run_slab,
)


def homogeneous_rate(mix: Mixture, particles: int, reduced_time: float) -> float:
    """Collisions/s of the homogeneous kernel on ``particles`` particles of ``mix``."""
    sysm = build_system(RunConfig(mix, particles=particles), np.random.default_rng(1))
    start_block(sysm)
    advance(sysm, 1e-3)  # compile / warm up
    c0 = sysm.counts.copy()
    t0 = time.perf_counter()
    advance(sysm, sysm.clock[1] + reduced_time)
    dt = time.perf_counter() - t0
    return float((sysm.counts - c0)[0]) / dt


def slab_rate(config: SlabConfig) -> tuple[float, float, int]:
    """Collisions/s of a whole slab run (its wall time, its collisions)."""
    t0 = time.perf_counter()
    result = run_slab(config)
    dt = time.perf_counter() - t0
    return result.collisions / dt, dt, int(result.collisions)


def step_breakdown(config: SlabConfig, steps: int = 300) -> dict[str, float]:
    """Seconds per step of each kernel of the slab step (the sequence of
    ``_Stepper.run``/``collide`` with a sample every ``sample_every`` steps), after 100 steps
    from the initial state, and the collisions per step."""
    state = initial_state(config)
    st = _Stepper(config, state)
    nb = config.nbins
    sums, walls, loss, heat = (np.zeros((nb, 2, SK.NSUM)), np.zeros((2, 2, 2)), np.zeros(3),
                               np.zeros(2))
    st.run(100, config.sample_every, sums, walls, loss, heat)
    cls_i, cls_j, cls_k, cls_alpha = st.cls
    t = dict.fromkeys(("stream (with samples)", "sort", "collisions and kicks"), 0.0)

    def timed(key, f, *args):
        t0 = time.perf_counter()
        f(*args)
        t[key] += time.perf_counter() - t0

    c0 = int(state.counts[0])
    for k in range(1, steps + 1):
        timed("sort", st.sort)
        timed("collisions and kicks", SK.collide_cells, state.V, st.d, st.masses, st.start, st.top,
              cls_i, cls_j, cls_k, cls_alpha, config.dt, state.rng_state, state.counts, loss,
              st.kick_variance, st.normals, heat)
        timed("stream (with samples)", st.stream, config.dt, walls,
              sums if k % config.sample_every == 0 else None)
    out = {key: v / steps for key, v in t.items()}
    out["collisions per step"] = (int(state.counts[0]) - c0) / steps
    return out


def _timed_lambda(config: SlabConfig) -> tuple[float, float, float, float]:
    """(Lambda, error, wall time, transient share of the steps) of one slab run."""
    t0 = time.perf_counter()
    result = run_slab(config)
    wall = time.perf_counter() - t0
    s = summarize(result, config)
    lam = s["thermal_diffusion_factor"]
    run = s["run_length"]
    transient_share = run["transient_time"] / (run["transient_time"]
                                               + run["blocks"] * run["block_time"])
    return lam["value"], lam["error"], wall, transient_share


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--particles", type=int, default=40_000)
    ap.add_argument("--blocks", type=int, default=20)
    ap.add_argument("--quick", action="store_true", help="part 1 only")
    args = ap.parse_args()
    n = args.particles
    mix = Mixture.create(3, 0.5, 2.0, 1.0, alpha=0.9)
    # 1. rates (a short slab: its collision work per unit of wall time)
    short = SlabConfig(mix, (3.0, 1.0), height=20.0, particles=n, thermostat_temperature=2.0,
                       transient=20.0, blocks=10, block_length=4.0, seed=3)
    run_slab(SlabConfig(mix, (3.0, 1.0), height=20.0, particles=2000,
                         thermostat_temperature=2.0, transient=2.0, blocks=10,
                         block_length=0.5, seed=3))  # compile
    homogeneous_rate(mix, 2000, 1e-2)  # compile
    # the VM's speed drifts by several per cent within a minute: the two rates are measured
    # in turn, three times, and the median of the three ratios is the figure
    pairs = []
    for _ in range(3):
        slab, slab_wall, slab_coll = slab_rate(short)
        pairs.append((slab, homogeneous_rate(mix, n, 5.0), slab_wall, slab_coll))
    ratios = [s_ / h_ for s_, h_, _, _ in pairs]
    slab, homo, slab_wall, slab_coll = pairs[int(np.argsort(ratios)[1])]
    print(f"[1] N = {n}, x1 = 0.5, m1/m2 = 2, alpha = 0.9, one core:")
    print(f"    slab (walls 3/1, thermostat 2, H = 20, whole step): {slab:.3e} collisions/s "
          f"({slab_coll:.3e} collisions in {slab_wall:.1f} s)")
    print(f"    homogeneous kernel: {homo:.3e} collisions/s")
    print(f"    slab / homogeneous = {float(np.median(ratios)):.2f} (goal >= 0.5) at the default "
          f"time step {short.dt:.4f} ({TIME_STEP_FRACTION:g} of the cold-wall mean free "
          f"time): the median of {', '.join(f'{r:.2f}' for r in ratios)}, the two rates "
          "measured in turn")
    tau = short.local_scales()["mean_free_time_min"]
    for fraction in sorted({0.2, 0.5, 0.8} - {TIME_STEP_FRACTION}):
        other = dataclasses.replace(short, time_step=fraction * tau)
        rate = slab_rate(other)[0]
        print(f"      at {fraction:g} of it: {rate:.3e} collisions/s, slab / homogeneous = "
              f"{rate / homo:.2f}")
    parts = step_breakdown(short)
    per_step = sum(v for key, v in parts.items() if key != "collisions per step")
    coll = parts["collisions per step"]
    print(f"    one slab step: {1e3 * per_step:.2f} ms, {coll:.0f} collisions "
          f"({coll / n:.3f} per particle); by kernel:")
    for key, v in parts.items():
        if key != "collisions per step":
            print(f"      {key:22s} {1e3 * v:6.3f} ms  {1e9 * v / n:5.1f} ns/particle  "
                  f"{100 * v / per_step:3.0f} %")
    ck = parts["collisions and kicks"]
    print(f"    the collision kernel (kicks included) alone: {coll / ck:.3e} collisions/s "
          f"= {coll / ck / homo:.2f} of the homogeneous kernel")
    if args.quick:
        return
    # 2. Lambda to 2 % on 2 cores: two seeds in parallel
    configs = [SlabConfig(mix, (3.0, 1.0), height=20.0, particles=n,
                          thermostat_temperature=2.0, blocks=args.blocks, seed=s)
               for s in (1, 2)]
    t0 = time.perf_counter()
    runs = run_tasks(_timed_lambda, [(c,) for c in configs], workers=2)
    wall = time.perf_counter() - t0
    lam, err, _ = weighted_mean([v for v, _, _, _ in runs], [e for _, e, _, _ in runs])
    share = float(np.mean([t for _, _, _, t in runs]))
    rel = err / abs(lam)
    need = wall * (share + (1.0 - share) * (rel / 0.02) ** 2)
    print(f"[2] Lambda at x1 = 0.5, m1/m2 = 2, alpha = 0.9 (walls 3/1, thermostat 2, H = 20, "
          f"N = {n}, {args.blocks} blocks, seeds 1 and 2 on 2 cores):")
    for (v, e, t, _), c in zip(runs, configs):
        print(f"    seed {c.seed}: {v:.4f} +- {e:.4f} ({t:.0f} s)")
    print(f"    weighted mean {lam:.4f} +- {err:.4f} ({100 * rel:.1f} %) in {wall:.0f} s of wall "
          f"time; transient {100 * share:.0f} % of the simulated time")
    print(f"    for 2 %: about {need:.0f} s ({need / 60:.1f} min; goal < 10 min), the "
          f"measuring time scaled by ({100 * rel:.1f} %/2 %)^2")


if __name__ == "__main__":
    main()
