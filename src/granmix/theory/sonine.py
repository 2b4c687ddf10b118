r"""First and second Sonine solutions of the mass-flux integral equations (3.5)-(3.7).

The second Sonine approximation (3.15)-(3.17) turns the integral equations into the 9x9 linear
system (a28) for the reduced Sonine coefficients (3.24.2)

.. math:: X = \{a_{1,1}^*, b_{1,1}^*, c_{1,1}^*, a_{1,2}^*, a_{2,2}^*, b_{1,2}^*,
               b_{2,2}^*, c_{1,2}^*, c_{2,2}^*\}.

It was re-derived here from the integral equations (docs/theory.md): velocity moments with
m_1 V and S_i(V), the cooling operator -zeta(T d_T + p d_p) applied through the T- and
p-scaling of each moment *and* of the test function S_i (which depends on T), and the
constraint j_1 = -j_2 (a_{2,1} = -delta gamma a_{1,1} etc.). The result coincides with the
matrix (a29)-(a30) and column (a31) of the paper, whereas eq. (a10) as printed repeats
b_{i,2} where c_{i,2} belong and eq. (a20) has the sign of its a_{1,1} term reversed
(docs/errata.md).

Regular form
------------
X contains a_{1,1}* ~ 1/x_1 and a_{i,2}* ~ 1/x_i, which diverge in the tracer limits. We
therefore solve for the finite amplitudes

.. math:: U = \{x_1\gamma_1 a_{1,1}^*, x_1\gamma_1 b_{1,1}^*, x_1\gamma_1 c_{1,1}^*,
               x_1 a_{1,2}^*, x_2 a_{2,2}^*, x_1 b_{1,2}^*, x_2 b_{2,2}^*,
               x_1 c_{1,2}^*, x_2 c_{2,2}^*\}
             = \{-D^*, -D_p^*, -D'^*, \dots\}

(eq. 3.24.1), with the rows of species i multiplied by x_i. Every matrix element is then a
finite expression in x_1 (the explicit x_j factors of the cross frequencies are divided out
analytically, :class:`granmix.theory.collision.CollisionFrequencies`), so x_1 = 0 and
x_1 = 1 are ordinary points and give the limits x_1 -> 0, 1 exactly.
"""

from __future__ import annotations

import numpy as np

from .collision import CollisionFrequencies
from .hcs import HomogeneousCoolingState

__all__ = [
    "UNKNOWNS",
    "FLAG_UNSTABLE",
    "FLAG_NOT_CONVERGED",
    "FLAG_SINGULAR",
    "FLAG_NEGATIVE_D",
    "FLAG_UNSTABLE_DIFFUSION",
    "hurwitz_stable",
    "second_sonine_stable",
    "second_sonine_system",
    "solve_second_sonine",
    "first_sonine",
    "tracer_limit_thermal_diffusion",
]

#: Names of the components of the regular unknown vector U (see module docstring).
UNKNOWNS = (
    "minus_D_star",
    "minus_D_p_star",
    "minus_D_prime_star",
    "x_1_a_12_star",
    "x_2_a_22_star",
    "x_1_b_12_star",
    "x_2_b_22_star",
    "x_1_c_12_star",
    "x_2_c_22_star",
)

#: flag bit: the pressure/thermal-diffusion (b, c) moment equations have an eigenvalue with
#: non-positive real part: no stable normal solution, D_p*, D'* and Lambda are undefined
#: (and so is D* for 0 < x_1 < 1, which couples to D_p* through d zeta*/d x_1)
FLAG_UNSTABLE = 1
#: flag bit: the second-Sonine system is numerically singular
FLAG_SINGULAR = 2
#: flag bit: D* <= 0, outside the domain where the Navier-Stokes mass flux is diffusive
FLAG_NEGATIVE_D = 4
#: flag bit: the mutual-diffusion (a) moment equations are unstable: D* is undefined
FLAG_UNSTABLE_DIFFUSION = 8
#: flag bit (converged solution only): the speed-grid solution did not reach its tolerance
#: (Newton's method for the HCS, or the grid cut-off at the largest allowed speed)
FLAG_NOT_CONVERGED = 16

_A = [0, 3, 4]  # a-unknowns: -D*, x1 a12*, x2 a22*
_B = [1, 5, 6]  # b-unknowns
_C = [2, 7, 8]  # c-unknowns
_A_ROWS, _A_COLS = np.array(_A)[:, None], np.array(_A)[None, :]


