r"""Theory values the DSMC results are compared with.

The general values (temperature ratio, cooling rate, first and second Sonine D*) come from the
theory package, :func:`granmix.theory.hcs.homogeneous_cooling_state` and
:func:`granmix.theory.diffusion.diffusion_coefficients`; :func:`theory_values` returns
``None`` for the parts that are not installed. For a one-component gas the DSMC tests also use
zeta* with the measured a_2, D*[1] of eq. (3.31) and the van Noije-Ernst first Sonine
estimate of a_2 (:func:`granmix.theory.hcs_cumulants.van_noije_ernst_a2`; known accuracy
against DSMC: a few 10^-3 in absolute value for alpha >= 0.5, since it neglects a_3 and the
nonlinear terms in a_2), all from the theory package.
"""

from __future__ import annotations

import importlib
import warnings

import numpy as np

from ..mixture import Mixture
from ..theory.hcs_cumulants import van_noije_ernst_a2
from ..theory.sonine import FLAG_NEGATIVE_D, FLAG_SINGULAR, FLAG_UNSTABLE, FLAG_UNSTABLE_DIFFUSION

__all__ = ["van_noije_ernst_a2", "cooling_rate_one_component",
           "self_diffusion_first_sonine", "theory_values"]


def cooling_rate_one_component(dimension, alpha, a2=0.0):
    r"""zeta* = zeta/nu_0 of a one-component gas (nu_0 of eq. 3.24), with the Sonine correction:

    .. math:: \zeta^* = \zeta^*_M\left(1+\tfrac{3}{16}a_2\right)

    zeta*_M (Maxwellian) is :func:`granmix.theory.collision.cooling_rates` for mechanically
    equivalent particles at T_1 = T_2 (2(1-alpha^2)/3 for d = 3, (1-alpha^2)/2 for d = 2).
    """
    from ..theory.collision import cooling_rates

    zeta_m = cooling_rates(Mixture.create(int(dimension), 0.5, alpha=float(alpha)), 1.0)[0]
    return float(zeta_m) * (1 + 3 * np.asarray(a2) / 16)


def self_diffusion_first_sonine(dimension, alpha):
    """First Sonine self-diffusion coefficient, eq. (3.31):
    :func:`granmix.theory.diffusion.self_diffusion_coefficient` with ``order=1``."""
    from ..theory.diffusion import self_diffusion_coefficient

    return self_diffusion_coefficient(dimension, alpha, order=1)


def _optional(module: str):
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:  # only a missing theory module, never a bug inside it
        if exc.name is not None and module.startswith(exc.name):
            return None
        raise


#: one word for a table cell, per reason D* is undefined (flags of
#: :data:`granmix.theory.diffusion.FLAG_MEANINGS`, the reason that decides first:
#: FLAG_UNSTABLE concerns D_p* and D'*, and makes D* undefined only for 0 < x_1 < 1)
_FLAG_WORDS = ((FLAG_SINGULAR, "singular"), (FLAG_UNSTABLE_DIFFUSION, "unstable"),
               (FLAG_NEGATIVE_D, "D*≤0"), (FLAG_UNSTABLE, "unstable"))


def theory_values(mixture: Mixture) -> dict:
    """Theory predictions for a scalar mixture; ``None`` where the theory module is missing.

    Keys: ``temperature_ratio`` (gamma = T_1/T_2, Maxwellian approximation), ``zeta_star``,
    ``D_star_first_sonine``, ``D_star_second_sonine`` (eq. 3.23 units), and ``undefined``:
    for each value the theory leaves undefined (NaN, flagged), ``{"word": ..., "reason":
    ...}`` with a one-word label for a table and the full reason
    (:data:`granmix.theory.diffusion.FLAG_MEANINGS`). No warning is emitted.
    """
    out: dict = {"temperature_ratio": None, "zeta_star": None, "D_star_first_sonine": None,
                 "D_star_second_sonine": None, "undefined": {}}
    hcs = _optional("granmix.theory.hcs")
    if hcs is not None:
        state = hcs.homogeneous_cooling_state(mixture)
        out["temperature_ratio"] = float(state.temperature_ratio)
        out["zeta_star"] = float(state.zeta_star)
    diff = _optional("granmix.theory.diffusion")
    if diff is not None:
        for order, key in ((1, "D_star_first_sonine"), (2, "D_star_second_sonine")):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                res = diff.diffusion_coefficients(mixture, order=order)
            value = float(res.D_star)
            out[key] = value
            if not np.isfinite(value):
                flags = int(res.flags)
                bit, word = next(((b, w) for b, w in _FLAG_WORDS if flags & b),
                                 (0, "undefined"))
                out["undefined"][key] = {"word": word, "reason": diff.FLAG_MEANINGS.get(
                    bit, "not defined by the theory")}
    return out
