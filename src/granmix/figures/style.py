"""One visual language for every figure (matplotlib, Agg backend).

* Sonine approximations by line style: first Sonine dashed, modified first Sonine dotted,
  second Sonine solid (as in the paper's captions), the converged solution heavy dash-dot;
  DSMC: open symbols with error bars.
* One colour per value of the varied parameter (mass ratio, size ratio, mole fraction, ...),
  the same colour for every approximation of that value.
* Sized for a journal column (3.4 x 2.6 in; two panels 7 x 2.6 in), fonts readable when
  printed at that size; PNG at 200 dpi, PDF vector.
"""

from __future__ import annotations

from typing import Any

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt

__all__ = ["APPROXIMATIONS", "COLORS", "RC", "new_figure", "sonine_line", "dsmc_points",
           "approximation_legend", "note", "SINGLE", "DOUBLE"]

SINGLE = (3.4, 2.6)
DOUBLE = (7.0, 2.7)

#: label and line style of each approximation
APPROXIMATIONS: dict[str, dict[str, Any]] = {
    "first": {"label": "first Sonine", "linestyle": (0, (5, 2.5)), "linewidth": 1.3},
    "modified": {"label": "modified first Sonine", "linestyle": (0, (1, 1.6)), "linewidth": 1.6},
    "second": {"label": "second Sonine", "linestyle": "-", "linewidth": 1.4},
    # the converged solution (docs/converged.md): dash-dot, heavier
    "converged": {"label": "converged", "linestyle": (0, (6, 1.5, 1.2, 1.5)), "linewidth": 1.9},
}

#: colour cycle for the varied parameter (colour-blind friendly, Okabe-Ito)
COLORS = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000")

RC: dict[Any, Any] = {  # matplotlib types the keys as a Literal of every rc name
    "font.size": 8.5,
    "axes.labelsize": 9,
    "axes.titlesize": 9,
    "legend.fontsize": 7,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "axes.linewidth": 0.8,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "xtick.top": True,
    "ytick.right": True,
    "legend.frameon": False,
    "figure.dpi": 100,
    "savefig.dpi": 200,
    "savefig.bbox": "tight",
    "pdf.fonttype": 42,
    "mathtext.fontset": "dejavuserif",
}


def new_figure(panels: int = 1, ax=None):
    """(figure, [axes]) for ``panels`` side-by-side panels, or wrap the given ``ax``.

    When ``ax`` is given (a single Axes, or a sequence of ``panels`` Axes) nothing is created.
    """
    if ax is not None:
        axes = list(ax) if isinstance(ax, (list, tuple)) else [ax]
        if len(axes) != panels:
            raise ValueError(f"this figure has {panels} panel(s); got {len(axes)} axes")
        return axes[0].figure, axes
    with plt.rc_context(RC):
        fig, axs = plt.subplots(1, panels, figsize=SINGLE if panels == 1 else DOUBLE,
                                squeeze=False, layout="constrained")
    return fig, list(axs[0])


def sonine_line(ax, x, y, approximation: str, color, label: str | None = None, **kw):
    """Plot one theory curve in the style of its approximation."""
    st = APPROXIMATIONS[approximation]
    return ax.plot(x, y, color=color, linestyle=st["linestyle"], linewidth=st["linewidth"],
                   label=label, **kw)


def dsmc_points(ax, x, y, err, color, label: str | None = None):
    """DSMC values with one-standard-error bars (open circles)."""
    return ax.errorbar(x, y, yerr=err, fmt="o", ms=3.5, mfc="white", mec=color, ecolor=color,
                       elinewidth=0.8, capsize=1.5, color=color, label=label, zorder=5)


def approximation_legend(ax, approximations=("first", "second"), dsmc: bool = False, **kw):
    """Legend entries for the line styles (black), so colours can be explained separately."""
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color="0.2", linestyle=APPROXIMATIONS[a]["linestyle"],
                      linewidth=APPROXIMATIONS[a]["linewidth"], label=APPROXIMATIONS[a]["label"])
               for a in approximations]
    if dsmc:
        handles.append(Line2D([], [], color="0.2", marker="o", mfc="white", linestyle="none",
                              ms=3.5, label="DSMC"))
    return ax.legend(handles=handles, **kw)


def note(ax, text: str, loc=(0.03, 0.04), **kw):
    """A small grey annotation inside the axes (e.g. 'DSMC not available')."""
    return ax.text(*loc, text, transform=ax.transAxes, fontsize=6.5, color="0.35",
                   va="bottom", ha="left", **kw)
