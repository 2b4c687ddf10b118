"""``granmix hcs``: the converged HCS distributions as CSV and a plot."""

import csv

import numpy as np
import pytest

from granmix.cli import main


def test_hcs_writes_the_distributions_and_the_plot(tmp_path, capsys):
    out = tmp_path / "hcs"
    rc = main(["hcs", "--mole-fraction", "0", "--alpha", "1", "--resolution", "0",
               "--points", "41", "--out", str(out)])
    assert rc == 0
    text = capsys.readouterr().out
    assert "T1/T2 = 1" in text
    rows = list(csv.DictReader((out / "hcs_distributions.csv").open()))
    assert len(rows) == 41 and rows[0]["c"] == "0.0"
    c = np.array([float(r["c"]) for r in rows])
    phi = np.array([float(r["phi_1"]) for r in rows])
    maxwellian = np.array([float(r["maxwellian"]) for r in rows])
    # elastic: the HCS is the Maxwellian (level 0, h = 1/3: within 5 % at c = 0, 1.5 % on
    # [1/2, 5/2]; beyond, the cubic B-splines' absolute error, ~1e-7 of the peak, exceeds the
    # Gaussian itself from c ~ 4 on)
    bulk = (c >= 0.5) & (c <= 2.5)
    assert np.allclose(phi[bulk], maxwellian[bulk], rtol=1.5e-2)
    assert np.all(np.abs(phi - maxwellian)[c > 3] < 1e-5 * maxwellian[0])
    assert phi[0] == pytest.approx(maxwellian[0], rel=6e-2)
    assert (out / "hcs_distributions.png").stat().st_size > 10_000


def test_hcs_takes_one_mixture_and_refuses_an_unknown_image_format(tmp_path, capsys):
    assert main(["hcs", "--alpha", "0.5,0.6", "--out", str(tmp_path)]) == 2
    assert "one mixture" in capsys.readouterr().err
    assert main(["hcs", "--alpha", "0.5", "--image", "x.nope", "--out", str(tmp_path)]) == 2
    assert "unknown image format" in capsys.readouterr().err
