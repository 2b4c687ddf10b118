r"""BNE/RBNE phase diagrams: the boundary Lambda = 0 in the (sigma_1/sigma_2, m_1/m_2) plane
(Sec. 6).

The thermal diffusion factor ``Lambda = D'*/(x_1 x_2 D*)`` (eq. 6.3) is evaluated on a
rectangular grid of diameter ratio omega = sigma_1/sigma_2 (linear) and mass ratio
mu = m_1/m_2 (logarithmic) in *one* vectorized call of the theory (a 400 x 400 grid takes about
a second per Sonine order), and the zero level set (eq. 6.4, D'* = 0) is traced by marching
squares (contourpy, the contouring library behind matplotlib) on the grid of (omega, ln mu),
with linear interpolation inside each cell. Grid points where the theory has no stable normal
solution (NaN, see :data:`granmix.FLAG_MEANINGS`) are masked and never produce a boundary.

Sign convention (paper Sec. 6): with sigma_1 >= sigma_2 and the hot plate below, Lambda > 0 is
the Brazil-nut effect (BNE, large particles rise), Lambda < 0 the reverse effect (RBNE).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import cast

import contourpy
import numpy as np

from .mixture import Mixture, ParameterError
from .resources import check_memory
from .theory.collision import collision_frequencies
from .theory.diffusion import diffusion_coefficients
from .theory.hcs import homogeneous_cooling_state

__all__ = ["PhaseDiagram", "phase_diagram", "boundary_mass_ratio"]


@dataclass(frozen=True)
class PhaseDiagram:
    """Lambda on a grid and its zero level set, for one Sonine order.

    ``diameter_ratio`` (n_omega,), ``mass_ratio`` (n_mu,), ``Lambda`` (n_mu, n_omega);
    ``boundaries``: list of (k, 2) arrays of (sigma_1/sigma_2, m_1/m_2) points along each
    connected piece of Lambda = 0; ``parameters``: the fixed mixture parameters.
    """

    order: int
    diameter_ratio: np.ndarray
    mass_ratio: np.ndarray
    Lambda: np.ndarray
    boundaries: list
    parameters: dict

    @property
    def regime(self) -> np.ndarray:
        """+1 BNE (Lambda > 0), -1 RBNE (Lambda < 0), 0 where Lambda is 0 or NaN."""
        return np.where(np.isnan(self.Lambda), 0, np.sign(self.Lambda)).astype(int)


def _grid_mixture(dimension, mole_fraction, alpha_11, alpha_22, alpha_12, omega, mu):
    return Mixture(dimension, mole_fraction, mu[:, None], omega[None, :], alpha_11, alpha_22,
                   alpha_12)


def phase_diagram(
    *,
    dimension: int = 3,
    mole_fraction: float,
    alpha_11: float,
    alpha_22: float,
    alpha_12: float,
    orders=(1, 2),
    diameter_ratio_range=(1.0, 5.0),
    mass_ratio_range=(0.05, 20.0),
    resolution: int | tuple[int, int] = 400,
) -> dict[int, PhaseDiagram]:
    """Phase diagrams for the requested Sonine ``orders`` (1 and/or 2) at fixed x_1 and alphas.

    ``resolution`` is the number of grid points per axis (or (n_omega, n_mu)). Returns
    {order: PhaseDiagram}. Both orders share one HCS solve.
    """
    orders = tuple(int(o) for o in np.atleast_1d(orders))
    if not orders or any(o not in (1, 2) for o in orders):
        raise ParameterError(f"orders must be 1 and/or 2, got {orders!r}")
    n_om, n_mu = cast(tuple[int, int], (resolution, resolution) if np.isscalar(resolution)
                      else resolution)
    if int(n_om) < 2 or int(n_mu) < 2:
        raise ParameterError(f"resolution must be at least 2 points per axis, got {resolution!r}")
    # the grid is solved whole: HCS, frequencies and the second-Sonine system (9 x 9) per
    # point, about 1.5 kB
    check_memory(1500.0 * int(n_om) * int(n_mu), f"a phase diagram of {int(n_om)} x "
                 f"{int(n_mu)} points", "use a lower resolution")
    (o_lo, o_hi), (m_lo, m_hi) = diameter_ratio_range, mass_ratio_range
    if not (0 < o_lo < o_hi) or not (0 < m_lo < m_hi):
        raise ParameterError(
            "diameter_ratio_range and mass_ratio_range must be increasing pairs of positive "
            f"numbers, got {diameter_ratio_range!r} and {mass_ratio_range!r}")
    omega = np.linspace(o_lo, o_hi, int(n_om))
    mu = np.geomspace(m_lo, m_hi, int(n_mu))
    mix = _grid_mixture(dimension, mole_fraction, alpha_11, alpha_22, alpha_12, omega, mu)
    hcs = homogeneous_cooling_state(mix)
    freq = collision_frequencies(mix, hcs.temperature_ratio)
    params = dict(dimension=int(dimension), mole_fraction=float(mole_fraction),
                  alpha_11=float(alpha_11), alpha_22=float(alpha_22), alpha_12=float(alpha_12))
    out = {}
    for order in orders:
        lam = diffusion_coefficients(mix, order, hcs=hcs, frequencies=freq).thermal_diffusion_factor
        lam = np.broadcast_to(lam, (mu.size, omega.size))
        out[order] = PhaseDiagram(order, omega, mu, np.array(lam), _zero_lines(omega, mu, lam),
                                  params)
    return out


def _zero_lines(omega, mu, lam):
    z = np.ma.masked_invalid(lam)
    gen = contourpy.contour_generator(omega, np.log(mu), z, line_type="Separate")
    lines = []
    for seg in gen.lines(0.0):
        seg = np.asarray(seg, dtype=float)
        if seg.shape[0] < 2:
            continue
        pts = np.column_stack([seg[:, 0], np.exp(seg[:, 1])])
        if pts[0, 0] > pts[-1, 0]:
            pts = pts[::-1]
        lines.append(pts)
    lines.sort(key=lambda p: -p.shape[0])
    return lines


def boundary_mass_ratio(diagram: PhaseDiagram, diameter_ratio) -> np.ndarray:
    """m_1/m_2 on the longest boundary piece at the given sigma_1/sigma_2 (NaN outside it)."""
    if not diagram.boundaries:
        return np.full(np.shape(diameter_ratio), np.nan)
    pts = diagram.boundaries[0]
    order = np.argsort(pts[:, 0])
    x, y = pts[order, 0], np.log(pts[order, 1])
    q = np.asarray(diameter_ratio, dtype=float)
    return np.where((q < x[0]) | (q > x[-1]), np.nan, np.exp(np.interp(q, x, y)))
