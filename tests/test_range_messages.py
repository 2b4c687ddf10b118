"""Every range message is true of the value it rejects: it names the parameter, the value
after "got" reads back as that value, and the interval it states does not contain it
(property tests over random bad values of every mixture parameter and of check_range)."""

import math
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from granmix.mixture import Mixture, ParameterError, check_range, range_text

MESSAGE = re.compile(r"^(\w+) must be a finite number in ([\[(])(\S+), (\S+)([\])]), "
                     r"got (\S+)( \(\d+ of \d+ values out of range\))?$")

#: the allowed interval of each field of Mixture: (low, high, low_open, high_open)
FIELDS = {
    "mole_fraction": (0.0, 1.0, False, False),
    "mass_ratio": (0.0, None, True, False),
    "diameter_ratio": (0.0, None, True, False),
    "alpha_11": (0.0, 1.0, True, False),
    "alpha_22": (0.0, 1.0, True, False),
    "alpha_12": (0.0, 1.0, True, False),
}


def _inside(v, low, high, low_open, high_open):
    if not math.isfinite(v):
        return False
    if low is not None and (v <= low if low_open else v < low):
        return False
    return not (high is not None and (v >= high if high_open else v > high))


def _check_message(text, name, value):
    m = MESSAGE.match(text)
    assert m, text
    got_name, lb, lo, hi, hb, got, _ = m.groups()
    assert got_name == name
    got = float(got)
    assert got == value or (math.isnan(got) and math.isnan(value)), text
    # the stated interval of finite numbers does not contain the value
    stated = _inside(value, float(lo), float(hi), lb == "(", hb == ")")
    assert not stated, text
    # an end at infinity is written open (inf and nan are never allowed)
    assert not (lo == "-inf" and lb == "["), text
    assert not (hi == "inf" and hb == "]"), text


def _bad(low, high, low_open, high_open):
    near = [x for x in (low, high) if x is not None]
    edges = [np.nextafter(x, d) for x in near for d in (-np.inf, np.inf)] + near
    return st.one_of(
        st.floats(allow_nan=True, allow_infinity=True),
        st.sampled_from([math.nan, math.inf, -math.inf, *edges]),
    ).filter(lambda v: not _inside(v, low, high, low_open, high_open))


@pytest.mark.parametrize("name", list(FIELDS))
@settings(max_examples=60, deadline=None, derandomize=True)
@given(data=st.data(), as_array=st.booleans())
def test_mixture_messages_are_true_of_the_rejected_value(name, data, as_array):
    value = data.draw(_bad(*FIELDS[name]))
    kwargs = dict(dimension=3, mole_fraction=0.5, mass_ratio=1.0, diameter_ratio=1.0,
                  alpha_11=0.9, alpha_22=0.9, alpha_12=0.9)
    kwargs[name] = np.array([0.5, value]) if as_array else value
    with pytest.raises(ParameterError) as info:
        Mixture(**kwargs)
    _check_message(str(info.value), name, value)


bounds = st.one_of(st.none(), st.floats(-1e6, 1e6, allow_subnormal=False))


@settings(max_examples=200, deadline=None, derandomize=True)
@given(low=bounds, high=bounds, low_open=st.booleans(), high_open=st.booleans(),
       data=st.data())
def test_check_range_messages_are_true_of_the_rejected_value(low, high, low_open, high_open,
                                                             data):
    if low is not None and high is not None and low > high:
        low, high = high, low
    value = data.draw(_bad(low, high, low_open, high_open))
    with pytest.raises(ParameterError) as info:
        check_range("some_parameter", value, low=low, high=high, low_open=low_open,
                    high_open=high_open)
    _check_message(str(info.value), "some_parameter", value)


def test_range_text():
    assert range_text(0.0, None, low_open=True) == "(0, inf)"
    assert range_text(None, 2.0, high_open=True) == "(-inf, 2)"
    assert range_text(0.0, 1.0, low_open=True) == "(0, 1]"
    assert range_text(None, None) == "(-inf, inf)"


@pytest.mark.parametrize("value, text", [
    (math.inf, "mass_ratio must be a finite number in (0, inf), got inf"),
    (0.0, "mass_ratio must be a finite number in (0, inf), got 0"),
    (math.nan, "mass_ratio must be a finite number in (0, inf), got nan"),
])
def test_mass_ratio_messages(value, text):
    with pytest.raises(ParameterError) as info:
        Mixture(3, 0.5, value)
    assert str(info.value) == text
