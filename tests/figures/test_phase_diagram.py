"""The phase-diagram API (granmix.segregation_diagram); the commands: tests/cli."""

from __future__ import annotations

import numpy as np
import pytest

from granmix import Mixture, diffusion_coefficients
from granmix.segregation_diagram import boundary_mass_ratio, phase_diagram

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")


def test_phase_boundary_400x400_lies_on_the_zero_set():
    diags = phase_diagram(mole_fraction=0.1, alpha_11=0.8, alpha_22=0.8, alpha_12=0.8)
    assert diags[2].Lambda.shape == (400, 400)  # speed: benchmarks/segregation.py
    for order, dg in diags.items():
        pts = dg.boundaries[0]
        lam = diffusion_coefficients(Mixture.create(3, 0.1, pts[:, 1], pts[:, 0], alpha=0.8),
                                     order).Lambda
        scale = np.nanmax(np.abs(dg.Lambda[np.abs(dg.Lambda) < 0.5]))
        assert np.max(np.abs(lam)) < 1e-3 * scale
        assert boundary_mass_ratio(dg, 1.0) == pytest.approx(1.0, abs=2e-3)
    assert set(np.unique(diags[2].regime)) <= {-1, 0, 1}


def test_phase_diagram_rejects_bad_ranges():
    from granmix import ParameterError

    with pytest.raises(ParameterError, match="increasing pairs"):
        phase_diagram(mole_fraction=0.5, alpha_11=1, alpha_22=1, alpha_12=1,
                      diameter_ratio_range=(2, 1))
    with pytest.raises(ParameterError, match="orders must be"):
        phase_diagram(mole_fraction=0.5, alpha_11=1, alpha_22=1, alpha_12=1, orders=(3,))
