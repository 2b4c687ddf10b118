"""The exact collision-integral quadrature against analytic results and Monte Carlo."""

from math import gamma, pi, sqrt

import numpy as np
import pytest

from granmix.quadrature.engine import collision_integral, collision_nodes


def _dot(a, b):
    return np.einsum("ij,ij->i", a, b)


@pytest.mark.parametrize("d", [2, 3, 4, 5])
def test_collision_rate_of_two_maxwellians(d):
    # int dsigma Theta (sigma.g)(sigma.g) = beta_d |g|, beta_d = pi^{(d-1)/2}/Gamma((d+1)/2);
    # <|g|> for the relative velocity of Maxwellians with a_i = m_i/2T_i is
    # Gamma((d+1)/2)/Gamma(d/2)/sqrt(B), B = a_i a_j/(a_i+a_j).
    m_i, m_j, T_i, T_j = 0.7, 1.9, 1.3, 0.6
    a_i, a_j = m_i / (2 * T_i), m_j / (2 * T_j)
    B = a_i * a_j / (a_i + a_j)
    expected = (pi ** ((d - 1) / 2) / gamma((d + 1) / 2) * gamma((d + 1) / 2) / gamma(d / 2)
                / sqrt(B))
    got = collision_integral(lambda v1, v2, p1, p2: np.ones(len(v1)), dimension=d, mass_i=m_i,
                             mass_j=m_j, temperature_i=T_i, temperature_j=T_j, alpha=0.5,
                             sigma=1.0, degree=0)
    assert got == pytest.approx(expected, rel=1e-13)


@pytest.mark.parametrize("d", [2, 3])
def test_momentum_conservation_and_energy_loss(d):
    m_i, m_j, T_i, T_j, alpha = 0.4, 1.1, 0.9, 1.7, 0.6
    kw = dict(dimension=d, mass_i=m_i, mass_j=m_j, temperature_i=T_i, temperature_j=T_j,
              alpha=alpha, sigma=1.3, degree=4)
    mom = collision_integral(
        lambda v1, v2, p1, p2: m_i * (p1 - v1)[:, 0] + m_j * (p2 - v2)[:, 0], **kw)
    mom_sq = collision_integral(
        lambda v1, v2, p1, p2: (m_i * (p1 - v1) + m_j * (p2 - v2))[:, 0] ** 2
        + 0 * _dot(v1, v1), **kw)
    assert abs(mom) < 1e-12 and abs(mom_sq) < 1e-12
    # energy loss of one collision: -(1-alpha^2) m_red (sigma.g)^2 / 2; its average weighted by
    # (sigma.g) gives -(1-alpha^2)/2 m_red <(sigma.g)^3>, compare with the integrand written
    # directly
    m_red = m_i * m_j / (m_i + m_j)
    loss = collision_integral(
        lambda v1, v2, p1, p2: 0.5 * (m_i * _dot(p1, p1) + m_j * _dot(p2, p2)
                                      - m_i * _dot(v1, v1) - m_j * _dot(v2, v2)), **kw)

    def sg_sq(v1, v2, p1, p2):
        # (sigma.g)^2 recovered from the impulse: p1 - v1 = -mu_ji (1+alpha)(sigma.g) sigma
        imp = (p1 - v1) / (-(m_j / (m_i + m_j)) * (1 + alpha))
        return _dot(imp, imp)

    expected = -0.5 * (1 - alpha**2) * m_red * collision_integral(sg_sq, **kw)
    assert loss == pytest.approx(expected, rel=1e-12)
    assert loss < 0


def test_rule_is_exact_once_degree_is_covered():
    def psi(v1, v2, p1, p2):
        return _dot(p1, p1) ** 2 * _dot(v2, v1) - _dot(v1, v1) * _dot(v1, p1)

    kw = dict(dimension=3, mass_i=0.3, mass_j=1.7, temperature_i=0.8, temperature_j=1.3, alpha=0.6)
    ref = collision_integral(psi, degree=16, **kw)
    assert collision_integral(psi, degree=6, **kw) == pytest.approx(ref, rel=1e-13)
    assert collision_integral(psi, degree=10, **kw) == pytest.approx(ref, rel=1e-13)


@pytest.mark.parametrize("d", [2, 3])
def test_agrees_with_monte_carlo(d):
    rng = np.random.default_rng(12345)
    m_i, m_j, T_i, T_j, alpha, N = 0.3, 1.7, 0.8, 1.3, 0.6, 1_000_000

    def psi(v1, v2, p1, p2):
        return _dot(p1, p1) * _dot(v2, v1) - _dot(v1, v1) * _dot(v1, v2)

    exact = collision_integral(psi, dimension=d, mass_i=m_i, mass_j=m_j, temperature_i=T_i,
                               temperature_j=T_j, alpha=alpha, degree=4)
    v1 = rng.normal(size=(N, d)) * sqrt(T_i / m_i)
    v2 = rng.normal(size=(N, d)) * sqrt(T_j / m_j)
    s = rng.normal(size=(N, d))
    s /= np.linalg.norm(s, axis=1)[:, None]
    sg = np.einsum("ij,ij->i", s, v1 - v2)
    area = 2 * pi ** (d / 2) / gamma(d / 2)
    imp = ((1 + alpha) * sg)[:, None] * s
    p1, p2 = v1 - m_j / (m_i + m_j) * imp, v2 + m_i / (m_i + m_j) * imp
    x = np.where(sg > 0, sg, 0.0) * area * psi(v1, v2, p1, p2)
    mean, err = x.mean(), x.std() / sqrt(N)
    assert abs(mean - exact) < 4 * err, (mean, err, exact)