def _sources(mass_ratio, x_1, hcs: HomogeneousCoolingState):
    """x_i-scaled right-hand side, the column (a31) times the row factors x_i."""
    x2 = 1.0 - x_1
    g1, g2 = hcs.gamma_1, hcs.gamma_2
    y = np.zeros(np.broadcast(x_1, g1, mass_ratio).shape + (9,))
    y[..., 0] = -hcs.d_x1_gamma_1 / g1
    y[..., 1] = -x_1 * (1.0 - mass_ratio / (g1 * (x2 + mass_ratio * x_1)))
    y[..., 3] = -x_1 * hcs.d_gamma_1_squared / (2.0 * g1**3)
    y[..., 4] = -x2 * hcs.d_gamma_2_squared / (2.0 * g2**3)
    y[..., 7] = -x_1 / g1
    y[..., 8] = -x2 / g2
    return y


def second_sonine_system(mass_ratio, x_1, hcs: HomogeneousCoolingState, f: CollisionFrequencies):
    r"""Assemble the regular 9x9 system  :math:`\tilde\Omega U = \tilde Y` (broadcast, (...,9,9)).

    Row/column order as :data:`UNKNOWNS`. Equivalent to (a28)-(a31) with
    :math:`\tilde\Omega = R\,\Omega\,S^{-1}`, :math:`\tilde Y = R\,Y`, R = diag(x_i of each row),
    S = diag(x_1\gamma_1, x_1\gamma_1, x_1\gamma_1, x_1, x_2, x_1, x_2, x_1, x_2).
    """
    x1 = np.asarray(x_1, dtype=float)
    x2 = 1.0 - x1
    g1, g2 = hcs.gamma_1, hcs.gamma_2
    z, zp = hcs.zeta_star, hcs.d_zeta_star
    nu = f.nu
    w12 = (f.Delta_12 - z / g1) / g1  # omega*_12 / gamma_1            (a32)
    w21 = -hcs.temperature_ratio * (f.Delta_21 - z / g2) / g1  # x2 omega*_21/(x1 gamma_1)
    t11, t12 = f.tau_11, x1 * f.tau_12_over_x_2
    n12 = x1 * f.nu_12_over_x_2
    n21 = x2 * f.nu_21_over_x_1
    shape = np.broadcast(x1, z, nu, f.nu_11, f.nu_22).shape
    M = np.zeros(shape + (9, 9))
    # rows 1-3: first-Sonine (V-moment) equations of species 1, (a14)-(a16) (a16 corrected)
    M[..., 0, 0] = (nu - z / 2) / g1
    M[..., 0, 1] = -zp / g1
    M[..., 0, 2] = -zp / g1
    M[..., 0, 3] = t11
    M[..., 0, 4] = t12
    M[..., 1, 1] = (nu - 1.5 * z) / g1
    M[..., 1, 2] = -z / g1
    M[..., 1, 5] = t11
    M[..., 1, 6] = t12
    M[..., 2, 2] = nu / g1
    M[..., 2, 1] = 0.5 * z / g1
    M[..., 2, 7] = t11
    M[..., 2, 8] = t12
    # rows 4-9: S_i-moment equations (a20)-(a22) of species 1 and their 1<->2 images
    M[..., 3, 0] = w12
    M[..., 3, 3] = f.nu_11 - 1.5 * z
    M[..., 3, 4] = n12
    M[..., 3, 5] = -zp
    M[..., 3, 7] = -zp
    M[..., 4, 0] = w21
    M[..., 4, 3] = n21
    M[..., 4, 4] = f.nu_22 - 1.5 * z
    M[..., 4, 6] = -zp
    M[..., 4, 8] = -zp
    M[..., 5, 1] = w12
    M[..., 5, 5] = f.nu_11 - 2.5 * z
    M[..., 5, 6] = n12
    M[..., 5, 7] = -z
    M[..., 6, 1] = w21
    M[..., 6, 5] = n21
    M[..., 6, 6] = f.nu_22 - 2.5 * z
    M[..., 6, 8] = -z
    M[..., 7, 2] = w12
    M[..., 7, 5] = 0.5 * z
    M[..., 7, 7] = f.nu_11 - z
    M[..., 7, 8] = n12
    M[..., 8, 2] = w21
    M[..., 8, 6] = 0.5 * z
    M[..., 8, 7] = n21
    M[..., 8, 8] = f.nu_22 - z
    return M, _sources(mass_ratio, x1, hcs)


