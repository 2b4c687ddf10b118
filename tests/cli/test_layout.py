"""The table views (default fits in 100 columns, --format wide, --columns), the one error path
of every command, and the library functions behind the commands."""

from __future__ import annotations

import csv
import io
import json
import re
import subprocess
import sys

import numpy as np
import pytest
from click.testing import CliRunner

from granmix import Mixture
from granmix.cli import cli, main
from granmix.cli.options import TABLE_WIDTH

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")

README_EXAMPLE = ["--dimension", "3", "--mole-fraction", "0.2", "--mass-ratio", "4",
                  "--alpha", "0.5:1:6"]
#: parameter sets of `granmix coefficients` whose default table must fit
TABLE_CASES = {
    "default point": [],
    "readme example": README_EXAMPLE,
    "orders 1-4": ["--mole-fraction", "0.2", "--mass-ratio", "4", "--alpha", "0.5",
                   "--order", "1,2,3,4"],
    "hcs cumulants": ["--mole-fraction", "0.2", "--mass-ratio", "4", "--alpha", "0.5",
                      "--order", "1,2", "--reference", "hcs-cumulants"],
    "every parameter varies": ["--dimension", "2,3", "--mole-fraction", "0.0526316,0.333333",
                               "--mass-ratio", "0.0526316,9.06441", "--diameter-ratio",
                               "0.840217,3", "--alpha-11", "0.927834,0.5", "--alpha-22",
                               "0.704385,0.6", "--alpha-12", "0.526427,0.7"],
}


def _run(args, columns_env=None):
    env = {"COLUMNS": columns_env}  # None: unset
    res = CliRunner().invoke(cli, args, env=env, catch_exceptions=False)
    assert res.exit_code == 0, res.output
    return res.stdout


def _numbers(text):
    return set(re.findall(r"-?\d[\d.e+-]*|nan", text))


@pytest.mark.parametrize("columns_env", [None, "80"], ids=["COLUMNS unset", "COLUMNS=80"])
@pytest.mark.parametrize("case", list(TABLE_CASES))
def test_default_coefficients_table_fits_in_100_columns(case, columns_env):
    out = _run(["coefficients", *TABLE_CASES[case]], columns_env)
    lines = out.splitlines()
    assert lines and max(len(line) for line in lines) <= TABLE_WIDTH, out
    # every number of the full output is shown, formatted as in the wide table
    wide = _run(["coefficients", *TABLE_CASES[case], "--format", "wide"], columns_env)
    assert _numbers(wide) == _numbers(out)


def test_wide_format_is_one_table_of_all_columns():
    out = _run(["coefficients", *README_EXAMPLE, "--format", "wide"])
    header = next(line for line in out.splitlines() if "D*[1]" in line)
    for h in ("d", "x1", "m1/m2", "s1/s2", "a11", "a22", "a12", "T1/T2", "zeta*", "D*[1]",
              "Dp*[1]", "D'*[1]", "Lambda[1]", "flags[1]", "D*[2]", "Lambda[2]", "flags[2]"):
        assert f" {h} " in header
    assert len(header) > TABLE_WIDTH
    assert sum(1 for line in out.splitlines() if line.startswith("│")) == 6


def test_default_table_moves_constant_parameters_to_the_title():
    out = _run(["coefficients", *README_EXAMPLE])
    assert "d=3, x1=0.2, m1/m2=4, s1/s2=1" in out
    header = next(line for line in out.splitlines() if "D*[1]" in line)
    assert " a12 " in header and " x1 " not in header and " m1/m2 " not in header
    # the varying parameters head every block
    assert sum(1 for line in out.splitlines() if line.startswith("┃ a11 ┃ a22 ┃ a12 ┃")) == 2


