r"""Compiled kernels of the homogeneous DSMC (with ``_slab_kernels``, which shares their
collision rule, the only modules of granmix that import numba).

An internal module: the plain Python API around it is :mod:`granmix.dsmc.run`. Only
``benchmarks/dsmc.py`` imports it from outside the package, because it measures these kernels
(and their memory floor, with :func:`uniform` and :func:`prefetch`).

Storage layout
--------------
All particles live in one C-contiguous ``float64`` array ``P`` of shape ``(N, 8)``: one
64-byte row (one cache line) per particle, so a candidate pair touches exactly two cache
lines and an accepted collision touches no other particle data (but for the rare compaction
of a fast list)::

    P[a, 0:d]      velocity w_a (simulation units, see below)
    P[a, d:2d]     position r_a at the time of its last velocity change (displacement since
                   the start of the current measurement block)
    P[a, 2d]       simulation time tau of that last velocity change
    P[a, 7]        tier: -1 (slow) or the particle's slot in the fast list (see below)

The rows must start on 64-byte boundaries (``run.particle_rows`` allocates them so); numpy's
own 16-byte alignment would make every row straddle two cache lines.

Species are stored contiguously: particles ``off[i] <= a < off[i+1]`` belong to species i
(0-based here; species 1 and 2 of the paper are i = 0, 1).

Clock and units
---------------
Hard spheres have no intrinsic time scale: multiplying all velocities by lambda and dividing
the clock by lambda is an exact change of units. The kernels therefore work with velocities w
that are periodically rescaled to keep the thermal speed of order one, a simulation clock tau
with d r = w d tau (positions stay in physical length units), and the reduced time

.. math:: s = \int \nu_0(t)\,dt = \int \nu_0(T_w)\,d\tau ,

where nu_0 is eq. (3.24) evaluated with the *simulation* temperature T_w; nu_0 d t is
invariant under the change of units. s is accumulated exactly, event by event:
nu_0(T_w) = s_coeff * sqrt(kin) is constant between collisions (kin = sum m w^2 over the
particles that define the temperature).

Collision process (exact, no time step)
---------------------------------------
The pair (a, b) of species (i, j) collides at rate k_ij |g_ab| (eq. 2.2 integrated over the
hemisphere sigma.g > 0: the factor beta_d = pi^{(d-1)/2}/Gamma((d+1)/2) is in k_ij). The
kernel simulates this Markov jump process by thinning a Poisson clock whose pair rates
k_ij (B_a + B_b) bound the true ones, |g| <= |w_a| + |w_b| <= B_a + B_b, with the two-tier
speed bound

.. math:: B_a = v^{cut}_i + [\,|w_a| > v^{cut}_i\,]\; v^{max}_i ,

v^max_i a bound of every speed of species i (raised at once when a post-collisional speed
exceeds it) and v^cut_i a threshold of about 3.5 r.m.s. velocity components (an input: any
value gives the same process, it only sets the cost). Particles above the threshold
("fast", about 1 %) are listed per species; the pair majorant summed over the pairs of
each class c splits into cells that are cheap to sample (:func:`_cell_table`): a slow cell
(a, b uniform in their species, weight K_c (v^cut_i + v^cut_j), K_c = k_c x number of pairs)
and fast cells (one end drawn from the F_i slots of a fast list, the other uniform). A
candidate is a cell chosen with probability proportional to its weight, its two particles,
and acceptance with probability |g|/(B_a + B_b) (the residual of the cell-choice uniform is
the acceptance uniform); a candidate on an empty slot of a list, or on a stale one (a
particle that has slowed down only marks its row; the list is compacted when full), is
rejected. Each pair is therefore proposed at rate k_ij (B_a + B_b) exactly, and about 3
candidates are needed per collision against 5.5 with the single bound v^max_i + v^max_j.

The total rate R changes only at accepted collisions, so the time to the next *accepted*
collision is the sum of Exp(1)/R over the candidates since the previous one; it is drawn as
-log(prod u)/R, one uniform per candidate and one logarithm per collision. Stopping at
``s_target`` discards the pending event (memoryless, hence exact).

The impact direction is drawn from the exact density proportional to (sigma.g)
Theta(sigma.g) (see :func:`_impulse`) and the velocities change by the collision rule (2.3)
(post-collisional form):

.. math:: w_a \to w_a - \mu_{ji}(1+\alpha_{ij})(\hat\sigma\cdot g)\hat\sigma,\qquad
          w_b \to w_b + \mu_{ij}(1+\alpha_{ij})(\hat\sigma\cdot g)\hat\sigma .

For the paper's tracer scheme (Sec. 4) the class (1,2) has ``update_b = 0``: only the tracer
velocity changes. Before a velocity changes, the particle's position is streamed to the
current time: r += w (tau - tau_last); tau_last = tau. No other particle is touched.

Random numbers
--------------
Randomness is counter based: draw n of stream ``key`` is SplitMix64(key + n * golden gamma)
(Steele, Lea & Flood 2014, the generator of Java's SplittableRandom; 53-bit uniforms).
Candidate t uses draws 4t .. 4t+3 of stream ``key1`` (cell and acceptance, a, b, time);
impact directions use stream ``key2`` sequentially. The whole state is ``rng_state = [key1,
key2, t, n2]`` (uint64), so the same seed gives the same numbers, a compiled call and
``NUMBA_DISABLE_JIT=1`` agree, and a checkpoint stores four integers.

Batches (memory-level parallelism without changing a result)
------------------------------------------------------------
Because candidate t's draws are known in advance, :func:`collide_until` handles BATCH = 64
candidates at a time. Phase A maps every candidate of the batch as a slow-cell candidate
(the cell search, a and b are pure functions of the draws and of the cell table) and issues
software prefetches of its two rows, so the ~130 independent cache misses overlap instead of
being paid one after the other. Phase B evaluates the acceptance test of these candidates.
Phase C walks through the batch in order. A candidate is *clean* if its cell is a slow one
and neither of its rows has changed since the batch began: every velocity change stamps the
row with the current time (column 2d), so "clean" is ``P[a, 2d] < tau_0 and P[b, 2d] <
tau_0`` with tau_0 the time at the start of the batch (a row stamped exactly at tau_0 counts
as changed: conservative). For a clean candidate phase B's verdict is the verdict the
one-at-a-time process would reach now; every other candidate (fast cells, rows changed by an
earlier collision of the batch) is evaluated again from its draws with the current lists and
rows. A change of the cell table (a raised speed bound or a grown fast list, rare after the
start) ends the batch and the next one starts at the next candidate. Hence the process, the
draws consumed and the result are those of the one-at-a-time kernel bit for bit
(``tests/dsmc/test_kernels.py``; ``benchmarks/dsmc.py --check`` compares with the previous
one-at-a-time kernel, that of git revision d176ad8, which the benchmark loads from git). The
cell choice is branch free (a mispredicted jump per candidate cost more than the whole
mapping).
"""