def _inv3(A):
    """Inverse and relative determinant of stacked 3x3 matrices (adjugate formula)."""
    a, b, c = A[..., 0, 0], A[..., 0, 1], A[..., 0, 2]
    d, e, f = A[..., 1, 0], A[..., 1, 1], A[..., 1, 2]
    g, h, i = A[..., 2, 0], A[..., 2, 1], A[..., 2, 2]
    co00, co01, co02 = e * i - f * h, f * g - d * i, d * h - e * g
    det = a * co00 + b * co01 + c * co02
    adj = np.empty_like(A)
    adj[..., 0, 0], adj[..., 1, 0], adj[..., 2, 0] = co00, co01, co02
    adj[..., 0, 1], adj[..., 1, 1], adj[..., 2, 1] = c * h - b * i, a * i - c * g, b * g - a * h
    adj[..., 0, 2], adj[..., 1, 2], adj[..., 2, 2] = b * f - c * e, c * d - a * f, a * e - b * d
    scale = np.sqrt(np.prod(np.sum(A * A, axis=-1), axis=-1))
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = adj / det[..., None, None]
        rel = np.abs(det) / scale
    return inv, rel


def _mv(A, x):
    return np.einsum("...ij,...j->...i", A, x)


def hurwitz_stable(M):
    r"""True where every eigenvalue of the stacked square matrices M has a positive real part.

    The characteristic polynomial det(lambda I + M) is built by the Faddeev-LeVerrier
    recursion and tested with the Routh array (Routh-Hurwitz criterion): vectorized, no
    eigenvalue solver. A zero in the first column (marginal stability) counts as unstable.
    """
    M = np.asarray(M, dtype=float)
    n = M.shape[-1]
    if n == 3:  # closed form: det(lambda I + M) = lambda^3 + a1 lambda^2 + a2 lambda + a3
        a1 = M[..., 0, 0] + M[..., 1, 1] + M[..., 2, 2]
        a2 = (M[..., 0, 0] * M[..., 1, 1] - M[..., 0, 1] * M[..., 1, 0]
              + M[..., 0, 0] * M[..., 2, 2] - M[..., 0, 2] * M[..., 2, 0]
              + M[..., 1, 1] * M[..., 2, 2] - M[..., 1, 2] * M[..., 2, 1])
        a3 = (M[..., 0, 0] * (M[..., 1, 1] * M[..., 2, 2] - M[..., 1, 2] * M[..., 2, 1])
              - M[..., 0, 1] * (M[..., 1, 0] * M[..., 2, 2] - M[..., 1, 2] * M[..., 2, 0])
              + M[..., 0, 2] * (M[..., 1, 0] * M[..., 2, 1] - M[..., 1, 1] * M[..., 2, 0]))
        return (a1 > 0) & (a3 > 0) & (a1 * a2 > a3)
    eye = np.eye(n)
    c = [np.ones(M.shape[:-2])]
    Mk = np.zeros_like(M)
    for k in range(1, n + 1):
        Mk = M @ Mk + c[-1][..., None, None] * eye
        c.append(-np.trace(M @ Mk, axis1=-2, axis2=-1) / k)
    # det(lambda I + M) = sum_k (-1)^k c_k lambda^{n-k}
    a = [(-1) ** k * c[k] for k in range(n + 1)]
    zero = np.zeros_like(a[0])
    row_prev = [a[k] for k in range(0, n + 1, 2)]
    row = [a[k] for k in range(1, n + 1, 2)]
    stable = (a[0] > 0) & (row[0] > 0) if row else a[0] > 0
    for _ in range(n - 1):
        width = len(row_prev)
        row = row + [zero] * (width - len(row))
        with np.errstate(divide="ignore", invalid="ignore"):
            nxt = [(row[0] * row_prev[j + 1] - row_prev[0] * row[j + 1]) / row[0]
                   if j + 1 < width else zero for j in range(width - 1)]
        if not nxt:
            break
        stable &= nxt[0] > 0
        row_prev, row = row, nxt
    return stable


