r"""Compiled kernels of the slab DSMC (thermal-diffusion segregation, paper Sec. 6).

An internal module of :mod:`granmix.dsmc`: the plain Python API around it is
:mod:`granmix.dsmc.slab` (``benchmarks/dsmc_slab.py`` also calls the kernels, to time them).
It shares the homogeneous kernels' random numbers (the counter-based SplitMix64 streams and
their ziggurat normal numbers), the impact-direction sampler ``_impulse`` and the collision
rule ``collision_factors`` (per class: ``class_factors``) of :mod:`granmix.dsmc._kernels`
(imported from there, not written again), and their numba cache fallback
(:func:`granmix.io.use_writable_numba_cache` runs when that module is imported, before numba
is: this module imports it first).

Geometry and state
------------------
A slab 0 < z < H, periodic (or infinite) in the other d - 1 directions: those need no
positions, only z is tracked. Particle a has its height ``Z[a]`` and its d-dimensional
velocity ``V[a, 0:d]``, component 0 being v_z (normal to the walls), 1..d-1 tangential.
Species are stored contiguously, particles ``off[i] <= a < off[i+1]`` of species i (0-based:
species 1 and 2 of the paper are i = 0, 1).

One time step (Strang splitting, second order in the step)
---------------------------------------------------------
stream dt/2 (:func:`stream`), sort into collision cells of width dz (:func:`sort_into_cells`),
collide for dt in each cell (:func:`collide_cells`), stream dt/2. Consecutive half-streams
are merged by the caller; where a sample is taken, the merged stream samples every particle
at half time (:func:`stream` with ``sums``).

Free flight (:func:`stream`) under a constant acceleration -g along z (g >= 0) is exact:
z(t) = z + v_z t - g t^2/2, v_z(t) = v_z - g t. The first wall crossing in the remaining
time is computed from the roots of that parabola in a cancellation-free form; at a wall the
particle is

* re-emitted (diffuse thermal wall at temperature T_w): v_z from the Rayleigh flux
  distribution ~ |v_z| exp(-m v_z^2/2T_w), i.e. |v_z| = sqrt(-2 T_w ln u/m), pointing into
  the gas, the d - 1 tangential components Gaussian with variance T_w/m (the ziggurat
  of :func:`granmix.dsmc._kernels._normal`); or
* reflected (specular wall): v_z -> -v_z.

The energy each wall gives to each species, and the number of hits, are accumulated.

Collisions in a cell (:func:`collide_cells`) follow the Markov jump process of the Boltzmann
collision term restricted to the cell, exactly as the homogeneous kernel does it for the
whole system: the pair (a, b) of class c = (i, j) collides at rate k_c |g_ab| with
k_c = beta_d sigma_ij^{d-1}/(cell volume in particles' units), and the process is simulated
by thinning a Poisson clock with the per-class majorant k_c (v^max_i + v^max_j) per pair,
v^max_i the largest speed of species i in the cell (raised when a collision produces a faster
particle; the bound needs to hold only at the times it is used). Candidates: exponential
waiting times of total rate R = sum_c k_c P_c (v^max_i + v^max_j) (P_c pairs of the class in
the cell), the class with probability proportional to its term, a and b uniform in their
species (b != a), acceptance |g|/(v^max_i + v^max_j); the collision runs until the cell's
clock passes dt (the pending candidate is discarded: memoryless, hence exact). R changes only
when a bound is raised, so the clock needs a logarithm only then (:func:`collide_cells`). An
accepted pair gets the impact direction of ``_impulse`` and the velocities of rule (2.3)
(``collision_factors``); the kinetic energy lost, (1 - alpha^2) m_i m_j/(2(m_i + m_j))
(sigma.g)^2 per collision, is accumulated per class.

Bulk stochastic thermostat (optional, in :func:`collide_cells`)
---------------------------------------------------------------
White-noise forcing: every velocity component of a particle of species i receives the
increment of a Wiener process, dv = sqrt(2 D_i) dW, i.e. the Fokker-Planck term
D_i nabla_v^2 f_i added to the Boltzmann equation; over a time tau the kick is Gaussian with
variance 2 D_i tau per component (exact) and gives on average m_i d D_i tau of kinetic energy
(accumulated per species). It acts on velocities only, like the collisions, and sits at the
symmetric point of the velocity part of the step: collide dt/2, kick dt, collide dt/2, inside
the stream halves, one cell after the other (:func:`collide_cells`; velocities in different
cells do not interact within a step, so this is the same splitting as three passes over all
cells). :mod:`granmix.dsmc.slab` chooses D_i.

Random numbers
--------------
``rng_state = [key_collide, key_impulse, key_wall, n_collide, n_impulse, n_wall]`` (uint64):
three counter-based streams (draw n of stream key is SplitMix64(key + n * golden gamma), see
:mod:`granmix.dsmc._kernels`). The same seed gives the same run, and a checkpoint stores six
integers. The thermostat's Gaussian kicks and the walls' Gaussian tangential velocities are
ziggurat normal numbers (:func:`granmix.dsmc._kernels.fill_normals`, ``_normal``) of the
wall stream (each draw is used once, so walls and kicks sharing it stay independent).
"""

