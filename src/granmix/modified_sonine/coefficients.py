r"""Modified first Sonine approximation to D*, D_p*, D'* (paper Sec. 5, ref. GFM09).

In the standard first Sonine approximation the unknowns of eqs. (3.5)-(3.7) are
A_i -> a_{i,1} f_{i,M} V (and likewise B_i, C_i) and the collision operators are evaluated with
the Maxwellians f_{i,M} (3.14). The *modified* first Sonine approximation (Garzó, Vega Reyes &
Montanero 2009) replaces, in both places, the Maxwellian by the HCS distribution with its
fourth cumulant,

.. math:: f_i^{(0)} = f_{i,M}\,[1 + a_{2,i} S^{(2)}(m_iV^2/2T_i)],\qquad
          \boldsymbol{\mathcal A}_i \to a_{i,1} f_i^{(0)}\mathbf V,\ \text{etc.}

What changes (derivation in docs/modified_sonine.md):

* The projections onto m_i V are unchanged: :math:`\int m_1\mathbf V\cdot f_1^{(0)}\mathbf V
  = d n_1T_1` for any isotropic f_1^{(0)} (T_1 *is* its second moment), so eqs. (3.19)-(3.21),
  the source moments of (3.11)-(3.13) and the time-derivative terms of (a14)-(a16) keep their
  form, and the first-Sonine solution keeps the form of eqs. (3.25)-(3.27).
* The collision frequency nu of eq. (a11) is evaluated with the non-Gaussian trial functions
  and reference distributions (like collisions drop out by momentum conservation):

  .. math:: \nu = -\frac{1}{dn_1T_1}\int m_1\mathbf V\cdot\bigl(J_{12}[f_1^{(0)}\mathbf V,
            f_2^{(0)}] - \delta\gamma J_{12}[f_1^{(0)}, f_2^{(0)}\mathbf V]\bigr),

  linearized in a_{2,1}, a_{2,2} and computed exactly with the quadrature engine
  (:mod:`granmix.quadrature.pair_tables`).
* gamma, zeta* and their x_1-derivatives are those of the HCS with cumulants
  (:func:`granmix.theory.hcs_cumulants.hcs_with_cumulants`).

For a_{2,i} = 0 and the Maxwellian gamma the result is identically the standard first Sonine
solution of :func:`granmix.diffusion_coefficients` (``order=1``) — tested.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..mixture import Mixture
from ..quadrature.pair_tables import linearized_pair_moment, pair_table
from ..theory.hcs import HomogeneousCoolingState
from ..theory.hcs_cumulants import hcs_with_cumulants, mass_groups
from ..theory.sonine import FLAG_NEGATIVE_D, FLAG_UNSTABLE

__all__ = ["ModifiedFirstSonine", "modified_first_sonine", "modified_collision_frequency"]


def _nu_star(g, x1, g1, g2, a21, a22):
    """nu* of eq. (a11) with the cumulant-corrected trial and reference distributions."""
    d = g.d
    tab = pair_table(d, g.m1, g.m2)
    b1, c1i, c1j = linearized_pair_moment(tab, "dV.V1", g1, g2, g.m1, g.m2, g.alpha_12, d)
    b2, c2i, c2j = linearized_pair_moment(tab, "dV.V2", g1, g2, g.m1, g.m2, g.alpha_12, d)
    k_trial_1 = b1 + c1i * a21 + c1j * a22
    k_trial_2 = b2 + c2i * a21 + c2j * a22
    x2 = 1.0 - x1
    nu = -g.m1 / (d * g1) * (x2 * k_trial_1 - x1 * g1 / g2 * k_trial_2)
    return nu / g.nu_0


def modified_collision_frequency(mixture: Mixture, hcs: HomogeneousCoolingState | None = None,
                                 *, include_cumulants: bool = True) -> np.ndarray:
    """nu* (eq. a11) with non-Gaussian HCS distributions; with ``include_cumulants=False`` the
    cumulants are set to zero (then, at the Maxwellian gamma, it equals eq. b1)."""
    if hcs is None:
        hcs = hcs_with_cumulants(mixture)
    shape = mixture.shape
    out = np.empty(int(np.prod(shape, dtype=int)))
    g1f, g2f, a1f, a2f = (np.broadcast_to(v, shape).ravel()
                          for v in (hcs.gamma_1, hcs.gamma_2, hcs.a2_1, hcs.a2_2))
    for g, x1, idx in mass_groups(mixture):
        scale = 1.0 if include_cumulants else 0.0
        out[idx] = _nu_star(g, x1, g1f[idx], g2f[idx], scale * a1f[idx], scale * a2f[idx])
    return out.reshape(shape)


@dataclass(frozen=True)
class ModifiedFirstSonine:
    """Modified first Sonine D*, D_p*, ``D'*``, Lambda (arrays of the mixture shape).

    ``hcs``: the :class:`~granmix.theory.hcs.HomogeneousCoolingState` with cumulants used;
    ``nu_star``: the modified collision frequency; ``flags``: bit mask as in
    :data:`granmix.FLAG_MEANINGS` (FLAG_UNSTABLE where nu* - zeta*/2 <= 0 or
    nu* - zeta* <= 0, FLAG_NEGATIVE_D where D* <= 0); flagged points are NaN.
    """

    mixture: Mixture
    D_star: np.ndarray
    D_p_star: np.ndarray
    D_prime_star: np.ndarray
    thermal_diffusion_factor: np.ndarray
    nu_star: np.ndarray
    hcs: HomogeneousCoolingState
    flags: np.ndarray


def modified_first_sonine(mixture: Mixture) -> ModifiedFirstSonine:
    r"""Modified first Sonine approximation: eqs. (3.25)-(3.27) with the modified nu*, gamma, zeta*.

    .. math::
        D_p^* = \frac{x_1(\gamma_1 - \mu/(x_2+\mu x_1))}{\nu^*-\tfrac32\zeta^*+\zeta^{*2}/2\nu^*},
        \quad D'^* = -\frac{\zeta^*}{2\nu^*}D_p^*,\quad
        D^* = \frac{\partial_{x_1}(x_1\gamma_1) + \partial_{x_1}\zeta^*\,(1-\zeta^*/2\nu^*)D_p^*}
                   {\nu^*-\zeta^*/2},

    and ``Lambda = D'*/(x_1 x_2 D*)`` (eq. 6.3), finite at x_1 = 0, 1.
    """
    if not isinstance(mixture, Mixture):
        raise TypeError(f"mixture must be a granmix.Mixture, got {type(mixture).__name__}")
    hcs = hcs_with_cumulants(mixture)
    nu = modified_collision_frequency(mixture, hcs)
    z, zp = hcs.zeta_star, hcs.d_zeta_star
    gam, g1 = hcs.temperature_ratio, hcs.gamma_1
    x1 = mixture.x_1
    x2 = 1.0 - x1
    mu = mixture.mass_ratio
    den_dp = (nu - z) * (2 * nu - z) / (2 * nu)
    den_d = nu - z / 2
    flags = np.where((den_d <= 0) | (nu - z <= 0), FLAG_UNSTABLE, 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        dp = x1 * (g1 - mu / (x2 + mu * x1)) / den_dp
        dprime = -z / (2 * nu) * dp
        d = (hcs.d_x1_gamma_1 + zp * (1 - z / (2 * nu)) * dp) / den_d
        dprime_red = (-z / (2 * nu) * (gam - mu) / ((1 + x1 * (gam - 1)) * (x2 + mu * x1))
                      / den_dp)
        lam = dprime_red / d
    flags = flags | np.where((flags == 0) & ~(d > 0), FLAG_NEGATIVE_D, 0)
    bad = flags != 0
    d, dp, dprime, lam = (np.where(bad, np.nan, v) for v in (d, dp, dprime, lam))
    return ModifiedFirstSonine(mixture, d, dp, dprime, lam, nu, hcs, flags)
