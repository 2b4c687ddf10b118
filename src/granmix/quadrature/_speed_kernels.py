r"""Compiled kernels of the speed-grid (B-spline) collision tables: internal to
:mod:`granmix.quadrature.speed_grid`, which documents the method.

One kernel, :func:`pair_tables`, fills for an ordered pair of species (i, j) the three weak-form
tables of the collision operator J_ij in cubic B-splines of speed,

.. math::
    T_0[a, b, k] = \int\!\!\int B^{(i)}_a(v_1) B^{(j)}_b(v_2)\,\Sigma[\psi_k],\quad
    T_{1a}[a, b, k] = \frac1d\int\!\!\int B^{(i)}_a B^{(j)}_b\,\Sigma[\mathbf v_1\cdot
        \mathbf v_1'\psi_k(v_1') - v_1^2\psi_k(v_1)],\quad
    T_{1b}[a, b, k] = \frac1d\int\!\!\int B^{(i)}_a B^{(j)}_b\,\Sigma[\mathbf v_2\cdot
        \mathbf v_1'\psi_k(v_1') - \mathbf v_1\cdot\mathbf v_2\,\psi_k(v_1)],

with :math:`\Sigma[F] = \int d\hat\sigma\,\Theta(\hat\sigma\cdot\mathbf g)(\hat\sigma\cdot
\mathbf g)\,F` (the first term of each bracket is the gain, evaluated at the post-collision
velocity :math:`\mathbf v_1' = \mathbf v_1 - \kappa(\hat\sigma\cdot\mathbf g)\hat\sigma`,
kappa = mu_ji (1 + alpha_ij)) and :math:`\psi_k = B^{(i)}_k`, the test functions of species i.
"""

from __future__ import annotations

from ..io import use_writable_numba_cache

use_writable_numba_cache(__file__)

import numpy as np  # noqa: E402  (numba reads NUMBA_CACHE_DIR when it is imported)
from numba import njit  # noqa: E402


@njit(cache=True, inline="always")
def _cubic_basis(x, knots, h, n_int, out, left, right):
    """The 4 non-zero cubic B-splines at 0 <= x < n_int h (clamped uniform knots, spacing h):
    values in ``out`` (``left``, ``right``: scratch of length 4), returns the index of the
    first one (Cox-de Boor, NURBS Book A2.2)."""
    j = int(x / h)
    if j >= n_int:
        j = n_int - 1
    mu = j + 3
    out[0] = 1.0
    for r in range(1, 4):
        left[r] = x - knots[mu + 1 - r]
        right[r] = knots[mu + r] - x
        saved = 0.0
        for s in range(r):
            temp = out[s] / (right[s + 1] + left[r - s])
            out[s] = saved + right[s + 1] * temp
            saved = left[r - s] * temp
        out[r] = saved
    return j


@njit(cache=True)
def basis_at(x, knots, h, n_int):
    """Index of the first non-zero cubic B-spline and the 4 values at each x (x < n_int h)."""
    n = x.shape[0]
    idx = np.empty(n, dtype=np.int64)
    val = np.empty((n, 4))
    buf = np.empty(4)
    left = np.empty(4)
    right = np.empty(4)
    for p in range(n):
        idx[p] = _cubic_basis(x[p], knots, h, n_int, buf, left, right)
        for r in range(4):
            val[p, r] = buf[r]
    return idx, val


