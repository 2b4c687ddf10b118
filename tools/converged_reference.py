"""Compute and ship the converged-solution values of the figures (issue 13, item 6).

Runs ``compute_converged`` of every figure module that draws converged curves, in the quick
and the full mode, with the run store ``<cache>/converged.json`` (resumable: an interrupted run
keeps every finished point), then writes ``src/granmix/figures/converged_reference.json``
with exactly the points the figures requested (granmix.figures.converged_points).

    python tools/converged_reference.py [--cache DIR] [--groups tracer,phase,...]

A point takes 1-10 s on one core; the whole set a few hundred points.
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

from granmix.figures import GROUPS
from granmix.figures import converged_points as cp

#: the figure groups with converged curves (each module has compute_converged)
CONVERGED_GROUPS = tuple(g for g, m in GROUPS.items() if hasattr(m, "compute_converged"))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", default="converged_reference_run", type=Path,
                    help="run folder (its converged.json is resumed)")
    ap.add_argument("--groups", default=",".join(CONVERGED_GROUPS))
    ap.add_argument("--no-ship", action="store_true", help="only fill the run store")
    args = ap.parse_args()
    groups = [g for g in args.groups.split(",") if g]
    args.cache.mkdir(parents=True, exist_ok=True)
    for group in groups:
        for quick in (True, False):
            t0 = time.perf_counter()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                GROUPS[group].compute_converged(quick, args.cache)
            print(f"{group} ({'quick' if quick else 'full'}): {time.perf_counter() - t0:.0f} s, "
                  f"{len(cp.requested)} points requested so far", flush=True)
    if args.no_ship:
        return
    every = {**cp.stored_points(args.cache / "converged.json"), **cp.stored_points()}
    missing = cp.requested - set(every)
    if missing:
        raise SystemExit(f"{len(missing)} requested point(s) in no store: not shipped")
    if set(groups) != set(CONVERGED_GROUPS):  # keep the other groups' shipped points
        keep = cp.stored_points()
        ship = {**keep, **{k: every[k] for k in cp.requested}}
    else:
        ship = {k: every[k] for k in cp.requested}
    cp.write_store(cp.SHIPPED_FILE, ship)
    print(f"wrote {len(ship)} points to {cp.SHIPPED_FILE}")


if __name__ == "__main__":
    main()
