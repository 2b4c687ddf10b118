"""Exact polynomial tables of pair collision integrals (granmix.quadrature.pair_tables)."""

from __future__ import annotations

import numpy as np
import pytest

from granmix.quadrature.engine import collision_integral
from granmix.quadrature.pair_tables import TEMPLATES, pair_table


@pytest.mark.parametrize("d", [2, 3])
def test_tables_reproduce_direct_engine_calls(d):
    """The polynomial tables are exact: compare with the engine at random T_i, T_j, alpha."""
    rng = np.random.default_rng(d)
    m_i, m_j = 0.35, 0.65
    tab = pair_table(d, m_i, m_j)
    bad = []
    for tpl in TEMPLATES:
        T_i, T_j, a = rng.uniform(0.1, 3.0), rng.uniform(0.1, 3.0), rng.uniform(0.05, 1.0)
        exact = collision_integral(tpl.integrand(), dimension=d, mass_i=m_i, mass_j=m_j,
                                   temperature_i=T_i, temperature_j=T_j, alpha=a,
                                   degree=tpl.velocity_degree)
        got = tab.evaluate(tpl, T_i, T_j, a)
        if abs(got - exact) > 1e-10 * abs(exact):
            bad.append((tpl, T_i, T_j, a, got, exact))
    assert not bad, bad