def second_sonine_stable(M, hcs: HomogeneousCoolingState, x_1=None):
    r"""Stability of the second-Sonine moment equations (all eigenvalues with Re > 0).

    Structure of the spectrum (derived in docs/theory.md): writing the a-block of the
    regular matrix with its first row multiplied by gamma_1 (which makes it similar to the
    paper's Omega) as K_a, the b- and c-equations are
    I (x) (K - zeta* H) - zeta* F (x) G with F = [[3/2, 1], [-1/2, 0]] (eigenvalues 1, 1/2),
    so the nine eigenvalues of Omega are those of K_a (twice) and of K_a - zeta*/2 (once).
    The a-equations (mutual diffusion) are block-triangular over (b, c) and own the spectrum
    of K_a; the (b, c) equations own K_a and K_a - zeta*/2. With zeta* >= 0, returns
    ``(stable_a, stable_bc)`` from 3x3 Routh-Hurwitz tests. In the tracer limits (``x_1`` = 0
    or 1) D* needs only the tracer's 2x2 part of K_a (the host's own S-equation does not feed
    back), so ``stable_a`` tests that block there. The first-Sonine restriction is
    nu* - zeta*/2 > 0 (a) and nu* - zeta* > 0 (b, c; cf. eq. 3.26).
    """
    Ka = np.array(M[..., _A, :][..., :, _A], copy=True)
    Ka[..., 0, :] *= np.asarray(hcs.gamma_1)[..., None]
    z = np.asarray(hcs.zeta_star)
    stable_full = hurwitz_stable(Ka)
    shifted = Ka - 0.5 * np.maximum(z, 0.0)[..., None, None] * np.eye(3)
    stable_bc = stable_full & hurwitz_stable(shifted)
    stable_a = stable_full
    if x_1 is not None:
        x1 = np.broadcast_to(x_1, stable_full.shape)
        for end, keep in ((0.0, [0, 1]), (1.0, [0, 2])):
            where = x1 == end
            if np.any(where):
                B = Ka[..., keep, :][..., :, keep]
                tr = B[..., 0, 0] + B[..., 1, 1]
                det = B[..., 0, 0] * B[..., 1, 1] - B[..., 0, 1] * B[..., 1, 0]
                stable_a = np.where(where, (tr > 0) & (det > 0), stable_a)
    return stable_a, stable_bc


def solve_second_sonine(M, y, hcs: HomogeneousCoolingState, *, singular_tol: float = 1e-13):
    r"""Solve the regular system with the structure of its spectrum; returns (U, singular_mask).

    With G = diag(1/gamma_1, 1, 1) and M_aa the a-block, the (b, c) equations read
    I (x) (K - zeta* H) - zeta* F (x) G with F = [[3/2, 1], [-1/2, 0]] = W diag(1, 1/2) W^-1,
    W = [[2, 1], [-1, -1]] (docs/theory.md), and K - zeta* H - zeta* G/2 = M_aa. In the variables
    (p, q) = W^-1 (u_b, u_c) they decouple:

    .. math:: (M_{aa} - 	frac12\zeta^* G)\,p = y_b + y_c,\qquad M_{aa}\,q = -y_b - 2y_c,

    u_b = 2p + q, u_c = -p - q; the a-equations couple to (b, c) only through
    -zeta*' G (u_b + u_c) = -zeta*' G p, so M_aa u_a = y_a + zeta*' G p. Two closed-form 3x3
    inverses per point. A block whose determinant is below ``singular_tol`` relative to the
    product of its row norms marks the point singular. (Equality with a dense solve of the
    assembled 9x9 system is tested.)
    """
    Maa = M[..., _A_ROWS, _A_COLS]
    g1 = np.asarray(hcs.gamma_1)
    z = np.asarray(hcs.zeta_star)
    zp = np.asarray(hcs.d_zeta_star)
    ya, yb, yc = y[..., _A], y[..., _B], y[..., _C]
    G = np.ones(np.shape(ya))
    G[..., 0] = 1.0 / g1
    Mp = Maa.copy()
    idx = np.arange(3)
    Mp[..., idx, idx] -= 0.5 * z[..., None] * G
    Ip, rel_p = _inv3(Mp)
    Ia, rel_a = _inv3(Maa)
    pvec = _mv(Ip, yb + yc)
    qvec = _mv(Ia, -yb - 2.0 * yc)
    U = np.empty(np.shape(y))
    U[..., _B] = 2.0 * pvec + qvec
    U[..., _C] = -pvec - qvec
    U[..., _A] = _mv(Ia, ya + zp[..., None] * G * pvec)
    singular = (rel_p < singular_tol) | (rel_a < singular_tol)
    singular |= ~np.all(np.isfinite(U), axis=-1)
    return U, singular


