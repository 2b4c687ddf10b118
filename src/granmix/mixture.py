"""Validated parameters of a dilute granular binary mixture.

A mixture of smooth inelastic hard disks (``dimension=2``), spheres (``dimension=3``) or
hyperspheres (any integer ``dimension >= 2``) is fixed, in reduced form, by six numbers
(paper, Sec. 3):

* ``mole_fraction``  x_1 = n_1/n in [0, 1] (x_2 = 1 - x_1),
* ``mass_ratio``     mu = m_1/m_2 > 0,
* ``diameter_ratio`` omega = sigma_1/sigma_2 > 0,
* ``alpha_11``, ``alpha_22``, ``alpha_12`` in (0, 1], the coefficients of normal restitution.

Every field may be a scalar or a numpy array; the fields are broadcast to one common shape, so
one :class:`Mixture` describes a whole parameter grid and every theory function evaluates the
grid in one vectorized call.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["Mixture", "ParameterError", "check_range", "check_dimension", "range_text",
           "format_value",
           "collision_frequency_nu_0", "partial_temperatures", "hemisphere_factor"]


class ParameterError(ValueError):
    """A mixture parameter is missing, of the wrong type or outside its allowed range."""


def check_range(
    name: str,
    value: Any,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
) -> np.ndarray:
    """Return ``value`` as a float array, or raise :class:`ParameterError` naming ``name``.

    Allowed are finite numbers between ``low`` and ``high`` (None: no bound), each end open or
    closed. The error message states that interval, e.g. ``alpha_12 must be a finite number in
    (0, 1], got 1.5``, and is true of the value it rejects: an end without a bound is written
    open (``(0, inf)``, since inf and nan are never allowed) and the rejected value is written
    with as many digits as it takes to tell it from the bound (``got 1.0000000000000002``).
    """
    rng = range_text(low, high, low_open=low_open, high_open=high_open)
    if isinstance(value, (str, bytes)) or value is None:
        raise ParameterError(f"{name} must be a real number in {rng}, got {value!r}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a real number in {rng}, got {value!r}") from None
    if np.iscomplexobj(np.asarray(value)):
        raise ParameterError(f"{name} must be real, got a complex value")
    with np.errstate(invalid="ignore"):
        bad = ~np.isfinite(arr)
        if low is not None:
            bad |= (arr <= low) if low_open else (arr < low)
        if high is not None:
            bad |= (arr >= high) if high_open else (arr > high)
    if np.any(bad):
        first = float(arr[bad].flat[0]) if arr.ndim else float(arr)
        where = "" if arr.ndim == 0 else f" ({int(bad.sum())} of {arr.size} values out of range)"
        raise ParameterError(
            f"{name} must be a finite number in {rng}, got {format_value(first)}{where}")
    return arr


def range_text(low: float | None, high: float | None, *, low_open: bool = False,
               high_open: bool = False) -> str:
    """The interval of finite numbers from ``low`` to ``high`` as text: ``(0, 1]``,
    ``(0, inf)``, ``(-inf, 2)``; a missing bound is an open end at -inf or inf."""
    lo = "(-inf" if low is None else ("(" if low_open else "[") + _fmt(low)
    hi = "inf)" if high is None else _fmt(high) + (")" if high_open else "]")
    return f"{lo}, {hi}"


def format_value(x: float) -> str:
    """``x`` in 6 significant digits (``%g``) where that reads back as ``x``, else in the
    shortest form that does (so 1 + 2^-52 is not printed as 1)."""
    short = f"{x:g}"
    return short if x != x or float(short) == x else repr(float(x))


def _fmt(x: float) -> str:
    return format_value(float(x))


def check_dimension(value: Any) -> np.ndarray:
    """Return ``value`` as an int64 array of dimensions, or raise :class:`ParameterError`."""
    if isinstance(value, bool) or value is None or isinstance(value, (str, bytes)):
        raise ParameterError(f"dimension must be an integer >= 2, got {value!r}")
    arr = np.asarray(value)
    if arr.dtype.kind not in "iuf" or arr.size == 0:
        raise ParameterError(f"dimension must be an integer >= 2, got {value!r}")
    if arr.dtype.kind == "f" and (not np.all(np.isfinite(arr)) or np.any(arr != np.round(arr))):
        raise ParameterError(f"dimension must be an integer >= 2, got {value!r}")
    if np.any(arr < 2):
        raise ParameterError(f"dimension must be an integer >= 2, got {value!r}")
    return arr.astype(np.int64)


@dataclass(frozen=True, eq=False)
class Mixture:
    """Reduced parameters of a dilute granular binary mixture (validated, broadcast, frozen).

    Parameters
    ----------
    dimension
        Spatial dimension d (integer >= 2): 2 for hard disks, 3 for hard spheres.
    mole_fraction
        x_1 = n_1/n, in [0, 1]. x_1 = 0 is the tracer limit of species 1 (handled exactly).
    mass_ratio
        mu = m_1/m_2 > 0.
    diameter_ratio
        omega = sigma_1/sigma_2 > 0.
    alpha_11, alpha_22, alpha_12
        Coefficients of normal restitution, each in (0, 1]. Use :meth:`common_alpha` (or the
        ``alpha`` keyword of :meth:`create`) for alpha_11 = alpha_22 = alpha_12.

    Notes
    -----
    Every value may be an array; all are broadcast together (``shape`` is the common shape).
    Construction validates every field and raises :class:`ParameterError` (a ``ValueError``)
    naming the offending parameter and its allowed range.
    """

    dimension: Any
    mole_fraction: Any
    mass_ratio: Any = 1.0
    diameter_ratio: Any = 1.0
    alpha_11: Any = 1.0
    alpha_22: Any = 1.0
    alpha_12: Any = 1.0
    shape: tuple[int, ...] = field(init=False)

    def __post_init__(self) -> None:
        d = check_dimension(self.dimension)
        vals = {
            "mole_fraction": check_range("mole_fraction", self.mole_fraction, low=0.0, high=1.0),
            "mass_ratio": check_range("mass_ratio", self.mass_ratio, low=0.0, low_open=True),
            "diameter_ratio": check_range(
                "diameter_ratio", self.diameter_ratio, low=0.0, low_open=True
            ),
        }
        for name in ("alpha_11", "alpha_22", "alpha_12"):
            vals[name] = check_range(name, getattr(self, name), low=0.0, high=1.0, low_open=True)
        try:
            arrays = np.broadcast_arrays(d, *vals.values())
        except ValueError as exc:
            shapes = ", ".join(f"{k}{np.shape(v)}" for k, v in [("dimension", d), *vals.items()])
            raise ParameterError(
                f"mixture parameters cannot be broadcast together: {shapes}") from exc
        object.__setattr__(self, "dimension", _freeze(arrays[0]))
        for name, arr in zip(vals, arrays[1:]):
            object.__setattr__(self, name, _freeze(arr.astype(float)))
        object.__setattr__(self, "shape", arrays[0].shape)

    # ----------------------------------------------------------------- constructors
    @classmethod
    def create(
        cls,
        dimension: Any = 3,
        mole_fraction: Any = 0.5,
        mass_ratio: Any = 1.0,
        diameter_ratio: Any = 1.0,
        *,
        alpha: Any = None,
        alpha_11: Any = None,
        alpha_22: Any = None,
        alpha_12: Any = None,
    ) -> Mixture:
        """Build a mixture; ``alpha`` sets every restitution coefficient not given explicitly."""
        common = 1.0 if alpha is None else alpha
        return cls(
            dimension,
            mole_fraction,
            mass_ratio,
            diameter_ratio,
            common if alpha_11 is None else alpha_11,
            common if alpha_22 is None else alpha_22,
            common if alpha_12 is None else alpha_12,
        )

    @classmethod
    def common_alpha(
        cls,
        dimension: Any,
        mole_fraction: Any,
        mass_ratio: Any = 1.0,
        diameter_ratio: Any = 1.0,
        alpha: Any = 1.0,
    ) -> Mixture:
        """Mixture with alpha_11 = alpha_22 = alpha_12 = ``alpha``."""
        return cls(dimension, mole_fraction, mass_ratio, diameter_ratio, alpha, alpha, alpha)

    # ----------------------------------------------------------------- derived quantities
    @property
    def x_1(self) -> np.ndarray:
        """Mole fraction of species 1 (alias of ``mole_fraction``)."""
        return self.mole_fraction

    @property
    def x_2(self) -> np.ndarray:
        """Mole fraction of species 2, x_2 = 1 - x_1."""
        return 1.0 - self.mole_fraction

    @property
    def mu_12(self) -> np.ndarray:
        """Reduced mass ratio mu_12 = m_1/(m_1+m_2) = mu/(1+mu) (paper, after eq. 2.3)."""
        return self.mass_ratio / (1.0 + self.mass_ratio)

    @property
    def mu_21(self) -> np.ndarray:
        """Reduced mass ratio mu_21 = m_2/(m_1+m_2) = 1/(1+mu)."""
        return 1.0 / (1.0 + self.mass_ratio)

    @property
    def sigma_1_over_sigma_12(self) -> np.ndarray:
        """sigma_1/sigma_12 = 2 omega/(1+omega), with sigma_12 = (sigma_1+sigma_2)/2."""
        return 2.0 * self.diameter_ratio / (1.0 + self.diameter_ratio)

    @property
    def sigma_2_over_sigma_12(self) -> np.ndarray:
        """sigma_2/sigma_12 = 2/(1+omega)."""
        return 2.0 / (1.0 + self.diameter_ratio)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape, dtype=np.int64))

    def swapped(self) -> Mixture:
        """The same mixture with the labels 1 and 2 exchanged.

        x_1 -> x_2, mu -> 1/mu, omega -> 1/omega, alpha_11 <-> alpha_22. Physical
        results must be invariant (D*) or change sign (D_p*, ``D'*``) under this operation.
        """
        return Mixture(
            self.dimension,
            1.0 - self.mole_fraction,
            1.0 / self.mass_ratio,
            1.0 / self.diameter_ratio,
            self.alpha_22,
            self.alpha_11,
            self.alpha_12,
        )

    def __getitem__(self, index: Any) -> Mixture:
        """Sub-grid of the parameter arrays (numpy indexing on the broadcast shape)."""
        return Mixture(
            self.dimension[index],
            self.mole_fraction[index],
            self.mass_ratio[index],
            self.diameter_ratio[index],
            self.alpha_11[index],
            self.alpha_22[index],
            self.alpha_12[index],
        )

    def as_dict(self) -> dict[str, np.ndarray]:
        return {
            "dimension": self.dimension,
            "mole_fraction": self.mole_fraction,
            "mass_ratio": self.mass_ratio,
            "diameter_ratio": self.diameter_ratio,
            "alpha_11": self.alpha_11,
            "alpha_22": self.alpha_22,
            "alpha_12": self.alpha_12,
        }

    def __repr__(self) -> str:
        if self.shape == ():
            inner = ", ".join(f"{k}={v.item():g}" for k, v in self.as_dict().items())
        else:
            inner = f"shape={self.shape}"
        return f"Mixture({inner})"


def _freeze(arr: np.ndarray) -> np.ndarray:
    arr = np.array(arr, copy=True)
    arr.setflags(write=False)
    return arr


def hemisphere_factor(dimension: int) -> float:
    """beta_d = int d sigma Theta(sigma.g)(sigma.g)/g = pi^{(d-1)/2}/Gamma((d+1)/2) (g the
    modulus of the relative velocity **g**): the
    impact-direction integral of the hard-sphere collision rate (pi for d = 3, 2 for d = 2)."""
    from math import lgamma, log, pi

    d = int(dimension)
    return float(np.exp(0.5 * (d - 1) * log(pi) - lgamma((d + 1) / 2)))


def collision_frequency_nu_0(dimension: ArrayLike, number_density: Any, temperature: Any,
                             mass_1: Any, mass_2: Any, sigma_12: Any) -> Any:
    r"""nu_0 of eq. (3.24), the collision frequency every reduced quantity is divided by:

    .. math:: \nu_0 = \sqrt{\pi}\, n\, \sigma_{12}^{d-1}\sqrt{2T\,\frac{m_1+m_2}{m_1 m_2}} .

    The one definition in granmix (theory, quadrature brackets, DSMC time and length scales);
    broadcasts over array arguments. In the reduced units of the theory (n = T = sigma_12 = 1,
    m_1 = mu_12, m_2 = mu_21) it is sqrt(2 pi/(mu_12 mu_21)).
    """
    d = np.asarray(dimension, dtype=float)
    return (np.sqrt(np.pi) * number_density * sigma_12 ** (d - 1)
            * np.sqrt(2.0 * temperature * (mass_1 + mass_2) / (mass_1 * mass_2)))


def partial_temperatures(mole_fraction: Any, temperature_ratio: Any) -> tuple[Any, Any]:
    r"""gamma_1 = T_1/T and gamma_2 = T_2/T from gamma = T_1/T_2, eq. (b14).

    T = x_1 T_1 + x_2 T_2 defines the mixture temperature; the one definition in granmix
    (theory, both HCS references, quadrature brackets). Complex-safe (complex-step
    derivatives).

    .. math:: \gamma_1 = \frac{\gamma}{1+x_1(\gamma-1)},\quad \gamma_2 = \frac{1}{1+x_1(\gamma-1)}
    """
    x1 = mole_fraction
    g = temperature_ratio
    denom = 1.0 + x1 * (g - 1.0)
    return g / denom, 1.0 / denom
