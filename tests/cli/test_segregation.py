"""`granmix segregation` / `granmix reproduce` commands (the phase-diagram API:
tests/figures/test_phase_diagram.py)."""

from __future__ import annotations

import json

import pytest

from granmix import Mixture, diffusion_coefficients
from granmix.cli import main

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")


def test_segregation_json_matches_theory(capsys):
    rc = main(["segregation", "--mole-fraction", "0.5", "--mass-ratio", "2",
               "--diameter-ratio", "5", "--alpha", "0.5", "--format", "json"])
    assert rc == 0
    rows = json.loads(capsys.readouterr().out)["rows"]
    lam = diffusion_coefficients(Mixture.create(3, 0.5, 2.0, 5.0, alpha=0.5), 2).Lambda
    assert rows[0]["Lambda_2"] == pytest.approx(float(lam), rel=1e-14)
    assert rows[0]["regime_2"] == "RBNE" and rows[0]["regime_1"] == "BNE"


def test_segregation_table_and_csv_with_ranges(capsys):
    assert main(["segregation", "--mass-ratio", "0.5:2:4", "--alpha", "0.9",
                 "--order", "2", "--format", "csv"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].split(",")[-2:] == ["Lambda_2", "regime_2"] and len(lines) == 5
    assert main(["segregation", "--alpha-11", "0.8", "--alpha-22", "0.9", "--alpha-12", "0.7",
                 "--mole-fraction", "0.2,0.9"]) == 0
    assert main(["segregation", "--alpha-11", "0.8", "--alpha-22", "0.9", "--alpha-12", "0.7",
                 "--mole-fraction", "0.2,0.9", "--format", "csv"]) == 0
    out = capsys.readouterr().out
    table, csv_text = out.split("mole_fraction,", 1)
    assert "Lambda[1]" in table and "BNE" in table and "RBNE" in table
    rows = csv_text.strip().splitlines()[1:]
    assert rows[0].split(",")[-1] == "BNE" and rows[1].split(",")[-1] == "RBNE"


@pytest.mark.parametrize("argv, message", [
    (["segregation", "--alpha", "1.5"], r"^error: alpha must be .*\(0, 1\]"),
    (["segregation", "--alpha-11", "1.5"], r"^error: alpha_11 must be .*\(0, 1\]"),
    (["segregation", "--mass-ratio", "abc"], r"^error: Invalid value: --mass-ratio must be"),
    (["segregation", "--order", "3"], r"^error: Invalid value for '--order'"),
    (["segregation", "--dimension", "1"], r"^error: dimension must be an integer >= 2"),
    (["reproduce", "--only", "fig99"], r"^error: unknown figure 'fig99'"),
    (["segregation", "--alpha", "0.5,0.7", "--phase-diagram", "x.png"],
     r"^error: --phase-diagram needs one value of alpha_11"),
])
def test_bad_input_is_one_line_exit_2(capsys, argv, message):
    import re

    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and re.match(message, err), err


def test_phase_diagram_command_writes_png_and_csv(tmp_path, capsys):
    png = tmp_path / "pd.png"
    assert main(["segregation", "--alpha", "0.8", "--mass-ratio", "0.7", "--diameter-ratio",
                 "3", "--phase-diagram", str(png), "--resolution", "120"]) == 0
    assert png.read_bytes()[:4] == b"\x89PNG"
    rows = png.with_suffix(".csv").read_text().splitlines()
    assert rows[0] == "order,piece,diameter_ratio,mass_ratio" and len(rows) > 100
