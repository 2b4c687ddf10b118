"""Slab kernels: the wall emission law, exact free flight under gravity, the sample inside
the stream, the normal numbers of the thermostat, conservation laws and the collision rate
(granmix.dsmc._slab_kernels)."""

import math

import numpy as np
import pytest
from scipy import stats

from granmix.dsmc import _kernels as K
from granmix.dsmc import _slab_kernels as SK
from granmix.dsmc.slab import SlabConfig, _classes, _Stepper, initial_state
from granmix.mixture import Mixture


def _state(n, d, seed=1):
    rng = np.random.default_rng(seed)
    off = np.array([0, n // 2, n], dtype=np.int64)
    rs = np.concatenate([rng.integers(0, 2**64, size=3, dtype=np.uint64),
                         np.zeros(3, dtype=np.uint64)])
    return rng, off, rs


NO_SAMPLE = np.zeros((0, 2, SK.NSUM))


@pytest.mark.parametrize("d", [2, 3])
def test_diffuse_wall_emits_the_maxwellian_flux_distribution(d):
    """Every particle hits the bottom wall (T = 2) at once and flies 1e-9 after: v_z follows
    the Rayleigh law P(v_z < v) = 1 - exp(-m v^2/2T) (KS test), the tangential components are
    N(0, T/m), and the energy the wall gives is the sum of (1/2) m (v_out^2 - v_in^2)."""
    n = 20000
    rng, off, rs = _state(n, d)
    masses = np.array([3.0, 1.0])
    T = 2.0
    Z = np.full(n, 1e-12)
    V = rng.standard_normal((n, d))
    V[:, 0] = -np.abs(V[:, 0]) - 0.1
    m = np.repeat(masses, np.diff(off))
    e_in = 0.5 * float(np.sum(m[:, None] * V ** 2))
    ws = np.zeros((2, 2, 2))
    SK.stream(Z, V, d, off, masses, 1e-9, 100.0, 0.0, 1, np.array([T, 1.0]), rs, ws,
              NO_SAMPLE, 1.0)
    assert ws[SK.BOTTOM, :, SK.HITS].sum() == n and ws[SK.TOP].sum() == 0
    for i in range(2):
        v = V[off[i]:off[i + 1]]
        assert np.all(v[:, 0] > 0)
        # the Rayleigh variable m v_z^2/(2T) is Exp(1)
        assert stats.kstest(masses[i] * v[:, 0] ** 2 / (2 * T), "expon").pvalue > 1e-3
        for k in range(1, d):
            assert stats.kstest(v[:, k] / math.sqrt(T / masses[i]), "norm").pvalue > 1e-3
    e_out = 0.5 * float(np.sum(m[:, None] * V ** 2))
    assert ws[SK.BOTTOM, :, SK.ENERGY].sum() == pytest.approx(e_out - e_in, rel=1e-12)


def test_free_flight_under_gravity_is_exact_with_a_specular_bounce():
    """A particle dropped from rest at z0 bounces off the specular floor and is back at z0 at
    rest after 2 sqrt(2 z0/g), whatever the step; halfway it is at the floor."""
    off = np.array([0, 1, 1], dtype=np.int64)
    rs = np.zeros(6, dtype=np.uint64)
    g, z0 = 9.81, 1.7
    t_fall = math.sqrt(2 * z0 / g)
    for steps in (1, 7):
        Z = np.array([z0])
        V = np.zeros((1, 3))
        ws = np.zeros((2, 2, 2))
        for _ in range(steps):
            SK.stream(Z, V, 3, off, np.array([1.0, 1.0]), 2 * t_fall / steps, 10.0, g, 0,
                      np.array([1.0, 1.0]), rs, ws, NO_SAMPLE, 1.0)
        assert Z[0] == pytest.approx(z0, abs=1e-12)
        assert V[0, 0] == pytest.approx(0.0, abs=1e-12)
        assert ws[SK.BOTTOM, 0, SK.HITS] == 1
    Z, V = np.array([z0]), np.zeros((1, 3))
    SK.stream(Z, V, 3, off, np.array([1.0, 1.0]), 0.5 * t_fall, 10.0, g, 0,
              np.array([1.0, 1.0]), rs, np.zeros((2, 2, 2)), NO_SAMPLE, 1.0)
    assert Z[0] == pytest.approx(z0 - 0.5 * g * (0.5 * t_fall) ** 2, rel=1e-14)


@pytest.mark.parametrize("gravity", [0.0, 0.8])
def test_the_sample_inside_the_stream_is_the_sample_between_two_half_streams(gravity):
    """Specular walls (no random numbers): stream dt with the sample at half time gives the
    same particles and the same bin sums as stream dt/2, sample_bins, stream dt/2."""
    rng, off, rs = _state(3000, 3)
    h, nb, dt = 5.0, 10, 0.7
    Z0 = rng.random(3000) * h
    V0 = rng.standard_normal((3000, 3))
    masses = np.array([2.0, 1.0])
    walls = np.array([1.0, 1.0])
    Z, V, ws, sums = Z0.copy(), V0.copy(), np.zeros((2, 2, 2)), np.zeros((nb, 2, SK.NSUM))
    SK.stream(Z, V, 3, off, masses, dt, h, gravity, 0, walls, rs.copy(), ws, sums, h / nb)
    Z2, V2, ws2, sums2 = Z0.copy(), V0.copy(), np.zeros((2, 2, 2)), np.zeros((nb, 2, SK.NSUM))
    for k in range(2):
        SK.stream(Z2, V2, 3, off, masses, dt / 2, h, gravity, 0, walls, rs.copy(), ws2,
                  NO_SAMPLE, 1.0)
        if k == 0:
            SK.sample_bins(Z2, V2, 3, off, h / nb, nb, sums2)
    np.testing.assert_allclose(Z, Z2, rtol=0, atol=1e-12)
    np.testing.assert_allclose(V, V2, rtol=0, atol=1e-12)
    np.testing.assert_allclose(sums, sums2, rtol=1e-12, atol=1e-9)
    assert ws[:, :, SK.HITS].sum() > 100 and np.array_equal(ws[:, :, SK.HITS],
                                                             ws2[:, :, SK.HITS])
    assert sums[:, :, SK.COUNT].sum() == 3000


@pytest.mark.parametrize("d", [2, 3])
def test_sample_bins_adds_every_particle_to_its_bin(d):
    """The per-bin sums (count, v_z, v_z^2, v^2, v^2 v_z) per species equal numpy's, for
    particles sorted by height within each species (the runs the kernel keeps in registers)
    and for unsorted ones; z = H goes to the last bin."""
    rng = np.random.default_rng(5)
    n, nb, h = 5000, 12, 6.0
    off = np.array([0, 2000, n], dtype=np.int64)
    Z = rng.random(n) * h
    Z[off[0]:off[1]].sort()
    Z[-1] = h
    V = rng.standard_normal((n, d))
    sums = np.zeros((nb, 2, SK.NSUM))
    SK.sample_bins(Z, V, d, off, h / nb, nb, sums)
    b = np.minimum((Z / (h / nb)).astype(int), nb - 1)
    v2 = (V ** 2).sum(1)
    for i in range(2):
        sl = slice(off[i], off[i + 1])
        for k in range(nb):
            m = b[sl] == k
            vz, w = V[sl][m, 0], v2[sl][m]
            want = [m.sum(), vz.sum(), (vz * vz).sum(), w.sum(), (w * vz).sum()]
            np.testing.assert_allclose(sums[k, i], want, rtol=1e-12, atol=1e-10)


def test_ziggurat_normal_numbers():
    """The ziggurat (granmix.dsmc._kernels): its 256 strips have equal areas to rounding; 10^6
    numbers pass the KS test against N(0, 1) and have its variance and fourth moment within 5
    standard errors; the tail beyond r (the rejection branch) holds its share 2(1 - Phi(r));
    the two-pass fill_normals (two numbers per 64-bit draw) gives exactly the numbers of
    _normal_half one by one; the walls' one-number form passes the KS test."""
    X, F = K._ZIG_X, K._ZIG_F
    v = X[0] * F[0]
    areas = X[1:-1] * (F[2:] - F[1:-1])
    assert np.max(np.abs(areas / v - 1)) < 1e-11
    n = 1_000_000
    z = np.empty(n)
    key = np.uint64(987654321)
    nxt = K.fill_normals(key, np.uint64(5), np.uint64(5 + n), z)
    assert stats.kstest(z, "norm").pvalue > 1e-3
    assert abs(z.mean()) < 5 / math.sqrt(n)
    assert abs(np.mean(z ** 2) - 1) < 5 * math.sqrt(2 / n)
    assert abs(np.mean(z ** 4) - 3) < 5 * math.sqrt(96 / n)
    tail = np.count_nonzero(np.abs(z) > K._ZIG_R)
    expected = n * 2 * stats.norm.sf(K._ZIG_R)
    assert abs(tail - expected) < 5 * math.sqrt(expected)
    assert 0 < int(nxt) - (5 + n) < 0.05 * n  # the second tries follow the slots

    # the two-pass fill (an odd count: the last draw's high half unused) against the numbers
    # one by one, low halves of the draws first, then the high halves
    count = 4001
    half = (count + 1) // 2
    z = np.empty(count)
    nxt = K.fill_normals(key, np.uint64(5), np.uint64(5 + half), z)
    one_by_one = np.empty(count)
    m = np.uint64(5 + half)
    for j in range(count):
        high = j >= half
        one_by_one[j], m = K.normal_half(key, np.uint64(5 + (j - half if high else j)), high, m)
        m = np.uint64(m)  # returned to Python as an int
    np.testing.assert_array_equal(z, one_by_one)
    assert m == nxt and int(nxt) > 5 + half  # some second tries were needed
    # the 64-bit one-number form (walls) is a normal number too
    w = np.array([K.normal_slot(key, np.uint64(10**7 + j), np.uint64(10**8 + 3 * j))[0]
                  for j in range(20000)])
    assert stats.kstest(w, "norm").pvalue > 1e-3


def test_thermostat_kicks_have_the_set_variance_and_their_energy_is_counted():
    """Kicks of variance 0.04 (species 1) and 0.01 (species 2) on resting particles in 7
    cells (start from the sort), with the collisions switched off (rate constants 0): every
    component gets N(0, s^2) (KS), components and particles are independent (no correlation
    between neighbours), every particle is kicked once, and the energy returned is the kinetic
    energy added."""
    n, d, ncell = 40000, 3, 7
    rng, off, rs = _state(n, d)
    V = np.zeros((n, d))
    Z = np.sort(rng.random(n) * 3.5)  # sorted by cell within each species
    start, top = np.zeros((2, ncell + 1), dtype=np.int64), np.zeros((2, ncell))
    SK.sort_into_cells(Z, V.copy(), off, 0.5, ncell, start, np.empty(n), np.empty((n, d)),
                       np.empty(n, dtype=np.int64), top)
    masses = np.array([2.0, 1.0])
    energy, loss, counts = np.zeros(2), np.zeros(3), np.zeros(2, dtype=np.int64)
    cls = (np.array([0, 0, 1]), np.array([0, 1, 1]), np.zeros(3), np.ones(3))
    SK.collide_cells(V, d, masses, start, top, *cls, 0.1, rs, counts, loss,
                     np.array([0.04, 0.01]), np.empty(V.size), energy)
    assert counts[0] == 0 and not loss.any() and int(rs[5]) > n * d // 2  # 2 per draw
    for i, s in ((0, 0.2), (1, 0.1)):
        v = V[off[i]:off[i + 1]]
        assert stats.kstest(v.ravel() / s, "norm").pvalue > 1e-3
        assert np.all(v != 0.0)
        assert energy[i] == pytest.approx(0.5 * masses[i] * float(np.sum(v ** 2)), rel=1e-12)
    flat = V.ravel()
    assert abs(np.corrcoef(flat[:-1], flat[1:])[0, 1]) < 5 / math.sqrt(flat.size)
    half = flat.size // 2  # the two numbers of one draw
    assert abs(np.corrcoef(flat[:half], flat[half:])[0, 1]) < 5 / math.sqrt(half)


def test_sort_into_cells_orders_every_species_by_cell():
    """The sort keeps every particle (its height and velocity rows) in its species' block,
    orders each block by cell (stably: a sorted block is left as it is) and gives the cell
    boundaries; heights 0, H and just below H land in the first and last cells. The largest
    squared speed of every species in every cell (0 for an empty one) comes with it, in two
    and three dimensions."""
    rng = np.random.default_rng(2)
    n, ncell, h = 1000, 7, 3.5
    for d in (2, 3):
        Z = rng.random(n) * h
        Z[:3] = (0.0, h, h - 1e-15)
        # no particle of species 1 in cell 1 (0.5 <= z < 1)
        Z[3:403] = np.where(Z[3:403] < 1.0, Z[3:403] + 1.0, Z[3:403])
        V = rng.standard_normal((n, d))
        off = np.array([0, 403, n], dtype=np.int64)
        start, top = np.zeros((2, ncell + 1), dtype=np.int64), np.full((2, ncell), -1.0)
        Z2, V2, cell = np.empty(n), np.empty((n, d)), np.empty(n, dtype=np.int64)
        SK.sort_into_cells(Z, V, off, h / ncell, ncell, start, Z2, V2, cell, top)
        for i in range(2):
            lo, hi = off[i], off[i + 1]
            assert start[i, 0] == lo and start[i, ncell] == hi
            key = np.minimum((Z[lo:hi] / (h / ncell)).astype(int), ncell - 1)
            perm = lo + np.argsort(key, kind="stable")
            np.testing.assert_array_equal(Z2[lo:hi], Z[perm])
            np.testing.assert_array_equal(V2[lo:hi], V[perm])
            for c in range(ncell):
                block = Z2[start[i, c]:start[i, c + 1]]
                assert np.all(np.minimum((block / (h / ncell)).astype(int), ncell - 1) == c)
                w2 = np.sum(V2[start[i, c]:start[i, c + 1]] ** 2, axis=1)
                assert top[i, c] == (np.max(w2) if len(w2) else 0.0)
        assert top[0, 1] == 0.0 and top[1, 1] > 0.0
        Z3, V3 = np.empty(n), np.empty((n, d))
        SK.sort_into_cells(Z2, V2, off, h / ncell, ncell, start, Z3, V3, cell, top)
        np.testing.assert_array_equal(Z3, Z2)
        np.testing.assert_array_equal(V3, V2)


def _box(d, alpha, gravity=0.0, walls="specular", n=3000, thermostat=None):
    mix = Mixture.create(d, 0.4, 2.5, 0.6, alpha_11=alpha[0], alpha_22=alpha[1],
                         alpha_12=alpha[2])
    cfg = SlabConfig(mix, (1.0, 1.0), height=6.0, particles=n, gravity=gravity, walls=walls,
                     time_step=0.2, cell_width=0.5, transient=0.0, blocks=1, block_length=1.0,
                     thermostat_temperature=thermostat)
    state = initial_state(cfg)
    return cfg, state, _Stepper(cfg, state)


def _energy(cfg, state):
    m = np.repeat(cfg.masses, np.diff(state.off))
    return (0.5 * float(np.sum(m[:, None] * state.V ** 2))
            + float(cfg.gravity) * float(np.sum(m * state.Z)))


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("gravity", [0.0, 0.7])
def test_energy_is_conserved_or_accounted_for(d, gravity):
    """Closed specular box, alpha = 1: kinetic + potential energy conserved to round-off
    (streaming is exact, collisions elastic); alpha < 1: the energy falls by exactly the
    accumulated collisional loss; diffuse walls: the change is the wall heat minus the loss;
    with the thermostat, plus the energy of its kicks. Collisions conserve the momentum."""
    for alpha, walls, th in (((1.0, 1.0, 1.0), "specular", None),
                             ((0.7, 0.5, 0.9), "specular", None),
                             ((0.7, 0.5, 0.9), "diffuse", None),
                             ((0.7, 0.5, 0.9), "diffuse", 1.0)):
        cfg, state, stepper = _box(d, alpha, gravity, walls, thermostat=th)
        e0 = _energy(cfg, state)
        ws, loss, heat = np.zeros((2, 2, 2)), np.zeros(3), np.zeros(2)
        stepper.run(100, None, np.zeros((cfg.nbins, 2, SK.NSUM)), ws, loss, heat)
        assert state.counts[0] > 3 * cfg.particles
        assert (heat.min() > 0.01 * e0) if th else not heat.any()
        change = _energy(cfg, state) - e0
        expected = ws[:, :, SK.ENERGY].sum() - loss.sum() + heat.sum()
        assert change == pytest.approx(expected, abs=1e-9 * e0)
        if alpha == (1.0, 1.0, 1.0):
            assert loss.sum() == 0.0 and abs(change) < 1e-10 * e0
        else:
            assert loss.sum() > 0.05 * e0
    # momentum: one collision stage alone
    cfg, state, stepper = _box(d, (0.7, 0.5, 0.9))
    m = np.repeat(cfg.masses, np.diff(state.off))
    p0 = (m[:, None] * state.V).sum(0)
    stepper.collide(np.zeros(3))
    np.testing.assert_allclose((m[:, None] * state.V).sum(0), p0, atol=1e-10 * cfg.particles)


@pytest.mark.parametrize("d", [2, 3])
def test_collision_rate_of_a_uniform_gas(d):
    """Equal elastic particles at T = 1, uniform density n_0 (lambda = 1): each collides at
    nu = n sigma^{d-1} beta_d <|g|> = <|v|> (units of slab.py), so N nu t / 2 collisions in a
    time t (the count is Poisson: 4 standard deviations)."""
    mix = Mixture.create(d, 0.5, 1.0, 1.0, alpha=1.0)
    cfg = SlabConfig(mix, (1.0, 1.0), height=4.0, particles=4000, walls="specular",
                     time_step=0.05, cell_width=0.5, transient=0.0, blocks=1, block_length=1.0)
    state = initial_state(cfg)
    stepper = _Stepper(cfg, state)
    steps = 100
    stepper.run(steps, None, np.zeros((cfg.nbins, 2, SK.NSUM)), np.zeros((2, 2, 2)),
                np.zeros(3))
    mean_speed = math.sqrt(8 / math.pi) if d == 3 else math.sqrt(math.pi / 2)
    expected = 0.5 * cfg.particles * mean_speed * steps * cfg.dt
    assert abs(state.counts[0] - expected) < 4 * math.sqrt(expected) + 0.01 * expected
    # the rate constants of _classes: sigma_12 = 1, k = H/(sqrt 2 N dz)
    np.testing.assert_allclose(_classes(cfg)[2],
                               cfg.height / (math.sqrt(2) * cfg.particles * cfg.dz))
