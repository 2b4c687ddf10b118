"""Convergence study of the Sonine expansion: API, Fig. 16 (``granmix convergence``:
tests/cli/test_convergence.py)."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

from granmix import Mixture, diffusion_coefficients
from granmix.cli import main
from granmix.convergence import convergence_table

MIXTURES = [Mixture.create(3, 0.2, 4.0, 1.0, alpha=0.5),
            Mixture(3, 0.0, 0.25, 0.5, 1.0, 0.5, 0.5)]


@pytest.mark.parametrize("mix", MIXTURES, ids=["x1=0.2 mu=4", "tracer"])
def test_orders_1_and_2_are_the_closed_forms(mix):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        t = convergence_table(mix, orders=(1, 2, 3))
    for k, n in enumerate((1, 2)):
        ref = diffusion_coefficients(mix, n)
        for f in ("D_star", "D_p_star", "D_prime_star", "thermal_diffusion_factor"):
            assert getattr(t, f)[k] == float(np.reshape(getattr(ref, f), -1)[0]), (n, f)
    assert list(t.orders) == [1, 2, 3] and np.all(t.flags == 0)
    assert np.all(np.isfinite(t.condition)) and np.all(t.condition >= 1)
    assert t.ratio("D_star")[0] == 1.0 and np.isfinite(t.D_star[2])
    rows = t.to_rows()
    assert [r["order"] for r in rows] == [1, 2, 3] and rows[1]["D_star"] == t.D_star[1]


def test_table_refuses_grids_and_bad_orders():
    with pytest.raises(ValueError, match="one mixture point, got 2"):
        convergence_table(Mixture.create(3, 0.5, 1.0, 1.0, alpha=[0.5, 0.6]))
    with pytest.raises(ValueError, match="distinct integers >= 1"):
        convergence_table(MIXTURES[0], orders=(0, 1))


def test_figure_quick_compute_is_finite(monkeypatch):
    """Fig. 16 in quick mode (N <= 4), with the DSMC adapter stubbed (the real DSMC path runs
    in tests/figures through the quick reproduce run)."""
    from granmix.figures import convergence, figure_by_name
    from granmix.figures.base import curve
    from granmix.figures.dsmc_points import DSMCPoint

    calls = []

    def fake(req, cache_dir=None):
        calls.append(req)
        return DSMCPoint(1.0, 0.01, {}, 0.0, "stub")

    monkeypatch.setattr(convergence, "measure_diffusion", fake)
    data = convergence.compute(True)
    assert {(r.kind, r.dimension) for r in calls} == {("self", 2), ("self", 3), ("tracer", 3)}
    for case in convergence.CASES:
        cur = curve(data, f"{case}, Sonine")
        assert list(cur["order"]) == [1, 2, 3, 4]
        assert all(np.all(np.isfinite(v)) for v in cur.values()), case
        assert cur["D_ratio"][0] == 1.0
    spec = figure_by_name("16")
    assert spec.name == "fig16_sonine_convergence" and spec.group == "convergence"
    rows = spec.headline(data)
    assert len(rows) == 5 and "close the gap to DSMC" in rows[0][2]
    import matplotlib.pyplot as plt

    plt.close(spec.plot(data))


def test_cumulant_reference_table_and_cli(capsys):
    """convergence_table(reference="hcs_cumulants"): every order from the order-N system;
    N = 1 is the modified first Sonine approximation."""
    from granmix.modified_sonine import modified_first_sonine
    from granmix.theory.sonine_n import sonine_solution

    mix = Mixture.create(3, 0.5, 1.0, 1.0, alpha=0.5)
    t = convergence_table(mix, orders=(1, 2, 3), reference="hcs_cumulants")
    assert t.reference == "hcs_cumulants" and np.all(t.flags == 0)
    assert t.D_star[0] == pytest.approx(float(modified_first_sonine(mix).D_star), rel=1e-10)
    assert t.D_star[2] == float(sonine_solution(mix, 3, reference="hcs_cumulants").D_star)
    assert main(["convergence", "--alpha", "0.5", "--max-order", "3", "--reference",
                 "hcs-cumulants", "--format", "json"]) == 0
    rows = json.loads(capsys.readouterr().out)["rows"]
    np.testing.assert_allclose([r["D_star"] for r in rows], t.D_star, rtol=1e-12)
    assert main(["convergence", "--reference", "cumulants"]) == 2
    assert capsys.readouterr().err.startswith("error:")