from __future__ import annotations

import numpy as np
from numba import config, njit

from ._kernels import (
    _ONE,
    _impulse,
    _mix,
    _normal,
    _uniform,
    _uniform_pos,
    class_factors,
    fill_normals,
)

# the two 32-bit halves of a draw (plain integers without the JIT, as in _kernels)
_S32, _MASK32 = ((32, 0xFFFFFFFF) if config.DISABLE_JIT
                 else (np.uint64(32), np.uint64(0xFFFFFFFF)))

#: columns of the per-bin, per-species sample sums of :func:`sample_bins`
COUNT, VZ, VZ2, V2, V2VZ = 0, 1, 2, 3, 4
NSUM = 5
#: indices into the last axis of ``wall_sums`` (:func:`stream`)
HITS, ENERGY = 0, 1
#: the walls (first axis of ``wall_sums``)
BOTTOM, TOP = 0, 1


@njit(cache=True, inline="always")
def _bottom_crossing(z, vz, g):
    """Time until z(t) = z + vz t - g t^2/2 reaches 0 (inf if never; g >= 0, z >= 0).

    g = 0: -z/vz for vz < 0. g > 0: the positive root of g t^2/2 - vz t - z = 0, written
    (vz + s)/g for vz >= 0 and 2z/(s - vz) for vz < 0 (s = sqrt(vz^2 + 2 g z)), free of
    cancellation."""
    if g == 0.0:
        return -z / vz if vz < 0.0 else np.inf
    s = np.sqrt(vz * vz + 2.0 * g * max(z, 0.0))
    if vz >= 0.0:
        return (vz + s) / g
    return 2.0 * z / (s - vz)


@njit(cache=True, inline="always")
def _top_crossing(z, vz, g, height):
    """Time until z(t) reaches ``height`` (inf if never): the smaller positive root of
    g t^2/2 - vz t + (H - z) = 0, 2(H - z)/(vz + sqrt(vz^2 - 2 g (H - z))), for vz > 0."""
    if vz <= 0.0:
        return np.inf
    disc = vz * vz - 2.0 * g * (height - z)
    if disc < 0.0:
        return np.inf
    return 2.0 * (height - z) / (vz + np.sqrt(disc))


