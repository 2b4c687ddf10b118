import json
import subprocess
import sys

import numpy as np
import pytest

from granmix import Mixture, evaluate_both
from granmix.cli import main

FIELDS = ["dimension", "mole_fraction", "mass_ratio", "diameter_ratio", "alpha_11", "alpha_22",
          "alpha_12", "temperature_ratio", "zeta_star"] + [
    f"{k}_{o}" for o in (1, 2) for k in ("D_star", "D_p_star", "D_prime_star", "Lambda", "flags")]


def test_json_output_has_the_documented_stable_fields(capsys):
    assert main(["coefficients", "--dimension", "3", "--mole-fraction", "0.2", "--mass-ratio", "4",
                 "--alpha", "0.5:1:6", "--format", "json"]) == 0
    data = json.loads(capsys.readouterr().out)
    rows = data["rows"]
    assert len(rows) == 6
    assert set(rows[0]) == set(FIELDS)
    alpha = np.array([r["alpha_12"] for r in rows])
    assert np.allclose(alpha, np.linspace(0.5, 1, 6))
    first, second = evaluate_both(Mixture.create(3, 0.2, 4.0, alpha=alpha))
    assert np.allclose([r["D_star_2"] for r in rows], second.D_star)
    assert np.allclose([r["Lambda_1"] for r in rows], first.thermal_diffusion_factor)


def test_csv_grid_of_explicit_coefficients(capsys):
    assert main(["coefficients", "--alpha-11", "0.8", "--alpha-22", "0.9", "--alpha-12", "0.5,0.7",
                 "--mole-fraction", "0:1:3", "--format", "csv", "--order", "2"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 1 + 6
    header = lines[0].split(",")
    assert "D_star_2" in header and "D_star_1" not in header


def test_table_output(capsys):
    assert main(["coefficients", "--mass-ratio", "2"]) == 0
    out = capsys.readouterr().out
    assert "D*[2]" in out and "Lambda[1]" in out


def test_output_file_is_written(tmp_path, capsys):
    target = tmp_path / "out.json"
    assert main(["coefficients", "--format", "json", "--output", str(target)]) == 0
    assert json.loads(target.read_text())["rows"][0]["D_star_1"] > 0


@pytest.mark.parametrize("args, message", [
    (["coefficients", "--alpha", "1.5"], "alpha must be a finite number in (0, 1]"),
    (["coefficients", "--mole-fraction", "-0.1"], "mole_fraction must be"),
    (["coefficients", "--mass-ratio", "0"], "mass_ratio must be"),
    (["coefficients", "--dimension", "1"], "dimension must be an integer >= 2"),
    (["coefficients", "--dimension", "2.5"], "dimension must be an integer >= 2"),
    (["coefficients", "--alpha", "nan"], "alpha must be a finite number"),
    (["coefficients", "--alpha", "x"], "--alpha must be a number"),
    (["coefficients", "--bogus"], "No such option"),
])
def test_errors_are_one_line_and_exit_2(args, message, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and message in err
    assert len(err.splitlines()) == 1 and "Traceback" not in err


def test_flagged_points_warn_on_stderr(capsys):
    assert main(["coefficients", "--mole-fraction", "0.01", "--mass-ratio", "9.06441",
                 "--diameter-ratio", "0.840217", "--alpha-11", "0.927834", "--alpha-22", "0.704385",
                 "--alpha-12", "0.526427", "--format", "json"]) == 0
    captured = capsys.readouterr()
    assert "warning:" in captured.err
    assert json.loads(captured.out)["rows"][0]["D_p_star_1"] is None  # NaN -> null


def test_python_dash_m_entry_point():
    proc = subprocess.run([sys.executable, "-m", "granmix", "coefficients", "--alpha", "2"],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.startswith("error: alpha must be") and "Traceback" not in proc.stderr


def test_higher_sonine_orders_from_the_command_line(capsys):
    assert main(["coefficients", "--mole-fraction", "0.3", "--mass-ratio", "2", "--alpha", "0.8",
                 "--order", "2,3", "--format", "json"]) == 0
    row = json.loads(capsys.readouterr().out)["rows"][0]
    from granmix.theory.sonine_n import sonine_solution

    m = Mixture.create(3, 0.3, 2.0, alpha=0.8)
    assert row["D_star_3"] == pytest.approx(float(sonine_solution(m, 3).D_star), rel=1e-12)
    assert row["D_star_2"] == pytest.approx(float(evaluate_both(m)[1].D_star), rel=1e-12)
    assert main(["coefficients", "--order", "2,2"]) == 2


def test_reference_option_of_coefficients(capsys):
    """--reference hcs-cumulants: every order around the HCS with fourth cumulants; N = 1 is
    the modified first Sonine approximation; the cumulants and their gamma are reported."""
    from granmix.modified_sonine import modified_first_sonine
    from granmix.theory.sonine_n import sonine_solution

    assert main(["coefficients", "--mole-fraction", "0.2", "--mass-ratio", "4", "--alpha", "0.5",
                 "--order", "1,3", "--reference", "hcs-cumulants", "--format", "json"]) == 0
    row = json.loads(capsys.readouterr().out)["rows"][0]
    m = Mixture.create(3, 0.2, 4.0, alpha=0.5)
    mod = modified_first_sonine(m)
    assert row["D_star_1"] == pytest.approx(float(mod.D_star), rel=1e-10)
    assert row["temperature_ratio"] == pytest.approx(float(mod.hcs.temperature_ratio), rel=1e-12)
    assert row["a2_1"] == pytest.approx(float(mod.hcs.a2_1), rel=1e-12)
    third = sonine_solution(m, 3, reference="hcs_cumulants")
    assert row["D_star_3"] == pytest.approx(float(third.D_star), rel=1e-12)
    # the default reference keeps the documented fields (no a2 columns)
    assert main(["coefficients", "--reference", "maxwellian", "--format", "json"]) == 0
    assert set(json.loads(capsys.readouterr().out)["rows"][0]) == set(FIELDS)


def test_bad_reference_is_one_line_error(capsys):
    assert main(["coefficients", "--reference", "gaussian"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error:") and "--reference" in err and "\n" not in err