def tracer_limit_thermal_diffusion(mass_ratio, hcs: HomogeneousCoolingState,
                                   f: CollisionFrequencies):
    r"""``lim_{x_1 -> 0} D'*[2]/x_1`` from the second-Sonine system, without 0/0.

    At small x_1 the species-1 (b, c) unknowns V_1 = (U_2, U_3, U_6, U_8) are proportional to
    x_1: their rows read A_1 V_1 + x_1 C_12 V_2 = x_1 r_1 (C_12 holds tau_12*/x_2 and
    nu_12*/x_2), while the host unknowns V_2 = (U_7, U_9) obey C_21 V_1 + A_2 V_2 = r_2.
    With V_1 = x_1 W_1 the system for (W_1, V_2) is regular; at x_1 = 0 it decouples:
    V_2 = A_2^{-1} r_2 and W_1 = A_1^{-1}(r_1 - C_12 V_2); the limit is -W_1[U_3].
    All inputs must be evaluated at x_1 = 0.
    """
    if np.any(np.asarray(hcs.gamma_2) != 1.0):
        raise ValueError("tracer_limit_thermal_diffusion needs quantities at x_1 = 0")
    x1 = np.zeros(np.shape(hcs.gamma_1))
    M, y = second_sonine_system(mass_ratio, x1, hcs, f)
    s1 = [1, 2, 5, 7]
    s2 = [6, 8]
    A1 = M[..., s1, :][..., :, s1]
    A2 = M[..., s2, :][..., :, s2]
    r2 = y[..., s2]
    t12, n12 = f.tau_12_over_x_2, f.nu_12_over_x_2
    C12 = np.zeros(A1.shape[:-2] + (4, 2))
    C12[..., 0, 0] = t12  # U_2 row couples to U_7 through x_1 tau_12*/x_2
    C12[..., 1, 1] = t12  # U_3 row couples to U_9
    C12[..., 2, 0] = n12  # U_6 row couples to U_7 through x_1 nu_12*/x_2
    C12[..., 3, 1] = n12  # U_8 row couples to U_9
    r1 = np.zeros(A1.shape[:-2] + (4,))
    r1[..., 0] = -(1.0 - mass_ratio / hcs.gamma_1)  # Y_2/x_1 at x_1 = 0
    r1[..., 3] = -1.0 / hcs.gamma_1  # Y_8/x_1
    V2 = np.linalg.solve(A2, r2[..., None])[..., 0]
    W1 = np.linalg.solve(A1, (r1 - _mv(C12, V2))[..., None])[..., 0]
    return -W1[..., 1]


def first_sonine(mass_ratio, x_1, hcs: HomogeneousCoolingState, f: CollisionFrequencies):
    r"""First Sonine approximation, eqs. (3.25)-(3.27).

    .. math::
        D_p^*[1] = \frac{x_1(\gamma_1 - \mu/(x_2+\mu x_1))}{\nu^* - \tfrac32\zeta^*
                   + \zeta^{*2}/(2\nu^*)},\quad
        D'^*[1] = -\frac{\zeta^*}{2\nu^*} D_p^*[1],\quad
        D^*[1] = \frac{(\partial_{x_1} x_1\gamma_1)_{p,T}
                 + (\partial_{x_1}\zeta^*)_{p,T}(1-\zeta^*/2\nu^*) D_p^*[1]}{\nu^*-\zeta^*/2}.

    Identical to :func:`solve_second_sonine` with the second-Sonine amplitudes forced to
    zero (tested). Returns ``(D*, D_p*, D'*, D'*/(x_1 x_2), stable_a, stable_bc)``: the
    first-Sonine matrix (rows 1-3 of a29-a30) has the eigenvalues nu* - zeta*/2 (a-equation,
    and b-c) and nu* - zeta* (b-c); D_p* diverges where nu* = zeta*. ``D'*/(x_1 x_2)`` is written
    with gamma_1 - mu/(x_2 + mu x_1) = x_2 (gamma - mu)/((x_2 + x_1 gamma)(x_2 + mu x_1)), so it
    is finite at x_1 = 0 and 1 (the limit of Lambda[1], eq. 6.5).
    """
    x1 = np.asarray(x_1, dtype=float)
    x2 = 1.0 - x1
    nu, z, zp = f.nu, hcs.zeta_star, hcs.d_zeta_star
    gam = hcs.temperature_ratio
    den_dp = (nu - z) * (2 * nu - z) / (2 * nu)  # = nu - 3z/2 + z^2/(2 nu)
    den_d = nu - z / 2
    stable_a = den_d > 0
    stable_bc = stable_a & (nu - z > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        # D_p*/(x_1 x_2), free of the cancellation gamma_1 - mu/(x_2 + mu x_1) -> 0 at x_1 -> 1
        dp_red = (gam - mass_ratio) / ((x2 + x1 * gam) * (x2 + mass_ratio * x1)) / den_dp
        dp = x1 * x2 * dp_red
        dprime = -z / (2 * nu) * dp
        d = (hcs.d_x1_gamma_1 + zp * (1 - z / (2 * nu)) * dp) / den_d
        dprime_red = -z / (2 * nu) * dp_red
    return d, dp, dprime, dprime_red, stable_a, stable_bc
