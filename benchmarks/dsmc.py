"""DSMC speed and scale (prints figures and ratios; never fails).

1. Compiled kernel: collisions per second per core, d = 3, alpha = 0.5, N = 2e6 particles per
   species (full mixture, x_1 = 0.5, so 4e6 particles), from a Maxwellian start; the same for
   the previous kernel (the one-at-a-time kernel of git revision ``PREVIOUS_REVISION``, loaded
   from git by this script, see :func:`previous_kernel`: one candidate at a time, same
   draws and same result) in the same run, alternating, and for the current kernel on rows
   that straddle cache lines (numpy's default alignment), and the ratios.
2. A plain vectorized-numpy DSMC of the same physics (same majorant, acceptance and collision
   rule; candidates processed in batches, pairs sharing a particle deferred), on fewer
   particles, per-collision rate and the ratio.
3. Memory at N = 4e6: bytes of the particle arrays and the process's peak RSS.
4. Wall time to measure the self-diffusion D* at alpha = 0.5 (d = 3) to 0.5% standard error
   with replicas on all cores, with the run length of the policy (pilot, blocks of 24
   correlation times, >= 10 blocks; more blocks until the error is reached) and its verdict.
5. The memory floor: ns per random 64-byte row read (batched software prefetch, the access
   pattern of the kernel) against the size of the particle array, and what it implies for
   collisions/s at the measured candidates per collision (two rows per candidate).

``--check`` first verifies on N = 2e5 (d = 2, 3; mixture and tracer) that the current and
the previous kernel give bit-identical particles, clocks and random-number states.

Usage: PYTHONPATH=src python benchmarks/dsmc.py [--quick] [--check]
"""

from __future__ import annotations

import argparse
import copy
import importlib.util
import math
import os
import resource
import subprocess
import tempfile
import time

import numpy as np
from numba import njit

from granmix.dsmc import _kernels as K
from granmix.dsmc.parallel import default_workers, run_replicas
from granmix.dsmc.run import RunConfig, advance, build_system, particle_rows, speed_cut, start_block
from granmix.mixture import Mixture

#: the last one-at-a-time kernel (before the batched kernel of ac75ba2): the frozen baseline.
#: Its hot loop calls the helper ``_retier`` with array arguments; numba's inlining of such a
#: call keeps ~5 atomic reference-count increments and decrements per call
#: (``NRT_incref``/``NRT_decref``, visible with ``collide_until.inspect_asm``), about 100 ns per
#: collision: the largest single cost of that kernel, removed in the current one.
PREVIOUS_REVISION = "d176ad805768150dfbd11cf83a811768320b93c6"


