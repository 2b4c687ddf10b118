"""Extreme parameters on the command line: an answer (flagged points) or one error line."""

from __future__ import annotations

import pytest

from granmix.cli import main


@pytest.mark.parametrize("args, status, first", [
    (["coefficients", "--dimension", "1000", "--order", "3"], 2,
     "error: dimension must be <= 200 for the order-N solution"),
    (["coefficients", "--dimension", "1000", "--order", "2", "--reference", "hcs-cumulants"], 2,
     "error: dimension must be <= 200"),
    (["coefficients", "--mass-ratio", "1e-300", "--order", "3", "--format", "csv"], 0,
     "warning:"),
])
def test_extremes_answer_or_refuse_in_one_line(args, status, first, capsys):
    assert main(args) == status
    err = capsys.readouterr().err
    assert err.startswith(first) and "Traceback" not in err and "internal error" not in err
    if status == 0:  # numpy's floating-point reports are counted into one line
        lines = err.splitlines()
        assert sum("numpy reported" in line for line in lines) == 1
        assert not any(" encountered in " in line for line in lines)