from __future__ import annotations

from ..io import use_writable_numba_cache

use_writable_numba_cache(__file__)

import numpy as np  # noqa: E402  (numba reads NUMBA_CACHE_DIR when it is imported)
from numba import config, njit  # noqa: E402

#: recorded with every DSMC result: 1 one candidate at a time, 2 batched candidates,
#: 3 batched candidates with the renormalizing sample pass (same collision process throughout)
KERNEL_VERSION = 3

ROW = 8  # doubles per particle row (one 64-byte cache line); supports d <= 3

# indices into the ``clock`` state array
TAU, S, KIN = 0, 1, 2

_M64 = (1 << 64) - 1
# uint64 constants for counter arithmetic (mixing uint64 and int64 in numba gives float64)
_ONE, _TWO, _THREE, _FOUR = (np.uint64(v) for v in range(1, 5))
_U53 = 2.0 ** -53
_GAMMA_I, _MIX1_I, _MIX2_I = 0x9E3779B97F4A7C15, 0xBF58476D1CE4E5B9, 0x94D049BB133111EB

if config.DISABLE_JIT:  # plain Python integers (numpy uint64 scalars warn on wrap-around)
    def _mix(key, n):
        z = (int(key) + int(n) * _GAMMA_I) & _M64
        z = ((z ^ (z >> 30)) * _MIX1_I) & _M64
        z = ((z ^ (z >> 27)) * _MIX2_I) & _M64
        return z ^ (z >> 31)

    def _uniform(key, n):
        """Draw n of stream key, uniform on [0, 1)."""
        return float(_mix(key, n) >> 11) * _U53

    def _uniform_pos(key, n):
        """Draw n of stream key, uniform on (0, 1]."""
        return float((_mix(key, n) >> 11) + 1) * _U53

    def _prefetch(P, a):
        pass
else:
    from llvmlite import ir
    from numba import types
    from numba.core import cgutils
    from numba.extending import intrinsic

    _GAMMA = np.uint64(_GAMMA_I)
    _MIX1 = np.uint64(_MIX1_I)
    _MIX2 = np.uint64(_MIX2_I)
    _S30, _S27, _S31, _S11 = np.uint64(30), np.uint64(27), np.uint64(31), np.uint64(11)

    @njit(inline="always")
    def _mix(key, n):
        z = key + n * _GAMMA
        z = (z ^ (z >> _S30)) * _MIX1
        z = (z ^ (z >> _S27)) * _MIX2
        return z ^ (z >> _S31)

    @njit(inline="always")
    def _uniform(key, n):
        return np.float64(_mix(key, n) >> _S11) * _U53

    @njit(inline="always")
    def _uniform_pos(key, n):
        return np.float64((_mix(key, n) >> _S11) + _ONE) * _U53

    @intrinsic
    def _prefetch(typingctx, arr, row):
        """Software prefetch of the cache line holding arr[row, 0] (a hint; no effect on
        results)."""
        sig = types.void(arr, row)

        def codegen(context, builder, signature, args):
            aryty, rowty = signature.args
            ary = context.make_array(aryty)(context, builder, args[0])
            idx = context.cast(builder, args[1], rowty, types.intp)
            zero = context.get_constant(types.intp, 0)
            ptr = cgutils.get_item_pointer(context, builder, aryty, ary, [idx, zero],
                                           wraparound=False)
            i8p = ir.IntType(8).as_pointer()
            i32 = ir.IntType(32)
            fnty = ir.FunctionType(ir.VoidType(), [i8p, i32, i32, i32])
            fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.prefetch.p0i8")
            builder.call(fn, [builder.bitcast(ptr, i8p), ir.Constant(i32, 0),
                              ir.Constant(i32, 3), ir.Constant(i32, 1)])
            return context.get_dummy_value()

        return sig, codegen

def _ziggurat_tables(layers: int = 256) -> tuple[float, np.ndarray, np.ndarray]:
    """Layer edges of the ziggurat for f(x) = exp(-x^2/2) (Marsaglia and Tsang, J. Stat.
    Softw. 5(8), 2000): ``layers`` strips of equal area v; strip 0 is the rectangle
    [0, r] x [0, f(r)] with the tail beyond r, strip k >= 1 the rectangle [0, X_k] x
    [f(X_k), f(X_{k+1})], X_1 = r, X_layers = 0. r is solved here (brentq) so that the top
    strip's area equals v to rounding, not copied from a table; X_0 = v/f(r) is the base
    strip's virtual width. Returns (r, X, F) with F_k = f(X_k) (F_0 = f(r), unused)."""
    from math import erfc, exp, log, pi, sqrt

    from scipy.optimize import brentq

    def f(x):
        return exp(-0.5 * x * x)

    def edges(r):
        v = r * f(r) + sqrt(pi / 2) * erfc(r / sqrt(2))
        x = [v / f(r), r]
        for _ in range(layers - 2):
            y = f(x[-1]) + v / x[-1] if x[-1] > 0 else 1.0
            x.append(sqrt(-2.0 * log(y)) if y < 1.0 else 0.0)
        return v, x

    def top_mismatch(r):
        v, x = edges(r)
        return x[-1] * (1.0 - f(x[-1])) - v if x[-1] > 0 else -v

    r = brentq(top_mismatch, 3.0, 4.5, xtol=1e-15, rtol=1e-15)
    _, x = edges(r)
    X = np.array(x + [0.0])
    F = np.array([f(r)] + [f(t) for t in X[1:]])
    return r, X, F


