"""Figs. 18-20 (the slab DSMC, issue 12): the shipped runs and the tool that writes them."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest

from granmix.dsmc.segregation_map import MAP_FIELDS, sign_agreement
from granmix.dsmc.slab import SLAB_KERNEL_VERSION
from granmix.figures import slab_dsmc
from granmix.figures.base import curve

ROOT = Path(__file__).resolve().parents[2]


def test_the_shipped_runs_are_of_this_kernel_and_complete():
    """Every shipped run is of the current slab kernel; the maps are 6 x 6 grids of the
    (sigma_1/sigma_2, m_1/m_2) plane at alpha = 0.8, the lines have 5 points; the stored sign
    agreement is that of the stored points; the profile windows lie inside the slab."""
    ref = slab_dsmc.shipped()
    assert ref["slab_kernel_version"] == SLAB_KERNEL_VERSION
    for name, x1 in slab_dsmc.MAPS.items():
        m = ref["maps"][name]
        pts = m["points"]
        assert len(pts) == 36 and {p["mole_fraction"] for p in pts} == {x1}
        assert len({(p["mass_ratio"], p["diameter_ratio"]) for p in pts}) == 36
        assert {p["alpha_12"] for p in pts} == {0.8}
        assert m["sign_agreement"] == json.loads(json.dumps(sign_agreement(pts)))
        assert m["slab"]["thermostat_temperature"] == 2.0
    for line in slab_dsmc.LINES:
        assert len(ref["lines"][line]["points"]) == 5
    assert ref["runs"] == 2 * 36 + 2 * 5
    for label, prof in ref["profiles"].items():
        z = np.array(prof["z"])
        lo, hi = prof["window"]
        assert 0 < lo < hi < z.max() + 1
        assert prof["regime"] == label


@pytest.fixture(scope="module")
def slab_data():
    return slab_dsmc.compute(True)


def test_the_figures_draw_the_shipped_runs(slab_data):
    data = slab_data
    ref = slab_dsmc.shipped()
    got = data["map x1=0.5, DSMC:Lambda"]
    want = [np.nan if p["Lambda"] is None else p["Lambda"]
            for p in ref["maps"]["x1=0.5"]["points"]]
    np.testing.assert_array_equal(got, want)
    for spec in slab_dsmc.FIGURES:
        rows = spec.headline(data)
        assert rows and all(len(r) == 3 for r in rows)
    # the theory of Fig. 19 is the paper's: Lambda[2] of the line at x1 = 0.5, alpha = 0.9
    cur = curve(data, "line alpha, second Sonine")
    assert np.all(np.isfinite(cur["Lambda"]))
    # the DSMC map's boundary lies between the RBNE and BNE runs: at x1 = 0.1 every decided
    # run at m1/m2 <= 0.5 is RBNE and every decided one at m1/m2 >= 1 (most of them) is BNE
    pts = curve(data, "map x1=0.1, DSMC")
    low, high = pts["mass_ratio"] <= 0.5, pts["mass_ratio"] >= 1
    assert set(pts["regime"][low]) <= {-1.0, 0.0} and set(pts["regime"][high]) <= {0.0, 1.0}
    assert np.sum(pts["regime"][low] == -1.0) > 10 and np.sum(pts["regime"][high] == 1.0) > 10
    for spec in slab_dsmc.FIGURES:
        fig = spec.plot(data)
        assert len(fig.axes) >= 2
        plt.close(fig)


def _fake_map(folder: Path, version: int) -> None:
    rows = []
    for k, mu in enumerate((0.5, 2.0)):
        name = f"point_{k:03d}"
        (folder / name).mkdir(parents=True)
        row = {f: 0.0 for f in MAP_FIELDS}
        row.update(point=k, folder=name, dimension=3, mole_fraction=0.5, mass_ratio=mu,
                   diameter_ratio=1.0, status="steady", regime="BNE" if mu > 1 else "RBNE",
                   seed=k)
        rows.append(row)
        result = {"slab_kernel_version": version, "window": {"z": [2.0, 8.0]},
                  "config": {"mixture": {"mass_ratio": mu, "diameter_ratio": 1.0,
                                         "mole_fraction": 0.5}},
                  "thermal_diffusion_factor": {"value": 0.1, "error": 0.01},
                  "theory": {"converged": 0.12}, "regime": row["regime"]}
        (folder / name / "result.json").write_text(json.dumps(result))
        with open(folder / name / "profiles.csv", "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(["z", "x_1", "x_1_error", "T", "T_error"])
            for z in (0.5, 5.0, 9.5):
                w.writerow([z, 0.5, 0.01, 2.0, 0.01])
    (folder / "map.json").write_text(json.dumps({
        "points": rows, "sign_agreement": sign_agreement(rows), "slab": {"height": 10.0},
        "regime_rule": "r", "theory_note": "t"}))


@pytest.mark.parametrize("version", [SLAB_KERNEL_VERSION, SLAB_KERNEL_VERSION - 1])
def test_the_tool_ships_map_folders_and_refuses_other_kernels(tmp_path, version):
    _fake_map(tmp_path / "m", version)
    m = str(tmp_path / "m")
    out = tmp_path / "ship.json"
    args = [sys.executable, str(ROOT / "tools" / "slab_reference.py"), "--out", str(out),
            "--map", f"x1=0.1:{m}", "--map", f"x1=0.5:{m}", "--line", f"alpha:{m}",
            "--line", f"x1:{m}", "--profile", f"BNE:{m}/point_001",
            "--profile", f"RBNE:{m}/point_000"]
    res = subprocess.run(args, capture_output=True, text=True)
    if version != SLAB_KERNEL_VERSION:
        assert res.returncode != 0 and "nothing written" in res.stderr and not out.exists()
        return
    assert res.returncode == 0, res.stderr
    ship = json.loads(out.read_text())
    assert ship["runs"] == 8 and ship["slab_kernel_version"] == SLAB_KERNEL_VERSION
    assert ship["profiles"]["BNE"]["z"] == [0.5, 5.0, 9.5]
    assert ship["maps"]["x1=0.5"]["points"][1]["regime"] == "BNE"
