"""The previous DSMC collision kernel (two-tier majorant, one candidate at a time with a
look-ahead prefetch), kept for the speed comparison in ``benchmarks/dsmc.py`` (not part of
the library).

It draws the same random numbers and produces the same collisions, bit for bit, as the
current batched :func:`granmix.dsmc._kernels.collide_until` (checked by ``--check`` of
``benchmarks/dsmc.py``). Its hot loop calls the helper ``_retier`` with array arguments;
numba's inlining of such a call keeps ~5 atomic reference-count increments and decrements
per call (``NRT_incref``/``NRT_decref``, visible with ``collide_until.inspect_asm``), about
100 ns per collision: the largest single cost of this kernel, removed in the current one.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from granmix.dsmc._kernels import (
    _FOUR,
    _ONE,
    _THREE,
    _TWO,
    KIN,
    TAU,
    TIER,
    S,
    _cell_table,
    _compact,
    _impulse,
    _pick,
    _prefetch,
    _tiers_and_cells,
    _uniform,
    _uniform_pos,
)

LOOKAHEAD = 8  # candidates prefetched ahead
_LOOK = np.uint64(LOOKAHEAD)


@njit(inline="always")
def _retier(P, a, i, w2, vcut, off, fast, nlist, cap):
    """Put particle a of species i into the tier of its new speed^2 w2.

    Slow -> fast appends a new entry to the fast list; fast -> slow only marks the row
    (TIER = -1), which leaves a stale entry behind (never a random write). Returns 1 if the
    capacity F_i changed (the cell weights change).
    """
    if w2 > vcut[i] * vcut[i]:
        if P[a, TIER] < 0.0:
            grew = 0
            if nlist[i] == cap[i]:
                _compact(P, off, i, fast, nlist)
                if 4 * nlist[i] > 3 * cap[i]:
                    cap[i] = min(off[i + 1] - off[i], cap[i] + cap[i] // 2 + 16)
                    grew = 1
            fast[off[i] + nlist[i]] = a
            P[a, TIER] = nlist[i]
            nlist[i] += 1
            return grew
    elif P[a, TIER] >= 0.0:
        P[a, TIER] = -1.0
    return 0


@njit(cache=True)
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

    Stopping at ``s_target`` discards the pending event; by the memorylessness of the process
    this is exact. Stopping after ``max_collisions`` consumes no extra draw, so chunking a run
    this way leaves the result unchanged. Returns 1 if ``s_target`` was reached, else 0.
    """
    fast, nlist, cap, LOW, CUM, INVW, CI, CJ, CC, CK, R = _tiers_and_cells(
        P, d, off, cls_i, cls_j, cls_K, vmax, vcut)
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
    tt = t
    for _ in range(LOOKAHEAD):
        base = tt * _FOUR
        tt += _ONE
        _, a, b, _, _, _, _ = _pick(_uniform(key1, base), _uniform(key1, base + _ONE),
                                    _uniform(key1, base + _TWO), R, LOW, CUM, INVW, CI, CJ,
                                    CK, off, fast, nlist, cap)
        _prefetch(P, a)
        _prefetch(P, b)
    prod = 1.0
    logsum = 0.0
    while ncoll < max_collisions:
        # prefetch the rows of candidate t + LOOKAHEAD (a hint: the mapping is redone below)
        base = (t + _LOOK) * _FOUR
        _, a, b, _, _, _, _ = _pick(_uniform(key1, base), _uniform(key1, base + _ONE),
                                    _uniform(key1, base + _TWO), R, LOW, CUM, INVW, CI, CJ,
                                    CK, off, fast, nlist, cap)
        _prefetch(P, a)
        _prefetch(P, b)
        base = t * _FOUR
        t += _ONE
        ncand += 1
        cell, a, b, sa, sb, ok, u_acc = _pick(
            _uniform(key1, base), _uniform(key1, base + _ONE), _uniform(key1, base + _TWO), R,
            LOW, CUM, INVW, CI, CJ, CK, off, fast, nlist, cap)
        prod *= _uniform_pos(key1, base + _THREE)
        if prod < 1e-250:
            logsum += np.log(prod)
            prod = 1.0
        if not ok:
            continue  # slot beyond the end of a fast list
        c = CC[cell]
        i = CI[cell]
        j = CJ[cell]
        ta = P[a, TIER]
        tb = P[b, TIER]
        if (sa >= 0 and ta != sa) or (sb >= 0 and tb != sb):
            continue  # stale entry of a fast list
        bound = vcut[i] + vcut[j]
        if ta >= 0.0:
            bound += vmax[i]
        if tb >= 0.0:
            bound += vmax[j]
        g2 = 0.0
        for k in range(d):
            g[k] = P[a, k] - P[b, k]
            g2 += g[k] * g[k]
        ub = u_acc * bound
        if ub * ub >= g2:
            continue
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
        mi = masses[i]
        mj = masses[j]
        one_alpha = 1.0 + cls_alpha[c]
        fa = one_alpha * mj / (mi + mj)  # mu_ji (1 + alpha_ij)
        fb = one_alpha * mi / (mi + mj)  # mu_ij (1 + alpha_ij)
        changed = 0
        # stream a to now, then kick
        dta = tau - P[a, tcol]
        wa2 = 0.0
        for k in range(d):
            P[a, d + k] += P[a, k] * dta
            P[a, k] -= fa * J[k]
            wa2 += P[a, k] * P[a, k]
        P[a, tcol] = tau
        if wa2 > vmax[i] * vmax[i]:
            vmax[i] = np.sqrt(wa2) * (1.0 + 1e-12)
            changed = 1
        changed += _retier(P, a, i, wa2, vcut, off, fast, nlist, cap)
        if cls_update_b[c] != 0:
            dtb = tau - P[b, tcol]
            wb2 = 0.0
            for k in range(d):
                P[b, d + k] += P[b, k] * dtb
                P[b, k] += fb * J[k]
                wb2 += P[b, k] * P[b, k]
            P[b, tcol] = tau
            if wb2 > vmax[j] * vmax[j]:
                vmax[j] = np.sqrt(wb2) * (1.0 + 1e-12)
                changed = 1
            changed += _retier(P, b, j, wb2, vcut, off, fast, nlist, cap)
        if changed != 0:
            R = _cell_table(cls_i, cls_j, cls_K, off, vmax, vcut, cap, LOW, CUM, INVW, CI,
                            CJ, CC, CK)
        if cls_heat[c] != 0:
            # kinetic-energy change (x2): -(1 - alpha^2) m_i m_j/(m_i+m_j) (sigma.g)^2
            a2 = 0.0
            for k in range(d):
                a2 += J[k] * J[k]
            kin -= (1.0 - cls_alpha[c] * cls_alpha[c]) * mi * mj / (mi + mj) * a2
            s_rate = s_coeff * np.sqrt(kin)
        ncoll += 1
    clock[TAU] = tau
    clock[S] = s
    clock[KIN] = kin
    rng_state[2] = t
    rng_state[3] = n2
    counts[0] += ncoll
    counts[1] += ncand
    return reached
