"""The DSMC segregation map (granmix.dsmc.segregation_map, `granmix dsmc segregation-map`):
one slab run per mixture point, resumable point by point, the sign agreement of each
approximation, and the shared executor (granmix.dsmc.parallel.run_tasks)."""

import csv
import json
import math

import pytest

from granmix import Mixture
from granmix.cli import main as granmix_main
from granmix.dsmc import segregation_map as sm
from granmix.dsmc.parallel import run_tasks
from granmix.dsmc.slab import SlabConfig

SLAB = ["--particles", "2000", "--height", "12", "--transient", "20", "--blocks", "10",
        "--block-length", "8", "--seed", "5"]


def _square(x):
    return x * x


def test_run_tasks_keeps_the_order_of_its_arguments_on_every_executor():
    args = [(k,) for k in range(5)]
    seen = []
    assert run_tasks(_square, args, workers=1, on_result=lambda k, r: seen.append(k)) == \
        [0, 1, 4, 9, 16]
    assert seen == [0, 1, 2, 3, 4]
    assert run_tasks(_square, args, workers=2) == [0, 1, 4, 9, 16]
    assert run_tasks(_square, args, workers=2, local_cluster=True) == [0, 1, 4, 9, 16]
    with pytest.raises(ValueError, match="workers"):
        run_tasks(_square, args, workers=0)


def test_map_configs_give_each_point_its_mixture_folder_and_seed():
    base = SlabConfig(Mixture.create(3, 0.5, 1.0, 1.0, alpha=0.8), (3.0, 1.0), seed=7)
    grid = Mixture.create(3, 0.5, [[0.5], [2.0]], [1.0, 2.0, 3.0], alpha=0.8)
    configs = sm.map_configs(base, grid)
    assert len(configs) == 6
    names = [n for n, _ in configs]
    assert len(set(names)) == 6 and names[0].startswith("point_000_x0.5_m0.5_s1_a0.8")
    assert [c.seed for _, c in configs] == list(range(7, 13))
    assert [(float(c.mixture.mass_ratio), float(c.mixture.diameter_ratio))
            for _, c in configs][:4] == [(0.5, 1.0), (0.5, 2.0), (0.5, 3.0), (2.0, 1.0)]
    assert all(c.wall_temperatures == (3.0, 1.0) for _, c in configs)


def _row(regime, **lam):
    row = {"regime": regime}
    for col in sm.APPROXIMATIONS.values():
        row[f"Lambda_{col}"] = lam.get(col, 0.1)
    return row


def test_sign_agreement_counts_decided_points_and_undefined_theory():
    rows = [_row("BNE", first_sonine=-0.1), _row("RBNE", first_sonine=-0.2, converged=-0.1,
                                                   second_sonine=math.nan),
            _row("undecided", first_sonine=-0.3), _row("BNE")]
    a = sm.sign_agreement(rows)
    assert a["points"] == 4 and a["decided_points"] == 3
    assert a["first_sonine"] == {"agree": 2, "decided": 3, "fraction": 2 / 3, "undefined": 0}
    assert a["second_sonine"] == {"agree": 2, "decided": 2, "fraction": 1.0, "undefined": 1}
    assert a["converged"]["agree"] == 3 and a["converged"]["fraction"] == 1.0
    assert math.isnan(sm.sign_agreement([])["converged"]["fraction"])


def test_segregation_map_runs_every_point_writes_the_map_and_resumes(tmp_path, capsys):
    out = tmp_path / "map"
    args = ["dsmc", "segregation-map", *SLAB, "--mass-ratio", "0.5,2", "--wall-temperatures",
            "3,1", "--workers", "1", "--out", str(out)]
    assert granmix_main(args) == 0
    printed = capsys.readouterr().out
    assert "[2/2]" in printed and "sign agreement, converged solution" in printed
    data = json.loads((out / "map.json").read_text())
    rows = data["points"]
    assert [r["mass_ratio"] for r in rows] == [0.5, 2.0]
    assert [r["seed"] for r in rows] == [5, 6]
    for r in rows:
        assert (out / r["folder"] / "result.json").exists()
        assert r["regime"] in ("BNE", "RBNE", "undecided")
        # the theory of each point is that of its own mixture: Lambda changes sign with mu
    assert rows[0]["Lambda_second_sonine"] < 0 < rows[1]["Lambda_second_sonine"]
    assert data["sign_agreement"]["points"] == 2
    with open(out / "map.csv") as fh:
        table = list(csv.DictReader(fh))
    assert [t["folder"] for t in table] == [r["folder"] for r in rows]
    assert set(sm.MAP_FIELDS) == set(table[0])
    # a second call finds every point done: nothing is run again, the same map
    stamps = [(out / r["folder"] / "result.json").stat().st_mtime_ns for r in rows]
    assert granmix_main(args) == 0
    assert [(out / r["folder"] / "result.json").stat().st_mtime_ns for r in rows] == stamps
    assert json.loads((out / "map.json").read_text())["points"] == rows
    # other settings in the same folder: refused in one line, nothing overwritten
    capsys.readouterr()
    changed = [a if a != "10" else "11" for a in args]  # --blocks 11
    assert granmix_main([*changed, "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "another slab configuration" in err and "Traceback" not in err
    assert [(out / r["folder"] / "result.json").stat().st_mtime_ns for r in rows] == stamps
    # a result of another slab kernel version (its process or random numbers differ): refused
    path = out / rows[0]["folder"] / "result.json"
    summary = json.loads(path.read_text())
    summary["slab_kernel_version"] = 1
    path.write_text(json.dumps(summary))
    assert granmix_main([*args, "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "slab kernel version 1" in err and "Traceback" not in err


def test_segregation_map_refuses_bad_input_in_one_line(tmp_path, capsys):
    code = granmix_main(["dsmc", "segregation-map", *SLAB, "--mass-ratio", "0.5,-2",
                         "--out", str(tmp_path / "bad")])
    assert code != 0
    err = capsys.readouterr().err
    assert "mass" in err and "Traceback" not in err


def test_the_map_table_tool_draws_the_grid_and_the_agreement(tmp_path):
    """tools/segregation_map_table.py on a synthetic map.json: mass ratio down, diameter
    ratio across, the regime letter and the theory signs, the agreement line."""
    import importlib.util
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    spec = importlib.util.spec_from_file_location(
        "segregation_map_table", root / "tools" / "segregation_map_table.py")
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)

    def point(m, s, lam, regime, conv):
        return {"mass_ratio": m, "diameter_ratio": s, "Lambda": lam, "Lambda_error": 0.01,
                "status": "steady", "regime": regime, "Lambda_first_sonine": -0.01,
                "Lambda_second_sonine": conv, "Lambda_converged": conv,
                "Lambda_order_6": conv}

    rows = [point(0.5, 2.0, -0.1, "RBNE", -0.09), point(2.0, 2.0, 0.2, "BNE", 0.15),
            point(0.5, 3.0, 0.005, "undecided", math.nan)]
    (tmp_path / "map.json").write_text(json.dumps(
        {"points": rows, "sign_agreement": sm.sign_agreement(rows)}))
    text = tool.table(tmp_path)
    lines = text.splitlines()
    assert lines[0] == "| m₁/m₂ \\ σ₁/σ₂ | 2 | 3 |"
    assert lines[2].startswith("| 0.5 | -0.100 ± 0.010 **R** (−−−) | 0.005 ± 0.010 **u** (−??)")
    assert lines[3].startswith("| 2 | 0.200 ± 0.010 **B** (−++) |")
    assert "2 of 3 points decided" in text and "first Sonine 1 of 2" in text
    assert "converged 2 of 2" in text
