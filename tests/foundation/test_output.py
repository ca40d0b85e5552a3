"""hea_core.output: NaN is refused in JSON unless a caller turned it into None on purpose."""

import math

import pytest

from hea_core.errors import ModelError
from hea_core.output import dumps, nan_to_none


def test_nan_to_none_is_recursive_and_keeps_numbers():
    doc = {"a": [1.0, math.nan, (2, math.inf)], "b": {"c": -math.inf, "d": "x"}}
    assert nan_to_none(doc) == {"a": [1.0, None, [2, None]], "b": {"c": None, "d": "x"}}
    assert dumps(nan_to_none(doc), indent=None) == '{"a": [1.0, null, [2, null]], "b": {"c": null, "d": "x"}}'


def test_a_nan_left_in_is_an_error():
    with pytest.raises(ModelError, match="non-finite"):
        dumps({"a": math.nan})
