r"""Diffusion transport coefficients D*, D_p*, D'* and the thermal diffusion factor Lambda.

The mass flux of species 1 to Navier-Stokes order is (eq. 1.1)

.. math:: \mathbf j_1 = -\frac{m_1 m_2 n}{\rho} D\nabla x_1 - \frac{\rho}{p} D_p\nabla p
                        - \frac{\rho}{T} D'\nabla T,

with the reduced coefficients of eq. (3.23). :func:`diffusion_coefficients` returns them in the
first (eqs. 3.25-3.27) or second (9x9 system a28-a31, re-derived) Sonine approximation,
vectorized over any :class:`~granmix.mixture.Mixture` grid, together with every intermediate
quantity (HCS, collision frequencies, Sonine amplitudes).

Thermal diffusion factor, eq. (6.3): ``Lambda = D'*/(x_1 x_2 D*)``. Sign convention (Sec. 6):
with sigma_1 >= sigma_2 and the hot plate at the bottom, Lambda > 0 means the large species 1
rises relative to species 2 (Brazil-nut effect, BNE), Lambda < 0 that it sinks (reverse
Brazil-nut effect, RBNE). At x_1 = 0 or 1, Lambda is the limit x_1 -> 0 (1), computed from the
finite ratio ``(D'*/x_1)/(x_2 D*)`` with ``D'*/x_1`` obtained analytically (``D'*`` is
proportional to x_1 x_2; see :func:`thermal_diffusion_factor`).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..mixture import Mixture
from ..resources import check_memory
from .collision import CollisionFrequencies, collision_frequencies
from .hcs import HomogeneousCoolingState, homogeneous_cooling_state
from .sonine import (
    FLAG_NEGATIVE_D,
    FLAG_NOT_CONVERGED,
    FLAG_SINGULAR,
    FLAG_UNSTABLE,
    FLAG_UNSTABLE_DIFFUSION,
    UNKNOWNS,
    first_sonine,
    second_sonine_stable,
    second_sonine_system,
    solve_second_sonine,
    tracer_limit_thermal_diffusion,
)

__all__ = ["DiffusionCoefficients", "diffusion_coefficients", "FLAG_MEANINGS", "CHUNK"]

#: Documented meaning of each bit of ``DiffusionCoefficients.flags``.
FLAG_MEANINGS = {
    FLAG_UNSTABLE: (
        "the pressure/thermal-diffusion moment equations have an eigenvalue with non-positive "
        "real part (cooling outpaces collisional relaxation): no stable normal solution, so "
        "D_p*, D'*, Lambda (and D* for 0 < x_1 < 1) are undefined"
    ),
    FLAG_UNSTABLE_DIFFUSION: (
        "the mutual-diffusion moment equations are unstable (e.g. nu* <= zeta*/2): D* undefined"
    ),
    FLAG_SINGULAR: "second Sonine: the 9x9 system (a28) is numerically singular",
    FLAG_NEGATIVE_D: "D* <= 0: outside the domain where the Navier-Stokes mass flux is diffusive",
    FLAG_NOT_CONVERGED: (
        "converged solution: the speed grid did not reach its tolerance (the results still "
        "changed when the speed range was widened to its limit, or Newton's method for the "
        "HCS did not converge): no number is given"
    ),
}

#: points per block in the vectorized evaluation (bounds the memory of the 9x9 stacks)
CHUNK = 1 << 13


@dataclass(frozen=True)
class DiffusionCoefficients:
    """Reduced diffusion coefficients of one Sonine approximation (arrays of the mixture shape).

    Attributes
    ----------
    mixture : the input :class:`~granmix.mixture.Mixture`.
    order : N (1: first Sonine, eqs. 3.25-3.27; 2: second Sonine, eqs. a28-a31; N >= 3: the
        order-N solution) or ``"converged"`` (:mod:`granmix.theory.converged`).
    D_star, D_p_star, D_prime_star : D*, D_p*, D'* of eq. (3.23).
    thermal_diffusion_factor : ``Lambda = D'*/(x_1 x_2 D*)``, eq. (6.3) (limit at x_i = 0).
    sonine : dict of the finite second-Sonine amplitudes x_1 a_12*, x_2 a_22*, x_1 b_12*,
        x_2 b_22*, x_1 c_12*, x_2 c_22* (keys as in :data:`granmix.theory.sonine.UNKNOWNS`);
        all zero for order 1. The paper's a_{i,2}* = (x_i a_{i,2}*)/x_i, see
        :meth:`sonine_coefficient`.
    hcs : the :class:`~granmix.theory.hcs.HomogeneousCoolingState` of the reference (gamma,
        zeta*, derivatives; a_2,1, a_2,2 zero for ``reference="maxwellian"``, those of
        :func:`~granmix.theory.hcs_cumulants.hcs_with_cumulants` for ``"hcs_cumulants"``).
    frequencies : :class:`~granmix.theory.collision.CollisionFrequencies` (nu*, tau*, ...) of
        the closed forms; None for the order-N solution.
    flags : int bit mask per point (0 = valid); meanings in :data:`FLAG_MEANINGS`. Flagged
        points are NaN and a RuntimeWarning names the reason.
    reference : ``"maxwellian"`` or ``"hcs_cumulants"``, the reference distributions of the
        expansion (:func:`granmix.theory.sonine_n.sonine_solution`); ``"converged"`` for the
        converged solution, whose reference is the converged HCS itself.
    condition : the order-N solution's condition number per point (None for the closed
        forms, which do not assemble that system).
    amplitudes : the order-N solution's Laguerre amplitudes, shape ``(*mixture.shape, 3, 2N-1)``
        (:func:`granmix.theory.sonine_n.sonine_solution`); None for the closed forms, whose
        amplitudes are in ``sonine``.
    """

    mixture: Mixture
    order: int | str
    D_star: np.ndarray
    D_p_star: np.ndarray
    D_prime_star: np.ndarray
    thermal_diffusion_factor: np.ndarray
    sonine: dict[str, np.ndarray]
    hcs: HomogeneousCoolingState
    frequencies: CollisionFrequencies | None
    flags: np.ndarray
    reference: str = "maxwellian"
    condition: np.ndarray | None = None
    amplitudes: np.ndarray | None = None

    @property
    def Lambda(self) -> np.ndarray:
        """Alias of ``thermal_diffusion_factor`` (the paper's symbol)."""
        return self.thermal_diffusion_factor

    def sonine_coefficient(self, name: str) -> np.ndarray:
        """The paper's reduced coefficient, e.g. ``'a_12'`` -> a_{1,2}* (infinite where x_i = 0)."""
        species = int(name[-2])
        key = f"x_{species}_{name}_star"
        if key not in self.sonine:
            raise KeyError(f"unknown Sonine coefficient {name!r}; use a_12, a_22, b_12, ...")
        x = self.mixture.x_1 if species == 1 else self.mixture.x_2
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.sonine[key] / x

    def to_table(self) -> dict[str, np.ndarray]:
        """Flat columns (1-D arrays) of parameters, results and intermediate quantities."""
        shape = self.mixture.shape
        cols: dict[str, np.ndarray] = {}
        for k, v in self.mixture.as_dict().items():
            cols[k] = np.broadcast_to(v, shape).ravel()
        cols["order"] = np.full(int(np.prod(shape, dtype=int)), self.order)
        for k in ("D_star", "D_p_star", "D_prime_star", "thermal_diffusion_factor"):
            cols[k] = np.broadcast_to(getattr(self, k), shape).ravel()
        for k, v in self.hcs.as_dict().items():
            cols[k] = np.broadcast_to(v, shape).ravel()
        if self.frequencies is not None:
            for k, v in self.frequencies.as_dict().items():
                cols[f"{k}_star"] = np.broadcast_to(v, shape).ravel()
        for k, v in self.sonine.items():
            cols[k] = np.broadcast_to(v, shape).ravel()
        if self.condition is not None:
            cols["condition"] = np.broadcast_to(self.condition, shape).ravel()
        cols["flags"] = np.broadcast_to(self.flags, shape).ravel()
        return cols


def _warn_flags(flags: np.ndarray) -> None:
    for bit, meaning in FLAG_MEANINGS.items():
        n = int(np.count_nonzero(np.asarray(flags) & bit))
        if n:
            warnings.warn(f"{n} point(s) flagged, affected coefficients set to NaN: {meaning}",
                          RuntimeWarning, stacklevel=3)


def _chunked(mixture: Mixture, order: int) -> DiffusionCoefficients:
    """Evaluate a large grid block by block (bounded memory, cache-sized temporaries)."""
    shape = mixture.shape
    # the results (about 60 arrays: coefficients, HCS, frequencies, amplitudes) and a flat
    # copy of the parameters, held whole
    check_memory(8.0 * 67 * mixture.size, f"the results of {mixture.size:,} points",
                 "evaluate the grid in parts (granmix coefficients --format csv streams it)")
    flat = Mixture(*(np.reshape(v, -1) for v in mixture.as_dict().values()))
    n = flat.size
    out: dict[str, np.ndarray] = {}

    def store(prefix: str, obj: Any, sl: slice) -> None:
        items = obj.items() if isinstance(obj, dict) else (
            (k, getattr(obj, k)) for k in obj.__dataclass_fields__)
        for k, v in items:
            key = f"{prefix}{k}"
            if key not in out:
                out[key] = np.empty(n, dtype=np.asarray(v).dtype)
            out[key][sl] = np.reshape(v, -1)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # re-emitted once for the whole grid
        for start in range(0, n, CHUNK):
            sl = slice(start, min(n, start + CHUNK))
            part = diffusion_coefficients(flat[sl], order)
            for k in ("D_star", "D_p_star", "D_prime_star", "thermal_diffusion_factor", "flags"):
                store("", {k: getattr(part, k)}, sl)
            store("sonine.", part.sonine, sl)
            store("hcs.", part.hcs, sl)
            store("freq.", part.frequencies, sl)

    def pick(prefix: str) -> dict[str, np.ndarray]:
        return {k[len(prefix):]: v.reshape(shape) for k, v in out.items() if k.startswith(prefix)}

    _warn_flags(out["flags"])
    return DiffusionCoefficients(
        mixture=mixture,
        order=order,
        D_star=out["D_star"].reshape(shape),
        D_p_star=out["D_p_star"].reshape(shape),
        D_prime_star=out["D_prime_star"].reshape(shape),
        thermal_diffusion_factor=out["thermal_diffusion_factor"].reshape(shape),
        sonine=pick("sonine."),
        hcs=HomogeneousCoolingState(**pick("hcs.")),
        frequencies=CollisionFrequencies(**pick("freq.")),
        flags=out["flags"].reshape(shape),
    )


def _lambda(d_prime_over_x1x2: np.ndarray, d_star: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        return d_prime_over_x1x2 / d_star


def _apply_validity(x1: np.ndarray, d: np.ndarray, dp: np.ndarray, dprime: np.ndarray,
                    dprime_red: np.ndarray, stable_a: np.ndarray, stable_bc: np.ndarray,
                    singular: np.ndarray) -> tuple[np.ndarray, ...]:
    """Flags and NaNs, one rule for both approximations (see :data:`FLAG_MEANINGS`).

    * singular: everything NaN;
    * a-equations unstable: D* and Lambda NaN;
    * (b, c)-equations unstable: D_p*, D'*, Lambda NaN, and D* too unless x_1 is 0 or 1 (in
      the tracer limits D* does not couple to D_p*, which vanishes there);
    * D* <= 0 (otherwise valid): D* and Lambda NaN.
    """
    interior = (x1 > 0) & (x1 < 1)
    flags = (np.where(~stable_bc, FLAG_UNSTABLE, 0) | np.where(singular, FLAG_SINGULAR, 0)
             | np.where(~stable_a, FLAG_UNSTABLE_DIFFUSION, 0))
    bad_bc = singular | ~stable_bc
    bad_d = singular | ~stable_a | (bad_bc & interior)
    negative = ~bad_d & ~(d > 0)
    flags = flags | np.where(negative, FLAG_NEGATIVE_D, 0)
    bad_d = bad_d | negative
    nan = np.nan
    d_out = np.array(np.where(bad_d, nan, d), dtype=float)
    dp = np.array(np.where(bad_bc, nan, dp), dtype=float)
    dprime = np.array(np.where(bad_bc, nan, dprime), dtype=float)
    lam = np.array(np.where(bad_d | bad_bc, nan, _lambda(dprime_red, d)), dtype=float)
    return d_out, dp, dprime, lam, np.array(flags, dtype=np.int64)


def diffusion_coefficients(
    mixture: Mixture,
    order: int | str = 2,
    *,
    reference: str = "maxwellian",
    hcs: HomogeneousCoolingState | None = None,
    frequencies: CollisionFrequencies | None = None,
    resolution: int | None = None,
) -> DiffusionCoefficients:
    """D*, D_p*, D'* and Lambda in the N-th Sonine approximation: the one entry point.

    Parameters
    ----------
    mixture
        Any (broadcast) :class:`~granmix.mixture.Mixture`; x_1 = 0 and x_1 = 1 are allowed and
        give the tracer limits exactly.
    order
        N >= 1. With the Maxwellian reference, N = 1 and 2 are the paper's closed forms
        (eqs. 3.25-3.27 and a28-a31, corrected: docs/errata.md), fully vectorized; N >= 3 is
        the order-N Galerkin solution with exactly integrated collision brackets
        (:func:`granmix.theory.sonine_n.sonine_solution`, point by point), which equals the
        closed forms at N = 1, 2 to round-off. ``"converged"``: the numerically exact solution
        of the HCS and of eqs. (3.5)-(3.7) on a speed grid, converged in its resolution
        (:func:`granmix.theory.converged.converged_solution`, docs/converged.md); its ``hcs``
        is the converged HCS (T_1/T_2, zeta*, a_2,i).
    reference
        ``"maxwellian"`` (the paper's f_{i,M}, eq. 3.14) or ``"hcs_cumulants"`` (the HCS
        distributions with their fourth cumulants; every order from the order-N solution,
        N = 1 being the modified first Sonine approximation), docs/theory.md.
    hcs, frequencies
        Optional precomputed Maxwellian HCS and collision frequencies of the same mixture
        (to evaluate several orders without solving the HCS twice); used where the method
        needs them (the order-N solution takes ``hcs`` as its result's HCS and needs no
        frequencies). Only with the Maxwellian reference.
    resolution
        Only for ``order="converged"``: the resolution level (default
        :data:`granmix.theory.converged.DEFAULT_LEVEL`; each level doubles the grid and every
        quadrature).

    Notes
    -----
    Points outside the domain of the theory are NaN, flagged in ``flags`` and reported by a
    RuntimeWarning (:data:`FLAG_MEANINGS`).

    Examples
    --------
    >>> from granmix import Mixture, diffusion_coefficients
    >>> m = Mixture.create(dimension=3, mole_fraction=0.0, mass_ratio=1.0, alpha=1.0)
    >>> round(float(diffusion_coefficients(m, order=1).D_star), 12)  # eq. (3.31): 3/(1+alpha)^2
    0.75
    >>> round(float(diffusion_coefficients(m, order=4).D_star), 6)  # order N: Galerkin solution
    0.764175
    """
    from .sonine_n import REFERENCES

    if not isinstance(mixture, Mixture):
        raise TypeError(f"mixture must be a granmix.Mixture, got {type(mixture).__name__}")
    if isinstance(order, str) and order == "converged":
        if hcs is not None or frequencies is not None or reference != "maxwellian":
            raise ValueError("order='converged' solves its own HCS: hcs, frequencies and "
                             "reference do not apply")
        from .converged import DEFAULT_LEVEL, converged_solution

        return converged_solution(mixture, DEFAULT_LEVEL if resolution is None else resolution)
    if resolution is not None:
        raise ValueError("resolution applies only to order='converged'")
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or order < 1:
        raise ValueError(f"order must be an integer >= 1 or 'converged', got {order!r}")
    if reference not in REFERENCES:
        raise ValueError(f"reference must be one of {', '.join(map(repr, REFERENCES))}, "
                         f"got {reference!r}")
    if reference != "maxwellian" and (hcs is not None or frequencies is not None):
        raise ValueError("hcs and frequencies are the Maxwellian HCS and frequencies; they do "
                         f"not apply to reference={reference!r}")
    if order > 2 or reference != "maxwellian":
        return _order_n(mixture, int(order), reference, hcs)
    order = int(order)
    if hcs is None and frequencies is None and mixture.size > CHUNK:
        return _chunked(mixture, order)
    if hcs is None:
        hcs = homogeneous_cooling_state(mixture)
    if frequencies is None:
        frequencies = collision_frequencies(mixture, hcs.temperature_ratio)
    shape = mixture.shape
    x1 = np.broadcast_to(mixture.x_1, shape)
    mass_ratio = mixture.mass_ratio
    if order == 1:
        d, dp, dprime, dprime_red, stable_a, stable_bc = first_sonine(mass_ratio, x1, hcs,
                                                                      frequencies)
        singular = np.zeros(shape, dtype=bool)
        sonine = {k: np.zeros(shape) for k in UNKNOWNS[3:]}
    else:
        U = np.empty(shape + (9,))
        singular = np.empty(shape, dtype=bool)
        stable_a = np.empty(shape, dtype=bool)
        stable_bc = np.empty(shape, dtype=bool)
        flat = [a.reshape(-1, *a.shape[len(shape):]) for a in (U, singular, stable_a, stable_bc)]
        n = flat[1].size
        hflat = {k: np.broadcast_to(v, shape).reshape(-1) for k, v in hcs.as_dict().items()}
        fflat = {k: np.broadcast_to(v, shape).reshape(-1) for k, v in frequencies.as_dict().items()}
        x1f = x1.reshape(-1)
        muf = np.broadcast_to(mass_ratio, shape).reshape(-1)
        for start in range(0, n, CHUNK):
            sl = slice(start, min(n, start + CHUNK))
            h = HomogeneousCoolingState(**{k: v[sl] for k, v in hflat.items()})
            f = CollisionFrequencies(**{k: v[sl] for k, v in fflat.items()})
            M, y = second_sonine_system(muf[sl], x1f[sl], h, f)
            flat[0][sl], flat[1][sl] = solve_second_sonine(M, y, h)
            flat[2][sl], flat[3][sl] = second_sonine_stable(M, h, x1f[sl])
        d, dp, dprime = -U[..., 0], -U[..., 1], -U[..., 2]
        sonine = {k: np.where(singular | ~stable_bc, np.nan, U[..., i])
                  for i, k in enumerate(UNKNOWNS) if i >= 3}
        dprime_red = _second_sonine_dprime_over_x1x2(mixture, dprime, stable_bc)
    d, dp, dprime, lam, flags = _apply_validity(x1, d, dp, dprime, dprime_red, stable_a,
                                                stable_bc, singular)
    if order == 2:
        _refine_near_pure_species_1(mixture, d, dp, dprime, lam, flags, sonine)
    _warn_flags(flags)
    return DiffusionCoefficients(
        mixture=mixture,
        order=order,
        D_star=d,
        D_p_star=dp,
        D_prime_star=dprime,
        thermal_diffusion_factor=lam,
        sonine=sonine,
        hcs=hcs,
        frequencies=frequencies,
        flags=flags,
    )


def _order_n(mixture: Mixture, order: int, reference: str,
             hcs: HomogeneousCoolingState | None = None) -> DiffusionCoefficients:
    """The order-N Galerkin solution (:func:`granmix.theory.sonine_n.sonine_solution`)."""
    from .sonine_n import sonine_solution

    return sonine_solution(mixture, order, reference=reference, hcs=hcs)


#: below this x_2 the second-Sonine D_p*, D'* (proportional to x_2) are taken from the mixture
#: with the species exchanged, where they are not obtained through a cancellation
_NEAR_PURE = 1e-6
#: below this mole fraction Lambda is the tracer limit itself
_TINY = 1e-150


def _refine_near_pure_species_1(mixture: Mixture, d: np.ndarray, dp: np.ndarray,
                                dprime: np.ndarray, lam: np.ndarray, flags: np.ndarray,
                                sonine: dict[str, np.ndarray]) -> None:
    """In place: for 0 < x_2 < 1e-6 use the exchanged mixture (D* symmetric, D_p*, D'* odd).

    Near x_1 = 1 the regular system yields D_p*, D'* = O(x_2) as differences of O(1) amplitudes
    (relative error ~ eps/x_2); for the exchanged mixture they are O(x_1') with x_1' = x_2 and
    are computed without cancellation.
    """
    shape = mixture.shape
    x2 = np.broadcast_to(mixture.x_2, shape)
    where = (x2 > 0) & (x2 < _NEAR_PURE)
    if not np.any(where):
        return
    sub = (mixture[where] if shape else mixture).swapped()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        r = diffusion_coefficients(sub, order=2)
    pairs = {"x_1_a_12_star": "x_2_a_22_star", "x_1_b_12_star": "x_2_b_22_star",
             "x_1_c_12_star": "x_2_c_22_star"}
    pairs.update({v: k for k, v in pairs.items()})
    targets = [(d, r.D_star, 1), (dp, r.D_p_star, -1), (dprime, r.D_prime_star, -1),
               (lam, r.thermal_diffusion_factor, -1), (flags, r.flags, 1)]
    # the A-functions respond to grad x_1 = -grad x_2: their amplitudes change sign under the
    # exchange; the B- and C-functions (grad p, grad T) do not
    targets += [(sonine[k], r.sonine[pairs[k]], -1 if "_a_" in k else 1) for k in sonine]
    for arr, value, sign in targets:
        arr[where] = sign * value


def _second_sonine_dprime_over_x1x2(mixture: Mixture, dprime: np.ndarray,
                                    stable_bc: np.ndarray) -> np.ndarray:
    """D'*/(x_1 x_2): a division inside (0, 1), the analytic tracer limit at x_1 = 0 and 1.

    At x_1 = 0 the limit comes from :func:`~granmix.theory.sonine.tracer_limit_thermal_diffusion`;
    at x_1 = 1 from the same function for the mixture with the species exchanged, using the
    antisymmetry of D'* (D'*/(x_1 x_2) changes sign under 1 <-> 2).
    """
    shape = mixture.shape
    x1 = np.broadcast_to(mixture.x_1, shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        red = np.array(dprime / (x1 * (1.0 - x1)), dtype=float)
    # below x_i = 1e-150 the limit is exact to double precision (and D'* may underflow)
    near = {0.0: x1 < _TINY, 1.0: (1.0 - x1) < _TINY}
    for end, sign in ((0.0, 1.0), (1.0, -1.0)):
        where = near[end] & stable_bc
        if not np.any(where):
            continue
        sub = mixture[where] if shape else mixture
        sub = Mixture(sub.dimension, np.full(np.shape(sub.x_1), end), sub.mass_ratio,
                      sub.diameter_ratio, sub.alpha_11, sub.alpha_22, sub.alpha_12)
        if end == 1.0:
            sub = sub.swapped()
        h = homogeneous_cooling_state(sub)
        f = collision_frequencies(sub, h.temperature_ratio)
        limit = sign * tracer_limit_thermal_diffusion(sub.mass_ratio, h, f)
        if shape:
            red[where] = limit
        else:
            red = np.asarray(limit, dtype=float)
    return red


def evaluate_both(mixture: Mixture) -> tuple[DiffusionCoefficients, DiffusionCoefficients]:
    """First and second Sonine results sharing one HCS solve (large grids block by block)."""
    if mixture.size > CHUNK:
        return diffusion_coefficients(mixture, 1), diffusion_coefficients(mixture, 2)
    hcs = homogeneous_cooling_state(mixture)
    f = collision_frequencies(mixture, hcs.temperature_ratio)
    return (
        diffusion_coefficients(mixture, 1, hcs=hcs, frequencies=f),
        diffusion_coefficients(mixture, 2, hcs=hcs, frequencies=f),
    )


def self_diffusion_coefficient(dimension: ArrayLike, alpha: ArrayLike,
                               order: int = 2) -> np.ndarray:
    r"""Reduced self-diffusion coefficient D* of mechanically equivalent particles (any x_1).

    First Sonine, eq. (3.31):

    .. math:: D^*[1] = \frac{2\Gamma(d/2)}{\pi^{d/2-1}}\frac{d}{(1+\alpha)^2}.

    Second Sonine, eq. (3.30) **corrected** (the printed equation carries a spurious factor
    1/d; as printed it gives D[2]/D[1] = 0.34 at alpha = 1, d = 3 instead of 59/58):

    .. math:: \frac{D^*[2]}{D^*[1]} = \frac{(1+\alpha)\,[12\alpha^2 + 3(2d-3)\alpha + 8 + 10d]}
              {12\alpha^3 + (6d-5)\alpha^2 + (16d+1)\alpha + 10d + 12}.

    Derived from the verified collision frequencies by ``tools/derive_self_diffusion.py`` and
    checked against the full 9x9 solution in the tests (docs/errata.md).
    """
    from scipy.special import gamma as _G

    from ..mixture import check_dimension, check_range

    a = check_range("alpha", alpha, low=0.0, high=1.0, low_open=True)
    d = check_dimension(dimension).astype(float)
    first = 2 * _G(d / 2) / np.pi ** (d / 2 - 1) * d / (1 + a) ** 2
    if order == 1:
        return first
    if order != 2:
        raise ValueError(f"order must be 1 or 2, got {order!r}")
    ratio = (1 + a) * (12 * a**2 + 3 * (2 * d - 3) * a + 8 + 10 * d) / (
        12 * a**3 + (6 * d - 5) * a**2 + (16 * d + 1) * a + 10 * d + 12)
    return first * ratio
