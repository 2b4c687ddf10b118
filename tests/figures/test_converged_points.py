"""The converged-value store of the figures (granmix.figures.converged_points): keys, the run
store, the shipped store against the solver, and that the figures' points are all shipped."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

from granmix import Mixture
from granmix.figures import GROUPS
from granmix.figures import converged_points as cp


@pytest.fixture
def no_solver(monkeypatch):
    """Any point not found in a store fails the test instead of being solved."""
    def refuse(point, level):
        raise AssertionError(f"not in any store: {point.as_dict()}")
    monkeypatch.setattr(cp, "_solve", refuse)


@pytest.fixture
def fresh(monkeypatch):
    """No values remembered from other tests; the shipped store read afresh."""
    monkeypatch.setattr(cp, "_memory", {})
    monkeypatch.setattr(cp, "_files", {})


def test_key_depends_on_parameters_level_and_version(monkeypatch):
    p = {"dimension": 3.0, "mole_fraction": 0.2, "mass_ratio": 4.0, "diameter_ratio": 1.0,
         "alpha_11": 0.5, "alpha_22": 0.5, "alpha_12": 0.5}
    k = cp.point_key(p, 0)
    assert cp.point_key({**p, "mass_ratio": 4.0 + 1e-15}, 0) == k  # 12 significant digits
    assert cp.point_key({**p, "mass_ratio": 4.001}, 0) != k
    assert cp.point_key(p, 1) != k
    from granmix.theory import converged

    monkeypatch.setattr(converged, "SOLVER_VERSION", converged.SOLVER_VERSION + 1)
    assert cp.point_key(p, 0) != k


def test_run_store_is_written_and_read_back(tmp_path, fresh, monkeypatch):
    calls = []

    def fake(point, level):
        calls.append(point.as_dict()["alpha_12"])
        return {"D_star": 1.5, "D_p_star": None, "D_prime_star": 0.0, "Lambda": None,
                "temperature_ratio": 1.0, "zeta_star": 0.1, "a2_1": 0.01, "a2_2": 0.01,
                "flags": 1}

    monkeypatch.setattr(cp, "_solve", fake)
    cp.use_shipped_converged(False)
    try:
        mix = Mixture.create(3, 0.0, 7.0, 1.3, alpha=np.array([[0.61, 0.62], [0.63, 0.64]]))
        v = cp.converged_values(mix, tmp_path)
        assert v["D_star"].shape == (2, 2) and np.all(v["D_star"] == 1.5)
        assert np.all(np.isnan(v["Lambda"])) and v["flags"].dtype == np.int64
        stored = json.loads((tmp_path / "converged.json").read_text())["points"]
        assert len(stored) == 4 and len(calls) == 4
        cp._memory.clear()
        cp._files.clear()  # a new process: only the file is left
        cp.converged_values(mix, tmp_path)
        assert len(calls) == 4  # read back, not solved again
    finally:
        cp.use_shipped_converged(True)


def test_shipped_points_match_the_solver(fresh):
    """Two shipped points (a cheap one of Fig. 1 and one of Fig. 17) solved from scratch."""
    shipped = cp.stored_points()
    wanted = [Mixture.create(3, 0.0, 1.0, 1.0, alpha=0.5),
              Mixture.create(3, 0.5, 2.0, 1.0, alpha=0.5)]
    cp.use_shipped_converged(False)
    try:
        for mix in wanted:
            key = cp.point_key(cp._params(mix), 0)
            assert key in shipped, mix.as_dict()
            new = cp._solve(mix, 0)
            for f in cp.FIELDS:
                if shipped[key][f] is None:
                    assert new[f] is None, f
                else:
                    # abs: Lambda of identical species is zero to rounding (1e-12)
                    assert new[f] == pytest.approx(shipped[key][f], rel=1e-9, abs=1e-10), f
    finally:
        cp.use_shipped_converged(True)


@pytest.mark.parametrize("quick", [True, False])
def test_every_converged_point_of_the_figures_is_shipped(quick, fresh, no_solver):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        for name, module in GROUPS.items():
            if hasattr(module, "compute_converged"):
                data = module.compute_converged(quick)
                assert data, name