def test_columns_selects_fields_in_every_format():
    cols = "alpha_12,D_star_2,Lambda_1"
    full = list(csv.DictReader(io.StringIO(_run(["coefficients", *README_EXAMPLE,
                                                  "--format", "csv"]))))
    text = _run(["coefficients", *README_EXAMPLE, "--format", "csv", "--columns", cols])
    picked = list(csv.DictReader(io.StringIO(text)))
    assert text.splitlines()[0] == cols
    assert picked == [{k: r[k] for k in cols.split(",")} for r in full]
    rows = json.loads(_run(["coefficients", *README_EXAMPLE, "--format", "json",
                            "--columns", cols]))["rows"]
    assert [list(r) for r in rows] == [cols.split(",")] * 6
    table = _run(["coefficients", *README_EXAMPLE, "--columns", "mass_ratio,D_star_1"])
    header = next(line for line in table.splitlines() if "D*[1]" in line)
    assert header.split() == ["┃", "m1/m2", "┃", "D*[1]", "┃"]


@pytest.mark.parametrize("value, message", [
    ("D_star_1,x", "error: --columns: unknown column 'x' (choose from dimension, "
                   "mole_fraction, mass_ratio, diameter_ratio, alpha_11, alpha_22, alpha_12, "
                   "temperature_ratio, zeta_star, D_star_1, "),
    ("D_star_3", "error: --columns: unknown column 'D_star_3' (choose from "),
    ("", "error: --columns: give a comma-separated list of column names"),
])
def test_unknown_column_is_one_line_exit_2(value, message, capsys):
    assert main(["coefficients", "--columns", value]) == 2
    err = capsys.readouterr().err
    assert err.startswith(message) and err.count("\n") == 1, err


