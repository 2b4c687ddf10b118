"""Shared fixtures: reproducible random parameter sets covering the supported range."""

import os

import numpy as np
import pytest

from granmix import Mixture


def random_mixtures(seed: int, n: int, dimension: int, *, alpha_min: float = 0.3,
                    log10_mass: float = 1.0, log10_size: float = 0.5,
                    x_range=(0.05, 0.95)) -> Mixture:
    """n random parameter points (vectorized Mixture) with the given spreads."""
    rng = np.random.default_rng(seed)
    return Mixture(
        dimension,
        rng.uniform(*x_range, n),
        10 ** rng.uniform(-log10_mass, log10_mass, n),
        10 ** rng.uniform(-log10_size, log10_size, n),
        rng.uniform(alpha_min, 1.0, n),
        rng.uniform(alpha_min, 1.0, n),
        rng.uniform(alpha_min, 1.0, n),
    )


@pytest.fixture(params=[0o022, 0o077, 0o002], ids=["umask022", "umask077", "umask002"])
def umask(request):
    """The process umask set to 022, 077 and 002 for the test (restored after): file-mode
    tests of every writer (tests/test_io.py, figures, DSMC run files, --output)."""
    old = os.umask(request.param)
    try:
        yield request.param
    finally:
        os.umask(old)


@pytest.fixture(params=[2, 3], ids=["d2", "d3"])
def dimension(request):
    return request.param


def assert_close_report(actual, expected, *, rtol, atol=0.0, inputs=None, what="value"):
    """np.allclose with a failure message listing every bad point (scipy.special style)."""
    actual = np.asarray(actual, dtype=float)
    expected = np.asarray(expected, dtype=float)
    bad = ~np.isclose(actual, expected, rtol=rtol, atol=atol)
    if np.any(bad):
        lines = [f"{int(bad.sum())} of {bad.size} {what}s differ (rtol={rtol}, atol={atol}):"]
        for idx in zip(*np.nonzero(np.atleast_1d(bad))):
            a = np.atleast_1d(actual)[idx]
            e = np.atleast_1d(expected)[idx]
            where = "" if inputs is None else f" at {inputs(idx)}"
            rel = abs(a - e) / max(abs(e), 1e-300)
            lines.append(f"  {what}={a!r} expected={e!r} rel.err={rel:.3e}{where}")
        raise AssertionError("\n".join(lines))
