"""The converged HCS distributions against the Maxwellian (``granmix hcs``).

:func:`write_hcs_distributions` evaluates
:func:`granmix.theory.converged.hcs_distributions` for one mixture and writes the CSV (c,
phi_1, phi_2, the Maxwellian and the first-Sonine shape M[1 + a_2,i S_2(c^2)] with the
converged a_2,i) and a two-panel plot: phi_i(c) on a log scale with the Maxwellian, and
phi_i/phi_M against c, where the overpopulated high-energy tails show. Values below
:data:`PLOT_FLOOR` of phi_i(0) are not drawn: there the grid's round-off (about 1e-14 of the
peak) is of the order of the function.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io import atomic_write_text
from ..mixture import Mixture
from ..quadrature.laguerre import sonine_s2
from .base import image_format, save_figure
from .style import COLORS, new_figure

__all__ = ["hcs_table", "plot_hcs_distributions", "write_hcs_distributions", "PLOT_FLOOR"]

#: phi_i is drawn where it exceeds this fraction of phi_i(0)
PLOT_FLOOR = 1e-11


def hcs_table(mixture: Mixture, c_max: float = 6.0, points: int = 241, level: int = 1) -> dict:
    """The data of ``granmix hcs``: :func:`~granmix.theory.converged.hcs_distributions` plus
    the first-Sonine shapes ``sonine_1``, ``sonine_2`` = phi_M [1 + a_2,i S_2(c^2)]."""
    from ..theory.converged import hcs_distributions

    data = hcs_distributions(mixture, c_max, points, level)
    d = int(mixture.dimension)
    s2 = sonine_s2(np.asarray(data["c"]) ** 2, d)
    for i in (1, 2):
        data[f"sonine_{i}"] = np.asarray(data["maxwellian"]) * (1 + float(data[f"a2_{i}"]) * s2)
    return data


def plot_hcs_distributions(data: dict, title: str = ""):
    """Two panels: log phi_i(c) with the Maxwellian; phi_i/phi_M (log scale) with the
    first-Sonine shape 1 + a_2,i S_2(c^2)."""
    fig, (ax, ratio) = new_figure(2)
    c = np.asarray(data["c"])
    maxw = np.asarray(data["maxwellian"])
    ax.semilogy(c, maxw, color="0.4", linestyle=(0, (5, 2.5)), label="Maxwellian")
    for i, color in zip((1, 2), COLORS):
        phi = np.asarray(data[f"phi_{i}"])
        shown = phi > PLOT_FLOOR * phi[0]
        shown &= np.cumprod(shown).astype(bool)  # up to the first value below the floor
        ax.semilogy(c[shown], phi[shown], color=color, label=f"species {i}")
        ratio.plot(c[shown], phi[shown] / maxw[shown], color=color, label=f"species {i}")
        sonine = np.asarray(data[f"sonine_{i}"]) / maxw
        ratio.plot(c[shown], sonine[shown], color=color, linestyle=(0, (1, 1.6)),
                   label=f"1 + a2,{i} S2 (a2,{i} = {float(data[f'a2_{i}']):.4f})")
    ax.set_xlabel(r"$c = V/\sqrt{2T_i/m_i}$")
    ax.set_ylabel(r"$\varphi_i(c)$")
    ax.legend(loc="lower left")
    ratio.set_yscale("log")
    ratio.set_xlabel(r"$c$")
    ratio.set_ylabel(r"$\varphi_i/\varphi_M$")
    ratio.legend(loc="upper left")
    if title:
        fig.suptitle(title, fontsize=8)
    return fig


def write_hcs_distributions(mixture: Mixture, folder, c_max: float = 6.0, points: int = 241,
                            image: str = "hcs_distributions.png",
                            level: int = 1) -> tuple[Path, Path, dict]:
    """Write ``folder/hcs_distributions.csv`` and the plot ``folder/<image>`` (atomically);
    returns (csv path, image path, data)."""
    folder = Path(folder)
    image_format(folder / image)  # an unknown suffix is refused before any computation
    data = hcs_table(mixture, c_max, points, level)
    cols = ["c", "phi_1", "phi_2", "maxwellian", "sonine_1", "sonine_2"]
    lines = [",".join(cols)]
    lines += [",".join(repr(float(data[k][n])) for k in cols) for n in range(len(data["c"]))]
    csv_path = atomic_write_text(folder / "hcs_distributions.csv", "\n".join(lines) + "\n")
    p = mixture.as_dict()
    title = (f"d={int(p['dimension'])}, x1={float(p['mole_fraction']):g}, "
             f"m1/m2={float(p['mass_ratio']):g}, s1/s2={float(p['diameter_ratio']):g}, "
             f"alpha = {float(p['alpha_11']):g}, {float(p['alpha_22']):g}, "
             f"{float(p['alpha_12']):g}; T1/T2 = {float(data['temperature_ratio']):.5g}")
    png = save_figure(plot_hcs_distributions(data, title), folder / image)
    return Path(csv_path), Path(png), data