@njit(cache=True)
def stream(Z, V, d, off, masses, dt, height, gravity, diffuse, wall_temperatures, rng_state,
           wall_sums, sums, dzb):
    r"""Free flight of every particle for ``dt`` under the acceleration -gravity e_z, with the
    walls at z = 0 and z = ``height`` (module docstring).

    ``diffuse`` = 1: thermal walls at ``wall_temperatures = [T_bottom, T_top]`` (re-emission
    from the wall Maxwellian flux distribution, draws from stream ``key_wall``); 0: specular.
    ``wall_sums[w, i, HITS]`` counts the hits of species i on wall w, ``wall_sums[w, i,
    ENERGY]`` adds the kinetic energy (1/2) m (v_out^2 - v_in^2) the wall gave (in place).

    ``sums`` of shape (nbins, 2, NSUM) (not empty): every particle is also sampled at half
    time (:func:`sample_bins`, bins of width ``dzb``): the same operations as stream dt/2,
    sample_bins, stream dt/2. An empty ``sums``: no sample. Two species (``off`` has three
    entries).
    """
    key = rng_state[2]
    n = rng_state[5]
    nbins = sums.shape[0]
    legs = 2 if nbins > 0 else 1
    h = dt / legs
    npart = Z.shape[0]
    flagged = np.empty(npart, dtype=np.int64)
    for leg in range(legs):
        # first every flight that meets no wall (the parabola is concave in t and, below its
        # apex or with v_z <= 0, stays under H), without a branch; the others are listed
        nf = 0
        for a in range(npart):
            z = Z[a]
            vz = V[a, 0]
            zn = z + (vz - 0.5 * gravity * h) * h
            free = ((zn > 0.0) & (zn < height)
                    & ((vz <= 0.0) | (gravity == 0.0) | (vz * vz < 2.0 * gravity * (height - z))))
            Z[a] = zn if free else z
            V[a, 0] = vz - gravity * h if free else vz
            flagged[nf] = a
            nf += 0 if free else 1
        # then the listed flights, wall by wall
        for q in range(nf):
            a = flagged[q]
            i = 0 if a < off[1] else 1
            m = masses[i]
            z = Z[a]
            vz = V[a, 0]
            left = h
            while True:
                tb = _bottom_crossing(z, vz, gravity)
                tt = _top_crossing(z, vz, gravity, height)
                th = min(tb, tt)
                if th >= left:
                    z += (vz - 0.5 * gravity * left) * left
                    vz -= gravity * left
                    z = min(max(z, 0.0), height)
                    break
                th = max(th, 0.0)
                vz -= gravity * th
                left -= th
                w = BOTTOM if tb <= tt else TOP
                z = 0.0 if w == BOTTOM else height
                e_in = vz * vz
                for k in range(1, d):
                    e_in += V[a, k] * V[a, k]
                if diffuse != 0:
                    s = np.sqrt(wall_temperatures[w] / m)
                    un = np.sqrt(-2.0 * np.log(_uniform_pos(key, n)))
                    n += _ONE
                    vz = s * un if w == BOTTOM else -s * un
                    e_out = vz * vz
                    for k in range(1, d):
                        z_k, n = _normal(key, n)
                        V[a, k] = s * z_k
                        e_out += V[a, k] * V[a, k]
                else:
                    vz = -vz
                    e_out = e_in
                wall_sums[w, i, HITS] += 1.0
                wall_sums[w, i, ENERGY] += 0.5 * m * (e_out - e_in)
            Z[a] = z
            V[a, 0] = vz
        if leg + 1 < legs:
            sample_bins(Z, V, d, off, dzb, nbins, sums)
    rng_state[5] = n


@njit(inline="always")
def _sort_species(Z, V, lo, hi, i, dz, ncell, start, Z_out, V_out, cell, top, D):
    """:func:`sort_into_cells` for the particles ``lo <= a < hi`` of species i, with D
    velocity components (a constant where the caller can give one: the copy loop unrolled)."""
    for c in range(ncell + 1):
        start[i, c] = 0
    for a in range(lo, hi):
        c = min(int(Z[a] / dz), ncell - 1)
        cell[a] = c
        start[i, c + 1] += 1
    start[i, 0] = lo
    for c in range(ncell):
        start[i, c + 1] += start[i, c]
        top[i, c] = 0.0
    fill = start[i, :ncell].copy()
    for a in range(lo, hi):
        c = cell[a]
        q = fill[c]
        fill[c] = q + 1
        Z_out[q] = Z[a]
        w2 = 0.0
        for m in range(D):
            v = V[a, m]
            V_out[q, m] = v
            w2 += v * v
        top[i, c] = max(top[i, c], w2)


