"""Slow, obvious implementations of the DSMC kernels (same physics, same random draws).

Written for clarity, one candidate at a time with numpy vector arithmetic, so the compiled
kernels in :mod:`granmix.dsmc._kernels` can be checked against them to round-off.
"""

from __future__ import annotations

import numpy as np

M64 = (1 << 64) - 1


def draw(key, n, positive=False):
    """Draw n of the counter-based stream ``key`` (SplitMix64): the top 53 bits m of the
    output give m/2^53 on [0, 1), or (m + 1)/2^53 on (0, 1] if ``positive``."""
    z = (int(key) + int(n) * 0x9E3779B97F4A7C15) & M64
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M64
    return (((z ^ (z >> 31)) >> 11) + positive) / 2.0**53


class Stream:
    """Sequential reader of stream ``key`` from draw ``n`` on."""

    def __init__(self, key, n):
        self.key, self.n = int(key), int(n)

    def random(self):
        self.n += 1
        return draw(self.key, self.n - 1)


def impulse(d, g, rng):
    """(sigma.g) sigma with sigma ~ (sigma.g)Theta(sigma.g), drawn like the kernel does."""
    gg = np.linalg.norm(g)
    ghat = g / gg
    if d == 2:
        sin_t = 2.0 * rng.random() - 1.0
        cos_t = np.sqrt(1.0 - sin_t**2)
        perp = np.array([-ghat[1], ghat[0]])
        sigma = cos_t * ghat + sin_t * perp
        return (sigma @ g) * sigma
    while True:  # Marsaglia: uniform n on the sphere; sigma ~ ghat + n (Lambert)
        x, y = 2.0 * rng.random() - 1.0, 2.0 * rng.random() - 1.0
        q = x * x + y * y
        if q < 1.0:
            n = np.array([2 * x * np.sqrt(1 - q), 2 * y * np.sqrt(1 - q), 1 - 2 * q])
            s = ghat + n
            if s @ s > 1e-300:
                break
    sigma = s / np.linalg.norm(s)
    return (sigma @ g) * sigma


TIER = 7
NCELL = 9


def tier_lists(P, d, off, vcut):
    """Fast lists in index order (|w| > v^cut), the slot of each fast particle in column 7."""
    lists = []
    for i in range(len(off) - 1):
        rows = np.arange(off[i], off[i + 1])
        fast = rows[(P[rows, :d] ** 2).sum(1) > vcut[i] ** 2]
        P[rows, TIER] = -1.0
        P[fast, TIER] = np.arange(fast.size)
        lists.append(list(fast))
    return lists


def cell_table(cls_i, cls_j, cls_K, off, vmax, vcut, cap):
    """Cells (class, kind, i, j, weight) of the two-tier majorant, zero weights left out."""
    cells = []
    for c, (i, j) in enumerate(zip(cls_i, cls_j)):
        ni, nj = off[i + 1] - off[i], off[j + 1] - off[j]
        weights = [cls_K[c] * (vcut[i] + vcut[j]),
                   cls_K[c] * (cap[i] / ni) * vmax[i] * (2.0 if i == j else 1.0) if ni else 0.0,
                   cls_K[c] * (cap[j] / nj) * vmax[j] if (nj and i != j) else 0.0]
        cells += [(c, kind, i, j, w) for kind, w in enumerate(weights) if w > 0]
    return cells