def test_convergence_columns_and_wide(capsys):
    assert main(["convergence", "--alpha", "0.5", "--max-order", "3", "--format", "csv",
                 "--columns", "order,D_star,condition"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "order,D_star,condition" and len(lines) == 4
    assert main(["convergence", "--alpha", "0.5", "--max-order", "3"]) == 0
    table = capsys.readouterr().out
    assert main(["convergence", "--alpha", "0.5", "--max-order", "3", "--format", "wide"]) == 0
    wide = capsys.readouterr().out
    assert table == wide  # fits in 100 columns: the same single table
    assert max(len(line) for line in table.splitlines()) <= TABLE_WIDTH
    assert main(["convergence", "--columns", "order,Lambda_2"]) == 2
    assert capsys.readouterr().err.startswith("error: --columns: unknown column 'Lambda_2' "
                                              "(choose from order, D_star, ")


# ---------------------------------------------------------------------------- one error path
BAD_INPUT = [
    ["coefficients", "--alpha", "1.5"],
    ["convergence", "--alpha", "1.5"],
    ["segregation", "--alpha", "1.5"],
    ["dsmc", "hcs", "--alpha", "1.5"],
    ["dsmc", "self-diffusion", "--alpha", "1.5"],
    ["dsmc", "tracer-diffusion", "--alpha", "1.5"],
]


@pytest.mark.parametrize("argv", BAD_INPUT, ids=[" ".join(a[:-2]) for a in BAD_INPUT])
def test_every_command_has_the_one_error_path(argv, capsys, tmp_path):
    extra = ["--out", str(tmp_path)] if argv[0] == "dsmc" else []
    assert main([*argv, *extra]) == 2
    captured = capsys.readouterr()
    assert captured.err == "error: alpha must be a finite number in (0, 1], got 1.5 " \
                           "(1 of 1 values out of range)\n"
    assert captured.out == ""


@pytest.mark.parametrize("argv, message", [
    (["reproduce", "--only", "fig99"], "error: unknown figure 'fig99'"),
    (["dsmc", "hcs", "--replicas", "0"], "error: replicas must be an integer >= 1, got 0"),
    (["dsmc", "self-diffusion", "--bogus"], "error: No such option '--bogus'"),
    (["dsmc", "tracer-diffusion", "--mole-fraction", "0.2"], "error: the tracer scheme"),
    (["dsmc", "nonsense"], "error: No such command 'nonsense'"),
    (["segregation", "--format", "xml"], "error: Invalid value for '--format'"),
])
def test_other_bad_input_is_one_line_exit_2(argv, message, capsys, tmp_path):
    extra = ["--out", str(tmp_path)] if argv[0] == "dsmc" and len(argv) > 2 else []
    assert main([*argv, *extra]) == 2
    err = capsys.readouterr().err
    assert err.startswith(message) and err.count("\n") == 1 and "Traceback" not in err, err


def test_python_dash_m_dsmc_is_the_same_program(tmp_path, capsys):
    argv = ["dsmc", "hcs", "--alpha", "1.5", "--out", str(tmp_path)]
    proc = subprocess.run([sys.executable, "-m", "granmix", *argv], capture_output=True,
                          text=True)
    assert main(argv) == 2
    assert proc.returncode == 2 and proc.stderr == capsys.readouterr().err
    assert proc.stdout == ""


# ---------------------------------------------------------------------------- library functions
def test_coefficient_rows_are_the_printed_rows(capsys):
    from granmix.tables import coefficient_rows

    assert main(["coefficients", *README_EXAMPLE, "--order", "1,3", "--format", "json"]) == 0
    printed = json.loads(capsys.readouterr().out)["rows"]
    rows = coefficient_rows(Mixture.create(3, 0.2, 4.0, alpha=np.linspace(0.5, 1, 6)), (1, 3))
    assert printed == json.loads(json.dumps(rows, default=float))
    assert list(rows[0])[:9] == ["dimension", "mole_fraction", "mass_ratio", "diameter_ratio",
                                 "alpha_11", "alpha_22", "alpha_12", "temperature_ratio",
                                 "zeta_star"]


def test_segregation_rows_and_regime(capsys):
    from granmix.tables import regime_labels, segregation_rows

    assert main(["segregation", "--mass-ratio", "0.5:2:4", "--alpha", "0.9", "--format",
                 "json"]) == 0
    printed = json.loads(capsys.readouterr().out)["rows"]
    rows = segregation_rows(Mixture.create(3, 0.5, np.linspace(0.5, 2, 4), alpha=0.9))
    assert printed == json.loads(json.dumps(rows, default=lambda v: v.item()))
    assert list(regime_labels([0.1, -0.1, 0.0, np.nan])) == ["BNE", "RBNE", "boundary",
                                                                   "undefined"]


def test_select_columns():
    from granmix import ParameterError
    from granmix.tables import select_columns

    rows = [{"a": 1, "b": 2, "c": 3}]
    assert select_columns(rows, ["c", "a", "c"]) == [{"c": 3, "a": 1}]
    with pytest.raises(ParameterError, match=r"unknown column 'x' \(choose from a, b, c\)"):
        select_columns(rows, ["x"])


def test_write_phase_diagram_is_what_the_command_writes(tmp_path, capsys):
    from granmix.figures.phase import write_phase_diagram

    png = tmp_path / "cli.png"
    assert main(["segregation", "--alpha", "0.8", "--mass-ratio", "0.7", "--diameter-ratio",
                 "3", "--phase-diagram", str(png), "--resolution", "60"]) == 0
    assert f"phase diagram: {png}" in capsys.readouterr().err
    image, data = write_phase_diagram(tmp_path / "api.png", dimension=3, mole_fraction=0.5,
                                      alpha_11=0.8, alpha_22=0.8, alpha_12=0.8,
                                      mass_ratio_range=(0.05, 10.0), resolution=60,
                                      points=[(3.0, 0.7)])
    assert image.read_bytes()[:4] == b"\x89PNG"
    assert data.read_text() == png.with_suffix(".csv").read_text()


def test_max_memory_holds_for_its_command_only():
    # an in-process call (CliRunner, a notebook) must not leave its --max-memory behind: the
    # budget before the call is restored when the command ends, and it was 10M during it
    from granmix import resources

    before = resources.memory_budget()[1]  # where the budget comes from
    res = CliRunner().invoke(cli, ["coefficients", "--max-memory", "10M", "--order", "6",
                                   "--alpha", "0.5"])
    # refused: the order-6 tables need ~63 MB (``cli`` is the bare group: no error handler)
    assert res.exit_code != 0 and "10 MB" in str(res.exception)
    assert resources.memory_budget()[1] == before != "--max-memory"