def test_nodes_validate_arguments():
    with pytest.raises(ValueError, match="dimension"):
        collision_nodes(1, 4)
    with pytest.raises(ValueError, match="degree"):
        collision_nodes(3, -1)


@pytest.mark.parametrize("d", [2, 3])
def test_laguerre_bracket_rule_is_exact_at_the_chosen_degree(d, monkeypatch):
    import granmix.quadrature.laguerre as lag

    kw = dict(dimension=d, mass_i=0.3, mass_j=0.7, temperature_i=1.3, temperature_j=0.8,
              alpha=0.6, sigma=1.1, order=4)
    chosen = lag.pair_brackets(**kw)
    chosen_w = lag.pair_brackets(cumulant_weights=True, **kw)
    monkeypatch.setattr(lag, "_NODE_RULE", lambda dim, degree: collision_nodes(dim, degree + 12))
    richer = lag.pair_brackets(**kw)
    richer_w = lag.pair_brackets(cumulant_weights=True, **kw)
    pairs = [(chosen.self_, richer.self_), (chosen.partner, richer.partner),
             (chosen_w.self_w, richer_w.self_w), (chosen_w.partner_w, richer_w.partner_w),
             (chosen_w.self_, richer.self_)]
    for a, b in pairs:
        assert np.allclose(a, b, rtol=1e-12, atol=1e-13 * np.abs(b).max())


@pytest.mark.parametrize("d", [2, 3, 4])
def test_paired_nodes_integrate_like_the_full_rule(d):
    """The reduced node set (joint parity, tight sizes) is exact for the theory's integrands."""
    from granmix.quadrature.engine import paired_collision_nodes
    from granmix.quadrature.pair_tables import TEMPLATES

    for tpl in TEMPLATES:
        psi = tpl.integrand()
        kw = dict(dimension=d, mass_i=0.35, mass_j=0.65, temperature_i=1.2, temperature_j=0.7,
                  alpha=0.6, sigma=1.3, degree=tpl.velocity_degree)
        full = collision_integral(psi, **kw)
        nodes = paired_collision_nodes(d, tpl.velocity_degree)
        assert nodes.size < collision_nodes(d, tpl.velocity_degree).size
        import granmix.quadrature.engine as eng
        orig = eng.collision_nodes
        try:
            eng.collision_nodes = paired_collision_nodes
            reduced = collision_integral(psi, **kw)
        finally:
            eng.collision_nodes = orig
        assert reduced == pytest.approx(full, rel=1e-12, abs=1e-14)


@pytest.mark.parametrize("d", [2, 3, 4])
def test_fast_brackets_equal_the_vector_evaluation(d):
    """pair_brackets (scalar node arrays, reduced rule) equals the original vector path."""
    import granmix.quadrature.laguerre as lag

    rng = np.random.default_rng(d)
    for order in range(1, 6):
        kw = dict(dimension=d, mass_i=rng.uniform(0.1, 0.9), temperature_i=rng.uniform(0.3, 3),
                  temperature_j=rng.uniform(0.3, 3), alpha=rng.uniform(0.2, 1), sigma=1.2,
                  order=order)
        kw["mass_j"] = 1 - kw["mass_i"]
        fast, ref = lag.pair_brackets(**kw), lag.pair_brackets_reference(**kw)
        for a, b in ((fast.self_, ref.self_), (fast.partner, ref.partner)):
            assert np.allclose(a, b, rtol=1e-12, atol=1e-13 * np.abs(b).max())


def test_cumulant_weighted_brackets_against_direct_engine_calls():
    """self_w, partner_w are the brackets with S2(c_1^2) / S2(c_2^2) in the integrand."""
    import granmix.quadrature.laguerre as lag

    d, order = 3, 3
    kw = dict(mass_i=0.3, mass_j=0.7, temperature_i=1.3, temperature_j=0.8, alpha=0.6,
              sigma=1.1)
    br = lag.pair_brackets(dimension=d, order=order, cumulant_weights=True, **kw)
    a_i, a_j = 0.3 / 2.6, 0.7 / 1.6

    def c2(v, a):
        return a * np.einsum("ij,ij->i", v, v)

    def xi(v, a, k):
        return lag.laguerre_values(c2(v, a), order, d / 2)[k][:, None] * v

    for l in range(order):
        for k in range(order):
            for p, (wfun) in enumerate((lambda v1, v2: lag.sonine_s2(c2(v1, a_i), d),
                                        lambda v1, v2: lag.sonine_s2(c2(v2, a_j), d))):
                def self_int(v1, v2, v1pp, v2pp, l=l, k=k, wfun=wfun):
                    change = xi(v1pp, a_i, l) - xi(v1, a_i, l)
                    return wfun(v1, v2) * np.einsum("ij,ij->i", xi(v1, a_i, k), change)

                def partner_int(v1, v2, v1pp, v2pp, l=l, k=k, wfun=wfun):
                    change = xi(v1pp, a_i, l) - xi(v1, a_i, l)
                    return wfun(v1, v2) * np.einsum("ij,ij->i", xi(v2, a_j, k), change)

                for fn, got in ((self_int, br.self_w[p][l, k]),
                                (partner_int, br.partner_w[p][l, k])):
                    exact = collision_integral(fn, dimension=d, degree=4 * order + 2, **kw)
                    assert got == pytest.approx(exact, rel=1e-11, abs=1e-13)