@njit(cache=True, nogil=True)
def pair_tables(d, kappa, v1, w1, idx1, val1, n_basis_1, v2, w2, idx2, val2, n_basis_2,
                knots, h, n_int, pair_x, pair_w, sig_s, sig_c, sig_w, phi_c, phi_w):
    """Fill T0, T1a, T1b (shapes (K_i, K_j, K_i): trial a, trial b, test k) for one ordered pair.

    v1, w1 (v2, w2): outer speed nodes and weights of species i (j), the weights including
    the radial measure v^{d-1} dv; idx, val: their B-spline values. knots, h, n_int: the
    species-i test basis (speeds). The pair angle: d = 3, nodes pair_x in [0, 1] mapped to
    the relative speed g in [|v1-v2|, v1+v2] (sin(theta) d theta = g dg/(v1 v2)); d = 2,
    nodes mapped to theta = pi u^2 in [0, pi] (dense near theta = 0, where g = |v1 - v2|
    has its kink). sig_s = sigma.g-hat, sig_c = sqrt(1-s^2) and
    sig_w: the hemisphere rule; phi_c = cos(phi), phi_w: the azimuth rule (d = 3) or the two
    points +-1 (d = 2). The pair measure factors (sphere areas) are applied by the caller.
    """
    t0 = np.zeros((n_basis_1, n_basis_2, n_basis_1))
    t1a = np.zeros((n_basis_1, n_basis_2, n_basis_1))
    t1b = np.zeros((n_basis_1, n_basis_2, n_basis_1))
    vmax = n_int * h
    loc0 = np.zeros(n_basis_1)
    loc1a = np.zeros(n_basis_1)
    loc1b = np.zeros(n_basis_1)
    buf = np.empty(4)
    left = np.empty(4)
    right = np.empty(4)
    n_pair = pair_x.shape[0]
    n_sig = sig_s.shape[0]
    n_phi = phi_c.shape[0]
    for p in range(v1.shape[0]):
        a_ = v1[p]
        a2 = a_ * a_
        for q in range(v2.shape[0]):
            b_ = v2[q]
            lo = n_basis_1
            hi = -1
            rate = 0.0
            rate_dot = 0.0
            for m in range(n_pair):
                if d == 3:
                    g_lo = abs(a_ - b_)
                    g = g_lo + (a_ + b_ - g_lo) * pair_x[m]
                    wm = pair_w[m] * (a_ + b_ - g_lo) * g / (a_ * b_)
                    cos_t = (a2 + b_ * b_ - g * g) / (2.0 * a_ * b_)
                else:
                    theta = np.pi * pair_x[m] * pair_x[m]
                    wm = pair_w[m] * 2.0 * np.pi * pair_x[m]
                    cos_t = np.cos(theta)
                    g = np.sqrt(max(a2 + b_ * b_ - 2.0 * a_ * b_ * cos_t, 0.0))
                if g <= 0.0:
                    continue
                dot12 = a_ * b_ * cos_t
                ga = (a2 - dot12) / g  # g-hat . v1
                gb = np.sqrt(max(a2 - ga * ga, 0.0))  # |v1 perpendicular to g|
                for n_ in range(n_sig):
                    s = sig_s[n_]
                    kgs = kappa * g * s
                    for f in range(n_phi):
                        sv1 = s * ga + sig_c[n_] * phi_c[f] * gb
                        wt = wm * sig_w[n_] * phi_w[f] * g * s
                        rate += wt
                        rate_dot += wt * dot12
                        vp2 = a2 - 2.0 * kgs * sv1 + kgs * kgs
                        vp = np.sqrt(max(vp2, 0.0))
                        if vp >= vmax:
                            continue
                        j = _cubic_basis(vp, knots, h, n_int, buf, left, right)
                        dot1 = a2 - kgs * sv1
                        dot2 = dot12 - kgs * (sv1 - s * g)
                        for r in range(4):
                            t = wt * buf[r]
                            loc0[j + r] += t
                            loc1a[j + r] += t * dot1
                            loc1b[j + r] += t * dot2
                        if j < lo:
                            lo = j
                        if j + 3 > hi:
                            hi = j + 3
            # loss: psi_k(v1) times the collision rate (the same quadrature)
            jp = idx1[p]
            for r in range(4):
                loc0[jp + r] -= rate * val1[p, r]
                loc1a[jp + r] -= rate * a2 * val1[p, r]
                loc1b[jp + r] -= rate_dot * val1[p, r]
            if jp < lo:
                lo = jp
            if jp + 3 > hi:
                hi = jp + 3
            wpq = w1[p] * w2[q] / d
            for ra in range(4):
                ia = idx1[p] + ra
                for rb in range(4):
                    ib = idx2[q] + rb
                    f_ = wpq * val1[p, ra] * val2[q, rb]
                    for k in range(lo, hi + 1):
                        t0[ia, ib, k] += d * f_ * loc0[k]
                        t1a[ia, ib, k] += f_ * loc1a[k]
                        t1b[ia, ib, k] += f_ * loc1b[k]
            for k in range(lo, hi + 1):
                loc0[k] = 0.0
                loc1a[k] = 0.0
                loc1b[k] = 0.0
    return t0, t1a, t1b
