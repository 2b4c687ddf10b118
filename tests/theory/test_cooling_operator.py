"""The cooling operator T d/dT in the Sonine basis, checked by direct velocity integration.

The order-N system (granmix.theory.sonine_n) uses, for X = F(V;T) T^(s-1) sum_k a_k L_k(c^2) V
with c^2 = m V^2/(2T) and fixed a_k (so that every moment int xi_l . X = T^(s-1) a_l N_l scales
as T^s, N_l being proportional to T),

    int xi_l . (T d_T X) dV = (s + l) a_l N_l - (l + d/2) a_{l-1} N_{l-1},

xi_l = L_l(c^2) V at the same T, N_l the basis norms. Here the left side is evaluated by
numerical integration over |V| and a finite difference in T, for several l and d.
"""

import numpy as np
import pytest
from scipy.special import gamma

from granmix.quadrature.laguerre import basis_norms, laguerre_values


@pytest.mark.parametrize("d", [2, 3, 4])
@pytest.mark.parametrize("s", [0.5, -0.5])
def test_cooling_operator_in_the_sonine_basis(d, s):
    m, T0, order = 0.7, 1.3, 5
    a = np.array([0.9, -0.4, 0.25, 0.1, -0.05])
    V = np.linspace(0.0, 14.0 * np.sqrt(T0 / m), 40001)
    area = 2 * np.pi ** (d / 2) / gamma(d / 2)

    def X_radial(T):
        """|V| times the scalar factor of X (X = factor * V)."""
        F = (m / (2 * np.pi * T)) ** (d / 2) * np.exp(-m * V**2 / (2 * T))
        L = laguerre_values(m * V**2 / (2 * T), order, d / 2)
        return T ** (s - 1) * F * (a @ L)

    h = 1e-5 * T0
    dX = T0 * (X_radial(T0 + h) - X_radial(T0 - h)) / (2 * h)
    Lt = laguerre_values(m * V**2 / (2 * T0), order, d / 2)
    N = basis_norms(order, d, m, T0)
    for l in range(order):
        integrand = Lt[l] * dX * V**2 * area * V ** (d - 1)  # xi_l . X = L_l * factor * V^2
        lhs = np.trapezoid(integrand, V)
        c = T0 ** (s - 1)
        rhs = c * ((s + l) * a[l] * N[l] - ((l + d / 2) * a[l - 1] * N[l - 1] if l else 0.0))
        assert lhs == pytest.approx(rhs, rel=1e-6, abs=1e-9)


@pytest.mark.parametrize("d", [2, 3])
def test_cooling_operator_with_the_cumulant_reference(d):
    """Same with the weight f^(0) = F [1 + a_2 S2(c^2)] (reference="hcs_cumulants"): the
    norms N_l become the Gram matrix G_lk = int xi_l . f^(0) xi_k, and

        int xi_l . (T d_T X) = sum_k [(s + l) G_lk - (l + d/2) G_{l-1,k}] a_k T^(s-1)."""
    from granmix.quadrature.laguerre import radial_rule, sonine_s2

    m, T0, order, a2, s = 0.7, 1.3, 4, 0.12, 0.5
    a = np.array([0.9, -0.4, 0.25, 0.1])
    V = np.linspace(0.0, 14.0 * np.sqrt(T0 / m), 40001)
    area = 2 * np.pi ** (d / 2) / gamma(d / 2)

    def X_radial(T):
        c2 = m * V**2 / (2 * T)
        F = (m / (2 * np.pi * T)) ** (d / 2) * np.exp(-c2) * (1 + a2 * sonine_s2(c2, d))
        return T ** (s - 1) * F * (a @ laguerre_values(c2, order, d / 2))

    h = 1e-5 * T0
    dX = T0 * (X_radial(T0 + h) - X_radial(T0 - h)) / (2 * h)
    Lt = laguerre_values(m * V**2 / (2 * T0), order, d / 2)
    rule = radial_rule(order, d)
    G = 2 * T0 / m * (rule.gram() + a2 * rule.gram(sonine_s2(rule.x, d)))
    for l in range(order):
        lhs = np.trapezoid(Lt[l] * dX * V**2 * area * V ** (d - 1), V)
        rhs = (s + l) * G[l] @ a - ((l + d / 2) * G[l - 1] @ a if l else 0.0)
        assert lhs == pytest.approx(T0 ** (s - 1) * rhs, rel=1e-6, abs=1e-9)
