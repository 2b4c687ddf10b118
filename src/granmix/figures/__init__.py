"""Every figure of the paper, regenerated from granmix (issue 4).

:data:`FIGURES` lists the :class:`~granmix.figures.base.FigureSpec` of each figure in the
paper's order; :data:`GROUPS` maps a group name to the module whose ``compute(quick)`` provides
the data of its figures. Figures after the paper's 15 go beyond it (Fig. 16: convergence of the
Sonine expansion; Fig. 17: the error of the Sonine approximations against the converged
solution; Figs. 18-20: the slab DSMC of thermal-diffusion segregation).
:func:`granmix.figures.reproduce.reproduce` writes PNG, PDF and CSV of each and
:mod:`granmix.figures.report` the HTML report.
"""

from __future__ import annotations

from . import (
    alpha_dependence,
    concentration,
    convergence,
    phase,
    segregation,
    self_diffusion,
    slab_dsmc,
    sonine_error,
    tracer,
)
from .base import FigureSpec

GROUPS = {
    "self_diffusion": self_diffusion,
    "tracer": tracer,
    "alpha_dependence": alpha_dependence,
    "concentration": concentration,
    "segregation": segregation,
    "phase": phase,
    "convergence": convergence,  # Fig. 16, beyond the paper (issue 5)
    "sonine_error": sonine_error,  # Fig. 17, beyond the paper (issue 13)
    "slab_dsmc": slab_dsmc,  # Figs. 18-20, beyond the paper (issue 12)
}

FIGURES: list[FigureSpec] = [spec for module in GROUPS.values() for spec in module.FIGURES]
FIGURES.sort(key=lambda s: s.number)

__all__ = ["FIGURES", "GROUPS", "FigureSpec", "figure_by_name"]


def figure_by_name(name: str) -> FigureSpec:
    """The spec named ``name`` (``fig04_D_alpha``), or by number (``4``, ``fig4``, ``fig04``)."""
    key = str(name).strip().lower()
    for spec in FIGURES:
        if key in (spec.name, str(spec.number), f"fig{spec.number}", f"fig{spec.number:02d}"):
            return spec
    known = ", ".join(s.name for s in FIGURES)
    raise KeyError(f"unknown figure {name!r}; known: {known} "
                   f"(or their numbers 1-{FIGURES[-1].number})")
