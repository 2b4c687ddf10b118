import numpy as np
import pytest

from granmix import Mixture, ParameterError


def test_scalar_fields_are_frozen_arrays():
    m = Mixture.create(3, 0.2, 4.0, 1.0, alpha=0.8)
    assert m.shape == ()
    assert float(m.alpha_12) == 0.8 and float(m.alpha_11) == 0.8
    with pytest.raises(ValueError):
        m.mole_fraction[...] = 0.5  # read-only
    with pytest.raises(AttributeError):
        m.mole_fraction = 0.3  # frozen dataclass


def test_broadcasting_and_indexing():
    m = Mixture.create(3, np.linspace(0, 1, 5)[:, None], np.array([0.5, 2.0]), alpha=0.9)
    assert m.shape == (5, 2)
    assert m.mass_ratio.shape == (5, 2)
    sub = m[1:3, 0]
    assert sub.shape == (2,) and np.all(sub.mass_ratio == 0.5)


def test_derived_quantities():
    m = Mixture.create(2, 0.25, 3.0, 4.0)
    assert np.isclose(m.mu_12, 0.75) and np.isclose(m.mu_21, 0.25)
    assert np.isclose(m.sigma_1_over_sigma_12, 1.6) and np.isclose(m.sigma_2_over_sigma_12, 0.4)
    assert np.isclose(m.x_2, 0.75)


def test_swapped_exchanges_species():
    m = Mixture(3, 0.2, 4.0, 2.0, 0.5, 0.7, 0.9)
    s = m.swapped()
    assert np.isclose(s.x_1, 0.8) and np.isclose(s.mass_ratio, 0.25)
    assert np.isclose(s.diameter_ratio, 0.5)
    assert float(s.alpha_11) == 0.7 and float(s.alpha_22) == 0.5 and float(s.alpha_12) == 0.9
    assert np.isclose(s.swapped().mass_ratio, 4.0)


@pytest.mark.parametrize(
    "kwargs, pattern",
    [
        (dict(alpha_12=0.0), r"alpha_12 must be a finite number in \(0, 1\]"),
        (dict(alpha_11=1.2), r"alpha_11 must be a finite number in \(0, 1\]"),
        (dict(alpha_22=np.nan), r"alpha_22 must be a finite number in \(0, 1\]"),
        (dict(mole_fraction=-0.1), r"mole_fraction must be a finite number in \[0, 1\]"),
        (dict(mole_fraction=1.5), r"mole_fraction must be a finite number in \[0, 1\]"),
        (dict(mass_ratio=0.0), r"mass_ratio must be a finite number in \(0, inf\)"),
        (dict(mass_ratio=-2), r"mass_ratio must be a finite number in \(0, inf\)"),
        (dict(diameter_ratio=np.inf), r"diameter_ratio must be a finite number in \(0, inf\)"),
        (dict(mass_ratio="heavy"), r"mass_ratio must be a real number"),
        (dict(mass_ratio=None), r"mass_ratio must be a real number"),
        (dict(dimension=1), r"dimension must be an integer >= 2"),
        (dict(dimension=2.5), r"dimension must be an integer >= 2"),
        (dict(dimension="3"), r"dimension must be an integer >= 2"),
        (dict(dimension=True), r"dimension must be an integer >= 2"),
    ],
)
def test_bad_input_names_the_parameter(kwargs, pattern):
    base = dict(dimension=3, mole_fraction=0.5, mass_ratio=1.0, diameter_ratio=1.0,
                alpha_11=0.9, alpha_22=0.9, alpha_12=0.9)
    base.update(kwargs)
    with pytest.raises(ParameterError, match=pattern):
        Mixture(**base)


def test_bad_value_inside_array_is_reported_with_count():
    with pytest.raises(ParameterError, match=r"alpha_12 .* got 1.5 \(1 of 3 values out of range"):
        Mixture.create(3, 0.5, alpha_12=np.array([0.5, 1.5, 0.7]))


def test_incompatible_shapes():
    with pytest.raises(ParameterError, match="cannot be broadcast"):
        Mixture.create(3, np.zeros(3), np.ones(4))


def test_parameter_error_is_value_error():
    assert issubclass(ParameterError, ValueError)


def test_hemisphere_factor_is_the_impact_integral():
    """beta_d = pi^{(d-1)/2}/Gamma((d+1)/2): pi in d = 3, 2 in d = 2, and equal to the
    hemisphere integral of sigma.g-hat done numerically in d = 3 (2 pi int_0^1 s ds)."""
    from granmix.mixture import hemisphere_factor

    assert hemisphere_factor(3) == pytest.approx(np.pi, rel=1e-15)
    assert hemisphere_factor(2) == pytest.approx(2.0, rel=1e-15)
    s, w = np.polynomial.legendre.leggauss(4)
    assert 2 * np.pi * np.sum(0.5 * w * 0.5 * (s + 1)) == pytest.approx(hemisphere_factor(3))
