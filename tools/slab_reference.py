"""Ship the slab DSMC runs of Figs. 18-20 (issue 12, item 7).

Reads the folders of ``granmix dsmc segregation-map`` runs (their ``map.json``, and the
``result.json`` and ``profiles.csv`` of single points) and writes
``src/granmix/figures/slab_reference.json``, which ``granmix reproduce`` draws from:

    python tools/slab_reference.py --map x1=0.5:DIR --map x1=0.1:DIR \\
        --line alpha:DIR --line x1:DIR --profile BNE:POINT_DIR --profile RBNE:POINT_DIR

Each map and line keeps its slab settings and every point its seed and theory values, so
the file records how its numbers were obtained; every run must be of the current slab
kernel version (``granmix.dsmc.slab.SLAB_KERNEL_VERSION``), or nothing is written.
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

from granmix.dsmc.segregation_map import MAP_FIELDS
from granmix.dsmc.slab import SLAB_KERNEL_VERSION
from granmix.figures.slab_dsmc import LINES, MAPS, SHIPPED_FILE
from granmix.io import atomic_write_json

PROFILE_COLUMNS = ("z", "x_1", "x_1_error", "T", "T_error")


def _pairs(values: list[str], known) -> dict[str, Path]:
    out = {}
    for v in values:
        name, _, folder = v.partition(":")
        if name not in known or not folder:
            raise SystemExit(f"expected NAME:DIR with NAME one of {sorted(known)}, got {v!r}")
        out[name] = Path(folder)
    return out


def _kernel_versions(folder: Path, rows: list[dict]) -> set:
    return {json.loads((folder / r["folder"] / "result.json").read_text())
            .get("slab_kernel_version") for r in rows}


def read_map(folder: Path) -> tuple[dict, set]:
    """The shipped part of a map: its points (the map.json columns), the sign agreement, the
    slab settings and the command; and the kernel versions of its runs."""
    m = json.loads((folder / "map.json").read_text())
    rows = [{k: r[k] for k in MAP_FIELDS} for r in m["points"]]
    return ({"points": rows, "sign_agreement": m["sign_agreement"], "slab": m["slab"],
             "regime_rule": m["regime_rule"], "theory_note": m["theory_note"]},
            _kernel_versions(folder, rows))


def read_profile(point: Path) -> tuple[dict, set]:
    """x_1(z), T(z) with errors, the fit window and Lambda of one point's run folder."""
    result = json.loads((point / "result.json").read_text())
    with open(point / "profiles.csv") as fh:
        table = list(csv.DictReader(fh))
    cfg = result["config"]["mixture"]
    out = {k: [float(r[k]) for r in table] for k in PROFILE_COLUMNS}
    out.update(window=result["window"]["z"], mass_ratio=cfg["mass_ratio"],
               diameter_ratio=cfg["diameter_ratio"], mole_fraction=cfg["mole_fraction"],
               Lambda=result["thermal_diffusion_factor"]["value"],
               Lambda_error=result["thermal_diffusion_factor"]["error"],
               Lambda_converged=result["theory"].get("converged"), regime=result["regime"],
               folder=point.name)
    return out, {result.get("slab_kernel_version")}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--map", action="append", default=[], help="NAME:DIR (x1=0.1, x1=0.5)")
    ap.add_argument("--line", action="append", default=[], help="NAME:DIR (alpha, x1)")
    ap.add_argument("--profile", action="append", default=[], help="BNE:DIR or RBNE:DIR")
    ap.add_argument("--out", type=Path, default=SHIPPED_FILE)
    args = ap.parse_args()
    maps, lines = _pairs(args.map, MAPS), _pairs(args.line, LINES)
    profiles = _pairs(args.profile, ("BNE", "RBNE"))
    if set(maps) != set(MAPS) or set(lines) != set(LINES) or len(profiles) != 2:
        raise SystemExit("give every map, every line and both profiles")
    versions: set = set()
    ship: dict = {"maps": {}, "lines": {}, "profiles": {}}
    for group, pairs, reader in (("maps", maps, read_map), ("lines", lines, read_map),
                                 ("profiles", profiles, read_profile)):
        for name, folder in pairs.items():
            ship[group][name], v = reader(folder)
            versions |= v
    if versions != {SLAB_KERNEL_VERSION}:
        raise SystemExit(f"runs of slab kernel versions {sorted(map(str, versions))}; this is "
                         f"version {SLAB_KERNEL_VERSION}: nothing written")
    ship["slab_kernel_version"] = SLAB_KERNEL_VERSION
    ship["runs"] = sum(len(m["points"]) for g in ("maps", "lines") for m in ship[g].values())
    atomic_write_json(args.out, ship)
    print(f"wrote {ship['runs']} runs and {len(profiles)} profiles to {args.out}")


if __name__ == "__main__":
    main()