@njit(cache=True)
def sort_into_cells(Z, V, off, dz, ncell, start, Z_out, V_out, cell, top):
    """Counting sort of the particles by cell within each species, cell = floor(z/dz) (the
    last cell takes z = H): the particles of species i are written to ``Z_out``/``V_out`` in
    the order of their cells (stable: the order within a cell is kept), so that those in cell
    c are ``start[i, c] <= a < start[i, c + 1]``, a range inside ``off[i]:off[i + 1]``.
    ``start`` has shape (2, ncell + 1); ``cell`` (N integers) is scratch space; ``top[i, c]``
    (shape (2, ncell)) gets the largest squared speed of species i in cell c, the collision
    kernel's first speed bound (:func:`collide_cells`; all in place).

    Particles move little in a step, so the sorted order changes little and the writes are
    nearly sequential; the collision kernel then reads each cell's particles from one
    contiguous block of memory."""
    for i in range(off.shape[0] - 1):
        if V.shape[1] == 3:
            _sort_species(Z, V, off[i], off[i + 1], i, dz, ncell, start, Z_out, V_out, cell,
                          top, 3)
        elif V.shape[1] == 2:
            _sort_species(Z, V, off[i], off[i + 1], i, dz, ncell, start, Z_out, V_out, cell,
                          top, 2)
        else:
            _sort_species(Z, V, off[i], off[i + 1], i, dz, ncell, start, Z_out, V_out, cell,
                          top, V.shape[1])


@njit(cache=True, inline="always")
def _class_weights(cls_i, cls_j, cls_k, cnt, vm, W):
    """Majorant rate of each class in a cell, W_c = k_c P_c (v^max_i + v^max_j) with P_c the
    pairs of the class (n_i(n_i - 1)/2 or n_i n_j); returns their sum R (W in place)."""
    R = 0.0
    for c in range(cls_i.shape[0]):
        i = cls_i[c]
        j = cls_j[c]
        pairs = cnt[i] * (cnt[i] - 1) * 0.5 if i == j else float(cnt[i] * cnt[j])
        W[c] = cls_k[c] * pairs * (vm[i] + vm[j])
        R += W[c]
    return R


@njit(inline="always")
def _kick(V, normals, lo, hi, s, D):
    """The thermostat's kicks of particles ``lo <= a < hi`` (D velocity components, a
    constant where the caller can give one), standard deviation s, number a D + k for
    component k of particle a: returns (the sum of v'^2 - v^2, the largest v'^2)."""
    e = 0.0
    top = 0.0
    for a in range(lo, hi):
        w2 = 0.0
        for m in range(D):
            dv = s * normals[a * D + m]
            e += dv * (2.0 * V[a, m] + dv)
            V[a, m] += dv
            w2 += V[a, m] * V[a, m]
        top = max(top, w2)
    return e, top


