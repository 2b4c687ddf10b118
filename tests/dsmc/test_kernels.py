"""Compiled kernels against the slow reference implementations, and conservation laws."""

import copy

import numpy as np
import pytest

from granmix.dsmc import _kernels as K
from granmix.dsmc.run import CUT_SIGMAS, advance, particle_rows, sample, speed_cut

from . import slow_reference as ref
from .conftest import small_system


def _kernel_args(sysm):
    return (sysm.d, sysm.off, sysm.masses, sysm.cls_i, sysm.cls_j, sysm.cls_K, sysm.cls_alpha,
            sysm.cls_update_b, sysm.cls_heat)


@pytest.mark.parametrize("stop", ["collisions", "time"])
@pytest.mark.parametrize("cut", [0.0, 0.3, 3.5])
def test_collide_until_matches_slow_reference(dimension, scheme, stop, cut):
    """Same draws, same collisions, same numbers, whatever the tier threshold (cut = 0: every
    particle fast; 3.5: the production value, about 1 % fast; 0.3: lists that churn, fill
    up, get compacted and grow; cut in r.m.s. velocity components)."""
    sysm, rng = small_system(dimension, scheme, particles=60)
    other = copy.deepcopy(sysm)
    kin0 = sysm.clock[K.KIN]
    vcut = cut * speed_cut(sysm) / CUT_SIGMAS
    s_target, max_coll = (1e9, 800) if stop == "collisions" else (8.0, 10**9)
    K.collide_until(sysm.P, *_kernel_args(sysm), sysm.vmax, vcut, sysm.clock, sysm.s_coeff,
                    s_target, max_coll, sysm.rng_state, sysm.counts)
    ref.collide_until(other.P, *_kernel_args(other), other.vmax, vcut, other.clock,
                      other.s_coeff, s_target, max_coll, other.rng_state, other.counts)
    assert sysm.counts[0] > 100
    np.testing.assert_array_equal(sysm.counts, other.counts)
    np.testing.assert_allclose(sysm.P, other.P, rtol=1e-11, atol=1e-12)
    # kin cools by orders of magnitude: its round-off is relative to the initial energy
    np.testing.assert_allclose(sysm.clock, other.clock, rtol=1e-11, atol=1e-14 * kin0)
    np.testing.assert_allclose(sysm.vmax, other.vmax, rtol=1e-12)
    # both consumed the same random numbers
    np.testing.assert_array_equal(sysm.rng_state, other.rng_state)
    # the tier column is exact after the run: fast (>= 0) if and only if |w| > v^cut
    for i in range(2):
        rows = slice(sysm.off[i], sysm.off[i + 1])
        fast = (sysm.P[rows, :dimension] ** 2).sum(1) > vcut[i] ** 2
        np.testing.assert_array_equal(sysm.P[rows, K.TIER] >= 0, fast)


