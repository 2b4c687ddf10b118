"""The previous DSMC collision kernel (one global speed majorant per species, counter-based
draws), kept for the speed comparison in ``benchmarks/dsmc.py`` (not part of the
library).

Same particle rows as :mod:`granmix.dsmc._kernels` (it ignores column 7, the tier column of
the current kernel); the majorant of class c is K_c (v^max_i + v^max_j), K_c = k_c x (number
of pairs of class c), with v^max_i a bound of every speed of species i; candidates are drawn
uniformly and accepted with probability |g|/(v^max_i + v^max_j).
"""

from __future__ import annotations

import numpy as np
from numba import njit

# the random numbers, the prefetch hint and the impact direction are those of the current
# kernel (unchanged since); only the pair selection below differs
from granmix.dsmc._kernels import (_FOUR, _LOOK, _ONE, _THREE, _TWO, KIN, LOOKAHEAD, S, TAU,
                                   _impulse, _prefetch, _uniform, _uniform_pos)


@njit(cache=True, inline="always")
def _class_weights(cls_i, cls_j, cls_K, vmax, W):
    R = 0.0
    for c in range(W.shape[0]):
        W[c] = cls_K[c] * (vmax[cls_i[c]] + vmax[cls_j[c]])
        R += W[c]
    return R


@njit(inline="always")
def _pick(u1, u2, u3, R, W, ncls, cls_i, cls_j, off):
    """Map the draws (u1, u2, u3) of a candidate to (class, a, b, acceptance uniform)."""
    x = u1 * R
    c = 0
    while c < ncls - 1 and x >= W[c]:
        x -= W[c]
        c += 1
    i = cls_i[c]
    j = cls_j[c]
    ni = off[i + 1] - off[i]
    a = off[i] + int(u2 * ni)
    if i == j:
        b = off[i] + int(u3 * (ni - 1))
        if b >= a:
            b += 1
    else:
        b = off[j] + int(u3 * (off[j + 1] - off[j]))
    return c, a, b, x / W[c]


@njit(cache=True)
def collide_until(P, d, off, masses, cls_i, cls_j, cls_K, cls_alpha, cls_update_b,
                  cls_heat, vmax, clock, s_coeff, s_target, max_collisions, rng_state, counts):
    """Run the exact collision process until s reaches ``s_target`` or ``max_collisions`` occur.

    Parameters (arrays are modified in place)
    ----------
    P : (N, 8) float64, particle rows (see module docstring).
    d : dimension (2 or 3).  off : (nspecies+1,) int64 species offsets.
    masses : (nspecies,) float64.
    cls_i, cls_j : (C,) int64 species of the two partners of each collision class.
    cls_K : (C,) float64 rate constant times number of pairs, K_c = k_c P_c.
    cls_alpha : (C,) float64 restitution coefficient alpha_ij of the class.
    cls_update_b : (C,) int64, 0 in the tracer scheme's (1,2) class (partner b unchanged).
    cls_heat : (C,) int64, 1 if the class changes ``kin`` (the temperature-defining energy).
    vmax : (nspecies,) float64 speed bounds (raised in place when exceeded).
    clock : [tau, s, kin] (in place).  s_coeff : nu_0 = s_coeff * sqrt(kin).
    rng_state : uint64 [key1, key2, t, n2] (in place; see the module docstring).
    counts : int64[2] incremented by (collisions, candidates).

    Stopping at ``s_target`` discards the pending event; by the memorylessness of the process
    this is exact. Stopping after ``max_collisions`` consumes no extra draw, so chunking a run
    this way leaves the result unchanged. Returns 1 if ``s_target`` was reached, else 0.
    """
    ncls = cls_i.shape[0]
    W = np.empty(ncls)
    R = _class_weights(cls_i, cls_j, cls_K, vmax, W)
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
    for lk in range(LOOKAHEAD):
        base = tt * _FOUR
        tt += _ONE
        _, a, b, _ = _pick(_uniform(key1, base), _uniform(key1, base + _ONE),
                           _uniform(key1, base + _TWO), R, W, ncls, cls_i, cls_j, off)
        _prefetch(P, a)
        _prefetch(P, b)
    prod = 1.0
    logsum = 0.0
    while ncoll < max_collisions:
        # prefetch the rows of candidate t + LOOKAHEAD (a hint: the mapping is redone below)
        base = (t + _LOOK) * _FOUR
        _, a, b, _ = _pick(_uniform(key1, base), _uniform(key1, base + _ONE),
                           _uniform(key1, base + _TWO), R, W, ncls, cls_i, cls_j, off)
        _prefetch(P, a)
        _prefetch(P, b)
        base = t * _FOUR
        t += _ONE
        ncand += 1
        c, a, b, u_acc = _pick(_uniform(key1, base), _uniform(key1, base + _ONE),
                               _uniform(key1, base + _TWO), R, W, ncls, cls_i, cls_j, off)
        prod *= _uniform_pos(key1, base + _THREE)
        if prod < 1e-250:
            logsum += np.log(prod)
            prod = 1.0
        i = cls_i[c]
        j = cls_j[c]
        g2 = 0.0
        for k in range(d):
            g[k] = P[a, k] - P[b, k]
            g2 += g[k] * g[k]
        gg = np.sqrt(g2)
        if u_acc * (vmax[i] + vmax[j]) >= gg:
            continue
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
            R = _class_weights(cls_i, cls_j, cls_K, vmax, W)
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
                R = _class_weights(cls_i, cls_j, cls_K, vmax, W)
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


