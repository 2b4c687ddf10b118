"""`granmix convergence`: rows, formats, one-line errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from granmix.cli import main


def test_cli_json_rows(capsys):
    # docs/theory.md convergence table: self-diffusion d = 3, alpha = 0.5
    assert main(["convergence", "--dimension", "3", "--alpha", "0.5", "--max-order", "3",
                 "--format", "json"]) == 0
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert [r["order"] for r in rows] == [1, 2, 3]
    np.testing.assert_allclose([r["D_star"] for r in rows], [1.333333, 1.277193, 1.290720],
                               atol=1e-6)
    assert set(rows[0]) == {"order", "D_star", "D_p_star", "D_prime_star", "Lambda",
                            "D_ratio", "condition", "flags"}
    assert rows[0]["D_ratio"] == 1.0


def test_cli_csv_and_table(capsys):
    assert main(["convergence", "--max-order", "2", "--format", "csv"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("order,D_star,") and len(lines) == 3
    assert main(["convergence", "--max-order", "1"]) == 0
    assert "Sonine convergence" in capsys.readouterr().out


@pytest.mark.parametrize("args, message", [
    (["--alpha", "0.5,0.6"], "one mixture point"),
    (["--mass-ratio", "1:2:3"], "one mixture point"),
    (["--max-order", "0"], "max-order"),
    (["--alpha", "1.5"], "alpha"),
])
def test_cli_bad_input_exits_2_with_one_line(capsys, args, message):
    assert main(["convergence", *args]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error:") and message in err and "\n" not in err
