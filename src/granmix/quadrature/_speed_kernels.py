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


@njit(cache=True, inline="always", fastmath={"contract"})
def _cubic_pieces(x, inv_h, n_int, coef, out):
    """As :func:`_cubic_basis`, from the polynomial pieces of the B-splines: ``coef[j, e, r]``
    is the coefficient of t^e (t = x/h - j) of B-spline j + r on knot interval j
    (:func:`granmix.quadrature.speed_grid.piece_coefficients`). No division."""
    y = x * inv_h
    j = int(y)
    if j >= n_int:
        j = n_int - 1
    t = y - j
    for r in range(4):
        out[r] = ((coef[j, 3, r] * t + coef[j, 2, r]) * t + coef[j, 1, r]) * t + coef[j, 0, r]
    return j


#: 4-point Gauss-Legendre rule on [-1, 1]: exact for the degree-6 integrands of
#: :func:`_sphere_gain` (r, r^2 + c^2 - R^2 and a cubic piece)
_GAUSS4_X = np.array([-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                      0.8611363115940526])
_GAUSS4_W = np.array([0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                      0.3478548451374538])


@njit(cache=True, inline="always", fastmath={"contract"})
def _sphere_gain(own2, dot12, other2, g, g_own, kappa, pref_w, h, inv_h, n_int, coef, vmax,
                 gx, gw, buf, loc0, loc1, loc2):
    r"""The gain of one particle for one pre-collision pair, integrated exactly over the
    impact direction (d = 3), added to ``loc0/1/2`` (test functions psi_k of its species).

    The particle's post-collision velocity v' = v - kappa (sigma.g) sigma lies on the sphere
    of centre c = v - (kappa/2) g and radius R = kappa g/2, and the hard-sphere measure of
    the impact direction is uniform there: int d sigma Theta(sigma.g)(sigma.g) F =
    (g/4) int dn F(c + R n). For F = psi_k(v') and F = (u . v') psi_k(v') the integral over n
    reduces to one over r = v' in [abs(c - R), c + R] (cut at vmax):
    (2 pi/(c R)) int psi_k r dr and (2 pi (u . c)/(c R)) int (r^2 + c^2 - R^2)/(2 c^2) psi_k
    r dr, u = v (T1a) or the other particle's velocity (T1b). On each knot interval the
    integrand is a polynomial of degree 6, integrated by 4-point Gauss to rounding.

    own2 = v^2, other2: the other's speed squared, dot12 = v_1 . v_2, g_own = g-hat . v in
    the particle's frame (g = v - v_other); pref_w: the pair-angle weight (no g). Returns the
    first and last test index touched (n_basis, -1 when none)."""
    lo = coef.shape[0] + 3
    hi = -1
    R = 0.5 * kappa * g
    c2 = own2 - kappa * g * g_own + R * R
    if c2 <= 0.0:
        return lo, hi
    c = np.sqrt(c2)
    ra = abs(c - R)
    rb = c + R
    if rb > vmax:
        rb = vmax
    if not ra < rb:
        return lo, hi
    pref = pref_w * g * np.pi / (2.0 * c * R)
    f1 = (own2 - 0.5 * kappa * g * g_own) / (2.0 * c2)
    f2 = (dot12 - 0.5 * kappa * (dot12 - other2)) / (2.0 * c2)
    shift = c2 - R * R
    ja = int(ra * inv_h)
    jb = int(rb * inv_h)
    if jb >= n_int:
        jb = n_int - 1
    for j in range(ja, jb + 1):
        x0 = j * h
        x1 = x0 + h
        if ra > x0:
            x0 = ra
        if rb < x1:
            x1 = rb
        if not x0 < x1:
            continue
        half = 0.5 * (x1 - x0)
        mid = 0.5 * (x1 + x0)
        for e in range(4):
            r = mid + half * gx[e]
            t = r * inv_h - j
            for s_ in range(4):
                buf[s_] = (((coef[j, 3, s_] * t + coef[j, 2, s_]) * t + coef[j, 1, s_]) * t
                           + coef[j, 0, s_])
            w = pref * half * gw[e] * r
            q = r * r + shift
            for s_ in range(4):
                t0 = w * buf[s_]
                loc0[j + s_] += t0
                loc1[j + s_] += t0 * f1 * q
                loc2[j + s_] += t0 * f2 * q
        if j < lo:
            lo = j
        hi = j + 3
    return lo, hi


