"""`granmix dsmc segregation`: result.json and profiles.csv, the verdict and exit status,
resume, one-line errors."""

import csv
import json

import pytest

from granmix.cli import main as granmix_main

SMALL = ["--mass-ratio", "2", "--particles", "3000", "--height", "12", "--transient", "30",
         "--blocks", "10", "--block-length", "10", "--seed", "3", "--quiet"]


def test_segregation_writes_the_result_and_the_profiles(tmp_path, capsys):
    out = tmp_path / "run"
    code = granmix_main(["dsmc", "segregation", *SMALL, "--out", str(out)])
    data = json.loads((out / "result.json").read_text())
    assert code == (0 if data["status"] == "steady" else 3)
    lam = data["thermal_diffusion_factor"]
    assert set(lam) >= {"value", "error"} and lam["error"] > 0
    # the block error widened for the correlation of consecutive blocks
    assert lam["factor"] >= 1.0
    assert lam["error"] == pytest.approx(lam["factor"] * lam["error_independent_blocks"])
    assert data["regime"] in ("BNE", "RBNE", "undecided")
    assert 0.4 < data["mole_fraction_bulk"] < 0.6
    t_lo, t_hi = data["temperature_range_bulk"]
    assert 1.0 < t_lo < t_hi < 1.5
    assert data["window"]["bins"] >= 4
    assert {"knudsen", "steady_state", "momentum_balance", "theory", "estimator",
            "run_length", "granmix_version", "slab_kernel_version"} <= set(data)
    assert data["theory"]["second_sonine"] == pytest.approx(0.276, abs=0.01)
    with open(out / "profiles.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 24 and {"z", "x_1", "x_1_error", "T", "p_zz", "q_z"} <= set(rows[0])
    assert "Lambda (DSMC)" in capsys.readouterr().out
    # resume of a finished run: the same numbers
    again = granmix_main(["dsmc", "segregation", *SMALL, "--out", str(out), "--resume"])
    assert again == code
    assert json.loads((out / "result.json").read_text())["thermal_diffusion_factor"] == lam


def test_a_slab_too_thin_for_its_knudsen_layers_is_not_a_result(tmp_path, capsys):
    out = tmp_path / "thin"
    code = granmix_main(["dsmc", "segregation", "--mass-ratio", "2", "--particles", "1000",
                         "--height", "3", "--transient", "5", "--blocks", "10",
                         "--block-length", "2", "--quiet", "--out", str(out)])
    assert code == 3
    data = json.loads((out / "result.json").read_text())
    assert data["status"] == "not a result" and data["regime"] == "undecided"
    assert data["thermal_diffusion_factor"]["valid"] is False
    assert any("too thin" in r for r in data["reasons"])
    captured = capsys.readouterr()
    assert "NOT A RESULT" in captured.err and "(not a result)" in captured.out


def test_with_gravity_the_lambda_fit_is_labelled_and_the_rising_species_printed(tmp_path,
                                                                                 capsys):
    out = tmp_path / "grav"
    code = granmix_main(["dsmc", "segregation", *SMALL, "--wall-temperatures", "3,1",
                         "--gravity", "0.04", "--out", str(out)])
    data = json.loads((out / "result.json").read_text())
    assert code == (0 if data["status"] == "steady" else 3)
    assert data["thermal_diffusion_factor"]["is_thermal_diffusion_factor"] is False
    assert data["gravity"]["rises"] in ("species 1", "species 2", "undecided")
    printed = capsys.readouterr().out
    assert "not Lambda" in printed and "rises" in printed and "g = 0 criterion" in printed


@pytest.mark.parametrize("args, message", [
    (["--wall-temperatures", "1.5"], "--wall-temperatures must be two numbers"),
    (["--wall-temperatures", "1.5,-1"], "wall_temperatures must be two finite numbers"),
    (["--alpha", "1.5"], "alpha must be"),
    (["--height", "-2"], "height must be"),
    (["--window", "5,2"], "--window must satisfy"),
    (["--thermostat-temperature", "1"], "needs some alpha_ij < 1"),
    (["--mole-fraction", "0.2,0.5"], "takes one mixture point"),
    (["--particles", "100000000", "--max-memory", "10M"], "needs about"),
])
def test_bad_input_gives_one_error_line_and_exit_2(tmp_path, capsys, args, message):
    code = granmix_main(["dsmc", "segregation", *args, "--quiet", "--out",
                         str(tmp_path / "x")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and err[0].startswith("error: ") and message in err[0]