def previous_kernel():
    """The kernel module of ``PREVIOUS_REVISION``, read from git and imported from a temporary
    file: a true frozen copy that imports nothing of the current package (None, with the
    reason printed, where the checkout has no git history)."""
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    try:
        text = subprocess.run(
            ["git", "-C", root, "show", f"{PREVIOUS_REVISION}:src/granmix/dsmc/_kernels.py"],
            capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError) as exc:
        print(f"[1] previous kernel not available ({exc}); its comparisons are skipped")
        return None
    path = os.path.join(tempfile.mkdtemp(prefix="granmix_previous_"), "previous_kernels.py")
    with open(path, "w") as fh:
        fh.write(text)
    spec = importlib.util.spec_from_file_location("granmix_previous_kernels", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_PREVIOUS = None


def _misaligned_copy(P: np.ndarray) -> np.ndarray:
    """A copy of P whose rows straddle two cache lines (numpy's 16-byte alignment)."""
    buf = np.zeros(P.size + 8)
    start = ((16 - buf.ctypes.data) % 64) // 8
    out = buf[start:start + P.size].reshape(P.shape)
    out[:] = P
    assert out.ctypes.data % 64 == 16
    return out


def advance_previous(sysm, s_target: float, max_collisions: int = 2**62) -> None:
    """``run.advance`` with the previous (one-at-a-time) kernel: same arguments, same tiers."""
    _PREVIOUS.collide_until(
        sysm.P, sysm.d, sysm.off, sysm.masses, sysm.cls_i, sysm.cls_j, sysm.cls_K,
        sysm.cls_alpha, sysm.cls_update_b, sysm.cls_heat, sysm.vmax, speed_cut(sysm),
        sysm.clock, sysm.s_coeff, float(s_target), int(max_collisions), sysm.rng_state,
        sysm.counts)


def kernel_rate(particles: int, reduced_time: float, seed: int = 1, previous: bool = False,
                aligned: bool = True):
    """Collisions/s of the current kernel (or of the previous one, ``previous=True``);
    ``aligned=False`` runs on rows that straddle cache lines (numpy's own alignment)."""
    mix = Mixture.create(3, 0.5, 1.0, 1.0, alpha=0.5)
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    sysm = build_system(RunConfig(mix, particles=particles), rng)
    if not aligned:
        sysm.P = _misaligned_copy(sysm.P)
    start_block(sysm)
    setup = time.perf_counter() - t0
    step = advance_previous if previous else advance
    step(sysm, 1e-3)  # compile / warm up
    c0 = sysm.counts.copy()
    t0 = time.perf_counter()
    step(sysm, sysm.clock[1] + reduced_time)
    dt = time.perf_counter() - t0
    dc = sysm.counts - c0
    nbytes = sysm.P.nbytes + sysm.C0.nbytes
    return dc[0] / dt, dc[0] / dc[1], dc[0], dt, setup, nbytes


def numpy_reference_rate(particles: int, collisions: int, batch: int = 4096, seed: int = 2):
    """Vectorized numpy DSMC (one species, d = 3, alpha = 0.5): exact majorant thinning."""
    rng = np.random.default_rng(seed)
    d, alpha, n = 3, 0.5, particles
    w = rng.standard_normal((n, d))
    w -= w.mean(0)
    r = np.zeros((n, d))
    tlast = np.zeros(n)
    k_pair = math.pi / n * n * (n - 1) / 2  # rate constant x pairs (n = sigma = 1)
    tau = 0.0
    vmax = np.sqrt((w**2).sum(1).max())
    done = 0
    t0 = time.perf_counter()
    while done < collisions:
        R = k_pair * 2 * vmax
        dt = rng.standard_exponential(batch) / R
        times = tau + np.cumsum(dt)
        a = rng.integers(0, n, batch)
        b = rng.integers(0, n - 1, batch)
        b += b >= a
        # pairs sharing a particle with an earlier pair of the batch are left out (the batch
        # is tiny compared with n, so this affects ~batch/n of the candidates)
        idx = np.concatenate([a, b])
        _, first = np.unique(idx, return_index=True)
        keep = np.zeros(2 * batch, bool)
        keep[first] = True
        ok = keep[:batch] & keep[batch:]
        a, b, times = a[ok], b[ok], times[ok]
        g = w[a] - w[b]
        gg = np.sqrt((g**2).sum(1))
        acc = rng.random(a.size) * 2 * vmax < gg
        a, b, g, gg, times = a[acc], b[acc], g[acc], gg[acc], times[acc]
        # sigma ~ g_hat + uniform unit vector (Lambert), J = (sigma.g) sigma
        nvec = rng.standard_normal((a.size, d))
        nvec /= np.linalg.norm(nvec, axis=1)[:, None]
        s = g / gg[:, None] + nvec
        J = ((s * g).sum(1) / (s**2).sum(1))[:, None] * s
        for p in (a, b):
            r[p] += w[p] * (times - tlast[p])[:, None]
            tlast[p] = times
        w[a] -= 0.5 * (1 + alpha) * J
        w[b] += 0.5 * (1 + alpha) * J
        vmax = max(vmax, np.sqrt((w[np.concatenate([a, b])] ** 2).sum(1).max()))
        tau = times[-1] if times.size else tau + dt.sum()
        done += a.size
    elapsed = time.perf_counter() - t0
    return done / elapsed, done, elapsed


def check_identical(particles: int = 200_000) -> bool:
    """Current and previous kernel from the same state: bit-identical results?"""
    ok_all = True
    for d in (2, 3):
        for scheme, x in (("mixture", 0.3), ("tracer", 0.0)):
            mix = Mixture.create(d, x, 2.0, 1.5, alpha=0.6)
            one = build_system(RunConfig(mix, particles=particles, scheme=scheme),
                               np.random.default_rng(7))
            start_block(one)
            two = copy.deepcopy(one)
            advance(one, 1e9, particles // 2)
            advance_previous(two, 1e9, particles // 2)
            same = all(np.array_equal(getattr(one, k), getattr(two, k))
                       for k in ("P", "clock", "rng_state", "counts", "vmax"))
            ok_all &= same
            print(f"[0] d={d} {scheme}: {one.counts[0]} collisions, {one.counts[1]} "
                  f"candidates; current == previous bit for bit: {same}")
    return ok_all


@njit(cache=True)
def _random_rows(P, reads, key):
    """Read ``reads`` random rows of P in batches of K.BATCH: prefetch all, then read all."""
    n = P.shape[0]
    idx = np.empty(K.BATCH, dtype=np.int64)
    acc = 0.0
    t = np.uint64(0)
    for _ in range(reads // K.BATCH):
        for q in range(K.BATCH):
            a = int(K.uniform(key, t) * n)
            t += np.uint64(1)
            idx[q] = a
            K.prefetch(P, a)
        for q in range(K.BATCH):
            acc += P[idx[q], 0]
    return acc


def random_row_ns(rows: int, reads: int = 4_000_000) -> float:
    """ns per random row read from an array of ``rows`` 64-byte rows (best of 3)."""
    P = particle_rows(rows)
    P[:, 0] = 1.0
    _random_rows(P, K.BATCH, np.uint64(1))
    best = math.inf
    for rep in range(3):
        t0 = time.perf_counter()
        _random_rows(P, reads, np.uint64(rep + 2))
        best = min(best, time.perf_counter() - t0)
    return best / reads * 1e9


def time_to_half_percent(particles: int, workers: int, target: float = 5e-3):
    """Pilot + plan (policy), then more blocks until the MSD error is below ``target``."""
    from granmix.dsmc.study import plan_measurement, summarize

    mix = Mixture.create(3, 0.5, 1.0, 1.0, alpha=0.5)
    t0 = time.perf_counter()
    blocks = pilot = None
    while True:
        plan = plan_measurement("self-diffusion", mix, particles=particles, replicas=workers,
                                seed=123, blocks=blocks, pilot=pilot)
        pilot = plan.pilot
        res = run_replicas(plan.config, list(range(workers)), workers=workers)
        summary = summarize("self-diffusion", plan, res)
        D = summary["estimates"]["diffusion"]
        rel = D["msd"].error / D["msd"].value
        if rel <= target or plan.config.blocks >= 64:
            return (D, rel, time.perf_counter() - t0, plan.config,
                    sum(r.collisions for r in res), summary)
        blocks = int(math.ceil(plan.config.blocks * (rel / target) ** 2 * 1.1))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="smaller kernel run")
    ap.add_argument("--check", action="store_true",
                    help="first check that the current and previous kernels agree bit for bit")
    args = ap.parse_args()
    global _PREVIOUS
    _PREVIOUS = previous_kernel()
    if args.check and _PREVIOUS is not None and not check_identical():
        print("[0] MISMATCH between the current and the previous kernel")
    per_species = 2_000_000
    N = 2 * per_species
    s_len = 0.2 if args.quick else 1.0
    print(f"load: {os.getloadavg()[0]:.2f} {os.getloadavg()[1]:.2f} (1, 5 min) on "
          f"{os.cpu_count()} cores")
    variants = {"new": dict(), "new, unaligned rows": dict(aligned=False)}
    if _PREVIOUS is not None:
        variants["previous"] = dict(previous=True)
    runs = {name: [] for name in variants}
    for _ in range(1 if args.quick else 2):
        for name, kw in variants.items():
            runs[name].append(kernel_rate(N, s_len, **kw))
    for name, res in runs.items():
        for rate, acc, ncoll, dt, setup, _ in res:
            print(f"[1] {name:24s} kernel, d=3, alpha=0.5, N={N:.0e} ({per_species:.0e} per "
                  f"species): {rate:.3e} collisions/s on one core ({ncoll:.3e} collisions in "
                  f"{dt:.2f} s; {1 / acc:.2f} candidates per collision; set-up {setup:.2f} s)")
    best = {k: max(r[0] for r in v) for k, v in runs.items()}
    rate, nbytes = best["new"], runs["new"][0][5]
    if "previous" in best:
        print(f"[1] ratio new/previous (best of each, same aligned rows): "
              f"{best['new'] / best['previous']:.2f}")
    print(f"[1] new aligned/unaligned rows: {best['new'] / best['new, unaligned rows']:.2f}")
    cand = 1 / runs["new"][0][1]
    np_n = 200_000
    np_rate, np_done, np_dt = numpy_reference_rate(np_n, 300_000 if args.quick else 1_000_000)
    small_rate = kernel_rate(np_n, 2.0)[0]
    print(f"[2] vectorized numpy reference, N={np_n:.0e}: {np_rate:.3e} collisions/s "
          f"({np_done} collisions in {np_dt:.2f} s); compiled kernel at the same N: "
          f"{small_rate:.3e}/s; ratio compiled/numpy = {small_rate / np_rate:.1f} "
          f"(at N=4e6: {rate / np_rate:.1f})")
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"[3] memory at N={N:.0e}: particle arrays {nbytes / 2**20:.0f} MiB "
          f"({nbytes / N:.0f} bytes/particle); peak RSS of this process {rss:.0f} MiB")
    workers = default_workers()
    D, rel, wall, cfg, ncoll, summary = time_to_half_percent(100_000, workers)
    print(f"[4] self-diffusion D* at alpha=0.5, d=3: {D['msd'].value:.4f} ± {D['msd'].error:.4f} "
          f"({100 * rel:.2f}% standard error; Green-Kubo {D['gk'].value:.4f} ± "
          f"{D['gk'].error:.4f}) "
          f"with {workers} replicas x N={cfg.particles} x {cfg.blocks} blocks of "
          f"{cfg.block_length:g}/nu_0 ({ncoll:.2e} collisions) in {wall:.1f} s wall on {workers} "
          f"cores, pilot included; verdict: {summary['status']}")
    for rows in (2**14, 2**17, 2**20, 2**22):
        ns = random_row_ns(rows)
        print(f"[5] random 64-byte row reads, array of {rows:.1e} rows ({rows * 64 / 2**20:.0f} "
              f"MiB): {ns:.2f} ns/row; at {cand:.2f} candidates x 2 rows per collision the "
              f"memory alone allows {1e9 / (2 * cand * ns):.2e} collisions/s")


if __name__ == "__main__":
    main()
