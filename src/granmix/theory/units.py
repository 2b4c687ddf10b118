r"""Diffusion coefficients and the mass flux in physical units, eqs. (1.1) and (3.23)-(3.24).

Any consistent set of units works (e.g. SI with the temperature as an energy, k_B T). The
reduced coefficients come from :func:`granmix.theory.diffusion.diffusion_coefficients`:

.. math::
    D = \frac{\rho T}{m_1 m_2 \nu_0} D^*,\quad D_p = \frac{n T}{\rho\nu_0} D_p^*,\quad
    D' = \frac{n T}{\rho\nu_0} D'^*,\qquad
    \nu_0 = \sqrt{\pi}\, n \sigma_{12}^{d-1}\sqrt{2T\frac{m_1+m_2}{m_1 m_2}},

and the mass flux of species 1 relative to the flow is (eq. 1.1, j_2 = -j_1)

.. math:: \mathbf j_1 = -\frac{m_1 m_2 n}{\rho} D\nabla x_1 - \frac{\rho}{p} D_p\nabla p
          - \frac{\rho}{T} D'\nabla T .

Note the paper's D carries a density factor: D/n is the ordinary diffusivity (length^2/time)
measured by a mean-square displacement (eq. 4.1 has the factor n_2).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..mixture import Mixture, check_range, collision_frequency_nu_0
from .diffusion import DiffusionCoefficients, diffusion_coefficients

__all__ = ["collision_frequency_nu_0", "PhysicalDiffusionCoefficients",
           "physical_diffusion_coefficients", "mass_flux"]


@dataclass(frozen=True)
class PhysicalDiffusionCoefficients:
    """D, D_p, D' in the units of the inputs, with the state they belong to.

    With these units eq. (1.1) is a mass flux: ``D`` has units of number density x
    length^2/time, ``D_p`` and ``D_prime`` of length^2/time. ``reduced`` is the
    dimensionless result they come from.
    """

    D: np.ndarray
    D_p: np.ndarray
    D_prime: np.ndarray
    nu_0: np.ndarray
    number_density: np.ndarray
    mass_density: np.ndarray
    temperature: np.ndarray
    mass_1: np.ndarray
    mass_2: np.ndarray
    reduced: DiffusionCoefficients


def physical_diffusion_coefficients(
    *,
    dimension: int,
    number_density,
    temperature,
    mole_fraction,
    mass_1,
    mass_2,
    diameter_1,
    diameter_2,
    alpha_11,
    alpha_22,
    alpha_12,
    order: int = 2,
) -> PhysicalDiffusionCoefficients:
    """D, D_p, D' (eq. 3.23) for a mixture given in physical units (all inputs broadcast)."""
    n = check_range("number_density", number_density, low=0.0, low_open=True)
    T = check_range("temperature", temperature, low=0.0, low_open=True)
    m1 = check_range("mass_1", mass_1, low=0.0, low_open=True)
    m2 = check_range("mass_2", mass_2, low=0.0, low_open=True)
    s1 = check_range("diameter_1", diameter_1, low=0.0, low_open=True)
    s2 = check_range("diameter_2", diameter_2, low=0.0, low_open=True)
    mix = Mixture(dimension, mole_fraction, m1 / m2, s1 / s2, alpha_11, alpha_22, alpha_12)
    red = diffusion_coefficients(mix, order=order)
    x1 = mix.x_1
    rho = n * (m1 * x1 + m2 * (1.0 - x1))
    nu0 = collision_frequency_nu_0(mix.dimension, n, T, m1, m2, 0.5 * (s1 + s2))
    return PhysicalDiffusionCoefficients(
        D=rho * T / (m1 * m2 * nu0) * red.D_star,
        D_p=n * T / (rho * nu0) * red.D_p_star,
        D_prime=n * T / (rho * nu0) * red.D_prime_star,
        nu_0=nu0,
        number_density=n,
        mass_density=rho,
        temperature=T,
        mass_1=m1,
        mass_2=m2,
        reduced=red,
    )


def mass_flux(coefficients: PhysicalDiffusionCoefficients, grad_mole_fraction, grad_pressure,
              grad_temperature) -> np.ndarray:
    """Mass flux j_1 of eq. (1.1) for given gradients (vectors on the last axis, broadcast).

    The gradients are arrays whose last axis holds the d components; the coefficients
    broadcast against the leading axes.
    """
    c = coefficients
    n, rho, T = c.number_density, c.mass_density, c.temperature
    p = n * T

    def col(a):
        return np.asarray(a)[..., None]

    return (-col(c.mass_1 * c.mass_2 * n / rho * c.D) * np.asarray(grad_mole_fraction)
            - col(rho / p * c.D_p) * np.asarray(grad_pressure)
            - col(rho / T * c.D_prime) * np.asarray(grad_temperature))