@njit(cache=True, error_model="numpy")
def collide_cells(V, d, masses, start, top, cls_i, cls_j, cls_k, cls_alpha, dt, rng_state, counts,
                  loss, kick_variance, normals, heat):
    r"""The velocity part of a time step in every cell (module docstring): the collision
    process for a time ``dt``, or, with the thermostat (``normals`` not empty), collisions for
    dt/2, the thermostat's kicks of dt, collisions for dt/2, one cell at a time (the cell's
    particles stay in cache).

    ``start`` and ``top`` (the largest squared speed per species and cell, the first speed
    bounds) from :func:`sort_into_cells` (two species, particles sorted by cell within
    each species); ``cls_k[c]`` is the pair
    rate constant k_c = beta_d sigma_ij^{d-1} / (particles' cell volume) of class c =
    (cls_i[c], cls_j[c]) (the same in every cell: cells of equal width), ``cls_alpha`` its
    alpha_ij. ``counts += (collisions, candidates)``, ``loss[c]`` += kinetic energy lost in
    collisions of class c.

    Kicks: every velocity component of a particle of species i gets a Gaussian increment of
    variance ``kick_variance[i]`` = 2 D_i dt; the normal numbers are the ziggurat's
    (:func:`granmix.dsmc._kernels.fill_normals`) of stream ``key_wall``, one number per
    velocity component, number a d + k for component k of particle a (``normals``: scratch
    space of at least N d doubles); ``heat[i]`` += the kinetic energy the kicks gave to
    species i. ``rng_state`` entries 0, 1, 3, 4 (and 5 with kicks) advance (in place).

    Candidate times: the waiting times Exp(1)/R of a cell are drawn as -log(u)/R, their sum
    since the last change of R as -log(prod u)/R: the clock passes the end of the phase when
    the running product falls below exp(-(t_end - t) R) (capped at e^-700, then the time is
    checked with the logarithm), so a logarithm is needed only when R changes (a speed bound
    raised). The uniform that picks the class also gives the acceptance uniform (its residual
    within the class's share of R); one 64-bit draw gives both particle indices (32 bits
    each, ``(u32 * count) >> 32``).
    """
    ncls = cls_i.shape[0]
    FA, FB, HEAT = class_factors(masses, cls_i, cls_j, cls_alpha)
    key1 = rng_state[0]
    key2 = rng_state[1]
    n1 = rng_state[3]
    n2 = rng_state[4]
    kicking = normals.shape[0] > 0
    if kicking:
        nk = V.shape[0] * d
        rng_state[5] = fill_normals(rng_state[2], rng_state[5],
                                    rng_state[5] + np.uint64((nk + 1) // 2), normals[:nk])
    sk = np.sqrt(kick_variance)
    phases = 2 if kicking else 1
    tend = dt / phases
    g = np.empty(3)
    J = np.empty(3)
    vm = np.zeros(2)
    cnt = np.zeros(2, dtype=np.int64)
    beg = np.zeros(2, dtype=np.int64)
    W = np.zeros(ncls)
    ncell = start.shape[1] - 1
    ncoll = 0
    ncand = 0
    for cell in range(ncell):
        for i in range(2):
            beg[i] = start[i, cell]
            cnt[i] = start[i, cell + 1] - beg[i]
            vm[i] = np.sqrt(top[i, cell]) * (1.0 + 1e-12)
        for phase in range(phases):
            if phase == 1:  # the kicks of the cell's particles, and their speed bounds anew
                for i in range(2):
                    lo = beg[i]
                    hi = lo + cnt[i]
                    if d == 3:
                        e, w2max = _kick(V, normals, lo, hi, sk[i], 3)
                    elif d == 2:
                        e, w2max = _kick(V, normals, lo, hi, sk[i], 2)
                    else:
                        e, w2max = _kick(V, normals, lo, hi, sk[i], d)
                    heat[i] += 0.5 * masses[i] * e
                    vm[i] = np.sqrt(w2max) * (1.0 + 1e-12)
            R = _class_weights(cls_i, cls_j, cls_k, cnt, vm, W)
            if R <= 0.0:
                continue
            t = 0.0
            prod = 1.0
            thr = np.exp(-min(tend * R, 700.0))
            while True:
                prod *= _uniform_pos(key1, n1)
                n1 += _ONE
                if prod < thr:
                    tc = t - np.log(prod) / R
                    if tc > tend:
                        break
                    t = tc
                    prod = 1.0
                    thr = np.exp(-min((tend - t) * R, 700.0))
                ncand += 1
                x = _uniform(key1, n1) * R
                n1 += _ONE
                c = 0
                low = 0.0
                acc = W[0]
                while x >= acc and c < ncls - 1:
                    c += 1
                    low = acc
                    acc += W[c]
                if W[c] <= 0.0:
                    continue  # rounding at the top of the last class
                i = cls_i[c]
                j = cls_j[c]
                r = _mix(key1, n1)
                n1 += _ONE
                pa = np.int64(((r >> _S32) * np.uint64(cnt[i])) >> _S32)
                if i == j:
                    pb = np.int64(((r & _MASK32) * np.uint64(cnt[i] - 1)) >> _S32)
                    pb += pb >= pa
                else:
                    pb = np.int64(((r & _MASK32) * np.uint64(cnt[j])) >> _S32)
                a = beg[i] + pa
                b = beg[j] + pb
                g2 = 0.0
                for m in range(d):
                    g[m] = V[a, m] - V[b, m]
                    g2 += g[m] * g[m]
                ub = min((x - low) / W[c], 1.0) * (vm[i] + vm[j])
                if ub * ub >= g2:
                    continue
                # accepted: rule (2.3) with the impact direction of the homogeneous kernel
                n2 = _impulse(d, g, np.sqrt(g2), key2, n2, J)
                wa = 0.0
                wb = 0.0
                a2 = 0.0
                for m in range(d):
                    V[a, m] -= FA[c] * J[m]
                    V[b, m] += FB[c] * J[m]
                    wa += V[a, m] * V[a, m]
                    wb += V[b, m] * V[b, m]
                    a2 += J[m] * J[m]
                loss[c] += 0.5 * HEAT[c] * a2
                ncoll += 1
                raised = False
                if wa > vm[i] * vm[i]:
                    vm[i] = np.sqrt(wa) * (1.0 + 1e-12)
                    raised = True
                if wb > vm[j] * vm[j]:
                    vm[j] = np.sqrt(wb) * (1.0 + 1e-12)
                    raised = True
                if raised:  # R changes: the clock is read at this candidate
                    t -= np.log(prod) / R
                    prod = 1.0
                    R = _class_weights(cls_i, cls_j, cls_k, cnt, vm, W)
                    thr = np.exp(-min((tend - t) * R, 700.0))
    rng_state[3] = n1
    rng_state[4] = n2
    counts[0] += ncoll
    counts[1] += ncand


@njit(cache=True)
def sample_bins(Z, V, d, off, dzb, nbins, sums):
    """Add one sample of every particle to the per-bin, per-species sums (in place):
    ``sums[b, i]`` += (1, v_z, v_z^2, v^2, v^2 v_z) over the particles of species i with
    floor(z/dzb) = b (the last bin takes z = H).

    The particles are sorted by cell (:func:`sort_into_cells`), so consecutive ones mostly
    share a bin: the five sums are kept in registers while the bin stays the same and added
    to ``sums`` when it changes (twice as fast as adding every particle to memory)."""
    for i in range(off.shape[0] - 1):
        if d == 3:
            _sample_species(Z, V, off[i], off[i + 1], i, dzb, nbins, sums, 3)
        elif d == 2:
            _sample_species(Z, V, off[i], off[i + 1], i, dzb, nbins, sums, 2)
        else:
            _sample_species(Z, V, off[i], off[i + 1], i, dzb, nbins, sums, d)


@njit(inline="always")
def _sample_species(Z, V, lo, end, i, dzb, nbins, sums, D):
    """:func:`sample_bins` for the particles ``lo <= a < end`` of species i, D velocity
    components (a constant where the caller can give one)."""
    inv = 1.0 / dzb
    cur = -1
    c0 = c1 = c2 = c3 = c4 = 0.0
    for a in range(lo, end + 1):  # a = end: the last run's sums are added
        b = min(np.int64(Z[a] * inv), nbins - 1) if a < end else -1
        if b != cur:
            if cur >= 0:
                sums[cur, i, COUNT] += c0
                sums[cur, i, VZ] += c1
                sums[cur, i, VZ2] += c2
                sums[cur, i, V2] += c3
                sums[cur, i, V2VZ] += c4
            if b < 0:
                break
            cur = b
            c0 = c1 = c2 = c3 = c4 = 0.0
        vz = V[a, 0]
        v2 = vz * vz
        for m in range(1, D):
            v2 += V[a, m] * V[a, m]
        c0 += 1.0
        c1 += vz
        c2 += vz * vz
        c3 += v2
        c4 += v2 * vz
