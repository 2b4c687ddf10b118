"""tools/slab_table.py (the markdown rows of docs/segregation_dsmc.md from slab run folders):
a row carries the run's numbers and the theory at the bulk x_1, in the column order of its
format (a synthetic result.json, no simulation)."""

import importlib.util
import json
from pathlib import Path

import pytest

from granmix import Mixture, diffusion_coefficients

ROOT = Path(__file__).resolve().parents[2]


def _tool():
    spec = importlib.util.spec_from_file_location("slab_table", ROOT / "tools" / "slab_table.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _summary(x1=0.2):
    mix = {"dimension": 3, "mole_fraction": 0.2, "mass_ratio": 2.0, "diameter_ratio": 1.0,
           "alpha_11": 0.9, "alpha_22": 0.9, "alpha_12": 0.9}
    return {
        "config": {"mixture": mix, "wall_temperatures": [2.0, 1.0], "height": 20.0,
                   "particles": 40000, "seed": 61, "thermostat_temperature": 1.5,
                   "resolved": {"time_step": 0.0869, "cell_width": 0.172}},
        "thermal_diffusion_factor": {"value": 0.2206, "error": 0.0384, "factor": 1.44,
                                     "lag1_correlation": 0.2},
        "mole_fraction_bulk": x1, "temperature_range_bulk": [1.311, 1.681],
        "window": {"z": [3.8, 17.7], "bins": 27, "rule": "3 local mean free paths ..."},
        "knudsen": {"temperature_max": 0.0194, "mole_fraction_max": 0.0043},
        "status": "steady", "run_length": {"collisions_per_particle": 3396.0},
        "wall_time_s_this_invocation": 218.0,
    }


@pytest.mark.parametrize("fmt", ["granular", "elastic"])
def test_a_row_has_the_runs_numbers_and_the_theory_at_the_bulk_mole_fraction(tmp_path, fmt):
    tool = _tool()
    summary = _summary()
    (tmp_path / "result.json").write_text(json.dumps(summary))
    row = tool.cells(tmp_path, summary, converged=False)
    assert set(tool.FORMATS[fmt]) <= set(row)
    lam6 = float(diffusion_coefficients(Mixture.create(3, 0.2, 2.0, 1.0, alpha=0.9), 6).Lambda)
    assert row["Λ[6]"] == f"{lam6:.3f}"
    assert row["Λ DSMC (error factor)"] == "**0.221 ± 0.038** (×1.44)"
    assert row["(Λ − Λ_conv)/err"] == f"{(0.2206 - lam6) / 0.0384:+.1f}"  # from Lambda[6]
    assert row["Λ converged"] == "—"
    assert row["walls"] == "2/1" and row["thermostat"] == "1.5" and row["seed"] == "61"
    assert row["wall time"] == "218 s"


def test_a_gravity_row_has_the_slope_its_prediction_and_the_zero_gravity_criterion(tmp_path):
    tool = _tool()
    summary = _summary()
    summary["gravity"] = {
        "gravity": 0.03, "barometric_number": 0.75,
        "slope_ln_n1_over_n2": {"value": -0.0123, "error": 0.0004, "factor": 1.2},
        "rises": "species 2", "knudsen_pressure_max": 0.021,
        "predicted_slope": {
            "converged": {"value": -0.0130, "error": 0.0003, "thermal_term": 0.0187,
                          "pressure_term": -0.0317, "rises": "species 2",
                          "deviation_in_errors": 1.4},
            "second_sonine": {"value": -0.0141, "error": 0.0003, "thermal_term": 0.0176,
                              "pressure_term": -0.0317, "rises": "species 2",
                              "deviation_in_errors": 3.6}},
        "zero_gravity_criterion": {"paper_regime": "BNE", "rises": "species 1",
                                   "reversed_by_gravity": True}}
    (tmp_path / "result.json").write_text(json.dumps(summary))
    row = tool.cells(tmp_path, summary, converged=False)
    assert set(tool.FORMATS["gravity"]) <= set(row)
    assert row["s DSMC (error factor)"] == "**-12.30 ± 0.40** (×1.20)"
    assert row["rises"] == "2" and row["g"] == "0.03" and row["m̄gH/T̄"] == "0.75"
    assert row["s conv (thermal + pressure)"] == "-13.00 (+18.70 -31.70) → 2"
    assert row["(s − s_conv)/err"] == "+1.4" and row["s[2]"] == "-14.10 (+3.6)"
    assert row["g = 0 criterion"] == "BNE → 1 (reversed)"
    assert row["Kn_T, Kn_x, Kn_p max"] == "0.019, 0.0043, 0.021"
    # a run without gravity has none of these columns
    assert "rises" not in tool.cells(tmp_path, _summary(), converged=False)


def test_a_run_that_is_not_a_result_is_marked_and_left_out_of_the_mean(tmp_path, capsys):
    """The elastic format has no status column: a run that is not steady says so next to its
    Lambda; --mean averages the steady runs only (two runs 0.2 ± 0.02 and 0.3 ± 0.02 give
    0.25 ± 0.0141, chi^2 = 12.5) and names the one left out."""
    tool = _tool()
    folders = []
    for k, (value, status) in enumerate(((0.2, "steady"), (0.3, "steady"),
                                         (0.9, "not a result"))):
        s = _summary()
        s["thermal_diffusion_factor"].update(value=value, error=0.02)
        s["status"], s["config"]["seed"] = status, 70 + k
        folder = tmp_path / f"run{k}"
        folder.mkdir()
        (folder / "result.json").write_text(json.dumps(s))
        folders.append(folder)
    s = json.loads((folders[2] / "result.json").read_text())
    row = tool.cells(folders[2], s, converged=False)
    assert row["Λ DSMC"] == "**0.900 ± 0.020** (not a result)"
    assert row["Λ DSMC (error factor)"] == "**0.900 ± 0.020** (×1.44)"  # status column there
    tool.main([str(f) for f in folders] + ["--format", "elastic", "--no-converged", "--mean"])
    out = capsys.readouterr().out
    assert ("weighted mean 0.2500 ± 0.0141, chi^2 = 12.50 for 1 degrees of freedom; "
            "left out: seed 72 (not a result)") in out
