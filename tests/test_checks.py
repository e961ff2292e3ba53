"""The shared input checks: the value back when valid, else one ValueError naming the parameter and the value."""

from __future__ import annotations

import numpy as np
import pytest

from clearwater._checks import positive_int


@pytest.mark.parametrize("value, expected", [(1, 1), (15, 15), (3.0, 3), (np.int64(7), 7)])
def test_positive_int_returns_the_whole_number_as_int(value, expected):
    out = positive_int(value, name="patch")
    assert out == expected and type(out) is int


@pytest.mark.parametrize("value", [0, -2, 2.5, True, False])
def test_positive_int_names_the_parameter_and_the_value(value):
    with pytest.raises(ValueError, match=rf"^radius must be a positive integer, got {value!r}$"):
        positive_int(value, name="radius")


def test_positive_int_says_the_unit_when_given():
    with pytest.raises(ValueError, match=r"^patch must be a positive integer \(pixels\), got 0$"):
        positive_int(0, name="patch", unit="pixels")


def test_one_of_returns_a_valid_choice():
    from clearwater._checks import one_of

    assert one_of("min", ("mean", "min"), name="reduce") == "min"
    assert one_of("cat02", {"cat02": 1, "hpe": 2}, name="cat") == "cat02"


@pytest.mark.parametrize("value", ["median", "", None, 3])
def test_one_of_lists_the_valid_choices_and_the_value(value):
    from clearwater._checks import one_of

    with pytest.raises(ValueError, match=rf"^reduce must be one of mean, min, max; got {value!r}$"):
        one_of(value, ("mean", "min", "max"), name="reduce")