#: the ziggurat of :func:`_normal` (256 strips), with X_{k+1}/X_k (0 for the top strip): an
#: abscissa U X_k is inside strip k's inner rectangle when U < X_{k+1}/X_k
_ZIG_R, _ZIG_X, _ZIG_F = _ziggurat_tables()
_ZIG_RATIO = np.append(_ZIG_X[1:] / _ZIG_X[:-1], 0.0)
# plain integers without the JIT (numpy uint64 scalars warn on wrap-around), uint64 with it
_MASK8, _S8, _S9, _S11N, _S32N, _MASK32N = (
    (255, 8, 9, 11, 32, 0xFFFFFFFF) if config.DISABLE_JIT
    else (np.uint64(255), np.uint64(8), np.uint64(9), np.uint64(11), np.uint64(32),
          np.uint64(0xFFFFFFFF)))
_U23 = 2.0 ** -23


@njit(cache=True, inline="always")
def _ziggurat_try(key, k, x, negative, n):
    """One ziggurat try with abscissa x in strip k: accepted at once inside the strip's inner
    rectangle; outside it, the tail beyond r for k = 0 (Marsaglia's exponential rejection,
    two draws per try) or else the wedge test (one draw). Returns (accepted, number, next
    unused draw)."""
    if x < _ZIG_X[k + 1]:
        return True, (-x if negative else x), n
    if k == 0:
        while True:
            e = -np.log(_uniform_pos(key, n)) / _ZIG_R
            w = -np.log(_uniform_pos(key, n + _ONE))
            n += _TWO
            if 2.0 * w > e * e:
                x = _ZIG_R + e
                return True, (-x if negative else x), n
    y = _ZIG_F[k] + _uniform(key, n) * (_ZIG_F[k + 1] - _ZIG_F[k])
    n += _ONE
    if y < np.exp(-0.5 * x * x):
        return True, (-x if negative else x), n
    return False, 0.0, n


@njit(cache=True)
def _normal_slot(key, slot, n):
    """A standard normal number from stream ``key``: draw ``slot`` first, further draws (rarely
    needed) from draw n on; returns the number and the next unused draw of the second run.
    The ziggurat of Marsaglia and Tsang (:func:`_ziggurat_tables`; exact): one 64-bit draw
    gives the strip (bits 0-7), the sign (bit 8) and the abscissa (bits 11-63); about 99 % of
    the numbers need nothing else, a wedge one uniform more, the tail beyond r (Marsaglia's
    exponential rejection) two per try. A caller that draws many numbers gives each its own
    slot (n + j, with the second run after the last slot): the slots are then independent of
    each other's rejections, and the hashing of consecutive numbers overlaps in the CPU (4-5
    times faster than one counter advanced draw by draw)."""
    u = _mix(key, slot)
    while True:
        k = np.int64(u & _MASK8)  # not int(): numba makes that 5 times slower
        negative = ((u >> _S8) & _ONE) != 0
        x = np.float64(np.int64(u >> _S11N)) * _U53 * _ZIG_X[k]
        ok, z, n = _ziggurat_try(key, k, x, negative, n)
        if ok:
            return z, n
        u = _mix(key, n)
        n += _ONE


@njit(cache=True)
def _normal(key, n):
    """A standard normal number from draws n, n + 1, ... of stream ``key`` and the next unused
    draw (:func:`_normal_slot` with slot n)."""
    return _normal_slot(key, n, n + _ONE)


@njit(cache=True)
def _normal_half(key, slot, high, n):
    """A standard normal number whose first ziggurat try is the low (``high`` = 0) or high 32
    bits of draw ``slot`` of stream ``key``: strip (bits 0-7 of the half), sign (bit 8),
    abscissa (bits 9-31, 23 bits); a rejected first try goes on with :func:`_normal` from
    draw n (full 64-bit tries). Returns the number and the next unused draw of the second
    run. The numbers of :func:`fill_normals`."""
    u = _mix(key, slot)
    w = (u >> _S32N) if high else (u & _MASK32N)
    k = np.int64(w & _MASK8)
    negative = ((w >> _S8) & _ONE) != 0
    x = np.float64(np.int64(w >> _S9)) * _U23 * _ZIG_X[k]
    ok, z, n = _ziggurat_try(key, k, x, negative, n)
    return (z, n) if ok else _normal(key, n)


@njit(inline="always")
def _first_try32(w):
    """The first ziggurat try of a 32-bit half w (:func:`_normal_half`) without a branch: the
    number, or it plus 1e300 when the try falls outside the strip's inner rectangle."""
    k = w & 255
    c = np.float64(w >> 9) * _U23
    sign = 1.0 - 2.0 * np.float64((w >> 8) & 1)
    return sign * c * _ZIG_X[k] + (c >= _ZIG_RATIO[k]) * 1e300


