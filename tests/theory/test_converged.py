"""The converged solution (granmix.theory.converged): limits, symmetry, and the project's DSMC."""

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

import granmix
from granmix import Mixture, diffusion_coefficients
from granmix.theory.converged import solve_point
from granmix.theory.diffusion import FLAG_MEANINGS
from granmix.theory.sonine import FLAG_UNSTABLE

REFERENCE = Path(granmix.__file__).parent / "figures" / "dsmc_reference"


def _quiet(fn, *args, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return fn(*args, **kw)


def _shipped(**request) -> dict:
    """The shipped full-scale DSMC point whose request has these values."""
    for f in REFERENCE.glob("*.json"):
        rec = json.loads(f.read_text())
        if all(rec["request"].get(k) == v for k, v in request.items()):
            return rec
    raise LookupError(request)


@pytest.mark.parametrize("args, order", [
    ((2, 0.5, 2.0, 1.0, 1.0, 1.0, 1.0), 12),  # elastic mixture, d = 2
    ((3, 0.5, 1.01, 1.0, 1.0, 1.0, 1.0), 10),  # isotopic: Chapman-Cowling's Lambda
])
def test_elastic_limit_equals_the_converged_order_n_solution(args, order):
    """In the elastic limit the Sonine series converges; its order-10/12 values (changing by
    < 2e-6 relative from N - 2 to N) equal the converged solution to 1e-5."""
    m = Mixture(*args)
    c = diffusion_coefficients(m, order="converged")
    s = _quiet(diffusion_coefficients, m, order=order)
    assert float(c.D_star) == pytest.approx(float(s.D_star), rel=1e-5)
    assert float(c.Lambda) == pytest.approx(float(s.Lambda), rel=1e-5)
    assert float(c.hcs.temperature_ratio) == pytest.approx(1.0, abs=1e-6)  # level-0 quadrature


def test_species_exchange_symmetry():
    """D* is symmetric, D_p* and D'* antisymmetric under 1 <-> 2 (eq. 3.23 and j_1 = -j_2);
    gamma inverts. The grids exchange with the species, so this holds to round-off."""
    m = Mixture(3, 0.3, 2.0, 1.5, 0.8, 0.7, 0.9)
    a = diffusion_coefficients(m, order="converged")
    b = diffusion_coefficients(m.swapped(), order="converged")
    assert float(b.D_star) == pytest.approx(float(a.D_star), rel=1e-8)
    assert float(b.D_p_star) == pytest.approx(-float(a.D_p_star), rel=1e-8)
    assert float(b.D_prime_star) == pytest.approx(-float(a.D_prime_star), rel=1e-8)
    assert float(b.hcs.temperature_ratio) == pytest.approx(1 / float(a.hcs.temperature_ratio),
                                                           rel=1e-9)


def test_tracer_limit_is_the_limit_of_the_mixture():
    """x_1 = 0 is solved directly (B, C as x_i Y_i, Lambda from a finite ratio); a mixture at
    x_1 = 1e-7 gives the same D*, Lambda and HCS."""
    m = Mixture(3, np.array([0.0, 1e-7]), 3.0, 0.7, 0.9, 0.7, 0.8)
    r = diffusion_coefficients(m, order="converged")
    assert r.D_star[1] == pytest.approx(r.D_star[0], rel=1e-6)
    assert r.Lambda[1] == pytest.approx(r.Lambda[0], rel=1e-5)
    assert r.hcs.temperature_ratio[1] == pytest.approx(r.hcs.temperature_ratio[0], rel=1e-6)
    assert r.hcs.a2_1[1] == pytest.approx(r.hcs.a2_1[0], rel=1e-5)


@pytest.mark.parametrize("request_, what", [
    # self-diffusion, d = 2, alpha = 0.5
    (dict(kind="self", dimension=2, alpha_12=0.5), ("D",)),
    # Fig. 2, alpha_12 = 1: the Maxwellian T1/T2 (1.975) is 4 % below DSMC
    (dict(kind="tracer", mass_ratio=0.25, alpha_12=1.0, alpha_22=0.5), ("D", "T", "a2")),
    # Fig. 3, the heavy hot tracer mu = 5: second Sonine is 28 % low
    (dict(kind="tracer", mass_ratio=5.0, alpha_12=0.5, alpha_22=0.5), ("D", "T", "a2")),
])
def test_agrees_with_the_shipped_dsmc_points(request_, what):
    """Within 3 combined standard errors plus 0.3 % (issue 13's criterion: statistical error
    plus 0.3 %), D*, T1/T2 and a_2,1 of the tracer."""
    rec = _shipped(scale="full", **request_)
    r = rec["request"]
    m = Mixture(r["dimension"], 0.0, r["mass_ratio"], r["diameter_ratio"], r["alpha_11"],
                r["alpha_22"], r["alpha_12"])
    p = solve_point(m)

    def close(theory, value, error, rel=3e-3):
        assert abs(theory - value) <= 3 * error + rel * abs(value), (theory, value, error)

    if "D" in what:
        close(p.D_star, rec["value"], rec["error"])
    if "T" in what:
        t = rec["temperature_ratio"]
        close(p.gamma[0] / p.gamma[1], t["value"], t["error"])
    if "a2" in what:
        a = rec["a2_1"]
        close(p.a2[0], a["value"], a["error"], rel=0.0)


def test_heavy_tracer_needs_a_wide_speed_range_and_flags_unstable_bc_as_sonine_does():
    """The mu = 5 tracer's Chapman-Enskog solution has a slow tail: the accepted range is far
    beyond the Gaussian cut-off; D_p*, D'* have no stable normal solution (Sonine says so)."""
    m = Mixture(3, 0.0, 5.0, 0.5, 1.0, 0.5, 0.5)
    p = solve_point(m)
    assert p.cutoff[0] > 10
    assert p.cutoff_change <= 1e-5
    assert p.flags & FLAG_UNSTABLE
    assert np.isnan(p.D_p_star) and np.isfinite(p.D_star)
    s = _quiet(diffusion_coefficients, m, order=2)
    assert int(s.flags) & FLAG_UNSTABLE


def test_entry_point_arguments():
    m = Mixture(3, 0.5, 2.0, 1.0, 0.9, 0.9, 0.9)
    with pytest.raises(ValueError, match="converged"):
        diffusion_coefficients(m, order="converged", reference="hcs_cumulants")
    with pytest.raises(ValueError, match="resolution"):
        diffusion_coefficients(m, order=2, resolution=1)
    with pytest.raises(ValueError, match="order"):
        diffusion_coefficients(m, order="exact")
    with pytest.raises(ValueError, match="d = 2 and 3"):
        diffusion_coefficients(Mixture(4, 0.5, 2.0, 1.0, 0.9, 0.9, 0.9), order="converged")
    assert any("converged" in text for text in FLAG_MEANINGS.values())


def _operators_of(m, cutoff=6.5):
    """Operators of the first HCS solve of a point on a small speed range (fast)."""
    from granmix.quadrature.brackets import nu_0, pair_geometry
    from granmix.theory import converged as C
    from granmix.theory.hcs import homogeneous_cooling_state

    h = homogeneous_cooling_state(m)
    geom = pair_geometry(m, float(h.temperature_ratio))
    nu = nu_0(geom)
    bases = C._bases(geom, geom.temperature, [cutoff, cutoff], 0)
    ops = C._Operators(geom, bases, 0)
    d, mass = geom.dimension, geom.mass
    u0 = tuple(b.fit(lambda v, i=i: (mass[i] / (2 * np.pi * geom.temperature[i])) ** (d / 2)
                     * np.exp(-mass[i] * v * v / (2 * geom.temperature[i])))
               for i, b in enumerate(bases))
    u, zeta, *_ = ops.solve_hcs(u0, float(h.zeta_star) * nu, geom.x, nu)
    du, dzeta = ops.hcs_x_derivative(u, zeta, geom.x)
    return ops.diffusion_systems(u, du, zeta, dzeta, geom.x), zeta, bases[0].size


@pytest.mark.parametrize("args", [
    (3, 0.0, 5.0, 0.5, 1.0, 0.5, 0.5),  # the mu = 5 tracer: (B, C) unstable
    (3, 0.3, 2.0, 1.5, 0.8, 0.7, 0.9),
    (2, 1.0, 3.0, 2.0, 0.6, 0.8, 0.7),  # x_1 = 1: block triangular
])
def test_bc_eigenvalues_are_those_of_the_a_family_and_shifted(args):
    """The (B, C) operator's eigenvalues are a and a - zeta/2 for the eigenvalues a of the A
    family's (converged._stability), so one eigenvalue problem of size n decides both."""
    from granmix.theory.converged import _eigenvalues, _stability

    (M, y, a_system, gram), zeta, split = _operators_of(Mixture(*args))
    n = gram.shape[0]
    Ma, _ = a_system(np.zeros(n), np.zeros(n))
    gram2 = np.block([[gram, np.zeros_like(gram)], [np.zeros_like(gram), gram]])
    direct = np.linalg.eigvals(np.linalg.solve(gram2, M[:2 * n]))
    ev = np.linalg.eigvals(np.linalg.solve(gram, Ma[:n]))
    derived = np.concatenate([ev - 0.5 * zeta, ev])
    scale = np.max(np.abs(direct))
    assert max(np.min(np.abs(derived - e)) for e in direct) < 1e-10 * scale
    assert max(np.min(np.abs(direct - e)) for e in derived) < 1e-10 * scale

    def stable(values, rates):  # the test as it was, on the direct eigenvalues
        keep = np.ones(values.size, dtype=bool)
        for rate in rates:
            keep[np.argmin(np.where(keep, np.abs(values - rate), np.inf))] = False
        return bool(np.all(values[keep].real > 0))

    assert _stability(Ma[:n], gram, zeta, split) == (stable(ev, (-0.5 * zeta,)),
                                                      stable(direct, (-0.5 * zeta, -zeta)))
    # the tracer points' A operator is block triangular, and its eigenvalues are taken from
    # the diagonal blocks: the same spectrum
    a = np.linalg.solve(gram, Ma[:n])
    blocks = not (np.any(a[:split, split:]) and np.any(a[split:, :split]))
    assert blocks == (args[1] in (0.0, 1.0))
    mine = _eigenvalues(a, split)
    assert max(np.min(np.abs(mine - e)) for e in ev) < 1e-10 * np.max(np.abs(ev))
    assert max(np.min(np.abs(ev - e)) for e in mine) < 1e-10 * np.max(np.abs(ev))
    if args[2] == 5.0:
        assert not stable(direct, (-0.5 * zeta, -zeta))


def test_a_point_solved_again_uses_the_cached_tables_and_gives_the_same_numbers():
    from granmix.quadrature import speed_grid

    speed_grid.clear_table_cache()
    m = Mixture(3, 0.0, 1.0, 1.0, 0.5, 0.5, 0.5)  # self-diffusion: one table set per solve
    a = solve_point(m)
    cold = speed_grid.table_cache_info()
    assert cold["misses"] == 2  # two speed ranges, T_11 = T_12 = T_21 = T_22 each
    b = solve_point(m)
    warm = speed_grid.table_cache_info()
    assert warm["misses"] == cold["misses"] and warm["hits"] == cold["hits"] + 2
    for k in ("D_star", "D_p_star", "D_prime_star", "thermal_diffusion_factor", "zeta",
              "gamma", "a2", "flags", "cutoff", "cutoff_change"):
        assert getattr(a, k) == getattr(b, k) or (np.isnan(getattr(a, k))
                                                  and np.isnan(getattr(b, k)))
    assert a.flags == 0 and a.cutoff_change <= 1e-5


@pytest.mark.parametrize("args", [
    (3, 0.0, 5.0, 0.5, 1.0, 0.5, 0.5),  # tracer: only species 2's rows are dependent
    (3, 0.3, 2.0, 1.5, 0.8, 0.7, 0.9),
    (2, 1.0, 3.0, 2.0, 0.6, 0.8, 0.7),  # x_1 = 1: only species 1's rows
])
def test_square_solves_agree_with_least_squares_and_fall_back_where_rows_are_not_dependent(
        args, monkeypatch):
    """converged._solve_consistent drops one row per dependency and solves by LU. Its
    solution of the diffusion systems equals the least-squares one (gelsy) of the whole
    system to 1e-9 relative; dropping rows that are not dependent (a tracer's) is detected
    by the check of the dropped rows and answered by least squares."""
    import scipy.linalg

    from granmix.theory import converged as C

    (M, y, a_system, gram), zeta, split = _operators_of(Mixture(*args))
    n = gram.shape[0]
    x1 = args[1]
    rs = np.linalg.norm(M, axis=1)
    Mn, yn = M / rs[:, None], y / rs
    calls = []
    real = scipy.linalg.lstsq
    monkeypatch.setattr(scipy.linalg, "lstsq", lambda *a, **k: calls.append(1) or real(*a, **k))
    reference = real(Mn, yn, lapack_driver="gelsy", check_finite=False)[0]
    m = Mixture(*args)
    mass = (float(m.mass_ratio) / (1 + float(m.mass_ratio)), 1 / (1 + float(m.mass_ratio)))
    last = (split - 1, n - 1)  # the last (tail) row of each species
    row = last[0] if mass[0] * x1 >= mass[1] * (1 - x1) else last[1]
    z = C._solve_consistent(Mn, yn, C._SquarePlan(Mn.shape, (row, n + row)))
    assert calls == []  # the square solve was accepted
    # on this short range (6.5 thermal speeds, for speed) the rows are dependent only to
    # 1e-8..1e-6 (momentum carried beyond the range): the two differ by as much; on the
    # accepted ranges they agree to rounding (the next test)
    assert np.max(np.abs(z - reference)) < 1e-4 * np.max(np.abs(reference))
    if x1 in (0.0, 1.0):  # the other species' rows: the check refuses, least squares answers
        other = last[1] if row == last[0] else last[0]
        z = C._solve_consistent(Mn, yn, C._SquarePlan(Mn.shape, (other, n + other)))
        assert calls == [1]
        np.testing.assert_array_equal(z, reference)


@pytest.mark.parametrize("args", [
    (3, 0.5, 1.0, 2.0, 0.7, 0.7, 0.7),
    (3, 0.5, 2.0, 1.0, 1.0, 1.0, 1.0),  # elastic: the momentum mode at zero
    (3, 0.0, 1.0, 1.0, 0.5, 0.5, 0.5),  # self-diffusion: the tracer's blocks solved apart
])
def test_the_square_solves_give_the_least_squares_results(args, monkeypatch):
    """The point solved with every consistent system solved by least squares (gelsy, as
    before the square solves) gives the same coefficients and HCS to 1e-9 relative."""
    import scipy.linalg

    from granmix.theory import converged as C

    m = Mixture(*args)
    fast = C.solve_point(m)
    monkeypatch.setattr(C, "_solve_consistent", lambda M, y, *_, **__: scipy.linalg.lstsq(
        M, y, lapack_driver="gelsy", check_finite=False)[0])
    slow = C.solve_point(m)
    for f in ("D_star", "D_p_star", "D_prime_star", "thermal_diffusion_factor", "zeta"):
        assert getattr(fast, f) == pytest.approx(getattr(slow, f), rel=1e-9, abs=1e-12), f
    for i in (0, 1):
        assert fast.gamma[i] == pytest.approx(slow.gamma[i], rel=1e-10)
        assert fast.a2[i] == pytest.approx(slow.a2[i], rel=1e-8, abs=1e-12)
    assert fast.cutoff == slow.cutoff and fast.flags == slow.flags
    assert fast.diffusion_residual < 1e-10


def test_a_block_triangular_square_system_is_solved_by_its_blocks():
    """converged._SquarePlan with a block whose rows involve only its columns: two LU
    solves, the same solution as one LU of the whole; a block that is not closed (one
    nonzero entry) is solved whole; the dropped rows are left out."""
    from granmix.theory.converged import _SquarePlan

    rng = np.random.default_rng(5)
    n, k = 12, 5
    A = rng.normal(size=(n, n)) + 4 * np.eye(n)
    rows = np.zeros(n + 1, dtype=bool)  # one more row, dropped
    rows[[1, 3, 4, 8, 10]] = True
    cols = np.zeros(n, dtype=bool)
    cols[[0, 2, 5, 6, 11]] = True
    A[np.ix_(rows[:n], ~cols)] = 0.0
    M = np.vstack([A, rng.normal(size=(1, n))])
    b = rng.normal(size=n)
    y = np.concatenate([b, [7.0]])
    plan = _SquarePlan(M.shape, (n,), (rows, cols))
    assert plan.k == k
    z, info = plan.solve(M, y)
    assert info == 0
    np.testing.assert_allclose(z, np.linalg.solve(A, b), rtol=1e-12, atol=1e-13)
    M[1, 3] = 1e-3  # no longer closed: the whole system
    z, info = plan.solve(M, y)
    np.testing.assert_allclose(M[:n] @ z, b, rtol=0, atol=1e-12)


def test_a_wider_range_started_from_the_narrower_solve_gives_the_maxwellian_start_result():
    """solve_point starts Newton's method on each wider range from the solve before it
    (converged._refit); with the square solves the result does not depend on the start."""
    from granmix.quadrature.brackets import nu_0, pair_geometry
    from granmix.theory import converged as C
    from granmix.theory.hcs import homogeneous_cooling_state

    m = Mixture(3, 0.2, 4.0, 1.0, 0.5, 0.5, 0.5)
    h = homogeneous_cooling_state(m)
    geom = pair_geometry(m, float(h.temperature_ratio))
    nu = nu_0(geom)
    zeta_m = float(h.zeta_star) * nu
    narrow = C._solve_on_grid(geom, nu, geom.temperature, zeta_m, [6.5, 6.5], 0)
    cold = C._solve_on_grid(geom, nu, geom.temperature, zeta_m, [9.75, 9.75], 0)
    warm = C._solve_on_grid(geom, nu, geom.temperature, zeta_m, [9.75, 9.75], 0, start=narrow)
    assert warm.hcs_iterations < cold.hcs_iterations
    for f in ("D_star", "D_p_star", "D_prime_star", "thermal_diffusion_factor", "zeta"):
        assert getattr(warm, f) == pytest.approx(getattr(cold, f), rel=1e-10), f
    for i in (0, 1):
        np.testing.assert_allclose(warm.phi[i], cold.phi[i], rtol=0,
                                   atol=1e-11 * np.max(np.abs(cold.phi[i])))
        assert warm.a2[i] == pytest.approx(cold.a2[i], rel=1e-9)


def test_one_particle_matrices_from_the_unit_scale_grid_equal_the_direct_ones():
    """The one-particle matrices of a basis of scale s are those of the same grid at unit
    scale times s^d or s^(d+2) (converged._unit_one_particle): equal to the direct
    quadrature to rounding."""
    from granmix.quadrature.engine import sphere_area
    from granmix.quadrature.speed_grid import SpeedBasis
    from granmix.theory import converged as C

    for d, scale in ((2, 0.37), (3, 1.9)):
        b = SpeedBasis(d, scale, 9.75, 39, 4)
        unit = C._unit_one_particle(b.unit)
        v, wv = b.nodes
        E, Ed = b.at_nodes
        wV = sphere_area(d) * wv
        direct = dict(mass=E.T @ wV, energy=(v * v * wV) @ E,
                      drift=-0.5 * (Ed * (v * wV)[:, None]).T @ E,
                      gram1=(E * (v * v * wV / d)[:, None]).T @ E,
                      vderiv1=(E * (v ** 3 * wV / d)[:, None]).T @ Ed)
        power = dict(mass=d, energy=d + 2, drift=d, gram1=d + 2, vderiv1=d + 2)
        for k, a in direct.items():
            np.testing.assert_allclose(scale ** power[k] * unit[k], a, rtol=0,
                                       atol=1e-12 * np.max(np.abs(a)))
        f = np.exp(-(v / scale) ** 2)  # fit_values: the cached unit-scale Cholesky factor
        gram = E.T @ (wv[:, None] * E)
        np.testing.assert_allclose(b.fit_values(f), np.linalg.solve(gram, E.T @ (wv * f)),
                                   rtol=1e-10, atol=1e-13)


def test_refit_onto_a_wider_range_reuses_the_values_at_the_shared_nodes():
    """converged._refit: onto the next speed range (the same knots, more of them) it takes
    the old values at the shared nodes; onto an unrelated grid it evaluates the old
    function; both give the L2 fit of the old function, zero beyond its range."""
    from granmix.quadrature.speed_grid import SpeedBasis
    from granmix.theory import converged as C

    old = SpeedBasis(3, 0.8, 6.5, 26, 4)
    coef = old.fit(lambda v: np.exp(-(v / 0.8) ** 2))
    wider = SpeedBasis(3, 0.8, 9.75, 39, 4)
    other = SpeedBasis(3, 0.9, 9.0, 40, 4)
    for new in (wider, other):
        direct = new.fit(lambda v: old.design(np.minimum(v, old.v_max)) @ coef
                         * (v <= old.v_max))
        np.testing.assert_allclose(C._refit(old, coef, new), direct, rtol=0,
                                   atol=1e-12 * np.max(np.abs(direct)))