def retier(P, a, i, w2, vcut, off, lists, cap):
    """New tier of particle a; returns True if the capacity of the fast list of i grew."""
    if w2 > vcut[i] ** 2:
        if P[a, TIER] < 0:
            grew = False
            if len(lists[i]) == cap[i]:  # full: drop the stale entries
                lists[i] = [p for q, p in enumerate(lists[i]) if P[p, TIER] == q]
                P[lists[i], TIER] = np.arange(len(lists[i]))
                if 4 * len(lists[i]) > 3 * cap[i]:
                    cap[i] = min(off[i + 1] - off[i], cap[i] + cap[i] // 2 + 16)
                    grew = True
            P[a, TIER] = len(lists[i])
            lists[i].append(a)
            return grew
    elif P[a, TIER] >= 0:
        P[a, TIER] = -1.0  # the list entry becomes stale
    return False


def collide_until(P, d, off, masses, cls_i, cls_j, cls_K, cls_alpha, cls_update_b, cls_heat,
                  vmax, vcut, clock, s_coeff, s_target, max_collisions, rng_state, counts):
    """Reference version of :func:`granmix.dsmc._kernels.collide_until` (same signature).

    Candidate t uses draws 4t..4t+3 of stream rng_state[0]: cell (whose residual is the
    acceptance uniform), a, b, and the time uniform u (in (0, 1]); the time from one accepted
    collision to the next is -log(prod u)/R over the candidates in between (a sum of
    exponentials). Impact directions read stream rng_state[1] sequentially. Pairs are
    proposed at rate k_c (B_a + B_b), B_a = v^cut_i + [a fast] v^max_i, from the cells of
    :func:`cell_table` and accepted with probability |g|/(B_a + B_b).
    """
    key1, t = int(rng_state[0]), int(rng_state[2])
    kick = Stream(rng_state[1], rng_state[3])
    tau, s, kin = clock
    ncoll = ncand = 0
    log_prod = 0.0
    lists = tier_lists(P, d, off, vcut)
    cap = [min(off[i + 1] - off[i], len(f) + len(f) // 2 + 16) for i, f in enumerate(lists)]
    cells = cell_table(cls_i, cls_j, cls_K, off, vmax, vcut, cap)
    while ncoll < max_collisions:
        R = sum(cell[4] for cell in cells)
        s_rate = s_coeff * np.sqrt(kin)
        u = [draw(key1, 4 * t + k, positive=(k == 3)) for k in range(4)]
        t += 1
        ncand += 1
        log_prod += np.log(u[3])
        x = u[0] * R
        cum = np.cumsum([cell[4] for cell in cells])
        k = min(int(np.sum(x >= cum[:NCELL - 1])), len(cells) - 1)
        c, kind, i, j, w = cells[k]
        u_acc = min((x - (cum[k - 1] if k else 0.0)) * (1.0 / w), 1.0)
        ni, nj = off[i + 1] - off[i], off[j + 1] - off[j]
        sa = sb = -1
        if kind == 1:
            sa = int(u[1] * cap[i])
            if sa >= len(lists[i]):
                continue  # empty slot
            a = lists[i][sa]
        else:
            a = off[i] + int(u[1] * ni)
        if i == j:
            b = off[i] + int(u[2] * (ni - 1))
            b += b >= a
        elif kind == 2:
            sb = int(u[2] * cap[j])
            if sb >= len(lists[j]):
                continue
            b = lists[j][sb]
        else:
            b = off[j] + int(u[2] * nj)
        if (sa >= 0 and P[a, TIER] != sa) or (sb >= 0 and P[b, TIER] != sb):
            continue  # stale entry
        bound = vcut[i] + vcut[j] + vmax[i] * (P[a, TIER] >= 0) + vmax[j] * (P[b, TIER] >= 0)
        g = P[a, :d] - P[b, :d]
        if u_acc * bound >= np.linalg.norm(g):
            continue
        dtau = -log_prod / R
        log_prod = 0.0
        if s + s_rate * dtau >= s_target:
            tau += (s_target - s) / s_rate
            s = s_target
            break
        s += s_rate * dtau
        tau += dtau
        J = impulse(d, g, kick)
        mi, mj, al = masses[i], masses[j], cls_alpha[c]
        changed = False
        # stream to the collision time, then collision rule (2.3)
        P[a, d:2 * d] += P[a, :d] * (tau - P[a, 2 * d])
        P[a, 2 * d] = tau
        P[a, :d] -= mj / (mi + mj) * (1 + al) * J
        wa = np.linalg.norm(P[a, :d])
        if wa > vmax[i]:
            vmax[i] = wa * (1 + 1e-12)
            changed = True
        changed |= retier(P, a, i, wa**2, vcut, off, lists, cap)
        if cls_update_b[c]:
            P[b, d:2 * d] += P[b, :d] * (tau - P[b, 2 * d])
            P[b, 2 * d] = tau
            P[b, :d] += mi / (mi + mj) * (1 + al) * J
            wb = np.linalg.norm(P[b, :d])
            if wb > vmax[j]:
                vmax[j] = wb * (1 + 1e-12)
                changed = True
            changed |= retier(P, b, j, wb**2, vcut, off, lists, cap)
        if changed:
            cells = cell_table(cls_i, cls_j, cls_K, off, vmax, vcut, cap)
        if cls_heat[c]:
            kin -= (1 - al**2) * mi * mj / (mi + mj) * (J @ J)
        ncoll += 1
    clock[:] = tau, s, kin
    rng_state[2], rng_state[3] = t, kick.n
    counts += (ncoll, ncand)


def sample_pass(P, C0, d, off, tau, rho_factor, c_factor, shift, scale):
    """Reference version of :func:`granmix.dsmc._kernels.sample_pass`: returns the sums
    (columns C2, C4, RHO2, C0RHO, C0C, WMAX2, W2NEW, WNEW..) and renormalizes P in place."""
    out = np.zeros((len(off) - 1, 7 + d))
    for i in range(len(off) - 1):
        rows = P[off[i]:off[i + 1]]
        w = rows[:, :d].copy()
        r = rows[:, d:2 * d] + w * (tau - rows[:, 2 * d])[:, None]
        c0 = C0[off[i]:off[i + 1]]
        c2 = (w**2).sum(1) * c_factor[i] ** 2
        wn = (w - shift[:d]) * scale
        rows[:, :d] = wn
        rows[:, d:2 * d] = r
        rows[:, 2 * d] = 0.0
        n2 = (wn**2).sum(1)
        out[i, :7] = [c2.sum(), (c2**2).sum(), rho_factor[i]**2 * (r**2).sum(),
                      rho_factor[i] * (c0 * r).sum(), c_factor[i] * (c0 * w).sum(),
                      n2.max() if n2.size else 0.0, n2.sum()]
        out[i, 7:] = wn.sum(0)
    return out