@njit(cache=True)
def _first_tries(key, slot, out):
    """The first pass of :func:`fill_normals` (its own function: in one function with the
    second pass, numba's loop was not vectorized and ran 5 times slower)."""
    m = out.shape[0]
    half = (m + 1) // 2
    for j in range(m // 2):
        u = _mix(key, slot + np.uint64(j))
        out[j] = _first_try32(np.int64(u & _MASK32N))
        out[half + j] = _first_try32(np.int64(u >> _S32N))
    if m % 2 == 1:  # the last low half, whose high half is not used
        out[half - 1] = _first_try32(np.int64(_mix(key, slot + np.uint64(half - 1)) & _MASK32N))


@njit(cache=True)
def fill_normals(key, slot, n, out):
    """Fill ``out`` (m numbers) with standard normal numbers: with h = ceil(m/2), number j < h
    is the one of the low 32 bits of draw ``slot + j``, number h + j that of its high 32 bits
    (:func:`_normal_half`, the same numbers), the rare second tries from draw n on; returns
    the next unused draw of those (the slots are ``slot .. slot + h - 1``).

    Two passes: the first evaluates every number's first try without a branch (a rejected one
    is marked by adding 1e300; the numbers are below 4 in size), so the compiler vectorizes
    it; the second redoes the ~1.5 % marked ones with :func:`_normal_half`. About 3 ns per
    number on the development VM (4 with a 64-bit draw per number, 8-10 one by one)."""
    _first_tries(key, slot, out)
    half = (out.shape[0] + 1) // 2
    for j in range(out.shape[0]):
        if out[j] > 1e299:
            high = j >= half
            out[j], n = _normal_half(key, slot + np.uint64(j - half if high else j), high, n)
    return n


#: the counter-based generator and the prefetch hint under public names, for the memory-floor
#: measurement of ``benchmarks/dsmc.py``, and the ziggurat's one-number form for the tests
#: (the kernels call the private names)
uniform = _uniform
prefetch = _prefetch
normal_slot = _normal_slot
normal_half = _normal_half


@njit(cache=True, inline="always")
def _impulse(d, g, gg, key, n, out):
    """Write J = (sigma.g) sigma into ``out``, sigma drawn with density ~ (sigma.g)Theta(sigma.g).

    Uses draws n, n+1, ... of stream ``key`` and returns the next unused counter.
    d = 2: sin(theta) = 2u - 1 is the exact inverse CDF of the density cos(theta)/2 on
    (-pi/2, pi/2); sigma = cos(theta) g_hat + sin(theta) g_perp.
    d = 3: Lambert's construction: if n is uniform on the unit sphere, the direction of
    g_hat + n has density cos(theta)/pi on the hemisphere around g_hat. n is drawn by
    Marsaglia's rejection method (two uniforms per try, acceptance pi/4).
    """
    if d == 2:
        st = 2.0 * _uniform(key, n) - 1.0
        n += _ONE
        ct = np.sqrt(1.0 - st * st)
        gx = g[0] / gg
        gy = g[1] / gg
        sx = ct * gx - st * gy
        sy = ct * gy + st * gx
        a = gg * ct
        out[0] = a * sx
        out[1] = a * sy
    else:
        while True:
            x = 2.0 * _uniform(key, n) - 1.0
            n += _ONE
            y = 2.0 * _uniform(key, n) - 1.0
            n += _ONE
            q = x * x + y * y
            if q < 1.0:
                f = 2.0 * np.sqrt(1.0 - q)
                n0 = f * x
                n1 = f * y
                n2 = 1.0 - 2.0 * q
                s0 = g[0] / gg + n0
                s1 = g[1] / gg + n1
                s2 = g[2] / gg + n2
                ss = s0 * s0 + s1 * s1 + s2 * s2
                if ss > 1e-300:
                    break
        a = (s0 * g[0] + s1 * g[1] + s2 * g[2]) / ss
        out[0] = a * s0
        out[1] = a * s1
        out[2] = a * s2
    return n


@njit(cache=True, inline="always")
def collision_factors(mi, mj, alpha):
    r"""Factors of the collision rule (2.3) for a pair of masses (m_i, m_j) and alpha_ij.

    Returns (f_a, f_b, h) = (mu_ji (1 + alpha), mu_ij (1 + alpha),
    (1 - alpha^2) m_i m_j/(m_i + m_j)), mu_ij = m_i/(m_i + m_j): with J = (sigma.g) sigma from
    :func:`_impulse` the post-collisional velocities are w_a - f_a J and w_b + f_b J, and the
    energy sum m_a w_a^2 + m_b w_b^2 falls by h |J|^2. The one statement of the rule that the
    homogeneous kernel (:func:`collide_until`) and the slab kernel
    (:func:`granmix.dsmc._slab_kernels.collide_cells`) share.
    """
    one_alpha = 1.0 + alpha
    return (one_alpha * mj / (mi + mj), one_alpha * mi / (mi + mj),
            (1.0 - alpha * alpha) * mi * mj / (mi + mj))


@njit(cache=True)
def class_factors(masses, cls_i, cls_j, cls_alpha):
    """:func:`collision_factors` of every collision class: arrays (f_a, f_b, h) by class."""
    ncls = cls_i.shape[0]
    FA = np.empty(ncls)
    FB = np.empty(ncls)
    HEAT = np.empty(ncls)
    for c in range(ncls):
        FA[c], FB[c], HEAT[c] = collision_factors(masses[cls_i[c]], masses[cls_j[c]],
                                                  cls_alpha[c])
    return FA, FB, HEAT


TIER = ROW - 1  # column holding the tier: -1 (slow) or the slot in the fast list


NCELL = 9  # at most 3 candidate cells per collision class, 3 classes


@njit(cache=True)
def _cell_table(cls_i, cls_j, cls_K, off, vmax, vcut, cap, LOW, CUM, INVW, CI, CJ, CC, CK):
    """Majorant rates of the candidate cells, as a table for :func:`_pick`; returns R.

    B_a = v^cut_i + [a fast] v^max_i bounds |w_a|, and the majorant of a pair of class c is
    k_c (B_a + B_b) (|g| <= |w_a| + |w_b|). Summed over the pairs (K_c = k_c x pairs) this
    gives up to three cells per class:

    * slow (kind 0), weight K_c (v^cut_i + v^cut_j): a and b uniform in their species;
    * fast-a (kind 1), K_c (F_i/n_i) v^max_i (times 2 for i == j: the cell carries both
      ends): a from one of the F_i slots of the fast list of species i, b uniform;
    * fast-b (kind 2, i != j only), K_c (F_j/n_j) v^max_j: b from the fast list of j.

    A candidate on an empty or stale slot is rejected, so each fast particle is proposed at
    rate k_c v^max_i per partner whatever the occupation of the list: the table changes only
    when a capacity F_i grows or a bound v^max_i is raised. Cells of zero weight are left
    out; unused entries have CUM = inf, so the search of :func:`_pick` never selects them
    (nor passes the last cell through round-off).
    """
    R = 0.0
    m = 0
    for c in range(cls_i.shape[0]):
        i = cls_i[c]
        j = cls_j[c]
        for kind in range(3):
            if kind == 0:
                w = cls_K[c] * (vcut[i] + vcut[j])
            elif kind == 1:
                ni = off[i + 1] - off[i]
                w = cls_K[c] * (cap[i] / ni) * vmax[i] if ni > 0 else 0.0
                if i == j:
                    w *= 2.0
            else:
                nj = off[j + 1] - off[j]
                w = cls_K[c] * (cap[j] / nj) * vmax[j] if (nj > 0 and i != j) else 0.0
            if w > 0.0:
                LOW[m] = R
                R += w
                CUM[m] = R
                INVW[m] = 1.0 / w
                CI[m] = i
                CJ[m] = j
                CC[m] = c
                CK[m] = kind
                m += 1
    for q in range(max(m - 1, 0), NCELL):  # x = u R < R: the last cell needs no upper end
        CUM[q] = np.inf
    for q in range(m, NCELL):  # never selected; defined for :func:`_cell_geometry`
        LOW[q] = R
        INVW[q] = 0.0
        CI[q] = 0
        CJ[q] = 0
        CC[q] = 0
        CK[q] = 0
    return R


@njit(cache=True)
def _cell_geometry(CI, CJ, CK, off, vcut, vmax, GI, GF, GS):
    """Per-cell constants of the batched kernel (one table lookup instead of chains of them).

    GI[k] = (off_i, off_j); GF[k] = (n_i, n_i - 1, n_j, v^cut_i + v^cut_j, v^max_i, v^max_j)
    as floats (exact: the products u n are the same numbers as with integer n);
    GS[k] = (i == j, slow cell). Rebuilt with the cell table.
    """
    for k in range(NCELL):
        i = CI[k]
        j = CJ[k]
        ni = off[i + 1] - off[i]
        GI[k, 0] = off[i]
        GI[k, 1] = off[j]
        GF[k, 0] = ni
        GF[k, 1] = ni - 1
        GF[k, 2] = off[j + 1] - off[j]
        GF[k, 3] = vcut[i] + vcut[j]
        GF[k, 4] = vmax[i]
        GF[k, 5] = vmax[j]
        GS[k, 0] = i == j
        GS[k, 1] = CK[k] == 0


@njit(inline="always")
def _pick(u1, u2, u3, R, LOW, CUM, INVW, CI, CJ, CK, off, fast, nlist, cap):
    """Map the draws (u1, u2, u3) of a candidate to (cell, a, b, sa, sb, ok, acceptance u).

    Branch-free (selects instead of jumps: the cell is a random choice the CPU cannot
    predict). sa (sb) is the fast-list slot a (b) was drawn from, -1 if drawn uniformly from
    its species; ok = 0 for a slot beyond the end of the list. A slot entry is valid only if
    the particle's TIER column still holds the slot (checked by the caller, which reads the
    row anyway).
    """
    x = u1 * R
    k = 0
    for q in range(NCELL - 1):
        k += x >= CUM[q]
    u_acc = min((x - LOW[k]) * INVW[k], 1.0)
    i = CI[k]
    j = CJ[k]
    kind = CK[k]
    ni = off[i + 1] - off[i]
    nj = off[j + 1] - off[j]
    # a: uniform in species i, or slot sa of the fast list of i
    sa = int(u2 * cap[i])
    af = np.int64(fast[off[i] + min(sa, max(nlist[i] - 1, 0))])
    a = af if kind == 1 else off[i] + int(u2 * ni)
    ok_a = sa < nlist[i]
    sa = sa if kind == 1 else -1
    # b: uniform among the other particles of i (i == j), uniform in j, or slot sb of j
    bi = off[i] + int(u3 * (ni - 1))
    bi += bi >= a
    sb = int(u3 * cap[j])
    bf = np.int64(fast[off[j] + min(sb, max(nlist[j] - 1, 0))])
    ok_b = sb < nlist[j]
    b = bi if i == j else (bf if kind == 2 else off[j] + int(u3 * nj))
    sb = sb if kind == 2 else -1
    ok = (ok_a or kind != 1) and (ok_b or kind != 2)
    return k, a, b, sa, sb, ok, u_acc


@njit(cache=True)
def build_tiers(P, d, off, vcut, fast, nlist):
    """Sort every particle into its tier: fast if |w| > v^cut of its species, else slow.

    Fast particles of species i fill ``fast[off[i]:off[i] + nlist[i]]`` in index order and
    carry their slot in column ``TIER``; slow particles carry -1 there (written only where
    it changes).
    """
    for i in range(off.shape[0] - 1):
        nf = 0
        cut2 = vcut[i] * vcut[i]
        for a in range(off[i], off[i + 1]):
            w2 = 0.0
            for k in range(d):
                w2 += P[a, k] * P[a, k]
            if w2 > cut2:
                fast[off[i] + nf] = a
                P[a, TIER] = nf
                nf += 1
            elif P[a, TIER] != -1.0:
                P[a, TIER] = -1.0
        nlist[i] = nf


@njit(cache=True)
def _compact(P, off, i, fast, nlist):
    """Drop the stale entries of the fast list of species i (keeps the order)."""
    n = 0
    for q in range(nlist[i]):
        a = fast[off[i] + q]
        if P[a, TIER] == q:
            fast[off[i] + n] = a
            P[a, TIER] = n
            n += 1
    nlist[i] = n


@njit(cache=True)
def _tiers_and_cells(P, d, off, cls_i, cls_j, cls_K, vmax, vcut):
    """Start of a kernel call: fast lists (:func:`build_tiers`) with capacities F_i = 1.5 x
    occupation + 16, and the cell table (:func:`_cell_table`).

    Returns (fast, nlist, cap, LOW, CUM, INVW, CI, CJ, CC, CK, R).
    """
    nsp = off.shape[0] - 1
    fast = np.zeros(P.shape[0], dtype=np.int32)
    nlist = np.zeros(nsp, dtype=np.int64)
    build_tiers(P, d, off, vcut, fast, nlist)
    cap = np.empty(nsp, dtype=np.int64)
    for i in range(nsp):
        cap[i] = min(off[i + 1] - off[i], nlist[i] + nlist[i] // 2 + 16)
    LOW = np.empty(NCELL)
    CUM = np.empty(NCELL)
    INVW = np.empty(NCELL)
    CI = np.empty(NCELL, dtype=np.int64)
    CJ = np.empty(NCELL, dtype=np.int64)
    CC = np.empty(NCELL, dtype=np.int64)
    CK = np.empty(NCELL, dtype=np.int64)
    R = _cell_table(cls_i, cls_j, cls_K, off, vmax, vcut, cap, LOW, CUM, INVW, CI, CJ, CC, CK)
    return fast, nlist, cap, LOW, CUM, INVW, CI, CJ, CC, CK, R


# candidates mapped, prefetched and pre-evaluated together (see collide_until): 64 measured
# 3-5 % faster than 128 or 256 at N = 4e6, 10 % faster than 512 (AMD EPYC, 32 KB L1d)
BATCH = 64


# error_model="numpy": no zero-divisor checks on the divisions (none can be zero here); the
# results are the same numbers, 2-3 % faster
@njit(cache=True, error_model="numpy")
def collide_until(P, d, off, masses, cls_i, cls_j, cls_K, cls_alpha, cls_update_b,
                  cls_heat, vmax, vcut, clock, s_coeff, s_target, max_collisions, rng_state,
                  counts):
    """Run the exact collision process until s reaches ``s_target`` or ``max_collisions`` occur.

    Parameters (arrays are modified in place)
    ----------
    P : (N, 8) float64, particle rows (see module docstring), 64-byte aligned.
    d : dimension (2 or 3).  off : (nspecies+1,) int64 species offsets.
    masses : (nspecies,) float64.
    cls_i, cls_j : (C,) int64 species of the two partners of each collision class.
    cls_K : (C,) float64 rate constant times number of pairs, K_c = k_c P_c.
    cls_alpha : (C,) float64 restitution coefficient alpha_ij of the class.
    cls_update_b : (C,) int64, 0 in the tracer scheme's (1,2) class (partner b unchanged).
    cls_heat : (C,) int64, 1 if the class changes ``kin`` (the temperature-defining energy).
    vmax : (nspecies,) float64 speed bounds (raised in place when exceeded).
    vcut : (nspecies,) float64 tier thresholds v^cut_i >= 0. Every value gives the same
        process; it only sets the number of candidates per collision.
    clock : [tau, s, kin] (in place).  s_coeff : nu_0 = s_coeff * sqrt(kin).
    rng_state : uint64 [key1, key2, t, n2] (in place; see the module docstring).
    counts : int64[2] incremented by (collisions, candidates).

    Candidates are processed in batches of ``BATCH`` (module docstring, "Batches"): phase A
    maps each candidate of the batch as if its cell were a slow one and prefetches its two
    rows; phase B evaluates the acceptance of the slow-cell candidates; phase C goes through
    the candidates in order, uses the phase-B verdict of a candidate whose two rows have not
    changed since the batch began (a row's time stamp P[a, 2d] is older than the batch) and
    re-evaluates every other one from its draws, exactly as a one-at-a-time kernel would. A
    change of the cell table (a speed bound raised, a fast list grown) ends the batch. The
    result is therefore that of the one-at-a-time kernel, bit for bit.

    Stopping at ``s_target`` discards the pending event; by the memorylessness of the process
    this is exact. Stopping after ``max_collisions`` consumes no extra draw, so chunking a run
    this way leaves the result unchanged. Returns 1 if ``s_target`` was reached, else 0.
    """
    fast, nlist, cap, LOW, CUM, INVW, CI, CJ, CC, CK, R = _tiers_and_cells(
        P, d, off, cls_i, cls_j, cls_K, vmax, vcut)
    GI = np.empty((NCELL, 2), dtype=np.int64)
    GF = np.empty((NCELL, 6))
    GS = np.empty((NCELL, 2), dtype=np.bool_)
    _cell_geometry(CI, CJ, CK, off, vcut, vmax, GI, GF, GS)
    # per class: mu_ji (1 + alpha_ij), mu_ij (1 + alpha_ij), and the energy loss factor
    # (1 - alpha_ij^2) m_i m_j / (m_i + m_j): the expressions of the one-at-a-time kernel, so
    # the same numbers
    FA, FB, HEAT = class_factors(masses, cls_i, cls_j, cls_alpha)
    # the batch: cell, a, b, acceptance uniform, time uniform, phase-B verdict
    QK = np.empty(BATCH, dtype=np.int64)
    QA = np.empty(BATCH, dtype=np.int64)
    QB = np.empty(BATCH, dtype=np.int64)
    QU = np.empty(BATCH)
    QT = np.empty(BATCH)
    QOK = np.empty(BATCH, dtype=np.bool_)
    g = np.empty(3)
    J = np.empty(3)
    tau = clock[TAU]
    s = clock[S]
    kin = clock[KIN]
    s_rate = s_coeff * np.sqrt(kin)
    key1 = rng_state[0]
    key2 = rng_state[1]
    t = rng_state[2]
    n2 = rng_state[3]
    ncoll = 0
    ncand = 0
    reached = 0
    tcol = 2 * d
    prod = 1.0
    logsum = 0.0
    while ncoll < max_collisions and reached == 0:
        tau0 = tau
        # phase A: map candidates t .. t + BATCH - 1 as slow-cell candidates, prefetch rows
        tq = t
        for q in range(BATCH):
            base = tq * _FOUR
            tq += _ONE
            u1 = _uniform(key1, base)
            u2 = _uniform(key1, base + _ONE)
            u3 = _uniform(key1, base + _TWO)
            x = u1 * R
            k = 0
            for m in range(NCELL - 1):
                k += x >= CUM[m]
            a = GI[k, 0] + int(u2 * GF[k, 0])
            bi = GI[k, 0] + int(u3 * GF[k, 1])
            bi += bi >= a
            bj = GI[k, 1] + int(u3 * GF[k, 2])
            b = bi if GS[k, 0] else bj
            _prefetch(P, a)
            _prefetch(P, b)
            QK[q] = k
            QA[q] = a
            QB[q] = b
            QU[q] = min((x - LOW[k]) * INVW[k], 1.0)
            QT[q] = _uniform_pos(key1, base + _THREE)
        # phase B: acceptance of the slow-cell candidates with the rows as they are now
        for q in range(BATCH):
            k = QK[q]
            a = QA[q]
            b = QB[q]
            bound = GF[k, 3]
            bound += GF[k, 4] if P[a, TIER] >= 0.0 else 0.0
            bound += GF[k, 5] if P[b, TIER] >= 0.0 else 0.0
            g2 = 0.0
            for m in range(d):
                gm = P[a, m] - P[b, m]
                g2 += gm * gm
            ub = QU[q] * bound
            QOK[q] = (ub * ub < g2) & GS[k, 1]
            if not GS[k, 1]:  # a fast cell (a few %): prefetch its true rows for phase C
                base = (t + np.uint64(q)) * _FOUR
                _, a, b, _, _, _, _ = _pick(_uniform(key1, base), _uniform(key1, base + _ONE),
                                            _uniform(key1, base + _TWO), R, LOW, CUM, INVW, CI,
                                            CJ, CK, off, fast, nlist, cap)
                _prefetch(P, a)
                _prefetch(P, b)
        # phase C: the candidates in order
        for q in range(BATCH):
            base = t * _FOUR
            t += _ONE
            ncand += 1
            prod *= QT[q]
            if prod < 1e-250:
                logsum += np.log(prod)
                prod = 1.0
            cell = QK[q]
            a = QA[q]
            b = QB[q]
            if CK[cell] == 0 and P[a, tcol] < tau0 and P[b, tcol] < tau0:
                if not QOK[q]:
                    continue  # phase B's verdict stands: neither row has changed since
                g2 = 0.0
                for m in range(d):
                    g[m] = P[a, m] - P[b, m]
                    g2 += g[m] * g[m]
            else:  # a fast cell, or a row changed in this batch: evaluate from the draws
                cell, a, b, sa, sb, ok, u_acc = _pick(
                    _uniform(key1, base), _uniform(key1, base + _ONE),
                    _uniform(key1, base + _TWO), R, LOW, CUM, INVW, CI, CJ, CK, off, fast,
                    nlist, cap)
                if not ok:
                    continue  # slot beyond the end of a fast list
                ta = P[a, TIER]
                tb = P[b, TIER]
                if (sa >= 0 and ta != sa) or (sb >= 0 and tb != sb):
                    continue  # stale entry of a fast list
                i = CI[cell]
                j = CJ[cell]
                bound = vcut[i] + vcut[j]
                if ta >= 0.0:
                    bound += vmax[i]
                if tb >= 0.0:
                    bound += vmax[j]
                g2 = 0.0
                for m in range(d):
                    g[m] = P[a, m] - P[b, m]
                    g2 += g[m] * g[m]
                ub = u_acc * bound
                if ub * ub >= g2:
                    continue
            c = CC[cell]
            i = CI[cell]
            j = CJ[cell]
            gg = np.sqrt(g2)
            # accepted: the time since the previous collision is Gamma(#candidates)/R
            dtau = -(np.log(prod) + logsum) / R
            prod = 1.0
            logsum = 0.0
            ds = s_rate * dtau
            if s + ds >= s_target:
                tau += (s_target - s) / s_rate
                s = s_target
                reached = 1
                break
            s += ds
            tau += dtau
            # collision rule (2.3)
            n2 = _impulse(d, g, gg, key2, n2, J)
            fa = FA[c]
            fb = FB[c]
            changed = 0
            # each end p of species sp: stream to now, kick by f J, then its tier (written
            # out here, not as a helper: numba keeps reference counting around an inlined
            # call with array arguments, ~100 ns per collision)
            for e in range(2):
                if e == 0:
                    p = a
                    sp = i
                    f = -fa
                else:
                    if cls_update_b[c] == 0:
                        break
                    p = b
                    sp = j
                    f = fb
                dt = tau - P[p, tcol]
                w2 = 0.0
                for m in range(d):
                    P[p, d + m] += P[p, m] * dt
                    P[p, m] += f * J[m]
                    w2 += P[p, m] * P[p, m]
                P[p, tcol] = tau
                if w2 > vmax[sp] * vmax[sp]:
                    vmax[sp] = np.sqrt(w2) * (1.0 + 1e-12)
                    changed = 1
                # tier: slow -> fast appends to the fast list (compacted when full, grown
                # when still 3/4 full); fast -> slow only marks the row (a stale entry)
                if w2 > vcut[sp] * vcut[sp]:
                    if P[p, TIER] < 0.0:
                        if nlist[sp] == cap[sp]:
                            _compact(P, off, sp, fast, nlist)
                            if 4 * nlist[sp] > 3 * cap[sp]:
                                cap[sp] = min(off[sp + 1] - off[sp], cap[sp] + cap[sp] // 2 + 16)
                                changed = 1
                        fast[off[sp] + nlist[sp]] = p
                        P[p, TIER] = nlist[sp]
                        nlist[sp] += 1
                elif P[p, TIER] >= 0.0:
                    P[p, TIER] = -1.0
            if cls_heat[c] != 0:
                # kinetic-energy change (x2): -(1 - alpha^2) m_i m_j/(m_i+m_j) (sigma.g)^2
                a2 = 0.0
                for m in range(d):
                    a2 += J[m] * J[m]
                kin -= HEAT[c] * a2
                s_rate = s_coeff * np.sqrt(kin)
            ncoll += 1
            if changed != 0:
                R = _cell_table(cls_i, cls_j, cls_K, off, vmax, vcut, cap, LOW, CUM, INVW, CI,
                                CJ, CC, CK)
                _cell_geometry(CI, CJ, CK, off, vcut, vmax, GI, GF, GS)
                break  # the mapping of the rest of the batch is stale: start a new batch
            if ncoll >= max_collisions:
                break
    clock[TAU] = tau
    clock[S] = s
    clock[KIN] = kin
    rng_state[2] = t
    rng_state[3] = n2
    counts[0] += ncoll
    counts[1] += ncand
    return reached


#: columns of the ``sums`` table of :func:`sample_pass` (per species)
C2, C4, RHO2, C0RHO, C0C, WMAX2, W2NEW, WNEW = 0, 1, 2, 3, 4, 5, 6, 7


@njit(cache=True)
def sample_pass(P, C0, d, off, tau, rho_factor, c_factor, shift, scale, sums):
    """One pass over all particles at simulation time ``tau``: measure, then renormalize.

    Measurement, with the velocities as they are (row i of ``sums`` for species i; ``sums``
    has at least 7 + d columns and is overwritten): C2 = sum c^2, C4 = sum c^4,
    RHO2 = sum rho^2, C0RHO = sum c0.rho, C0C = sum c0.c, where r(tau) = r + w (tau - tau_last)
    is the displacement since the block start, rho = rho_factor[i] r (displacement in units
    of v_th/nu_0) and c = c_factor[i] w (velocity in units of v_th = sqrt(2T/m_i)); c0 is c
    at the block start.

    Renormalization (the exact change of units of docs/dsmc.md, "Time scaling"): every row is
    streamed to ``tau`` (r = r(tau), tau_last = 0, so the caller restarts the clock at 0) and
    its velocity becomes (w - shift) * scale: a Galilean shift (the round-off drift of the
    centre of mass) and a change of the velocity unit. Of the new velocities it accumulates
    WMAX2 = max |w|^2, W2NEW = sum |w|^2 and WNEW + k = sum w_k (k < d).
    ``scale = 1`` and ``shift = 0`` leave the velocities unchanged (a pure measurement).
    """
    tcol = 2 * d
    for i in range(off.shape[0] - 1):
        s_c2 = 0.0
        s_c4 = 0.0
        s_r2 = 0.0
        s_c0r = 0.0
        s_c0c = 0.0
        m2 = 0.0
        s_w2 = 0.0
        mom0 = 0.0
        mom1 = 0.0
        mom2 = 0.0
        rf = rho_factor[i]
        cf = c_factor[i]
        for a in range(off[i], off[i + 1]):
            dt = tau - P[a, tcol]
            w2 = 0.0
            r2 = 0.0
            c0r = 0.0
            c0w = 0.0
            n2 = 0.0
            for k in range(d):
                w = P[a, k]
                r = P[a, d + k] + w * dt
                P[a, d + k] = r
                w2 += w * w
                r2 += r * r
                c0r += C0[a, k] * r
                c0w += C0[a, k] * w
                wn = (w - shift[k]) * scale
                P[a, k] = wn
                n2 += wn * wn
                if k == 0:
                    mom0 += wn
                elif k == 1:
                    mom1 += wn
                else:
                    mom2 += wn
            P[a, tcol] = 0.0
            c2 = w2 * cf * cf
            s_c2 += c2
            s_c4 += c2 * c2
            s_r2 += r2
            s_c0r += c0r
            s_c0c += c0w
            s_w2 += n2
            if n2 > m2:
                m2 = n2
        sums[i, C2] = s_c2
        sums[i, C4] = s_c4
        sums[i, RHO2] = s_r2 * rf * rf
        sums[i, C0RHO] = s_c0r * rf
        sums[i, C0C] = s_c0c * cf
        sums[i, WMAX2] = m2
        sums[i, W2NEW] = s_w2
        sums[i, WNEW] = mom0
        if d > 1:
            sums[i, WNEW + 1] = mom1
        if d > 2:
            sums[i, WNEW + 2] = mom2


@njit(cache=True)
def start_block(P, C0, d, off, scale, c_factor):
    """Rescale velocities by ``scale`` and start a new block: r = 0, tau_last = 0, c0 = c."""
    tcol = 2 * d
    for i in range(off.shape[0] - 1):
        cf = c_factor[i]
        for a in range(off[i], off[i + 1]):
            for k in range(d):
                w = P[a, k] * scale
                P[a, k] = w
                P[a, d + k] = 0.0
                C0[a, k] = cf * w
            P[a, tcol] = 0.0