def test_batched_kernel_matches_reference_when_batches_are_clean(dimension, scheme):
    """With N >> BATCH most candidates of a batch use the phase-B verdict (neither row has
    changed since the batch began); the result must still be the one-at-a-time process."""
    sysm, rng = small_system(dimension, scheme, particles=4000)
    other = copy.deepcopy(sysm)
    vcut = speed_cut(sysm)
    args = (sysm.clock[K.S] + 5.0, 3000)
    K.collide_until(sysm.P, *_kernel_args(sysm), sysm.vmax, vcut, sysm.clock, sysm.s_coeff,
                    *args, sysm.rng_state, sysm.counts)
    ref.collide_until(other.P, *_kernel_args(other), other.vmax, vcut, other.clock,
                      other.s_coeff, *args, other.rng_state, other.counts)
    assert sysm.counts[0] == 3000 and sysm.counts[1] > 3 * K.BATCH
    np.testing.assert_array_equal(sysm.counts, other.counts)
    np.testing.assert_array_equal(sysm.rng_state, other.rng_state)
    np.testing.assert_allclose(sysm.P, other.P, rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(sysm.clock, other.clock, rtol=1e-11)


def test_rows_are_cache_line_aligned():
    for n in (1, 999, 4001):
        P = particle_rows(n)
        assert P.shape == (n, K.ROW) and P.ctypes.data % 64 == 0 and not P.any()


@pytest.mark.parametrize("scale", [1.0, 1.7])
def test_sample_pass_matches_reference(dimension, scheme, scale):
    """The measurement and the renormalization (streaming, Galilean shift, rescaling)."""
    sysm, rng = small_system(dimension, scheme)
    advance(sysm, 2.0)
    other = copy.deepcopy(sysm)
    shift = np.array([0.01, -0.02, 0.03])
    sums = np.zeros((2, K.WNEW + 3))
    K.sample_pass(sysm.P, sysm.C0, sysm.d, sysm.off, sysm.clock[K.TAU], sysm.rho_factor,
                  sysm.c_factor(), shift, scale, sums)
    expected = ref.sample_pass(other.P, other.C0, other.d, other.off, other.clock[K.TAU],
                               other.rho_factor, other.c_factor(), shift, scale)
    np.testing.assert_allclose(sums[:, :K.WNEW + dimension], expected, rtol=1e-12,
                               atol=1e-14)
    np.testing.assert_allclose(sysm.P, other.P, rtol=1e-13, atol=1e-15)
    assert np.all(sums[:, K.RHO2] > 0)  # particles have moved
    assert np.all(sysm.P[:, 2 * dimension] == 0.0)  # every row streamed to tau


def test_impulse_direction_distribution(dimension):
    """sigma.g_hat has density ~ (sigma.g) on the hemisphere: check its first two moments."""
    n = np.uint64(0)
    g = np.array([0.3, -1.2, 0.7][:dimension])
    out = np.empty(3)
    x = np.empty(40_000)
    for k in range(x.size):
        n = np.uint64(K._impulse(dimension, g, np.linalg.norm(g), np.uint64(11), n, out))
        J = out[:dimension]
        # J = (sigma.g) sigma  =>  |J| = (sigma.g), sigma.g_hat = |J|/|g|
        x[k] = np.linalg.norm(J) / np.linalg.norm(g)
        assert J @ g > 0
    if dimension == 3:  # p(x) = 2x on [0, 1]
        mean, second = 2 / 3, 1 / 2
    else:  # theta ~ cos(theta)/2 on (-pi/2, pi/2)
        mean, second = np.pi / 4, 2 / 3
    se = x.std() / np.sqrt(x.size)
    assert abs(x.mean() - mean) < 4 * se
    assert abs((x**2).mean() - second) < 4 * (x**2).std() / np.sqrt(x.size)


def _momentum(sysm):
    return sum(sysm.masses[i] * sysm.P[sysm.off[i]:sysm.off[i + 1], :sysm.d].sum(0)
               for i in range(2))


def test_momentum_conserved_to_roundoff(dimension):
    sysm, rng = small_system(dimension, "mixture", particles=400)
    p0 = _momentum(sysm)
    scale = np.sum(sysm.masses[0] * np.abs(sysm.P[:, :sysm.d]))
    advance(sysm, 1e9, max_collisions=20_000)
    assert sysm.counts[0] == 20_000
    np.testing.assert_allclose(_momentum(sysm), p0, rtol=0, atol=1e-12 * scale)
    # and the gas is cooling (inelastic), so this is not a trivial state
    assert sysm.exact_kin() < 0.5 * sysm.P.shape[0]


def test_tracer_scheme_leaves_gas_momentum_alone(dimension):
    sysm, rng = small_system(dimension, "tracer", particles=300)
    gas = slice(sysm.off[1], sysm.off[2])
    p0 = sysm.P[gas, :sysm.d].sum(0)
    tracer0 = sysm.P[:sysm.off[1], :sysm.d].copy()
    advance(sysm, 1e9, max_collisions=5000)
    np.testing.assert_allclose(sysm.P[gas, :sysm.d].sum(0), p0, atol=1e-11)
    assert not np.allclose(sysm.P[:sysm.off[1], :sysm.d], tracer0)


def test_elastic_energy_conserved(dimension):
    from granmix.dsmc.run import RunConfig, build_system, start_block
    from granmix.mixture import Mixture

    mix = Mixture.create(dimension, 0.3, 3.0, 1.7, alpha=1.0)
    rng = np.random.default_rng(5)
    sysm = build_system(RunConfig(mix, particles=500), rng)
    start_block(sysm)
    e0 = sysm.exact_kin()
    advance(sysm, 1e9, max_collisions=20_000)
    assert sysm.exact_kin() == pytest.approx(e0, rel=1e-12)
    assert sysm.clock[K.KIN] == pytest.approx(e0, rel=1e-12)  # incremental tracking


def test_incremental_energy_tracks_exact_energy(dimension, scheme):
    sysm, rng = small_system(dimension, scheme, particles=400)
    kin0 = sysm.exact_kin()
    advance(sysm, 1e9, max_collisions=20_000)
    # round-off of 2e4 subtractions from the initial energy (the gas cools by ~1e6)
    assert abs(sysm.clock[K.KIN] - sysm.exact_kin()) < 1e-11 * kin0
    assert sysm.exact_kin() < 1e-2 * kin0
    sample(sysm)
    assert sysm.clock[K.KIN] == pytest.approx(sysm.exact_kin(), rel=1e-14)


def test_positions_stream_with_velocities():
    """A particle that does not collide moves by w * elapsed time."""
    sysm, rng = small_system(3, "mixture")
    sysm.P[:, 6] = 0.0
    w = sysm.P[:, :3].copy()
    sums = ref.sample_pass(sysm.P.copy(), sysm.C0, 3, sysm.off, 2.5, sysm.rho_factor,
                           sysm.c_factor(), np.zeros(3), 1.0)
    expected = [sysm.rho_factor[i] ** 2 * 2.5**2 * (w[sysm.off[i]:sysm.off[i + 1]] ** 2).sum()
                for i in range(2)]
    np.testing.assert_allclose(sums[:, K.RHO2], expected, rtol=1e-12)