#: fastmath "contract" only: multiply-adds may be fused (rounding-level changes, measured
#: 5e-16 of a table's maximum; the kernel is about 30 % faster). No reassociation.
@njit(cache=True, nogil=True, fastmath={"contract"})
def joint_pair_tables(d, same, exact, kappa_1, kappa_2,
                      v1, w1, idx1, val1, n_basis_1, h1, n_int_1, coef_1,
                      v2, w2, idx2, val2, n_basis_2, h2, n_int_2, coef_2,
                      pair_x, pair_w, sig_s, sig_c, sig_w, phi_c, phi_w):
    """The tables of both ordered pairs (i, j) and (j, i) of :func:`pair_tables` in one pass
    over the pre-collision quadrature of the pair (v1 a node of species i, v2 of species j).

    kappa_1 = mu_ji (1 + alpha_ij) (particle 1, species i, test basis 1), kappa_2 = mu_ij
    (1 + alpha_ij) (particle 2, species j, test basis 2). Returns (T0, T1a, T1b) of (i, j),
    shapes (K_i, K_j, K_i), and of (j, i), shapes (K_j, K_i, K_j) (trial of particle 1 first
    as always: species j's index leads). Particle 2's gain is computed in its own frame,
    exactly as :func:`pair_tables` of (j, i) computes particle 1's: g-hat' = -g-hat, the
    azimuth measured from the same perpendicular direction (the azimuth and impact rules are
    symmetric, so this is the same quadrature of the same integral).

    ``same``: i = j (identical bases, kappa_1 = kappa_2). Exchange symmetry: the (q, p)
    contribution to particle 1 is the (p, q) contribution to particle 2, so only p <= q are
    visited, and both particles' contributions go to the one set of tables (returned twice).

    ``exact`` (d = 3 only): the impact direction is integrated exactly (:func:`_sphere_gain`)
    instead of by the impact x azimuth rule, which is then not used.
    """
    t0 = np.zeros((n_basis_1, n_basis_2, n_basis_1))
    t1a = np.zeros((n_basis_1, n_basis_2, n_basis_1))
    t1b = np.zeros((n_basis_1, n_basis_2, n_basis_1))
    if same:
        u0, u1a, u1b = t0, t1a, t1b
    else:
        u0 = np.zeros((n_basis_2, n_basis_1, n_basis_2))
        u1a = np.zeros((n_basis_2, n_basis_1, n_basis_2))
        u1b = np.zeros((n_basis_2, n_basis_1, n_basis_2))
    vmax1 = n_int_1 * h1
    vmax2 = n_int_2 * h2
    # a cheap test on the square before the square root (loose: the exact test follows)
    cut1 = (vmax1 * (1.0 + 1e-12)) ** 2
    cut2 = (vmax2 * (1.0 + 1e-12)) ** 2
    inv_h1 = 1.0 / h1
    inv_h2 = 1.0 / h2
    # particle 1: gain - loss against psi_k of species i (T0, T1a, T1b), particle 2: of j
    loc0 = np.zeros(n_basis_1)
    loc1 = np.zeros(n_basis_1)
    loc2 = np.zeros(n_basis_1)
    mloc0 = np.zeros(n_basis_2)
    mloc1 = np.zeros(n_basis_2)
    mloc2 = np.zeros(n_basis_2)
    buf = np.empty(4)
    n_pair = pair_x.shape[0]
    n_sig = sig_s.shape[0]
    n_phi = phi_c.shape[0]
    # the impact rule's products, once: c_nf = sqrt(1 - s^2) cos(phi), w_nf = w_n w_f s
    c_nf = np.empty((n_sig, n_phi))
    w_nf = np.empty((n_sig, n_phi))
    w_all = 0.0
    for n_ in range(n_sig):
        for f in range(n_phi):
            c_nf[n_, f] = sig_c[n_] * phi_c[f]
            w_nf[n_, f] = sig_w[n_] * phi_w[f] * sig_s[n_]
            w_all += w_nf[n_, f]
    if exact:
        w_all = np.pi  # int d sigma Theta(s) s, which the impact rule gives to rounding
    gx = _GAUSS4_X
    gw = _GAUSS4_W
    # d = 2: the pair angle's nodes do not depend on the speeds
    cos_2 = np.empty(n_pair)
    wm_2 = np.empty(n_pair)
    for m in range(n_pair):
        cos_2[m] = np.cos(np.pi * pair_x[m] * pair_x[m])
        wm_2[m] = pair_w[m] * 2.0 * np.pi * pair_x[m]
    for p in range(v1.shape[0]):
        a_ = v1[p]
        a2 = a_ * a_
        q0 = p if same else 0
        for q in range(q0, v2.shape[0]):
            b_ = v2[q]
            b2 = b_ * b_
            both = not same or q != p
            lo = n_basis_1
            hi = -1
            lo2 = n_basis_2
            hi2 = -1
            rate = 0.0
            rate_dot = 0.0
            for m in range(n_pair):
                if d == 3:
                    g_lo = abs(a_ - b_)
                    g = g_lo + (a_ + b_ - g_lo) * pair_x[m]
                    wm = pair_w[m] * (a_ + b_ - g_lo) * g / (a_ * b_)
                    cos_t = (a2 + b2 - g * g) / (2.0 * a_ * b_)
                else:
                    wm = wm_2[m]
                    cos_t = cos_2[m]
                    g = np.sqrt(max(a2 + b2 - 2.0 * a_ * b_ * cos_t, 0.0))
                if g <= 0.0:
                    continue
                dot12 = a_ * b_ * cos_t
                ga = (a2 - dot12) / g  # g-hat . v1
                gb = np.sqrt(max(a2 - ga * ga, 0.0))  # |v1 perpendicular to g|
                ga2 = (b2 - dot12) / g  # particle 2's frame: (-g-hat) . v2
                gb2 = np.sqrt(max(b2 - ga2 * ga2, 0.0))
                wmg = wm * g
                rate += wmg * w_all
                rate_dot += wmg * w_all * dot12
                if exact:
                    j, k = _sphere_gain(a2, dot12, b2, g, ga, kappa_1, wm, h1, inv_h1,
                                        n_int_1, coef_1, vmax1, gx, gw, buf, loc0, loc1, loc2)
                    if j < lo:
                        lo = j
                    if k > hi:
                        hi = k
                    if both:
                        j, k = _sphere_gain(b2, dot12, a2, g, ga2, kappa_2, wm, h2, inv_h2,
                                            n_int_2, coef_2, vmax2, gx, gw, buf, mloc0, mloc1,
                                            mloc2)
                        if j < lo2:
                            lo2 = j
                        if k > hi2:
                            hi2 = k
                    continue
                for n_ in range(n_sig):
                    s = sig_s[n_]
                    kgs = kappa_1 * g * s
                    kgs2 = kappa_2 * g * s
                    sga = s * ga
                    sga2 = s * ga2
                    sg = s * g
                    for f in range(n_phi):
                        wt = wmg * w_nf[n_, f]
                        sv1 = sga + c_nf[n_, f] * gb
                        vp2 = a2 - 2.0 * kgs * sv1 + kgs * kgs
                        if vp2 < cut1:
                            vp = np.sqrt(max(vp2, 0.0))
                            if vp < vmax1:
                                j = _cubic_pieces(vp, inv_h1, n_int_1, coef_1, buf)
                                dot1 = a2 - kgs * sv1
                                dot2 = dot12 - kgs * (sv1 - sg)
                                for r in range(4):
                                    t = wt * buf[r]
                                    loc0[j + r] += t
                                    loc1[j + r] += t * dot1
                                    loc2[j + r] += t * dot2
                                if j < lo:
                                    lo = j
                                if j + 3 > hi:
                                    hi = j + 3
                        if both:
                            sv2 = sga2 + c_nf[n_, f] * gb2
                            vq2 = b2 - 2.0 * kgs2 * sv2 + kgs2 * kgs2
                            if vq2 < cut2:
                                vq = np.sqrt(max(vq2, 0.0))
                                if vq < vmax2:
                                    j = _cubic_pieces(vq, inv_h2, n_int_2, coef_2, buf)
                                    dot1 = b2 - kgs2 * sv2
                                    dot2 = dot12 - kgs2 * (sv2 - sg)
                                    for r in range(4):
                                        t = wt * buf[r]
                                        mloc0[j + r] += t
                                        mloc1[j + r] += t * dot1
                                        mloc2[j + r] += t * dot2
                                    if j < lo2:
                                        lo2 = j
                                    if j + 3 > hi2:
                                        hi2 = j + 3
            # loss: psi_k(v1) (psi_k(v2)) times the collision rate (the same quadrature)
            jp = idx1[p]
            for r in range(4):
                loc0[jp + r] -= rate * val1[p, r]
                loc1[jp + r] -= rate * a2 * val1[p, r]
                loc2[jp + r] -= rate_dot * val1[p, r]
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
                        t1a[ia, ib, k] += f_ * loc1[k]
                        t1b[ia, ib, k] += f_ * loc2[k]
            for k in range(lo, hi + 1):
                loc0[k] = 0.0
                loc1[k] = 0.0
                loc2[k] = 0.0
            if not both:
                continue
            jq = idx2[q]
            for r in range(4):
                mloc0[jq + r] -= rate * val2[q, r]
                mloc1[jq + r] -= rate * b2 * val2[q, r]
                mloc2[jq + r] -= rate_dot * val2[q, r]
            if jq < lo2:
                lo2 = jq
            if jq + 3 > hi2:
                hi2 = jq + 3
            for rb in range(4):
                ib = idx2[q] + rb
                for ra in range(4):
                    ia = idx1[p] + ra
                    f_ = wpq * val2[q, rb] * val1[p, ra]
                    for k in range(lo2, hi2 + 1):
                        u0[ib, ia, k] += d * f_ * mloc0[k]
                        u1a[ib, ia, k] += f_ * mloc1[k]
                        u1b[ib, ia, k] += f_ * mloc2[k]
            for k in range(lo2, hi2 + 1):
                mloc0[k] = 0.0
                mloc1[k] = 0.0
                mloc2[k] = 0.0
    return t0, t1a, t1b, u0, u1a, u1b
