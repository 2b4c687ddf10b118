"""Recompute the stored records of DSMC figure points from their saved replicas.

Usage: PYTHONPATH=src python tools/rederive_dsmc_records.py CACHE_DIR [--out DIR]

``CACHE_DIR`` is the ``cache`` folder of a ``granmix reproduce`` run (it holds
``dsmc/<key>.json`` and the run folders ``dsmc/runs/<key>/`` with ``plan.json`` and
``replicas/``). For every point whose run folder is complete, the record is computed anew
with the current estimators and verdict (``granmix.dsmc.study.summarize``) from the saved
replicas and the stored plan, keeping the wall time of the original run; nothing is
simulated. Written to ``--out`` (default: in place). Used when an estimator or a diagnostic
changes after the simulations, so that all shipped records come from one version of the code.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from granmix.dsmc.policy import Pilot, Plan
from granmix.dsmc.run import RunConfig
from granmix.dsmc.study import load_replica, summarize
from granmix.figures.dsmc_points import DSMCRequest, point_record
from granmix.io import atomic_write_json
from granmix.mixture import Mixture


def rederive(point: Path, run_dir: Path) -> dict | None:
    old = json.loads(point.read_text())
    req = DSMCRequest(**old["request"])
    plan_file = json.loads((run_dir / "plan.json").read_text())
    cfg = dict(plan_file["config"])
    cfg["mixture"] = Mixture(**cfg["mixture"])
    config = RunConfig(**cfg)
    plan = Plan(config=config, pilot=Pilot.from_dict(plan_file["pilot"]),
                choices=plan_file["choices"])
    fp = config.fingerprint()
    replicas = []
    for k in range(old["replicas"]):
        res = load_replica(run_dir / "replicas" / f"replica_{k:04d}_{fp}.npz", config)
        if res is None:
            return None
        replicas.append(res)
    record = point_record(req, summarize(req.command, plan, replicas), old["wall_s"])
    record["written"] = old.get("written", record["written"])
    return record


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("cache")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    dsmc = Path(args.cache) / "dsmc"
    out = Path(args.out) if args.out else dsmc
    for point in sorted(dsmc.glob("*.json")):
        run_dir = dsmc / "runs" / point.stem
        record = rederive(point, run_dir) if run_dir.is_dir() else None
        if record is None:
            print(f"{point.name}: no complete run folder, left alone")
            continue
        atomic_write_json(out / point.name, record)
        print(f"{point.name}: {record['value']:.6g} ± {record['error']:.2g} "
              f"({record['status']}; window at "
              f"{record['run_length']['window_start_correlation_times']:.3g} tau)")


if __name__ == "__main__":
    main()
